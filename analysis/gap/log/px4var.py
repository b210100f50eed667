"""The estimator's own uncertainty of each state column, from a PX4 ULog: ``sigma_*`` columns.

EKF2 logs the diagonal of its state covariance and summary accuracies. Each group of columns
takes the first source the log has, in this order (standard deviations, the units of the
column; linearly interpolated onto the log's samples):

=====================================  ====================================================
columns                                sources, in order
=====================================  ====================================================
``sigma_x sigma_y sigma_z`` (m)        1. ``estimator_states.covariances`` (v1.12 on)
                                       2. ``estimator_status.covariances`` (v1.11 and older)
                                       3. ``vehicle_local_position.eph epv``: ``sigma_x =
                                          sigma_y = eph / sqrt 2``, ``sigma_z = epv``
``sigma_u sigma_v sigma_w`` (m/s)      1., 2. as above (NED velocity variances); 3.
                                       ``evh / sqrt 2`` north and east, ``evv`` down; all
                                       rotated into the body frame, ``diag(R^T C R)``
``sigma_phi sigma_theta sigma_psi``    1., 2. as above: quaternion variances through the
(rad)                                  Jacobian of the Euler angles; the 25-state EKF (v1.15
                                       on, ``states[24]`` present) logs rotation-error
                                       variances instead, taken as roll, pitch, yaw (small
                                       angles)
``sigma_p sigma_q sigma_r`` (rad/s)    the parameter ``EKF2_GYR_NOISE`` (constant)
=====================================  ====================================================

Covariance layouts: the 24-state EKF (``states[0..23]``) orders its states quaternion 0-3,
velocity NED 4-6, position NED 7-9 (then biases, magnetic field, wind); the 25-state one
rotation error 0-2, velocity 3-5, position 6-8 in ``covariances``. The diagnosis's noise floor
is estimated from the data unless ``--noise log`` asks for these columns' standard deviations
(:func:`analysis.gap.evidence.noise.with_log_sigmas`, docs/diagnosis.md).
"""

from __future__ import annotations

import math

import numpy as np

from .quat import euler_of_quat

__all__ = ["estimator_sigmas", "layout_of"]


def layout_of(tp, topic: str) -> dict | None:
    """Indices of the attitude, velocity and position variances in ``topic.covariances``."""
    d = tp.data.get(topic)
    if d is None or "covariances[9]" not in d:
        return None
    if topic == "estimator_states" and "states[24]" in d:
        return {"att": (0, 1, 2), "vel": (3, 4, 5), "pos": (6, 7, 8), "kind": "rotation"}
    return {"att": (0, 1, 2, 3), "vel": (4, 5, 6), "pos": (7, 8, 9), "kind": "quaternion"}


def _interp(t_src, v, t_us):
    return np.column_stack([np.interp(t_us.astype(float), t_src.astype(float), c) for c in v.T])


