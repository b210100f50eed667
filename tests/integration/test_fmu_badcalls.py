"""Bad calls return fmi2Error (or fmi2Discard where the standard allows it) with a logged
message naming the problem, and never crash or hang."""

from __future__ import annotations

import ctypes
import math

import pytest
from conftest import CS, ME, Callbacks, EventInfo, doubles, vrs, fmi2Error

from model.effects import NX_PLANT as NX  # the FMU's continuous states (the plant's 18)

NAN, INF = math.nan, math.inf


def expect_error(raw, status, *words):
    assert status == fmi2Error, (status, raw.messages[-3:])
    message = raw.last_error()
    for word in words:
        assert word in message, (word, message)


def test_instantiate_rejects_bad_arguments(raw):
    guid = raw.guid.encode()
    cb = ctypes.byref(raw.callbacks)
    cases = [
        ((None, CS, guid, None, cb, 0, 0), "instanceName"),
        ((b"", CS, guid, None, cb, 0, 0), "instanceName"),
        ((b"x", 7, guid, None, cb, 0, 0), "fmuType"),
        ((b"x", CS, b"{not-it}", None, cb, 0, 0), "expected GUID"),
        ((b"x", CS, None, None, cb, 0, 0), "expected GUID"),
    ]
    for args, word in cases:
        assert raw.f.fmi2Instantiate(*args) is None
        assert word in raw.last_error()
    no_memory = Callbacks(raw.callbacks.logger)
    assert raw.f.fmi2Instantiate(b"x", CS, guid, None, ctypes.byref(no_memory), 0, 0) is None
    assert "allocateMemory" in raw.last_error()
    assert raw.f.fmi2Instantiate(b"x", CS, guid, None, None, 0, 0) is None  # no callbacks: nothing to log to


def test_null_instance_is_an_error_not_a_crash(raw):
    f = raw.f
    assert f.fmi2DoStep(None, 0.0, 0.01, 1) == fmi2Error
    assert f.fmi2GetReal(None, None, 0, None) == fmi2Error
    assert f.fmi2EnterInitializationMode(None) == fmi2Error
    assert f.fmi2Reset(None) == fmi2Error
    f.fmi2FreeInstance(None)


