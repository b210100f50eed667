"""Dynamics (5)-(9), (29)-(36): invariants, an independent Newton-Euler, the printed forms."""

import math

import casadi as ca
import numpy as np
import pytest

from model import dynamics, functions, morphing, printed
from model.frames import rot_zyx
from model.numpy_rhs import NumpyModel
from model.parameters import Parameters

P = Parameters()
PV = P.vector()
RNG = np.random.default_rng(11)
BETAS = np.linspace(-math.pi / 2, math.pi / 2, 19)


def _np(a):
    return np.asarray(ca.DM(a), dtype=float)


@pytest.mark.parametrize("beta", BETAS[::3])
def test_coriolis_is_skew_and_does_no_work(beta):
    """nu^T C(nu) nu = 0 for random nu, for C_RB and C_A, and C(nu) = -C(nu)^T."""
    for M in (_np(dynamics.rigid_body_mass(beta, P)), _np(dynamics.added_mass(P))):
        for _ in range(20):
            nu = RNG.normal(size=6) * [2, 2, 2, 3, 3, 3]
            C = _np(dynamics.coriolis(ca.DM(M), ca.DM(nu)))
            assert abs(nu @ C @ nu) < 1e-13 * (1 + np.abs(C).max() * nu @ nu)
            assert np.allclose(C, -C.T, atol=1e-15)


@pytest.mark.parametrize("beta", BETAS)
@pytest.mark.parametrize("medium", [0, 1, 2])
def test_mass_matrix_symmetric_positive_definite(beta, medium):
    M = _np(functions.get("mass_matrix")(beta, PV, medium))
    assert np.allclose(M, M.T, atol=0)
    assert np.linalg.eigvalsh(M).min() > 0.07
    # the pattern solve_mass relies on: couplings u-q and v-p only
    pattern = np.zeros((6, 6), bool)
    pattern[np.diag_indices(6)] = True
    pattern[0, 4] = pattern[4, 0] = pattern[1, 3] = pattern[3, 1] = True
    assert np.all(M[~pattern] == 0.0)


def test_added_mass_symmetric_where_print_is_not():
    """Erratum E6: the printed (33) swaps (1,5) and (2,4); the symmetric one agrees with (35)."""
    MA = _np(dynamics.added_mass(P))
    MAp = printed.added_mass_printed(P)
    assert np.allclose(MA, MA.T)
    assert not np.allclose(MAp, MAp.T)
    assert MA[0, 4] == -P["X_qdot"] and MA[1, 3] == -P["Y_pdot"]
    # (35): a = M_A11 v + M_A12 w, b = M_A21 v + M_A22 w with the printed a_i, b_i
    nu = RNG.normal(size=6)
    u, v, w, p, q, r = nu
    a = -np.array([P["X_udot"] * u + P["X_qdot"] * q, P["Y_vdot"] * v + P["Y_pdot"] * p, P["Z_wdot"] * w])
    b = -np.array([P["K_pdot"] * p + P["Y_pdot"] * v, P["M_qdot"] * q + P["X_qdot"] * u, P["N_rdot"] * r])
    assert np.allclose(MA @ nu, np.r_[a, b], atol=1e-15)
    assert not np.allclose(MAp @ nu, np.r_[a, b], atol=1e-6)


def test_rigid_body_mass_has_the_inertia_about_the_cob():
    """Erratum E5: (30) shows I_g on the diagonal; about the CoB it is I_g + m dz^2 (x, y)."""
    beta = 0.3
    dz = float(morphing.dz(beta, P))
    Ig = _np(morphing.inertia_closed_form(beta, P)).ravel()
    M = _np(dynamics.rigid_body_mass(beta, P))
    Mp = printed.rigid_body_mass_printed(P["m"], dz, Ig)
    assert np.allclose(np.diag(M) - np.diag(Mp), [0, 0, 0, P["m"] * dz**2, P["m"] * dz**2, 0], atol=1e-16)
    off = ~np.eye(6, dtype=bool)
    assert np.allclose(M[off], Mp[off], atol=0)


