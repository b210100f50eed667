"""The FMI 3.0 FMU (``alioth build-fmu --fmi-version 3``): fmpy validates it and simulates both
interfaces; the same variables as the FMI 2.0 FMU (omega and tau_ext as arrays); co-simulation
agrees with the FMI 2.0 FMU to 1e-9, model exchange with co-simulation to the solver
tolerance; events in co-simulation (event mode, early return); FMU states; directional
derivatives with array seeds; bad calls."""

from __future__ import annotations

import ctypes
import math
import subprocess

import numpy as np
import pytest
from conftest import CS, RawFMU, doubles, vrs
from fmi3raw import DISCARD, ERROR, OK

G = 9.80665
T_DROP = math.sqrt(2 * 0.5 / G)  # free fall from z = -0.5 m to the surface
OUT = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")


def test_validate_fmu_reports_no_problem(fmu3_path):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu3_path)) == []


def test_interfaces_and_capabilities(md3, fmu3_dir):
    import xml.etree.ElementTree as ET

    assert md3.fmiVersion == "3.0" and md3.guid.startswith("{")
    root = ET.parse(fmu3_dir / "modelDescription.xml").getroot()  # fmpy maps the FMI 3.0 names to 2.0 ones
    cs, me = root.find("CoSimulation").attrib, root.find("ModelExchange").attrib
    assert cs["modelIdentifier"] == me["modelIdentifier"] == "MirsAlioth"
    for i in (cs, me):
        assert i["canGetAndSetFMUState"] == i["canSerializeFMUState"] == i["providesDirectionalDerivatives"] == "true"
    assert cs["canHandleVariableCommunicationStepSize"] == cs["hasEventMode"] == cs["mightReturnEarlyFromDoStep"]
    assert cs["hasEventMode"] == "true" and me["needsCompletedIntegratorStep"] == "false"
    assert len(md3.derivatives) == 18 and len(md3.eventIndicators) == 4
    assert [v.name for v in md3.modelVariables if v.causality == "independent"] == ["time"]


def test_same_variables_as_fmi2_with_arrays(md3, model_description):
    v3 = {v.name: v for v in md3.modelVariables}
    arrays = {"omega": 4, "tau_ext": 6}
    for name, n in arrays.items():
        assert v3[name].shape == (n,) and v3[name].causality == "input"
    assert v3["omega"].unit == "rad/s" and v3["tau_ext"].unit is None  # mixed units N and N.m: none declared
    for v in model_description.modelVariables:
        base = v.name.split("[")[0]
        if base in arrays:  # an element of an FMI 3.0 array: same start, same array VR base
            k = int(v.name.split("[")[1].rstrip("]")) - 1
            assert float(v3[base].start.split()[k]) == float(v.start), v.name
            assert v.valueReference == v3[base].valueReference + k
            continue
        w = v3[v.name]
        assert (w.valueReference, w.causality, w.variability, w.unit, w.description) == (
            v.valueReference, v.causality, v.variability, v.unit, v.description), v.name
        assert (w.start is None) == (v.start is None) and (v.start is None or float(w.start) == float(v.start)), v.name
        assert w.type == {"Real": "Float64", "Integer": "Int32"}[v.type]
    extra = set(v3) - {v.name for v in model_description.modelVariables} - set(arrays)
    assert extra == {"time"} | {f"event_indicator[{k}]" for k in range(1, 5)}


def test_library_exports_only_fmi3_symbols(fmu3_lib):
    proc = subprocess.run(["nm", "-D", "--defined-only", str(fmu3_lib)], capture_output=True, text=True, check=True)
    names = [line.split()[-1] for line in proc.stdout.splitlines() if line.strip()]
    assert len(names) == 75  # every function of fmi3Functions.h, nothing else
    assert all(name.startswith("fmi3") for name in names), [n for n in names if not n.startswith("fmi3")]