def test_out_of_sequence_calls(raw, vr):
    f = raw.f
    c = raw.instantiate(CS)
    expect_error(raw, f.fmi2DoStep(c, 0.0, 0.01, 1), "fmi2DoStep", "illegal call sequence", "Instantiated")
    assert f.fmi2Reset(c) == 0  # the Error state allows a reset
    expect_error(raw, f.fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode", "illegal call sequence")
    assert f.fmi2Reset(c) == 0
    expect_error(raw, f.fmi2GetReal(c, vrs([vr["x"]]), 1, doubles([0])), "fmi2GetReal", "illegal call sequence")
    assert f.fmi2Reset(c) == 0
    # functions of the other interface
    expect_error(raw, f.fmi2NewDiscreteStates(c, ctypes.byref(EventInfo())), "ModelExchange", "CoSimulation")
    assert f.fmi2Reset(c) == 0
    assert f.fmi2EnterInitializationMode(c) == 0
    expect_error(raw, f.fmi2GetDerivatives(c, doubles([0] * NX), NX), "fmi2GetDerivatives", "CoSimulation")
    assert f.fmi2Reset(c) == 0
    assert f.fmi2EnterInitializationMode(c) == 0
    expect_error(raw, f.fmi2EnterInitializationMode(c), "illegal call sequence", "InitializationMode")
    # after an error only getters, FMU states, reset and free: stepping stays an error
    expect_error(raw, f.fmi2DoStep(c, 0.0, 0.01, 1), "illegal call sequence", "state Error")
    assert f.fmi2Reset(c) == 0
    f.fmi2FreeInstance(c)
    m = raw.instantiate(ME)
    expect_error(raw, f.fmi2DoStep(m, 0.0, 0.01, 1), "fmi2DoStep", "ModelExchange")
    assert f.fmi2Reset(m) == 0
    expect_error(raw, f.fmi2SetTime(m, 0.0), "fmi2SetTime", "illegal call sequence")
    f.fmi2FreeInstance(m)


def _every_function(c, vr):
    """One call of every fmi2 function with well-formed arguments."""
    x, n, d = vrs([vr["x"]]), 1, doubles([0.0] * (NX + 2))
    info, flag, value = EventInfo(), ctypes.c_int(), ctypes.c_double()
    state = ctypes.c_void_p()
    return {
        "fmi2SetupExperiment": lambda f: f.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
        "fmi2EnterInitializationMode": lambda f: f.fmi2EnterInitializationMode(c),
        "fmi2ExitInitializationMode": lambda f: f.fmi2ExitInitializationMode(c),
        "fmi2Terminate": lambda f: f.fmi2Terminate(c),
        "fmi2SetReal": lambda f: f.fmi2SetReal(c, vrs([vr["omega[1]"]]), 1, d),
        "fmi2DoStep": lambda f: f.fmi2DoStep(c, 0.0, 0.01, 1),
        "fmi2CancelStep": lambda f: f.fmi2CancelStep(c),
        "fmi2GetReal": lambda f: f.fmi2GetReal(c, x, n, d),
        "fmi2GetInteger": lambda f: f.fmi2GetInteger(c, vrs([vr["medium"]]), 1, (ctypes.c_int * 1)()),
        "fmi2GetDirectionalDerivative": lambda f: f.fmi2GetDirectionalDerivative(c, vrs([vr["der(x)"]]), 1, vrs([vr["u"]]), 1, d, d),
        "fmi2EnterEventMode": lambda f: f.fmi2EnterEventMode(c),
        "fmi2NewDiscreteStates": lambda f: f.fmi2NewDiscreteStates(c, ctypes.byref(info)),
        "fmi2EnterContinuousTimeMode": lambda f: f.fmi2EnterContinuousTimeMode(c),
        "fmi2CompletedIntegratorStep": lambda f: f.fmi2CompletedIntegratorStep(c, 1, ctypes.byref(flag), ctypes.byref(flag)),
        "fmi2SetTime": lambda f: f.fmi2SetTime(c, 0.0),
        "fmi2SetContinuousStates": lambda f: f.fmi2SetContinuousStates(c, d, NX),
        "fmi2GetDerivatives": lambda f: f.fmi2GetDerivatives(c, d, NX),
        "fmi2GetEventIndicators": lambda f: f.fmi2GetEventIndicators(c, d, 4),
        "fmi2GetContinuousStates": lambda f: f.fmi2GetContinuousStates(c, d, NX),
        "fmi2GetRealStatus": lambda f: f.fmi2GetRealStatus(c, 2, ctypes.byref(value)),
        "fmi2GetBooleanStatus": lambda f: f.fmi2GetBooleanStatus(c, 3, ctypes.byref(flag)),
        "fmi2SetRealInputDerivatives": lambda f: f.fmi2SetRealInputDerivatives(c, x, 0, None, None),
        "fmi2GetFMUstate": lambda f: f.fmi2GetFMUstate(c, ctypes.byref(state)),
    }


@pytest.mark.parametrize("kind", [CS, ME])
def test_every_function_out_of_sequence_after_terminate(raw, vr, kind):
    """In the Terminated state only getters, FMU states, reset and free are allowed."""
    allowed = {"fmi2GetReal", "fmi2GetInteger", "fmi2GetDirectionalDerivative", "fmi2GetFMUstate",
               "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetDerivatives", "fmi2GetRealStatus",
               "fmi2GetBooleanStatus"}
    for name in _every_function(None, vr):
        c = raw.initialized(kind)
        assert raw.f.fmi2Terminate(c) == 0
        status = _every_function(c, vr)[name](raw.f)
        other = (kind == CS and name in ("fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetDerivatives",
                                         "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
                                         "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates")) or (
            kind == ME and name in ("fmi2DoStep", "fmi2CancelStep", "fmi2GetRealStatus", "fmi2GetBooleanStatus",
                                    "fmi2SetRealInputDerivatives"))
        if name in allowed and not other:
            assert status == 0, (name, raw.messages[-2:])
        else:
            expect_error(raw, status, name)
            assert "illegal call sequence" in raw.last_error() or "not available" in raw.last_error()
        raw.f.fmi2FreeInstance(c)


def test_null_pointers(raw, vr):
    f = raw.f
    c = raw.initialized(CS)
    cases = [
        (lambda: f.fmi2GetReal(c, None, 1, doubles([0])), "vr"),
        (lambda: f.fmi2GetReal(c, vrs([vr["x"]]), 1, None), "value"),
        (lambda: f.fmi2SetReal(c, vrs([vr["beta"]]), 1, None), "value"),
        (lambda: f.fmi2GetInteger(c, vrs([vr["medium"]]), 1, None), "value"),
        (lambda: f.fmi2GetFMUstate(c, None), "FMUstate"),
        (lambda: f.fmi2SetFMUstate(c, None), "FMUstate"),
        (lambda: f.fmi2SerializedFMUstateSize(c, None, None), "FMUstate"),
        (lambda: f.fmi2GetRealStatus(c, 2, None), "value"),
        (lambda: f.fmi2GetDirectionalDerivative(c, None, 1, None, 0, None, None), "vUnknown_ref"),
        (lambda: f.fmi2SetDebugLogging(c, 1, 2, None), "categories"),
    ]
    for call, word in cases:
        expect_error(raw, call(), "NULL", word)
        assert f.fmi2Reset(c) == 0
        assert f.fmi2EnterInitializationMode(c) == 0 and f.fmi2ExitInitializationMode(c) == 0
    assert f.fmi2GetReal(c, None, 0, None) == 0  # nothing asked, nothing read
    f.fmi2FreeInstance(c)
    m = raw.initialized(ME)
    for call, word in [
        (lambda: f.fmi2NewDiscreteStates(m, None), "eventInfo"),
        (lambda: f.fmi2GetEventIndicators(m, None, 4), "eventIndicators"),
        (lambda: f.fmi2GetContinuousStates(m, None, NX), "x"),
    ]:
        expect_error(raw, call(), "NULL", word)
    f.fmi2FreeInstance(m)


def _reinit(f, c):
    assert f.fmi2Reset(c) == 0
    assert f.fmi2EnterInitializationMode(c) == 0 and f.fmi2ExitInitializationMode(c) == 0


def test_unknown_value_references_and_sizes(raw, vr):
    f = raw.f
    c = raw.initialized(ME)
    expect_error(raw, f.fmi2GetReal(c, vrs([99999]), 1, doubles([0])), "unknown value reference 99999")
    _reinit(f, c)
    expect_error(raw, f.fmi2GetReal(c, vrs([vr["medium"]]), 1, doubles([0])), "Integer variable 'medium'", "not a Real")
    _reinit(f, c)
    expect_error(raw, f.fmi2SetReal(c, vrs([4242]), 1, doubles([1.0])), "unknown value reference 4242")
    _reinit(f, c)
    expect_error(raw, f.fmi2GetBoolean(c, vrs([1]), 1, (ctypes.c_int * 1)()), "no Boolean variables")
    _reinit(f, c)
    expect_error(raw, f.fmi2GetDerivatives(c, doubles([0] * NX), NX - 1), f"expected nx = {NX} but was {NX - 1}")
    _reinit(f, c)
    expect_error(raw, f.fmi2GetEventIndicators(c, doubles([0] * 4), 3), "expected ni = 4 but was 3")
    _reinit(f, c)
    expect_error(raw, f.fmi2GetDirectionalDerivative(c, vrs([vr["der(x)"]]), 1, vrs([vr["m"]]), 1, doubles([1.0]),
                                                    doubles([0.0])), "known 'm'", "states and inputs")
    f.fmi2FreeInstance(c)


def test_non_finite_and_out_of_domain_values(raw, vr):
    f = raw.f
    c = raw.instantiate(CS)
    cases = [
        ("omega[1]", NAN, "expected a finite value"),
        ("tau_ext[3]", INF, "expected a finite value"),
        ("m", INF, "expected a finite value"),
        ("m", -1.0, "expected > 0 but got -1"),
        ("X_udot", 0.5, "expected <= 0"),
        ("beta", 2.0, "expected a value in [-1.57"),
        ("z_start", NAN, "expected a finite value"),
        ("solver.rtol", 0.0, "expected > 0"),
        ("x", 1.0, "computed by the FMU"),
    ]
    for name, value, words in cases:
        expect_error(raw, f.fmi2SetReal(c, vrs([vr[name]]), 1, doubles([value])), f"'{name}'", words)
        assert f.fmi2Reset(c) == 0
    # all or nothing: a bad value in a list leaves the others unset
    assert f.fmi2SetReal(c, vrs([vr["z_start"], vr["m"]]), 2, doubles([-2.0, NAN])) == fmi2Error
    assert f.fmi2Reset(c) == 0 and f.fmi2EnterInitializationMode(c) == 0
    assert raw.get_real(c, [vr["z_start"]]) == [-1.0]
    assert f.fmi2ExitInitializationMode(c) == 0
    # a fixed parameter after initialisation, a NaN input while stepping
    expect_error(raw, f.fmi2SetReal(c, vrs([vr["z_start"]]), 1, doubles([0.0])), "fixed parameter")
    f.fmi2FreeInstance(c)


def test_bad_step_sizes_and_communication_points(raw, vr):
    f = raw.f
    for h, words in [(0.0, "communicationStepSize > 0"), (-0.01, "communicationStepSize > 0"),
                     (NAN, "communicationStepSize"), (INF, "communicationStepSize")]:
        c = raw.initialized(CS)
        expect_error(raw, f.fmi2DoStep(c, 0.0, h, 1), "fmi2DoStep", words)
        f.fmi2FreeInstance(c)
    for t, words in [(NAN, "finite currentCommunicationPoint"), (INF, "finite currentCommunicationPoint"),
                     (0.5, "expected currentCommunicationPoint = 0")]:
        c = raw.initialized(CS)
        expect_error(raw, f.fmi2DoStep(c, t, 0.01, 1), "fmi2DoStep", words)
        f.fmi2FreeInstance(c)
    c = raw.instantiate(CS)
    expect_error(raw, f.fmi2SetupExperiment(c, 0, 0.0, NAN, 0, 0.0), "startTime")
    assert f.fmi2Reset(c) == 0
    expect_error(raw, f.fmi2SetupExperiment(c, 1, -1e-3, 0.0, 0, 0.0), "tolerance > 0")
    assert f.fmi2Reset(c) == 0
    assert f.fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 0.05) == 0
    assert f.fmi2EnterInitializationMode(c) == 0 and f.fmi2ExitInitializationMode(c) == 0
    assert f.fmi2DoStep(c, 0.0, 0.04, 1) == 0
    expect_error(raw, f.fmi2DoStep(c, 0.04, 0.04, 1), "past stopTime")
    f.fmi2FreeInstance(c)
    m = raw.initialized(ME)
    assert f.fmi2EnterContinuousTimeMode(m) == 0
    expect_error(raw, f.fmi2SetTime(m, NAN), "fmi2SetTime", "finite time")
    assert f.fmi2Reset(m) == 0
    f.fmi2FreeInstance(m)
    m = raw.initialized(ME)
    assert f.fmi2EnterContinuousTimeMode(m) == 0
    x = doubles([0.0] * NX)
    assert f.fmi2GetContinuousStates(m, x, NX) == 0
    x[7] = NAN
    expect_error(raw, f.fmi2SetContinuousStates(m, x, NX), "x[7]", "'u'", "finite")
    f.fmi2FreeInstance(m)


