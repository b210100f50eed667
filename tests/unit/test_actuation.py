"""Control effectiveness B_k(beta) from geometry against the printed (10)-(13)."""

import math

import casadi as ca
import numpy as np
import pytest

from model import actuation, printed
from model.numpy_rhs import NumpyModel
from model.parameters import Parameters

P = Parameters()
BETAS = np.linspace(-math.pi / 2, math.pi / 2, 37)
MEDIA = [("air", P["K_0T"], P["K_0M"]), ("water", P["K_1T"], P["K_1M"])]


def derived(beta, K_T, K_M):
    return np.asarray(ca.DM(actuation.control_effectiveness(beta, K_T, K_M, P)), dtype=float)


def print_(beta, K_T, K_M):
    return printed.control_effectiveness_printed(beta, K_T, K_M, P["l"], P["z_t"])


@pytest.mark.parametrize("beta", BETAS)
@pytest.mark.parametrize("medium, K_T, K_M", MEDIA)
def test_force_rows_and_pitch_row_equal_the_print(beta, medium, K_T, K_M):
    """Rows X, Y, Z (10) and M (12) as printed: the print is self-consistent there."""
    D, Pr = derived(beta, K_T, K_M), print_(beta, K_T, K_M)
    scale = np.abs(Pr).max()
    for row in (0, 1, 2, 4):
        assert np.allclose(D[row], Pr[row], rtol=0, atol=1e-14 * scale), row


@pytest.mark.parametrize("beta", BETAS)
@pytest.mark.parametrize("medium, K_T, K_M", MEDIA)
def test_roll_and_yaw_rows_differ_from_the_print_by_the_signs_of_errata_e3(beta, medium, K_T, K_M):
    """(11): the c_beta term has the opposite sign; (13): the K_T l c_beta term has the opposite sign."""
    cb, sb = math.cos(beta), math.sin(beta)
    l, zt = P["l"], P["z_t"]
    D = derived(beta, K_T, K_M)
    k1 = l * sb * K_T - cb * (K_M - zt * K_T)
    k3 = -K_T * l * cb - sb * K_M
    scale = np.abs(D).max()
    assert np.allclose(D[3], math.sqrt(2) / 2 * k1 * np.array(actuation.E_PHI), atol=1e-14 * scale)
    assert np.allclose(D[5], k3 * np.array(actuation.E_PSI), atol=1e-14 * scale)
    Pr = print_(beta, K_T, K_M)
    if abs(cb) > 1e-6:
        assert not np.allclose(D[3], Pr[3], atol=1e-3 * abs(D[3]).max())
        assert not np.allclose(D[5], Pr[5], atol=1e-3 * abs(D[5]).max())
    else:  # at beta = +-pi/2 the print is right
        assert np.allclose(D[[3, 5]], Pr[[3, 5]], atol=1e-14 * scale)


def test_signs_from_first_principles_at_beta_zero():
    """Motor 1 (front right) at beta = 0 pushes forward-left, perpendicular to its arm, from a
    point z_t above the CoB: pushing left above the CoB rolls the vehicle left (K < 0), and a
    forward-left push at the front right turns the nose left (N < 0)."""
    K_T, K_M = 1.0, 0.0
    col = derived(0.0, K_T, K_M)[:, 0]
    assert col[0] > 0 and col[1] < 0 and col[2] == pytest.approx(0.0, abs=1e-16)
    assert col[3] < 0
    assert col[5] < 0
    r = np.array([P["l"] / math.sqrt(2), P["l"] / math.sqrt(2), -P["z_t"]])
    f = np.array([1.0, -1.0, 0.0]) / math.sqrt(2)
    assert np.allclose(col[3:], np.cross(r, f), atol=1e-16)


def test_hover_at_pi_2_is_a_pure_vertical_force():
    u = np.ones(4) * 1e6
    tau = derived(math.pi / 2, P["K_0T"], P["K_0M"]) @ u
    assert tau[2] == pytest.approx(-4e6 * P["K_0T"], rel=1e-14)
    assert np.abs(tau[[0, 1, 3, 4, 5]]).max() < 1e-15


@pytest.mark.parametrize("beta", BETAS[::6])
def test_wrench_agrees_with_the_numpy_model(beta):
    rng = np.random.default_rng(3)
    omega = rng.uniform(-500, 1500, 4)
    u = omega * np.abs(omega)
    for wet, (_, K_T, K_M) in ((False, MEDIA[0]), (True, MEDIA[1])):
        a = derived(beta, K_T, K_M) @ u
        b = NumpyModel(P.vector()).wrench(beta, omega, wet)
        assert np.allclose(a, b, rtol=1e-13, atol=1e-16)


def test_thrust_input_is_signed_square():
    w = ca.DM([-3.0, 0.0, 2.0, 5.0])
    assert np.allclose(np.asarray(actuation.thrust_input(w)).ravel(), [-9.0, 0.0, 4.0, 25.0])