def schedule(k: int) -> tuple[list[float], float, list[float]]:
    """The inputs of step k (10 ms): the drop (motors off), then under water a dive, a yaw turn
    and an external moment."""
    t = k * 0.01
    omega, beta, tau = [0.0] * 4, 0.0, [0.0] * 6
    if t >= 1.0 - 1e-9:
        omega, beta = [40.0] * 4, -0.3
    if t >= 2.0 - 1e-9:
        omega, tau = [45.0, 45.0, 35.0, 35.0], [0.0, 0.05, 0.0, 0.0, 0.0, 0.002]
    return omega, beta, tau


def _fly_fmi2(raw, vr, n):
    c = raw.initialized(CS, {"z_start": -0.5}, vr)
    refs = [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]] + [vr[f"tau_ext[{i}]"] for i in range(1, 7)]
    out = [vr[n] for n in OUT] + [vr["t_switch"]]
    rows = []
    for k in range(n):
        omega, beta, tau = schedule(k)
        assert raw.f.fmi2SetReal(c, vrs(refs), 11, doubles(omega + [beta] + tau)) == 0
        assert raw.f.fmi2DoStep(c, k * 0.01, 0.01, 1) == 0, raw.last_error()
        rows.append(raw.get_real(c, out))
    raw.f.fmi2FreeInstance(c)
    return np.array(rows)


def _fly_fmi3(raw3, vr3, n, c=None, k0=0):
    if c is None:
        c = raw3.co_simulation()
        raw3.initialize(c, {"z_start": -0.5}, vr3)
    refs = [vr3["omega"], vr3["beta"], vr3["tau_ext"]]  # 3 value references, 11 values
    out = [vr3[n] for n in OUT] + [vr3["t_switch"]]
    rows = []
    for k in range(k0, n):
        omega, beta, tau = schedule(k)
        assert raw3.set(c, refs, omega + [beta] + tau) == OK, raw3.last_error()
        status, event, terminate, early, last = raw3.do_step(c, k * 0.01, 0.01)
        assert (status, event, terminate, early) == (OK, False, False, False), raw3.last_error()
        assert last == pytest.approx((k + 1) * 0.01, abs=1e-12)
        rows.append(raw3.get(c, out))
    return np.array(rows), c


def test_co_simulation_agrees_with_fmi2(raw, vr, raw3, vr3):
    a = _fly_fmi2(raw, vr, 300)
    b, c = _fly_fmi3(raw3, vr3, 300)
    raw3.f.fmi3FreeInstance(c)
    assert np.max(np.abs(a - b)) <= 1e-9  # (in fact the same computation, bit for bit)
    assert len(set(a[:, -1])) >= 3  # the flight crosses the surface (t_switch changes)
    assert np.ptp(a[100:, 5]) > 0.3  # and turns under water


def test_fmpy_simulates_both_interfaces(fmu3_path):
    from fmpy import simulate_fmu

    opts = dict(stop_time=1.0, output_interval=0.01, start_values={"z_start": -0.5}, output=["z", "w", "medium",
                                                                                              "t_switch"])
    cs = simulate_fmu(str(fmu3_path), **opts)
    first = np.flatnonzero(cs["medium"] == 1)[0]
    assert abs(cs["t_switch"][first] - T_DROP) < 1e-8  # located inside the step to the event tolerance
    assert cs["medium"][-1] == 2
    tight = simulate_fmu(str(fmu3_path), **{**opts, "start_values": {"z_start": -0.5, "solver.rtol": 1e-10}})
    me = simulate_fmu(str(fmu3_path), fmi_type="ModelExchange", relative_tolerance=1e-10, **opts)
    first = np.flatnonzero(me["medium"] == 1)[0]
    assert abs(me["t_switch"][first] - T_DROP) < 1e-3  # CVode's event location
    for name, tol in (("z", 1e-6), ("w", 1e-5)):  # both integrators at rtol 1e-10
        me_on_cs = np.interp(tight["time"], me["time"], me[name])
        assert np.max(np.abs(tight[name] - me_on_cs)) < tol, name


