"""The command delay in the FMU (``delay_s``, effect ``command_delay``): co-simulation delays the
motor speeds and the tilt (not ``tau_ext``), model exchange cannot and says so.

* Co-simulation, FMI 2.0 and 3.0, a delay that is not a multiple of the 10 ms step, commands
  that change every step: the FMU equals the Python simulator of the plant fed the delayed
  commands (``test_fmu_effects.command_pieces``, the documented rule in exact fractions)
  within ``TOL``; and the FMU without a delay, stepped at the pieces' ends with the commands of
  the pieces, to ``SAME`` (the internal steps end where the delayed commands switch).
* ``delay_s`` changed between steps (down, up, off): the commands in between are skipped, the
  actuators hold theirs on an increase (a command overtaken never comes back).
* FMU states: the history is part of the state (a fresh instance continues bit for bit; the
  serialised size grows by one command per step of the delay).
* Model exchange: a warning (always logged, ``fmi2Warning``), the inputs act at once.
* A history longer than the FMU keeps is refused (``fmi2Error`` naming ``delay_s``), checked on
  an FMU built with a cap of 8 commands.
"""

from __future__ import annotations

import ctypes
import math
from fractions import Fraction

import numpy as np
import pytest
from conftest import CS, ME, RawFMU, doubles, fmi2Warning, vrs
from fmi3raw import OK, WARNING
from test_fmu_effects import DT, EULER, T_END, Y0, _angle_error, _inputs, command_pieces, fly_simulator, schedule

TOL = 1e-6  # m and rad over 10 s, as for the other effects against the simulator
SAME = 1e-10  # m and rad: the same computation, up to the rounding of the switch times
N = int(round(T_END / DT))
OUTS = EULER + ("Omega[1]", "beta_a")


def commands(k: int) -> np.ndarray:
    """The open-loop schedule with the motor speeds and the tilt changed a little at every step
    (so that every step's command reaches the plant on its own)."""
    u = schedule(k * DT)
    u[0:4] *= 1.0 + 0.02 * math.sin(0.7 * k)
    u[4] = min(math.pi / 2, max(-math.pi / 2, u[4] + 0.05 * math.sin(0.3 * k)))
    return u


COMMANDS = [commands(k) for k in range(N)]


def _start(raw, vr, kind=CS, params=None):
    start = {f"{n}_start": v for n, v in zip(EULER, Y0)}
    start.update({"solver.rtol": 1e-10, "solver.atol": 1e-12, **(params or {})})
    c = raw.instantiate(kind)
    assert raw.f.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
    names = list(start)
    assert raw.f.fmi2SetReal(c, vrs(vr[n] for n in names), len(names), doubles(start[n] for n in names)) == 0
    assert raw.f.fmi2SetReal(c, vrs(_inputs(vr)), 11, doubles(COMMANDS[0])) == 0
    return c


def fly(raw, vr, delays, c=None, k0=0, k1=N):
    """FMI 2.0 co-simulation, 10 ms steps k0 .. k1 - 1 with ``COMMANDS``; ``delay_s`` set to
    ``delays[k]`` before step k where it changes. The outputs after each step (and before the
    first, from a new instance) and the instance."""
    if c is None:
        c = _start(raw, vr, params={"delay_s": delays[0]})
        assert raw.f.fmi2EnterInitializationMode(c) == 0 and raw.f.fmi2ExitInitializationMode(c) == 0
    ys = [raw.get_real(c, [vr[n] for n in OUTS])] if k0 == 0 else []
    for k in range(k0, k1):
        if k > 0 and delays[k] != delays[k - 1]:
            assert raw.f.fmi2SetReal(c, vrs([vr["delay_s"]]), 1, doubles([delays[k]])) == 0, raw.last_error()
        assert raw.f.fmi2SetReal(c, vrs(_inputs(vr)), 11, doubles(COMMANDS[k])) == 0
        assert raw.f.fmi2DoStep(c, k * DT, DT, 1) == 0, raw.last_error()
        ys.append(raw.get_real(c, [vr[n] for n in OUTS]))
    return np.array(ys), c


