"""The quaternion and Euler forms are one model; the hybrid rhs picks the medium by depth."""

import numpy as np
import pytest

from model import functions
from model.frames import euler_rate_matrix, euler_to_quat, quat_rate
from model.parameters import Parameters

P = Parameters()
PV = P.vector()
RNG = np.random.default_rng(5)


def _state_pair():
    e = RNG.uniform([-1, -1, -1, -2.5, -1.3, -3], [1, 1, 1, 2.5, 1.3, 3])
    nu = RNG.normal(size=6)
    q = np.asarray(euler_to_quat(*e[3:6])).ravel()
    return np.r_[e[:3], q, nu], np.r_[e, nu]


@pytest.mark.parametrize("medium", [0, 1, 2])
def test_euler_and_quaternion_forms_agree(medium):
    fq, fe = functions.get("rhs"), functions.get("rhs_euler")
    for _ in range(50):
        xq, xe = _state_pair()
        u = np.r_[RNG.uniform(0, 1500, 4), RNG.uniform(-1.5, 1.5), RNG.normal(size=6)]
        dq = np.asarray(fq(xq, u, PV, medium)).ravel()
        de = np.asarray(fe(xe, u, PV, medium)).ravel()
        assert np.allclose(dq[0:3], de[0:3], rtol=1e-12, atol=1e-12)
        assert np.allclose(dq[7:13], de[6:12], rtol=1e-12, atol=1e-12)
        # the quaternion rate maps to the Euler rate
        qdot = np.asarray(quat_rate(xq[3:7], xq[10:13])).ravel()
        assert np.allclose(dq[3:7], qdot, atol=1e-14)
        assert np.allclose(de[3:6], np.asarray(euler_rate_matrix(xe[3], xe[4]) @ xe[9:12]).ravel(), atol=1e-12)


def test_hybrid_rhs_uses_the_medium_of_the_depth():
    fh, f = functions.get("rhs_hybrid"), functions.get("rhs")
    xq, _ = _state_pair()
    u = np.r_[[300.0] * 4, 0.4, np.zeros(6)]
    for z, medium in ((-0.2, 0), (0.0, 1), (P["z_delta"] / 2, 1), (P["z_delta"], 2), (3.0, 2)):
        xq[2] = z
        assert np.allclose(np.asarray(fh(xq, u, PV)).ravel(), np.asarray(f(xq, u, PV, medium)).ravel(), atol=0)
    for name, medium in (("rhs_air", 0), ("rhs_transition", 1), ("rhs_water", 2)):
        assert np.allclose(np.asarray(functions.get(name)(xq, u, PV)).ravel(),
                           np.asarray(f(xq, u, PV, medium)).ravel(), atol=0)


def test_exact_jacobian_equals_finite_differences():
    J = functions.rhs_jacobian("rhs")
    f = functions.get("rhs")
    xq, _ = _state_pair()
    u = np.r_[[600.0] * 4, 0.7, np.zeros(6)]
    _, A, B = J(xq, u, PV, 2)
    A, B = np.asarray(A), np.asarray(B)
    h = 1e-6
    for i in range(13):
        d = np.zeros(13)
        d[i] = h
        fd = (np.asarray(f(xq + d, u, PV, 2)) - np.asarray(f(xq - d, u, PV, 2))).ravel() / (2 * h)
        assert np.allclose(A[:, i], fd, rtol=1e-6, atol=1e-6)


def test_plant_with_effects_off_is_the_paper_model():
    fp, f = functions.get("plant_rhs"), functions.get("rhs")
    for medium in (0, 1, 2):
        for _ in range(30):
            xq, _ = _state_pair()
            xq[2] = RNG.uniform(-0.1, 0.2)
            u = np.r_[RNG.uniform(-300, 1500, 4), RNG.uniform(-1.5, 1.5), RNG.normal(size=6)]
            a = np.asarray(f(xq, u, PV, medium)).ravel()
            b = np.asarray(fp(np.r_[xq, RNG.normal(size=5)], u, PV, medium)).ravel()
            assert np.array_equal(a, b[:13])
            assert np.all(b[13:] == 0)


def test_all_parameters_are_symbolic_inputs():
    """Changing any paper parameter at run time changes some Function's value (no constant folding)."""
    from model.parameters import PAPER_NAMES, NAMES

    xq, _ = _state_pair()
    xq[2] = 0.02
    u = np.r_[[800.0, 700, 750, 820], 0.3, np.zeros(6)]
    base = {m: np.asarray(functions.get("rhs")(xq, u, PV, m)).ravel() for m in (0, 1, 2)}
    depths = (0.042, 0.055)
    nm_base = {(m, z): float(functions.get("next_medium")(m, z, PV)) for m in (0, 1, 2) for z in depths}
    for name in PAPER_NAMES:
        p = list(PV)
        i = NAMES.index(name)
        p[i] = p[i] * 1.1 if p[i] != 0 else 0.01
        changed = any(not np.allclose(np.asarray(functions.get("rhs")(xq, u, p, m)).ravel(), base[m], rtol=0, atol=0)
                      for m in (0, 1, 2))
        changed = changed or any(float(functions.get("next_medium")(m, z, p)) != nm_base[m, z] for (m, z) in nm_base)
        assert changed, name