def test_event_mode_and_early_return(raw3, vr3):
    """With eventModeUsed and earlyReturnAllowed, fmi3DoStep stops at the medium change (the
    crossing time), asks for event mode; fmi3UpdateDiscreteStates changes no continuous state."""
    c = raw3.co_simulation(event_mode=True, early_return=True)
    raw3.initialize(c, {"z_start": -0.5}, vr3)
    status, *flags = raw3.update_discrete_states(c)  # after initialisation: event mode
    assert status == OK and flags[0] is False
    assert raw3.f.fmi3EnterStepMode(c) == OK
    t, events = 0.0, []
    while t < 0.5 - 1e-12:
        h = min(0.01, 0.5 - t)
        status, event, terminate, early, last = raw3.do_step(c, t, h)
        assert status == OK and not terminate
        if event:
            events.append((t, last, early))
            assert raw3.f.fmi3EnterEventMode(c) == OK
            status, need, term, nominals, values, timed, _ = raw3.update_discrete_states(c)
            assert status == OK and (need, term, nominals, values, timed) == (False,) * 5
            assert raw3.f.fmi3EnterStepMode(c) == OK
        t = last
    assert len(events) == 2  # into the transition, then into the water
    t0, last, early = events[0]
    assert early and t0 < last < t0 + 0.01 and abs(last - T_DROP) < 1e-9
    medium = (ctypes.c_int * 1)()
    assert raw3.f.fmi3GetInt32(c, vrs([vr3["medium"]]), 1, medium, 1) == OK and medium[0] == 2
    raw3.f.fmi3FreeInstance(c)
    # without event mode the FMU handles the change inside the step and never asks
    c = raw3.co_simulation()
    raw3.initialize(c, {"z_start": -0.5}, vr3)
    assert raw3.do_step(c, 0.0, 0.5)[:4] == (OK, False, False, False)
    assert raw3.f.fmi3EnterEventMode(c) == ERROR and "eventModeUsed = false" in raw3.last_error()
    raw3.f.fmi3FreeInstance(c)


def _serialize(raw3, c) -> bytes:
    state = ctypes.c_void_p()
    assert raw3.f.fmi3GetFMUState(c, ctypes.byref(state)) == OK
    size = ctypes.c_size_t()
    assert raw3.f.fmi3SerializedFMUStateSize(c, state, ctypes.byref(size)) == OK
    buf = (ctypes.c_uint8 * size.value)()
    assert raw3.f.fmi3SerializeFMUState(c, state, buf, size.value) == OK
    assert raw3.f.fmi3FreeFMUState(c, ctypes.byref(state)) == OK and not state
    return bytes(buf)


def _restore(raw3, c, data: bytes) -> int:
    buf = (ctypes.c_uint8 * len(data)).from_buffer_copy(data)
    state = ctypes.c_void_p()
    status = raw3.f.fmi3DeserializeFMUState(c, buf, len(data), ctypes.byref(state))
    if status != OK:
        return status
    status = raw3.f.fmi3SetFMUState(c, state)
    assert raw3.f.fmi3FreeFMUState(c, ctypes.byref(state)) == OK
    return status