@pytest.mark.parametrize("k", [0, 1])
def test_restoring_moment_rights_the_vehicle(k):
    """Erratum E4: a tilt phi > 0 (or theta > 0) must meet a moment -g that turns it back: weight
    at the CoG dz below the origin, dz G sin; the printed (14) pushes it over, with B."""
    beta = 0.0
    dz = float(morphing.dz(beta, P))
    for phi, theta in ((0.3, 0.0), (0.0, 0.3), (-0.2, 0.25)):
        down = _np(rot_zyx(phi, theta, 0.0))[2]
        g = _np(dynamics.restoring(ca.DM(down), beta, P, k)).ravel()
        assert g[3] == pytest.approx(dz * P.G * math.cos(theta) * math.sin(phi), rel=1e-14, abs=1e-16)
        assert g[4] == pytest.approx(dz * P.G * math.sin(theta), rel=1e-14, abs=1e-16)
        assert g[5] == 0.0
        if phi:
            assert -g[3] * phi < 0  # restoring
        gp = printed.restoring_printed(phi, theta, P.G, P["B"], dz, k)
        assert np.allclose(gp[:3], g[:3], rtol=1e-14)  # force rows: as printed
        if theta:
            assert -gp[4] * theta > 0  # the printed moment would tip it further
        assert gp[4] == pytest.approx(-g[4] * P["B"] / P.G, rel=1e-12)


@pytest.mark.parametrize("medium", [0, 1, 2])
def test_casadi_rhs_agrees_with_the_numpy_implementation(medium):
    f = functions.get("rhs_euler")
    nm = NumpyModel(PV)
    for _ in range(100):
        x = RNG.normal(size=12)
        x[4] = RNG.uniform(-1.3, 1.3)
        u = np.r_[RNG.uniform(-500, 1500, 4), RNG.uniform(-1.57, 1.57), RNG.normal(size=6)]
        a = _np(f(x, u, PV, medium)).ravel()
        b = nm.rhs_euler(x, u, medium)
        assert np.allclose(a, b, rtol=1e-11, atol=1e-12)


def test_air_dynamics_equal_newton_euler_about_the_cog():
    """An independent derivation: Newton and Euler at the CoG, moved to the CoB origin.

    v_G = v + w x r_g;  m (v_G' + w x v_G) = F;  I_g w' + w x I_g w = M_O - r_g x F;
    v' = v_G' - w' x r_g. F and M_O: weight and thrust (no hydrodynamics in air).
    """
    f = functions.get("rhs_euler")
    for _ in range(50):
        x = RNG.normal(size=12)
        x[4] = RNG.uniform(-1.2, 1.2)
        beta = RNG.uniform(-1.5, 1.5)
        u = np.r_[RNG.uniform(0, 1500, 4), beta, RNG.normal(size=6)]
        dz = float(morphing.dz(beta, P))
        Ig = np.diag(_np(morphing.inertia_closed_form(beta, P)).ravel())
        rg = np.array([0, 0, dz])
        R = _np(rot_zyx(*x[3:6]))
        v, w = x[6:9], x[9:12]
        wrench = NumpyModel(PV).wrench(beta, u[0:4], False) + u[5:11]
        F = wrench[:3] + P.G * R[2]
        M_O = wrench[3:] + np.cross(rg, P.G * R[2])
        vG = v + np.cross(w, rg)
        wdot = np.linalg.solve(Ig, M_O - np.cross(rg, F) - np.cross(w, Ig @ w))
        vGdot = F / P["m"] - np.cross(w, vG)
        vdot = vGdot - np.cross(wdot, rg)  # body-frame derivative of v_G = v + w x r_g
        xdot = _np(f(x, u, PV, 0)).ravel()
        assert np.allclose(xdot[6:9], vdot, rtol=1e-10, atol=1e-10)
        assert np.allclose(xdot[9:12], wdot, rtol=1e-10, atol=1e-10)


def test_printed_coriolis_31_is_not_a_6x6_matrix():
    """Erratum E7: the printed (31) has 12 rows of 6 entries; the model uses Fossen's (3.46)."""
    assert printed.c_rb_printed_shape() != (6, 6)


def test_medium_flags():
    for medium, flags in ((0, (0, 0)), (1, (1, 0)), (2, (1, 1))):
        k, kp = dynamics.medium_flags(medium)
        assert (float(k), float(kp)) == flags