def test_non_finite_right_hand_side_names_the_derivative(raw, vr):
    f = raw.f
    c = raw.initialized(CS)
    refs = [vr["K_0T"], vr["omega[1]"], vr["omega[2]"], vr["omega[3]"], vr["omega[4]"]]
    assert f.fmi2SetReal(c, vrs(refs), 5, doubles([1e300, 1e10, 1e10, 1e10, 1e10])) == 0  # finite, absurd
    expect_error(raw, f.fmi2DoStep(c, 0.0, 0.01, 1), "fmi2DoStep", "not finite", "der(")
    f.fmi2FreeInstance(c)


def test_debug_logging_categories(raw, vr):
    f = raw.f
    c = raw.initialized(CS)
    cats = (ctypes.c_char_p * 1)(b"noSuchCategory")
    expect_error(raw, f.fmi2SetDebugLogging(c, 1, 1, cats), "unknown log category", "noSuchCategory")
    assert f.fmi2Reset(c) == 0
    cats = (ctypes.c_char_p * 1)(b"logEvents")
    assert f.fmi2SetDebugLogging(c, 1, 1, cats) == 0
    assert f.fmi2SetReal(c, vrs([vr["z_start"]]), 1, doubles([-0.05])) == 0
    assert f.fmi2EnterInitializationMode(c) == 0 and f.fmi2ExitInitializationMode(c) == 0
    for k in range(20):
        assert f.fmi2DoStep(c, k * 0.01, 0.01, 1) == 0
    events = [m for s, cat, m in raw.messages if cat == "logEvents"]
    assert any("medium 0 -> 1" in m for m in events), events
    f.fmi2FreeInstance(c)