def test_serialised_state_continues_bit_identically(raw3, vr3, raw, vr):
    full, a = _fly_fmi3(raw3, vr3, 300)
    first, b = _fly_fmi3(raw3, vr3, 150)
    data = _serialize(raw3, b)
    assert data[:8] == b"FMI3STAT"
    fresh = raw3.co_simulation(name=b"fresh")  # never initialised: everything comes from the bytes
    assert _restore(raw3, fresh, data) == OK
    second, _ = _fly_fmi3(raw3, vr3, 300, c=fresh, k0=150)
    both = np.vstack([first, second])
    assert np.array_equal(both.view(np.uint64), full.view(np.uint64))
    # an FMI 2.0 state is not an FMI 3.0 one, and back
    c2 = raw.initialized(CS, {"z_start": -0.5}, vr)
    st = ctypes.c_void_p()
    size = ctypes.c_size_t()
    assert raw.f.fmi2GetFMUstate(c2, ctypes.byref(st)) == 0
    assert raw.f.fmi2SerializedFMUstateSize(c2, st, ctypes.byref(size)) == 0
    buf2 = (ctypes.c_char * size.value)()
    assert raw.f.fmi2SerializeFMUstate(c2, st, buf2, size.value) == 0
    assert _restore(raw3, fresh, bytes(buf2)) == ERROR and "FMI3STAT" in raw3.last_error()
    back = (ctypes.c_char * len(data)).from_buffer_copy(data)
    assert raw.f.fmi2DeSerializeFMUstate(c2, back, len(data), ctypes.byref(st)) == 3
    assert "FMI2STAT" in raw.last_error()
    raw.f.fmi2FreeFMUstate(c2, ctypes.byref(st))
    raw.f.fmi2FreeInstance(c2)
    for c in (a, b, fresh):
        raw3.f.fmi3FreeInstance(c)


def _me_at(raw3, vr3, z):
    c = raw3.model_exchange()
    raw3.initialize(c, {"z_start": z}, vr3)
    assert raw3.update_discrete_states(c)[0] == OK
    assert raw3.f.fmi3EnterContinuousTimeMode(c) == OK
    return c


def test_directional_derivative_with_array_seed(raw3, vr3, md3, raw, vr, model_description):
    """d der(x) / d omega through the array omega (4 seeds for one value reference) equals the
    FMI 2.0 FMU's through omega[1]..omega[4], and central finite differences."""
    c3 = _me_at(raw3, vr3, 1.0)
    u3 = [40.0, 45.0, 35.0, 50.0]
    assert raw3.set(c3, [vr3["omega"], vr3["beta"]], u3 + [-0.3]) == OK
    ders = [d.variable.valueReference for d in md3.derivatives]
    seed = [1.0, -0.5, 0.25, 2.0]
    out = doubles([0.0] * 18)
    f = raw3.f
    assert f.fmi3GetDirectionalDerivative(c3, vrs(ders), 18, vrs([vr3["omega"]]), 1, doubles(seed), 4, out, 18) == OK
    d3 = np.array(out[:18])
    # FMI 2.0 at the same point
    from conftest import EventInfo, ME

    c2 = raw.initialized(ME, {"z_start": 1.0}, vr)
    assert raw.f.fmi2NewDiscreteStates(c2, ctypes.byref(EventInfo())) == 0
    assert raw.f.fmi2EnterContinuousTimeMode(c2) == 0
    refs2 = [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]]
    assert raw.f.fmi2SetReal(c2, vrs(refs2), 5, doubles(u3 + [-0.3])) == 0
    ders2 = [d.variable.valueReference for d in model_description.derivatives]
    out2 = doubles([0.0] * 18)
    assert raw.f.fmi2GetDirectionalDerivative(c2, vrs(ders2), 18, vrs(refs2[:4]), 4, doubles(seed), out2) == 0
    assert np.array_equal(d3, np.array(out2[:18]))
    # finite differences along the seed
    h = 1e-4

    def xdot(u):
        assert raw3.set(c3, [vr3["omega"]], u) == OK
        buf = doubles([0.0] * 18)
        assert f.fmi3GetContinuousStateDerivatives(c3, buf, 18) == OK
        return np.array(buf[:18])

    fd = (xdot(list(np.add(u3, h * np.array(seed)))) - xdot(list(np.subtract(u3, h * np.array(seed))))) / (2 * h)
    assert np.max(np.abs(d3 - fd)) <= 1e-6 * max(1.0, np.max(np.abs(fd)))
    assert np.max(np.abs(d3)) > 0.1  # the motors do act under water
    assert f.fmi3GetDirectionalDerivative(c3, vrs(ders), 18, vrs([vr3["omega"]]), 1, doubles(seed), 3, out, 18) == ERROR
    assert "expected nSeed = 4" in raw3.last_error()  # (seeds count elements: omega has 4)
    raw3.f.fmi3FreeInstance(c3)
    raw.f.fmi2FreeInstance(c2)


