"""The kinematics (1) and (2) along a log: ``R(phi, theta, psi)`` and ``T(phi, theta)`` of many
samples at once, from :mod:`model.frames` (one definition), mapped over chunks of samples and
compiled (:func:`model.compiled.compiled`); ``R v`` and ``T [p q r]`` of a log's states.

Used by the refusal checks (the kinematic relations, the thrust on the vertical) and by the
noise model (the kinematic residuals).
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from model.compiled import compiled
from model.frames import euler_rate_matrix, rot_zyx

__all__ = ["CHUNK", "attitude_maps", "kinematic_rates"]

#: Samples per call of the compiled rotation maps (the last chunk is padded).
CHUNK = 4096


@lru_cache(maxsize=None)
def _maps():
    """``R`` of (1) and ``T`` of (2), from :mod:`model.frames` (one definition), mapped over
    :data:`CHUNK` samples and compiled (:func:`model.compiled.compiled`)."""
    e = ca.SX.sym("e", 3)
    R, T = rot_zyx(e[0], e[1], e[2]), euler_rate_matrix(e[0], e[1])
    f = ca.Function("gap_frames", [e], [ca.reshape(R.T, 9, 1), ca.reshape(T.T, 9, 1)])
    return compiled(f.map(CHUNK, "serial"))


def attitude_maps(eul: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``R(phi, theta, psi)`` and ``T(phi, theta)`` (each (N, 3, 3)) of ZYX Euler angles (N, 3)."""
    n = len(eul)
    R, T = np.empty((n, 3, 3)), np.empty((n, 3, 3))
    f = _maps()
    buf = np.zeros((CHUNK, 3))
    for s in range(0, n, CHUNK):
        e = min(n, s + CHUNK)
        buf[: e - s] = eul[s:e]
        r, t = f(buf.ravel())
        R[s:e] = r.reshape(CHUNK, 3, 3)[: e - s]
        T[s:e] = t.reshape(CHUNK, 3, 3)[: e - s]
    return R, T


def kinematic_rates(y: np.ndarray, v: np.ndarray | None = None, maps=None) -> tuple[np.ndarray, np.ndarray]:
    """``R v`` (default ``v = [u v w]``) and ``T [p q r]`` (each (N, 3)) of the states ``y`` (N, 12);
    ``maps`` are the :func:`attitude_maps` of ``y`` if known."""
    R, T = attitude_maps(y[:, 3:6]) if maps is None else maps
    v = y[:, 6:9] if v is None else v
    return np.einsum("nij,nj->ni", R, v), np.einsum("nij,nj->ni", T, y[:, 9:12])