def _euler_jacobian(q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """d(phi, theta, psi) / d(q) (N, 3, 4) by central differences."""
    J = np.empty((len(q), 3, 4))
    for j in range(4):
        dq = np.zeros(4)
        dq[j] = eps
        d = euler_of_quat(q + dq) - euler_of_quat(q - dq)
        d[:, [0, 2]] = (d[:, [0, 2]] + math.pi) % (2 * math.pi) - math.pi
        J[:, :, j] = d / (2 * eps)
    return J


def _sd(var):
    return np.sqrt(np.clip(var, 0.0, None))


def estimator_sigmas(tp, t_us: np.ndarray, q: np.ndarray, R: np.ndarray) -> tuple[dict, list]:
    """The ``sigma_*`` columns the log has sources for, and their mapping entries.

    Parameters
    ----------
    tp : analysis.gap.log.px4.Topics
    t_us : ndarray (N,)
        The log's sample times (us, the ULog's clock).
    q : ndarray (N, 4)
        Attitude quaternions at those times.
    R : ndarray (N, 3, 3)
        Rotations body -> NED at those times.

    Returns
    -------
    columns : dict of str to ndarray (N,)
    entries : list of (columns, source, conversion)
        The mapping's lines.
    """
    cols, entries = {}, []
    qn = q / np.linalg.norm(q, axis=1, keepdims=True)
    cov = None
    for topic in ("estimator_states", "estimator_status"):
        lay = layout_of(tp, topic)
        if lay is not None:
            n = sum(1 for k in tp.data[topic] if k.startswith("covariances["))
            c = np.column_stack([tp.data[topic][f"covariances[{i}]"].astype(float) for i in range(n)])
            cov = (topic, lay, _interp(tp.times(topic), c, t_us))
            break
    lp = tp.data.get("vehicle_local_position", {})
    tl = tp.times("vehicle_local_position") if lp else None
    # position
    if cov is not None:
        topic, lay, c = cov
        var = c[:, list(lay["pos"])]
        src = f"{topic}.covariances[{lay['pos'][0]}..{lay['pos'][-1]}]"
        conv = f"sqrt of the NED position variances ({lay['kind']} layout)"
    elif "eph" in lp and "epv" in lp:
        e = _interp(tl, np.column_stack([lp["eph"], lp["epv"]]).astype(float), t_us)
        var = np.column_stack([e[:, 0] ** 2 / 2, e[:, 0] ** 2 / 2, e[:, 1] ** 2])
        src, conv = "vehicle_local_position.eph epv", "sigma_x = sigma_y = eph / sqrt 2, sigma_z = epv"
    else:
        var = None
    if var is not None:
        for i, name in enumerate(("sigma_x", "sigma_y", "sigma_z")):
            cols[name] = _sd(var[:, i])
        entries.append(("sigma_x sigma_y sigma_z", src, conv))
    # velocity
    if cov is not None:
        topic, lay, c = cov
        var = c[:, list(lay["vel"])]
        src = f"{topic}.covariances[{lay['vel'][0]}..{lay['vel'][-1]}]"
        conv = "NED velocity variances rotated into the body frame, sqrt diag(R^T C R)"
    elif "evh" in lp and "evv" in lp:
        e = _interp(tl, np.column_stack([lp["evh"], lp["evv"]]).astype(float), t_us)
        var = np.column_stack([e[:, 0] ** 2 / 2, e[:, 0] ** 2 / 2, e[:, 1] ** 2])
        src, conv = "vehicle_local_position.evh evv", "evh / sqrt 2 north and east, evv down, rotated into the body frame"
    else:
        var = None
    if var is not None:
        body = np.einsum("nji,nj->ni", R**2, var)
        for i, name in enumerate(("sigma_u", "sigma_v", "sigma_w")):
            cols[name] = _sd(body[:, i])
        entries.append(("sigma_u sigma_v sigma_w", src, conv))
    # attitude
    if cov is not None:
        topic, lay, c = cov
        var = c[:, list(lay["att"])]
        if lay["kind"] == "quaternion":
            J = _euler_jacobian(qn)
            eul = np.einsum("nij,nj->ni", J**2, var)
            conv = "quaternion variances through the Jacobian of the ZYX Euler angles"
        else:
            eul = var
            conv = "rotation-error variances taken as roll, pitch, yaw (small angles)"
        for i, name in enumerate(("sigma_phi", "sigma_theta", "sigma_psi")):
            cols[name] = _sd(eul[:, i])
        entries.append(("sigma_phi sigma_theta sigma_psi",
                                f"{topic}.covariances[{lay['att'][0]}..{lay['att'][-1]}]", conv))
    # rates
    g = tp.params.get("EKF2_GYR_NOISE")
    if g is not None and g > 0:
        for name in ("sigma_p", "sigma_q", "sigma_r"):
            cols[name] = np.full(len(t_us), float(g))
        entries.append(("sigma_p sigma_q sigma_r", "parameter EKF2_GYR_NOISE",
                                "the estimator's gyro noise (rad/s), constant"))
    return cols, entries