def test_bad_calls_name_the_problem_and_terminate(raw3, vr3):
    f = raw3.f
    c = raw3.co_simulation()
    # before initialisation only what has a start value can be read
    assert raw3.set(c, [vr3["omega"]], [1.0, 2.0, 3.0, 4.0]) == OK
    assert raw3.get(c, [vr3["omega"], vr3["z_start"]], 5) == [1.0, 2.0, 3.0, 4.0, -1.0]
    out = doubles([0.0] * 4)
    assert f.fmi3GetFloat64(c, vrs([vr3["z"]]), 1, out, 1) == ERROR and "computed by the FMU" in raw3.last_error()
    assert f.fmi3Reset(c) == OK  # an error leaves FMI 3.0 instances Terminated: reset
    assert f.fmi3GetFloat64(c, vrs([vr3["omega"]]), 1, out, 3) == ERROR
    assert "expected nValues = 4" in raw3.last_error()
    status, *_ = raw3.do_step(c, 0.0, 0.01)
    assert status == ERROR and "state Terminated" in raw3.last_error()  # the error terminated it
    assert f.fmi3Reset(c) == OK
    assert raw3.set(c, [vr3["time"]], [1.0]) == ERROR and "independent variable" in raw3.last_error()
    assert f.fmi3Reset(c) == OK
    assert raw3.set(c, [vr3["omega"]], [1.0, math.nan, 0.0, 0.0]) == ERROR and "omega[2]" in raw3.last_error()
    assert f.fmi3Reset(c) == OK
    assert f.fmi3GetBoolean(c, None, 0, None, 0) == OK  # no Boolean variables: an empty request is fine
    assert f.fmi3EnterConfigurationMode(c) == ERROR and "no structural parameters" in raw3.last_error()
    assert f.fmi3Reset(c) == OK
    raw3.initialize(c, {"z_start": -0.5}, vr3)
    assert raw3.do_step(c, 0.0, 0.01)[0] == OK
    assert raw3.do_step(c, 0.5, 0.01)[0] == ERROR and "currentCommunicationPoint = 0.01" in raw3.last_error()
    f.fmi3FreeInstance(c)
    assert f.fmi3InstantiateCoSimulation(b"x", b"{not-it}", None, False, False, False, False, None, 0, None,
                                         raw3._log, None) is None
    assert "expected GUID" in raw3.last_error()
    assert f.fmi3InstantiateModelExchange(b"  ", raw3.token.encode(), None, False, False, None, raw3._log) is None
    assert "instanceName" in raw3.last_error()
    f.fmi3FreeInstance(None)  # ignored


def test_chattering_step_is_discarded_and_rolled_back(raw3, vr3):
    """FMI 3.0: fmi3Discard leaves the FMU as before the call (FMI 2.0 stops where it was)."""
    k0t, m = 1.0989e-6, 0.7
    omega = math.sqrt(0.5 * m * G / 4 / k0t)  # thrust half the weight: bobbing at the surface
    c = raw3.co_simulation()
    raw3.initialize(c, {"z_start": -0.02, "z_hyst": 0.0}, vr3)
    assert raw3.set(c, [vr3["omega"], vr3["beta"]], [omega] * 4 + [math.pi / 2]) == OK
    t = 0.0
    for _ in range(3000):
        before = raw3.get(c, [vr3[n] for n in OUT])
        status, *_, last = raw3.do_step(c, t, 0.01)
        if status != OK:
            break
        t = last
    assert status == DISCARD and "medium changes in one communication step" in raw3.last_error()
    assert last == t and raw3.get(c, [vr3[n] for n in OUT]) == before  # back where the step began
    assert raw3.do_step(c, t, 1e-4)[0] in (OK, DISCARD)  # still in step mode: the master may retry
    raw3.f.fmi3FreeInstance(c)