def fly_pieces(raw, vr, delay):
    """The FMU without a delay, stepped at the ends of the pieces of ``command_pieces`` with
    each piece's command: the outputs at the 10 ms points."""
    c = _start(raw, vr)
    assert raw.f.fmi2EnterInitializationMode(c) == 0 and raw.f.fmi2ExitInitializationMode(c) == 0
    ys, oldest, dt = [raw.get_real(c, [vr[n] for n in OUTS])], 0, Fraction(DT).limit_denominator(10**6)
    for k in range(N):
        pieces, oldest = command_pieces(k, delay, oldest)
        a = k * dt
        for seconds, j in pieces:
            b = a + Fraction(seconds).limit_denominator(10**9)
            u = np.r_[COMMANDS[j][0:5], COMMANDS[k][5:]]
            assert raw.f.fmi2SetReal(c, vrs(_inputs(vr)), 11, doubles(u)) == 0
            assert raw.f.fmi2DoStep(c, float(a), float(b) - float(a), 1) == 0, raw.last_error()
            a = b
        ys.append(raw.get_real(c, [vr[n] for n in OUTS]))
    raw.f.fmi2FreeInstance(c)
    return np.array(ys)


def _error(a, b) -> float:
    return max(float(np.max(np.abs(a[:, 0:3] - b[:, 0:3]))), float(np.max(_angle_error(a[:, 3:6], b[:, 3:6]))))


@pytest.mark.parametrize("delay", [0.025, 0.0333])
def test_delay_not_a_multiple_of_the_step(raw, vr, delay):
    y, c = fly(raw, vr, [delay] * N)
    raw.f.fmi2FreeInstance(c)
    ys, _ = fly_simulator({"delay_s": delay}, commands=COMMANDS)
    assert _error(y, ys) < TOL
    assert _error(y, fly_pieces(raw, vr, delay)) < SAME  # the internal steps end at the switches
    assert _error(y, fly_simulator({"delay_s": delay + 0.001}, commands=COMMANDS)[0]) > 1e-3  # 1 ms matters
    assert not any(s >= fmi2Warning for s, _, _ in raw.messages)


def test_delay_changed_between_steps(raw, vr):
    """Down from 25 to 12 ms at 2 s (commands skipped), up to 47 ms at 5 s (the actuators hold
    their command until newer ones arrive), off at 7 s."""
    delays = [0.025] * 200 + [0.012] * 300 + [0.047] * 200 + [0.0] * (N - 700)
    y, c = fly(raw, vr, delays)
    raw.f.fmi2FreeInstance(c)
    ys, _ = fly_simulator({}, delays=delays, commands=COMMANDS)
    assert _error(y, ys) < TOL
    # the rule on an increase matters here: older commands coming back would differ by far more
    assert _error(y, fly_simulator({}, delays=delays, commands=COMMANDS, hold=False)[0]) > 100 * TOL
    # and from 7 s on, the inputs act at once, as without a delay: the same steps
    y0, c = fly(raw, vr, [0.0] * N)
    raw.f.fmi2FreeInstance(c)
    assert _error(y[:701], y0[:701]) > 1e-3


def _serialise(raw, c) -> bytes:
    state = ctypes.c_void_p()
    size = ctypes.c_size_t()
    assert raw.f.fmi2GetFMUstate(c, ctypes.byref(state)) == 0
    assert raw.f.fmi2SerializedFMUstateSize(c, state, ctypes.byref(size)) == 0
    buf = (ctypes.c_char * size.value)()
    assert raw.f.fmi2SerializeFMUstate(c, state, buf, size.value) == 0
    assert raw.f.fmi2FreeFMUstate(c, ctypes.byref(state)) == 0
    return bytes(buf)


def _restore(raw, c, data: bytes) -> None:
    buf = (ctypes.c_char * len(data)).from_buffer_copy(data)
    state = ctypes.c_void_p()
    assert raw.f.fmi2DeSerializeFMUstate(c, buf, len(data), ctypes.byref(state)) == 0, raw.last_error()
    assert raw.f.fmi2SetFMUstate(c, state) == 0
    assert raw.f.fmi2FreeFMUstate(c, ctypes.byref(state)) == 0


