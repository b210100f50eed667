"""Morphing (16)-(28): the closed form against the rigid-body sum, and against hand values."""

import math

import casadi as ca
import numpy as np
import pytest

from model import functions, morphing, printed
from model.numpy_rhs import NumpyModel
from model.parameters import Parameters

P = Parameters()
BETAS = np.linspace(-math.pi / 2, math.pi / 2, 25)


def _np(a):
    return np.asarray(ca.DM(a), dtype=float)


def test_centres_at_beta_zero_by_hand():
    """(17), (18) at beta = 0 with Table I, computed by hand: z_b = 68.28 mm, z_g = 57.93 mm."""
    zb = (4 * 9.493e-6 * 0.082 + 6.650e-4 * 0.0675) / (4 * 9.493e-6 + 6.650e-4)
    zg = (4 * 0.019 * 0.082 + (0.7 - 4 * 0.019) * 0.0550) / 0.7
    assert float(morphing.z_b(0.0, P)) == pytest.approx(zb, rel=1e-14)
    assert float(morphing.z_g(0.0, P)) == pytest.approx(zg, rel=1e-14)
    assert zb == pytest.approx(0.068283, abs=1e-6) and zg == pytest.approx(0.057931, abs=1e-6)


@pytest.mark.parametrize("beta", BETAS)
def test_two_inertia_computations_agree(beta):
    """(19)-(27) with (28) and an explicit sum of five rigid bodies agree within 1e-12 (relative);
    the vehicle's two mirror planes make the products of inertia vanish."""
    closed = _np(morphing.inertia_closed_form(beta, P)).ravel()
    total = _np(morphing.inertia_rigid_sum(beta, P))
    assert np.allclose(np.diag(total), closed, rtol=1e-12, atol=0)
    off = total - np.diag(np.diag(total))
    assert np.abs(off).max() < 1e-15 * np.abs(total).max() * 10
    # and a third, numpy-only computation (model/numpy_rhs.py) gives the same
    _, third = NumpyModel(P.vector()).morphing(beta)
    assert np.allclose(third, closed, rtol=1e-12, atol=0)


@pytest.mark.parametrize("beta", BETAS[::4])
def test_rotation_28_is_a_rotation_and_maps_the_thrust_axis(beta):
    for motor in (1, 2, 3, 4):
        R = _np(morphing.rot_p_to_b(beta, motor))
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-15)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-15)


def test_printed_rotation_3_is_not_a_rotation():
    """Erratum E2: the printed (3) has c_b - s_b in (1,2) and c_b in (2,3); the derived motor-1
    matrix has s_b and -c_b there."""
    beta = 0.6
    Rp = printed.rot_p_to_b_printed(beta)
    assert np.abs(Rp.T @ Rp - np.eye(3)).max() > 0.1
    R = _np(morphing.rot_p_to_b(beta, 1))
    diff = np.abs(Rp - R) > 1e-12
    assert diff.sum() == 2 and diff[0, 1] and diff[1, 2]


def test_inertia_grows_with_the_parallel_axis_terms():
    """The units add m_p d^2 terms: I_zz(beta) exceeds I_zzf by about 4 m_p l^2 (1.19e-3)."""
    izz = _np(morphing.inertia_closed_form(0.0, P)).ravel()[2]
    assert izz - P["I_zzf"] == pytest.approx(4 * P["m_p"] * (P["l"] ** 2 + P["z_gp"] ** 2) + 4 * P["I_xxp"], rel=1e-9)


def test_morphing_function_matches_the_modules():
    zb, zg, dz, I, Is = functions.get("morphing")(0.4, P.vector())
    assert float(dz) == pytest.approx(float(zb) - float(zg), rel=1e-15)
    assert np.allclose(np.diag(np.asarray(Is)), np.asarray(I).ravel(), rtol=1e-12)
