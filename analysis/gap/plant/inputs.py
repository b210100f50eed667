"""The actual motor speeds and tilt behind the logged commands, for a given plant.

The log holds the COMMANDED motor speeds and tilt. A plant with ``motor_lag`` or ``servo_lag``
(:mod:`model.effects`) responds through first-order lags,

    Omega_dot = (sat(omega_cmd) - Omega) / tau_m      (tau_m per medium of the propellers)
    beta_a_dot = (beta_cmd - beta_a) / tau_servo

with ``sat`` the water torque limit ``|omega| <= sqrt(Q_max_water / K_1M)``. With the commands
held between samples (zero-order hold, as the controller sends them) the lags have the exact
discrete solution computed here, so the plant's lag states at every sample follow from the
commands and the candidate's time constants alone: the fitted lag is exactly the model's.
With a lag off (``tau = 0``) the actual value is the (saturated) command. :func:`sensed_speeds`
is what a speed sensor (an ESC's rpm) reports of the motor states: clamped at the limit in water.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter

from model.dynamics import WATER

__all__ = ["ACTUATOR_PARAMS", "motor_speeds", "servo_tilt", "first_order_hold", "sensed_speeds"]

#: Every parameter :func:`motor_speeds` and :func:`servo_tilt` read (besides the switching
#: depths ``z_delta`` and ``z_hyst`` of the crossings): the actual inputs of two plants that
#: agree on these are the same (``tests/unit/test_gap_inputs.py`` checks it).
ACTUATOR_PARAMS = ("tau_m_air", "tau_m_water", "Q_max_water", "K_1M", "tau_servo")


def first_order_hold(cmd: np.ndarray, h: np.ndarray, tau: np.ndarray, x0) -> np.ndarray:
    """Exact response at the samples of ``x_dot = (cmd - x) / tau`` to a held ``cmd``.

    Parameters
    ----------
    cmd : ndarray (N,) or (N, k)
        Command at each sample, held to the next.
    h : ndarray (N - 1,)
        Sample spacings (s).
    tau : ndarray (N - 1,) or float
        Time constant over each interval (s); 0 means no lag (the state jumps to the command).
    x0 : float or ndarray (k,)
        State at the first sample.

    Returns
    -------
    ndarray like ``cmd``
        The state at every sample (``x[0] = x0``).
    """
    cmd = np.asarray(cmd, dtype=float)
    squeeze = cmd.ndim == 1
    c = cmd[:, None] if squeeze else cmd
    tau = np.broadcast_to(np.asarray(tau, dtype=float), h.shape)
    a = np.where(tau > 0, np.exp(-h / np.maximum(tau, 1e-12)), 0.0)
    out = np.empty_like(c)
    out[0] = x0
    # x[k+1] = a_k x[k] + (1 - a_k) c[k]: one linear recursion with a varying pole. Runs of a
    # constant to 1e-7 (the jitter of logged times is far below) go through lfilter; where a
    # varies (non-uniform time, a change of medium) the runs are joined by a loop.
    change = np.flatnonzero(np.abs(np.diff(a)) > 1e-7) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(a)]])
    state = np.array(out[0], dtype=float)
    for s, e in zip(starts, ends):
        ak = a[s]
        drive = (1 - ak) * c[s:e]
        if ak == 0.0:
            seg = drive
        else:
            seg, _ = lfilter([1.0], [1.0, -ak], drive, axis=0, zi=(ak * state)[None, :])
        out[s + 1 : e + 1] = seg
        state = seg[-1]
    return out[:, 0] if squeeze else out


def _limit(P) -> float:
    q, k = P["Q_max_water"], P["K_1M"]
    return math.sqrt(q / k) if q > 0 and k > 0 else math.inf


def motor_speeds(cmd: np.ndarray, h: np.ndarray, medium: np.ndarray, P, z: np.ndarray | None = None) -> np.ndarray:
    """Actual motor speeds (N, 4) of a plant with parameters ``P`` for commanded ``cmd`` (N, 4).

    Returns the plant's motor states ``Omega``; the plant itself applies the torque limit to
    them in water, as :func:`model.effects.plant_rhs` does. Where the propellers enter or
    leave the water inside an interval, the interval is split at the crossing, located by
    linear interpolation of the depth ``z`` (if given) between the samples: the time constant
    and the limit change there, and the state at the entry decides the thrust for the next
    tenths of a second.
    """
    cmd = np.asarray(cmd, dtype=float)
    wet = np.asarray(medium) == WATER
    lim = _limit(P)
    sat = np.where(wet[:, None], np.clip(cmd, -lim, lim), cmd)
    ta, tw = P["tau_m_air"], P["tau_m_water"]
    if ta <= 0 and tw <= 0:
        return sat
    tau = np.where(wet[:-1], tw, ta)
    switches = np.flatnonzero(wet[:-1] != wet[1:])
    if not len(switches):
        return first_order_hold(sat, h, tau, sat[0])
    out = np.empty_like(cmd)
    out[0] = sat[0]
    pos = 0
    for k in switches:
        if k > pos:
            out[pos:k + 1] = first_order_hold(sat[pos:k + 1], h[pos:k], tau[pos:k], out[pos])
        alpha = 0.5
        if z is not None:
            b = P["z_delta"] if wet[k + 1] else P["z_delta"] - P["z_hyst"]
            dz = z[k + 1] - z[k]
            alpha = float(np.clip((b - z[k]) / dz, 0.0, 1.0)) if dz != 0 else 0.5
        t1, t2 = (tw, ta) if wet[k] else (ta, tw)
        c1 = np.clip(cmd[k], -lim, lim) if wet[k] else cmd[k]
        c2 = np.clip(cmd[k], -lim, lim) if wet[k + 1] else cmd[k]
        a1 = math.exp(-alpha * h[k] / t1) if t1 > 0 else 0.0
        a2 = math.exp(-(1 - alpha) * h[k] / t2) if t2 > 0 else 0.0
        mid = c1 + (out[k] - c1) * a1
        out[k + 1] = c2 + (mid - c2) * a2
        pos = k + 1
    if pos < len(cmd) - 1:
        out[pos:] = first_order_hold(sat[pos:], h[pos:], tau[pos:], out[pos])
    return out


def sensed_speeds(om: np.ndarray, medium: np.ndarray, limit: float) -> np.ndarray:
    """What a speed sensor sees: the motor state, clamped at the torque limit in water."""
    if limit <= 0 or not math.isfinite(limit):
        return om
    wet = (np.asarray(medium) == WATER)[:, None]
    return np.where(wet, np.clip(om, -limit, limit), om)


def servo_tilt(beta_cmd: np.ndarray, h: np.ndarray, P) -> np.ndarray:
    """Actual tilt (N,) of a plant with parameters ``P`` for the commanded tilt."""
    beta_cmd = np.asarray(beta_cmd, dtype=float)
    if P["tau_servo"] <= 0:
        return beta_cmd
    return first_order_hold(beta_cmd, h, P["tau_servo"], beta_cmd[0])