def test_state_with_a_delay_round_trip(raw, vr):
    delays = [0.035] * N
    full, a = fly(raw, vr, delays, k1=600)
    first, b = fly(raw, vr, delays, k1=300)
    data = _serialise(raw, b)
    _, none = fly(raw, vr, [0.0] * N, k1=300)
    # the commands in force over the last 35 ms (set at 2.96 .. 2.99 s), one without a delay
    assert len(data) - len(_serialise(raw, none)) == 3 * 6 * 8  # 3 more commands of time + 5 values
    fresh = raw.instantiate(CS)  # never initialised: the history comes from the bytes
    _restore(raw, fresh, data)
    second, _ = fly(raw, vr, delays, c=fresh, k0=300, k1=600)
    assert np.array_equal(np.vstack([first, second]).view(np.uint64), full.view(np.uint64))
    # in the same instance: back to 3 s after the history has moved on, and the same again
    state = ctypes.c_void_p()
    assert raw.f.fmi2GetFMUstate(b, ctypes.byref(state)) == 0
    once, _ = fly(raw, vr, delays, c=b, k0=300, k1=400)
    assert raw.f.fmi2SetFMUstate(b, state) == 0 and raw.f.fmi2FreeFMUstate(b, ctypes.byref(state)) == 0
    again, _ = fly(raw, vr, delays, c=b, k0=300, k1=400)
    assert np.array_equal(once.view(np.uint64), again.view(np.uint64))
    assert np.array_equal(once.view(np.uint64), full[301:401].view(np.uint64))
    for c in (a, b, none, fresh):
        raw.f.fmi2FreeInstance(c)


def test_model_exchange_warns_that_it_cannot_delay(raw, vr):
    der = [vr[f"der({n})"] for n in ("u", "w", "q", "Omega[1]")]
    plain = _start(raw, vr, ME)
    assert raw.f.fmi2EnterInitializationMode(plain) == 0 and raw.f.fmi2ExitInitializationMode(plain) == 0
    c = _start(raw, vr, ME, {"delay_s": 0.03})  # instantiated with logging off: warnings still come
    assert raw.f.fmi2EnterInitializationMode(c) == 0
    assert raw.f.fmi2ExitInitializationMode(c) == fmi2Warning
    warnings = [(cat, m) for s, cat, m in raw.messages if s == fmi2Warning]
    assert len(warnings) == 1 and warnings[0][0] == "logStatusWarning"
    assert "delay_s = 0.03 s" in warnings[0][1] and "model exchange cannot" in warnings[0][1]
    assert raw.get_real(c, der) == raw.get_real(plain, der)  # the inputs act at once
    set_delay = lambda v: raw.f.fmi2SetReal(c, vrs([vr["delay_s"]]), 1, doubles([v]))  # noqa: E731
    assert set_delay(0.05) == fmi2Warning and "delay_s = 0.05 s" in raw.messages[-1][2]  # in event mode
    n = len(raw.messages)
    assert set_delay(0.05) == 0 and set_delay(0.0) == 0 and len(raw.messages) == n  # said once; off
    assert set_delay(0.05) == fmi2Warning  # on again: said again
    cs = _start(raw, vr, CS, {"delay_s": 0.03})  # co-simulation delays: nothing to warn about
    assert raw.f.fmi2EnterInitializationMode(cs) == 0 and raw.f.fmi2ExitInitializationMode(cs) == 0
    for inst in (plain, c, cs):
        raw.f.fmi2FreeInstance(inst)


@pytest.fixture(scope="module")
def capped(tmp_path_factory):
    """The FMU built with room for 8 delayed commands (linux64)."""
    from fmpy import read_model_description

    from fmu_build.package import build_fmu

    path = tmp_path_factory.mktemp("capped") / "MirsAlioth.fmu"
    build_fmu(path, extra_cflags=("-DDELAY_MAX_ENTRIES=8",), platforms=("linux64",))
    import zipfile

    with zipfile.ZipFile(path) as zf:
        zf.extractall(path.parent / "unzipped")
    md = read_model_description(str(path))
    return RawFMU(path.parent / "unzipped" / "binaries" / "linux64" / "MirsAlioth.so", md.guid)


def test_a_history_too_long_is_refused(capped, vr):
    c = _start(capped, vr, params={"delay_s": 0.075})  # 8 commands of 10 ms fit, the ninth not
    assert capped.f.fmi2EnterInitializationMode(c) == 0 and capped.f.fmi2ExitInitializationMode(c) == 0
    status = []
    for k in range(12):
        assert capped.f.fmi2SetReal(c, vrs(_inputs(vr)), 11, doubles(COMMANDS[k])) == 0
        status.append(capped.f.fmi2DoStep(c, k * DT, DT, 1))
        if status[-1] != 0:
            break
    assert status == [0] * 8 + [3]  # fmi2Error at the ninth
    assert "delay_s = 0.075 s spans more than 8 commands" in capped.last_error()
    capped.f.fmi2FreeInstance(c)
    c = _start(capped, vr, params={"delay_s": 0.065})  # 7 in force at once: fine for ever
    assert capped.f.fmi2EnterInitializationMode(c) == 0 and capped.f.fmi2ExitInitializationMode(c) == 0
    for k in range(50):
        assert capped.f.fmi2SetReal(c, vrs(_inputs(vr)), 11, doubles(COMMANDS[k])) == 0
        assert capped.f.fmi2DoStep(c, k * DT, DT, 1) == 0, capped.last_error()
    capped.f.fmi2FreeInstance(c)


