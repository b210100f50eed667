"""Unit quaternions of PX4 (Hamilton ``[w x y z]``, body FRD to earth NED): Euler angles and
rotation matrices, vectorised over samples."""

from __future__ import annotations

import numpy as np

__all__ = ["euler_of_quat", "rot_of_quat"]


def euler_of_quat(q: np.ndarray) -> np.ndarray:
    """ZYX Euler angles ``[phi theta psi]`` (N, 3) of quaternions (N, 4); any norm."""
    w, x, y, z = q.T
    n = w * w + x * x + y * y + z * z
    phi = np.arctan2(2 * (w * x + y * z), w * w - x * x - y * y + z * z)
    theta = np.arcsin(np.clip(2 * (w * y - x * z) / n, -1, 1))
    psi = np.arctan2(2 * (w * z + x * y), w * w + x * x - y * y - z * z)
    return np.column_stack([phi, theta, psi])


def rot_of_quat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices body -> NED (N, 3, 3) of quaternions (N, 4), normalised first."""
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    R = np.empty((len(q), 3, 3))
    R[:, 0] = np.column_stack([w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)])
    R[:, 1] = np.column_stack([2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)])
    R[:, 2] = np.column_stack([2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z])
    return R
