"""The FMU's side of a medium switch in model exchange (docs/fmu.md, "Masters and their
solvers"): the event changes the discrete state only. fmi2NewDiscreteStates (FMI 3.0:
fmi3UpdateDiscreteStates) reports that no continuous state changed, the states are those the
master set, bit for bit, and the derivatives are those of the new medium: the CasADi model's
right-hand side in that medium, not the old one's. A master must restart its integrator there
on its own (fmpy does; fmusim's CVODE does not unless the states changed)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from conftest import ME, EventInfo, doubles, vrs
from fmi3raw import OK

from fmu_build.spec import default_spec

NX = 18


@pytest.fixture(scope="module")
def model():
    spec = default_spec()
    p = np.array([v.start for v in spec.table.of_kind("param")])
    return spec, p


def _rhs(model, x, u, medium):
    spec, p = model
    return np.asarray(spec.rhs(x, u, p, medium), dtype=float).ravel()


#: (depth before, depth after the crossing, medium before, after): entering the transition, then
#: the water; leaving the water upwards only z_hyst (0.01 m) above z_delta (0.0525 m).
CROSSINGS = [(-1e-3, 1e-3, 0, 1), (0.05, 0.055, 1, 2), (0.045, 0.04, 2, 1)]


@pytest.mark.parametrize("z0, z1, before, after", CROSSINGS)
def test_fmi2_event_changes_the_medium_not_the_states(raw, vr, model, z0, z1, before, after):
    f = raw.f
    start = 0.06 if before == 2 else z0  # to be in the water, come from below
    c = raw.initialized(ME, {"z_start": start, "w_start": 0.3}, vr)
    assert f.fmi2NewDiscreteStates(c, ctypes.byref(EventInfo())) == 0
    assert f.fmi2EnterContinuousTimeMode(c) == 0
    u = np.array([300.0, 310.0, 290.0, 305.0, 0.4] + [0.0] * 6)
    refs = [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]] + [vr[f"tau_ext[{i}]"] for i in range(1, 7)]
    assert f.fmi2SetReal(c, vrs(refs), 11, doubles(u)) == 0
    x = doubles([0.0] * NX)
    assert f.fmi2GetContinuousStates(c, x, NX) == 0
    x = np.array(x[:NX])
    x[2] = z0
    assert f.fmi2SetContinuousStates(c, doubles(x), NX) == 0
    medium = (ctypes.c_int * 1)()
    assert f.fmi2GetInteger(c, vrs([vr["medium"]]), 1, medium) == 0 and medium[0] == before
    # the master's integrator crossed a boundary: the state just past it
    x[2] = z1
    assert f.fmi2SetTime(c, 0.5) == 0 and f.fmi2SetContinuousStates(c, doubles(x), NX) == 0
    ind = doubles([0.0] * 4)
    assert f.fmi2GetEventIndicators(c, ind, 4) == 0
    assert f.fmi2EnterEventMode(c) == 0
    info = EventInfo()
    assert f.fmi2NewDiscreteStates(c, ctypes.byref(info)) == 0
    assert info.valuesOfContinuousStatesChanged == 0 and info.newDiscreteStatesNeeded == 0
    assert info.nominalsOfContinuousStatesChanged == 0 and info.terminateSimulation == 0
    assert f.fmi2GetInteger(c, vrs([vr["medium"]]), 1, medium) == 0 and medium[0] == after
    now = doubles([0.0] * NX)
    assert f.fmi2GetContinuousStates(c, now, NX) == 0
    assert np.array_equal(np.array(now[:NX]), x)  # no state jumped
    assert f.fmi2EnterContinuousTimeMode(c) == 0
    xdot = doubles([0.0] * NX)
    assert f.fmi2GetDerivatives(c, xdot, NX) == 0
    xdot = np.array(xdot[:NX])
    new, old = _rhs(model, x, u, after), _rhs(model, x, u, before)
    assert np.max(np.abs(xdot - new)) <= 1e-12 * max(1.0, np.max(np.abs(new)))  # the new medium's dynamics
    assert np.max(np.abs(new - old)) > 1.0  # which differ from the old medium's (m/s2, rad/s2)
    f.fmi2FreeInstance(c)


def test_fmi3_event_changes_the_medium_not_the_states(raw3, vr3, model):
    f = raw3.f
    c = raw3.model_exchange()
    raw3.initialize(c, {"z_start": -1e-3, "w_start": 0.3}, vr3)
    assert raw3.update_discrete_states(c)[0] == OK and f.fmi3EnterContinuousTimeMode(c) == OK
    u = np.array([300.0, 310.0, 290.0, 305.0, 0.4] + [0.0] * 6)
    assert raw3.set(c, [vr3["omega"], vr3["beta"], vr3["tau_ext"]], u) == OK
    x = doubles([0.0] * NX)
    assert f.fmi3GetContinuousStates(c, x, NX) == OK
    x = np.array(x[:NX])
    x[2] = 1e-3
    assert f.fmi3SetTime(c, 0.5) == OK and f.fmi3SetContinuousStates(c, doubles(x), NX) == OK
    assert f.fmi3EnterEventMode(c) == OK
    status, need, terminate, nominals, values, timed, _ = raw3.update_discrete_states(c)
    assert status == OK and (need, terminate, nominals, values, timed) == (False,) * 5
    medium = (ctypes.c_int * 1)()
    assert f.fmi3GetInt32(c, vrs([vr3["medium"]]), 1, medium, 1) == OK and medium[0] == 1
    assert f.fmi3EnterContinuousTimeMode(c) == OK
    xdot = doubles([0.0] * NX)
    assert f.fmi3GetContinuousStateDerivatives(c, xdot, NX) == OK
    new = _rhs(model, x, u, 1)
    assert np.max(np.abs(np.array(xdot[:NX]) - new)) <= 1e-12 * max(1.0, np.max(np.abs(new)))
    f.fmi3FreeInstance(c)
