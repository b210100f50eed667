"""Directional derivatives against central finite differences of fmi2GetDerivatives: the
paper's model (effects off, the fast variant) in each medium, and the plant with an effect
switched on (the full variant), every state (the lag states included) and input as a known."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from conftest import ME, EventInfo, doubles, vrs

from model.effects import TRUTH

RTOL = 1e-6  # relative, per known direction (norm of the column)


def _setup(raw, vr, z0, params=None):
    c = raw.initialized(ME, start={"z_start": z0, **(params or {})}, vr=vr)
    info = EventInfo()
    assert raw.f.fmi2NewDiscreteStates(c, ctypes.byref(info)) == 0
    assert raw.f.fmi2EnterContinuousTimeMode(c) == 0
    return c


def _derivatives(raw, c, x, inputs, u):
    assert raw.f.fmi2SetContinuousStates(c, doubles(x), len(x)) == 0
    assert raw.f.fmi2SetReal(c, vrs(inputs), len(inputs), doubles(u)) == 0
    out = doubles([0.0] * len(x))
    assert raw.f.fmi2GetDerivatives(c, out, len(x)) == 0
    return np.array(out[: len(x)])


CASES = [(-0.5, 0, None), (0.02, 1, None), (1.0, 2, None),
         (-0.5, 0, "motor_lag"), (1.0, 2, "motor_lag"), (1.0, 2, "quadratic_damping"),
         (0.02, 1, "partial_submersion"), (-0.5, 0, "servo_lag"), (1.0, 2, "beta_hydrodynamics")]


@pytest.mark.parametrize("z0, medium, effect", CASES)
def test_directional_derivatives_match_finite_differences(raw, vr, model_description, z0, medium, effect):
    md = model_description
    states = [d.variable.derivative for d in md.derivatives]
    derivs = [d.variable for d in md.derivatives]
    nx = len(states)
    inputs = [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]] + [vr[f"tau_ext[{i}]"] for i in range(1, 7)]
    c = _setup(raw, vr, z0, TRUTH[effect] if effect else None)
    med = (ctypes.c_int * 1)()
    assert raw.f.fmi2GetInteger(c, vrs([vr["medium"]]), 1, med) == 0 and med[0] == medium
    assert raw.f.fmi2GetInteger(c, vrs([vr["solver.rhs_variant"]]), 1, med) == 0 and med[0] == (1 if effect else 0)
    rng = np.random.default_rng(medium)
    x = np.array(raw.get_real(c, [s.valueReference for s in states]))
    x += rng.normal(scale=0.1, size=nx)
    x[2] = z0
    x[3:7] /= np.linalg.norm(x[3:7])
    u = np.concatenate([rng.uniform(300, 900, 4) * (1 if medium < 2 else 0.05), [0.4], rng.normal(scale=0.1, size=6)])
    if nx > 13:  # the motor states away from the commands, the tilt state away from beta
        x[13:17] = u[0:4] * rng.uniform(0.5, 0.9, 4)
        x[17] = 0.9
    knowns = [s.valueReference for s in states] + inputs
    point = np.concatenate([x, u])
    unknowns = [d.valueReference for d in derivs]
    for j, ref in enumerate(knowns):
        seed = doubles([1.0])
        dd = doubles([0.0] * nx)
        _derivatives(raw, c, x, inputs, u)
        assert raw.f.fmi2GetDirectionalDerivative(c, vrs(unknowns), nx, vrs([ref]), 1, seed, dd) == 0
        dd = np.array(dd[:nx])
        h = 1e-6 * max(1.0, abs(point[j]))
        plus, minus = point.copy(), point.copy()
        plus[j] += h
        minus[j] -= h
        fd = (_derivatives(raw, c, plus[:nx], inputs, plus[nx:]) - _derivatives(raw, c, minus[:nx], inputs, minus[nx:])) / (2 * h)
        scale = max(np.max(np.abs(fd)), 1e-12)
        assert np.max(np.abs(dd - fd)) <= RTOL * scale + 1e-9, (j, dd, fd)
    raw.f.fmi2FreeInstance(c)


def test_output_derivatives_and_combined_seeds(raw, vr, model_description):
    """Outputs (the Euler angles) w.r.t. the quaternion, and a seed over several knowns at once."""
    md = model_description
    states = [d.variable.derivative.valueReference for d in md.derivatives]
    c = _setup(raw, vr, -0.5)
    x = np.array(raw.get_real(c, states))
    q = np.array([0.9, 0.1, -0.2, 0.3])
    x[3:7] = q / np.linalg.norm(q)
    assert raw.f.fmi2SetContinuousStates(c, doubles(x), len(x)) == 0
    euler = [vr["phi"], vr["theta"], vr["psi"]]
    seed = np.array([0.3, -0.1, 0.2, 0.5])
    dd = doubles([0.0] * 3)
    assert raw.f.fmi2GetDirectionalDerivative(c, vrs(euler), 3, vrs(states[3:7]), 4, doubles(seed), dd) == 0
    h = 1e-6

    def angles(xq):
        assert raw.f.fmi2SetContinuousStates(c, doubles(xq), len(xq)) == 0
        return np.array(raw.get_real(c, euler))

    xp, xm = x.copy(), x.copy()
    xp[3:7] += h * seed
    xm[3:7] -= h * seed
    fd = (angles(xp) - angles(xm)) / (2 * h)
    assert np.max(np.abs(np.array(dd[:3]) - fd)) <= RTOL * np.max(np.abs(fd))
    raw.f.fmi2FreeInstance(c)
