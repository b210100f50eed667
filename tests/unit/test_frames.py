"""Rotations (1), (2) and the quaternion kinematics; the printed (1) against the derived one."""

import math

import casadi as ca
import numpy as np
import pytest

from model import frames, printed

RNG = np.random.default_rng(7)
ANGLES = [tuple(RNG.uniform([-math.pi, -1.5, -math.pi], [math.pi, 1.5, math.pi])) for _ in range(50)]


def _np(a):
    return np.asarray(ca.DM(a), dtype=float)


@pytest.mark.parametrize("phi, theta, psi", ANGLES)
def test_zyx_rotation_is_orthonormal_and_equals_the_quaternion_one(phi, theta, psi):
    R = _np(frames.rot_zyx(phi, theta, psi))
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    q = frames.euler_to_quat(phi, theta, psi)
    assert np.allclose(_np(frames.quat_to_rot(q)), R, atol=1e-14)
    # and it is Rz(psi) Ry(theta) Rx(phi), built from elementary rotations
    Rx = np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)], [0, math.sin(phi), math.cos(phi)]])
    Ry = np.array([[math.cos(theta), 0, math.sin(theta)], [0, 1, 0], [-math.sin(theta), 0, math.cos(theta)]])
    Rz = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]])
    assert np.allclose(Rz @ Ry @ Rx, R, atol=1e-14)


def test_printed_rotation_1_is_not_a_rotation():
    """Erratum E1: the printed (1) has c_theta in entries (1,2), (2,2); off by up to ~1 in an entry."""
    phi, theta, psi = 0.4, 1.2, -0.3
    Rp = printed.rot_zyx_printed(phi, theta, psi)
    R = _np(frames.rot_zyx(phi, theta, psi))
    assert np.abs(Rp.T @ Rp - np.eye(3)).max() > 0.15
    diff = np.abs(Rp - R) > 1e-12
    assert diff.sum() == 2 and diff[0, 1] and diff[1, 1]
    # at theta = pi/4 s_theta = c_theta and the print coincides with the derivation
    assert np.allclose(printed.rot_zyx_printed(phi, math.pi / 4, psi), _np(frames.rot_zyx(phi, math.pi / 4, psi)))


@pytest.mark.parametrize("phi, theta, psi", ANGLES[:20])
def test_euler_rate_matrix_2_matches_the_quaternion_kinematics(phi, theta, psi):
    w = RNG.normal(size=3)
    q = _np(frames.euler_to_quat(phi, theta, psi)).ravel()
    qdot = _np(frames.quat_rate(q, w)).ravel()
    h = 1e-6
    e1 = _np(frames.quat_to_euler(q + h * qdot)).ravel()
    e0 = _np(frames.quat_to_euler(q - h * qdot)).ravel()
    numeric = (e1 - e0) / (2 * h)
    analytic = _np(frames.euler_rate_matrix(phi, theta) @ w).ravel()
    assert np.allclose(numeric, analytic, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("phi, theta, psi", ANGLES[:20])
def test_euler_quaternion_round_trip(phi, theta, psi):
    e = _np(frames.quat_to_euler(frames.euler_to_quat(phi, theta, psi))).ravel()
    assert np.allclose(e, [phi, theta, psi], atol=1e-12)


def test_quaternion_stabilisation_leaves_unit_norm_alone_and_pulls_back():
    q = _np(frames.euler_to_quat(0.1, 0.2, 0.3)).ravel()
    w = np.array([0.3, -0.2, 0.5])
    assert float(q @ _np(frames.quat_rate(q, w)).ravel()) == pytest.approx(0.0, abs=1e-15)
    q2 = 1.01 * q
    assert float(q2 @ _np(frames.quat_rate(q2, w)).ravel()) < 0  # norm shrinks back