# --- FMI 3.0 ------------------------------------------------------------------------------------


def fly3(raw3, vr3, delay, c=None, k0=0, k1=N):
    """FMI 3.0 co-simulation with event mode and early return (a medium change ends the step
    there; the master goes on from it with the same command), ``delay_s = delay``."""
    refs = [vr3["omega"], vr3["beta"], vr3["tau_ext"]]
    if c is None:
        c = raw3.co_simulation(event_mode=True, early_return=True)
        start = {f"{n}_start": v for n, v in zip(EULER, Y0)}
        start.update({"solver.rtol": 1e-10, "solver.atol": 1e-12, "delay_s": delay})
        for name, value in start.items():
            assert raw3.set(c, [vr3[name]], [value]) == OK
        assert raw3.set(c, refs, COMMANDS[0]) == OK
        raw3.initialize(c)
        assert raw3.update_discrete_states(c)[0] == OK and raw3.f.fmi3EnterStepMode(c) == OK
    ys, early = ([raw3.get(c, [vr3[n] for n in OUTS])] if k0 == 0 else []), 0
    for k in range(k0, k1):
        t, end = k * DT, (k + 1) * DT
        while t < end - 1e-12:
            assert raw3.set(c, refs, COMMANDS[k]) == OK
            status, event, _, returned, t = raw3.do_step(c, t, end - t)
            assert status == OK, raw3.last_error()
            early += returned
            if event:
                assert raw3.f.fmi3EnterEventMode(c) == OK and raw3.update_discrete_states(c)[0] == OK
                assert raw3.f.fmi3EnterStepMode(c) == OK
        ys.append(raw3.get(c, [vr3[n] for n in OUTS]))
    return np.array(ys), c, early


def test_fmi3_co_simulation_with_early_returns(raw3, vr3):
    y, c, early = fly3(raw3, vr3, 0.025)
    raw3.f.fmi3FreeInstance(c)
    assert early >= 2  # the flight crosses the surface, stopping at each change
    assert _error(y, fly_simulator({"delay_s": 0.025}, commands=COMMANDS)[0]) < TOL


def test_fmi3_state_with_a_delay_round_trip(raw3, vr3):
    full, a, _ = fly3(raw3, vr3, 0.035, k1=400)
    first, b, _ = fly3(raw3, vr3, 0.035, k1=200)
    state, size = ctypes.c_void_p(), ctypes.c_size_t()
    assert raw3.f.fmi3GetFMUState(b, ctypes.byref(state)) == OK
    assert raw3.f.fmi3SerializedFMUStateSize(b, state, ctypes.byref(size)) == OK
    buf = (ctypes.c_uint8 * size.value)()
    assert raw3.f.fmi3SerializeFMUState(b, state, buf, size.value) == OK
    fresh = raw3.co_simulation(event_mode=True, early_return=True, name=b"fresh")
    copy = ctypes.c_void_p()
    assert raw3.f.fmi3DeserializeFMUState(fresh, buf, size.value, ctypes.byref(copy)) == OK
    assert raw3.f.fmi3SetFMUState(fresh, copy) == OK
    second, _, _ = fly3(raw3, vr3, 0.035, c=fresh, k0=200, k1=400)
    assert np.array_equal(np.vstack([first, second]).view(np.uint64), full.view(np.uint64))
    for inst, st in ((b, state), (fresh, copy)):
        assert raw3.f.fmi3FreeFMUState(inst, ctypes.byref(st)) == OK
    for inst in (a, b, fresh):
        raw3.f.fmi3FreeInstance(inst)


def test_fmi3_model_exchange_warns(raw3, vr3):
    c = raw3.model_exchange()
    assert raw3.set(c, [vr3["delay_s"]], [0.02]) == OK
    assert raw3.f.fmi3EnterInitializationMode(c, False, 0.0, 0.0, False, 0.0) == OK
    assert raw3.f.fmi3ExitInitializationMode(c) == WARNING
    assert raw3.messages[-1][0] == WARNING and "delay_s = 0.02 s" in raw3.messages[-1][2]
    raw3.f.fmi3FreeInstance(c)
