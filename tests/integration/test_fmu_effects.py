"""The unmodelled effects in the FMU: switched on and off through parameters.

* Effects off, the FMU is the paper's model to the last bit: the standard mission through it
  equals the flight through the paper's 13-state FMU (``fmu_build.spec.paper_spec``, the
  standard FMU before the effects) bit for bit (``test_fmu_reference`` checks it against the
  tight scipy integration of the paper's rhs).
* Each effect switched on with its truth values (``model.effects.TRUTH``) changes the flight and
  matches the Python simulator of the plant (``analysis.mission.simulate.Simulator``, RK4 at 0.25 ms,
  crossings located to 1e-12 s) on an open-loop schedule through air, the surface and water
  within ``TOL`` in position and attitude over 10 s (FMU tolerances rtol 1e-10, atol 1e-12);
  for motor lag and partial submersion also the tight scipy integration of the plant's rhs. The
  command delay is the co-simulation wrapper's (the plant's rhs does not see it): the simulator
  gets the delayed commands from :func:`command_pieces` (more in ``test_fmu_delay.py``).
* The selector: an effect switched on selects the plant, switched off again the paper's model
  (``solver.rhs_variant``), with the same results as if it had never been on.
* Directional derivatives with an effect on equal central finite differences.
"""

from __future__ import annotations

import ctypes
import math
from fractions import Fraction

import numpy as np
import pytest
from conftest import CS, ME, EventInfo, RawFMU, doubles, vrs

from analysis.mission import standard_mission
from analysis.mission.cli import fly_fmu
from analysis.mission.simulate import Simulator
from fmu_build.reference import simulate_reference
from fmu_build.spec import default_spec
from model import functions
from model.effects import EFFECTS, NX_PLANT, TRUTH
from model.frames import euler_to_quat
from model.parameters import Parameters

TOL = 1e-6  # m in position, rad in attitude: the FMU against the Python simulator, 10 s, every effect
DT = 0.01
T_END = 10.0
EULER = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
Y0 = (0.0, 0.0, -0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def schedule(t: float) -> np.ndarray:
    """Open-loop inputs (held over 10 ms): fall from the air into the water, dive forward with
    the units tilted down and differential speeds, then climb upright back to the surface and
    bob in it (the last 3.5 s)."""
    k = int(t / 0.5 + 1e-9)
    u = np.zeros(11)
    if t < 0.6:  # air: below hover thrust
        w, beta = [1100.0, 1120.0, 1090.0, 1105.0], math.pi / 2
    elif t < 1.5:  # motors off: the momentum carries it under
        w, beta = [0.0] * 4, math.pi / 2
    elif t < 3.5:  # water: tilted down and forward, a yaw moment
        base = 40.0 + 15.0 * (k % 3)
        w, beta = [base, base * 1.05, base * 0.95, base * 1.02], -math.pi / 3 + 0.2 * math.sin(k)
        u[10] = 0.002 * ((k % 2) * 2 - 1)
    else:  # upright, climbing
        base = 45.0 + 10.0 * (k % 2)
        w, beta = [base, base * 1.03, base * 0.97, base], math.pi / 2 - 0.1 * (k % 3)
    u[0:4], u[4] = w, beta
    return u


def _angle_error(a, b):
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi)


def _inputs(vr):
    return [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]] + [vr[f"tau_ext[{i}]"] for i in range(1, 7)]


def _integer(raw, c, ref) -> int:
    out = (ctypes.c_int * 1)()
    assert raw.f.fmi2GetInteger(c, vrs([ref]), 1, out) == 0
    return out[0]


def fly_open_loop(raw, vr, params, rtol=1e-10, atol=1e-12):
    """The schedule through the FMU (co-simulation, the first inputs set before initialisation):
    outputs, Omega[1], beta_a at every step; the media; rhs evaluations; the variant."""
    start = {f"{n}_start": v for n, v in zip(EULER, Y0)}
    start.update(params)
    start.update({"solver.rtol": rtol, "solver.atol": atol})
    ins = _inputs(vr)
    c = raw.instantiate(CS)
    assert raw.f.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
    names = list(start)
    assert raw.f.fmi2SetReal(c, vrs(vr[n] for n in names), len(names), doubles(start[n] for n in names)) == 0
    assert raw.f.fmi2SetReal(c, vrs(ins), 11, doubles(schedule(0.0))) == 0
    assert raw.f.fmi2EnterInitializationMode(c) == 0 and raw.f.fmi2ExitInitializationMode(c) == 0
    outs = [vr[n] for n in EULER + ("Omega[1]", "beta_a")]
    ys, media = [raw.get_real(c, outs)], [_integer(raw, c, vr["medium"])]
    for k in range(int(round(T_END / DT))):
        assert raw.f.fmi2SetReal(c, vrs(ins), 11, doubles(schedule(k * DT))) == 0
        assert raw.f.fmi2DoStep(c, k * DT, DT, 1) == 0, raw.last_error()
        ys.append(raw.get_real(c, outs))
        media.append(_integer(raw, c, vr["medium"]))
    n_rhs = raw.get_real(c, [vr["solver.n_rhs"]])[0]
    variant = _integer(raw, c, vr["solver.rhs_variant"])
    raw.f.fmi2FreeInstance(c)
    return np.array(ys), np.array(media), n_rhs, variant


def command_pieces(k: int, delay: float, oldest: int) -> tuple[list[tuple[float, int]], int]:
    """The commands the plant gets over step ``k`` with the input delay ``delay`` (the FMU's
    documented rule, written here apart from its C, in exact fractions of a second): the
    command of step ``j`` is set at ``j DT``; at ``s`` the plant gets the latest one set at or
    before ``s - delay`` (the first before the start), never one older than a command that has
    already reached it (``oldest``, the running maximum).

    Returns
    -------
    pieces : list of (seconds, j)
        Consecutive parts of the step and the command in force over each.
    oldest : int
        The newest command that has reached the plant by the step's end.
    """
    dt, d = Fraction(DT).limit_denominator(10**6), Fraction(delay).limit_denominator(10**9)
    t0, t1 = k * dt, (k + 1) * dt

    def latest(q):  # the last command set at or before q (the first before the start)
        return max(math.floor(q / dt), 0)

    pieces, a, j = [], t0, max(latest(t0 - d), oldest)
    while a < t1:
        b = min((j + 1) * dt + d, t1)  # command j + 1 arrives at (j + 1) DT + delay
        pieces.append((float(b - a), j))
        a, j = b, j + 1
    return pieces, max(oldest, latest(t1 - d))


def fly_simulator(params, delays=None, commands=None, hold=True):
    """The schedule (or ``commands[k]``, the inputs of step k) through the Python simulator of
    the plant, the lag states starting at the first inputs (as the FMU's default
    ``lags_start_at_inputs = 1``); the commands (motor speeds, tilt; not ``tau_ext``) delayed by
    ``delays[k]`` over step k (default: ``delay_s`` of ``params``, or none). ``hold=False``: a
    command older than one that has reached the plant may reach it again (not the FMU's rule:
    to show that a test tells them apart)."""
    n = int(round(T_END / DT))
    delays = [params.get("delay_s", 0.0)] * n if delays is None else delays
    commands = [schedule(k * DT) for k in range(n)] if commands is None else commands
    P = Parameters().replace(**params)
    sim = Simulator(P, "plant_rhs", max_step=2.5e-4, event_tol=1e-12)
    x = np.zeros(NX_PLANT)
    x[0:3], x[7:13] = Y0[0:3], Y0[6:12]
    x[3:7] = np.asarray(euler_to_quat(*Y0[3:6]), dtype=float).ravel()
    u0 = commands[0]
    x[13:17], x[17] = u0[0:4], u0[4]
    medium = int(float(functions.get("next_medium")(0, float(x[2]), P.vector())))
    out = functions.get("plant_outputs")
    ys, media = [np.r_[np.asarray(out(x)).ravel(), x[13], x[17]]], [medium]
    oldest = 0
    for k in range(n):
        pieces, oldest = command_pieces(k, delays[k], oldest if hold else 0)
        for seconds, j in pieces:
            u = np.r_[commands[j][0:5], commands[k][5:]]  # the external wrench is not delayed
            x, medium, _ = sim.advance(x, medium, u, seconds)
        ys.append(np.r_[np.asarray(out(x)).ravel(), x[13], x[17]])
        media.append(medium)
    return np.array(ys), np.array(media)


@pytest.fixture(scope="module")
def paper_fmu(tmp_path_factory):
    """The paper's model alone as an FMU (13 states, 39 parameters): the standard FMU before
    the effects were added."""
    from fmu_build.package import build_fmu
    from fmu_build.spec import paper_spec

    path = tmp_path_factory.mktemp("paper") / "MirsAliothPaper.fmu"
    build_fmu(path, spec=paper_spec(), platforms=("linux64",))
    return path


@pytest.fixture(scope="module")
def effects_off(raw_module, vr):
    return fly_open_loop(raw_module, vr, {})


@pytest.fixture(scope="module")
def raw_module(fmu_lib, model_description):
    return RawFMU(fmu_lib, model_description.guid)


def test_effects_off_equals_the_paper_fmu_bit_for_bit(fmu_path, paper_fmu):
    mission = standard_mission()
    new = fly_fmu(fmu_path, mission)
    old = fly_fmu(paper_fmu, mission)
    assert np.array_equal(new.y.view(np.uint64), old.y.view(np.uint64))  # every output, every step, every bit
    assert np.array_equal(new.medium, old.medium) and new.switch_times == old.switch_times
    assert new.n_rhs == old.n_rhs  # the same internal steps: the fast variant integrates 13 states


def test_effects_off_open_loop_uses_the_fast_variant(effects_off):
    y, media, _, variant = effects_off
    assert variant == 0
    assert set(media) == {0, 1, 2}  # the schedule visits every medium
    assert np.all(y[:, 12] == y[0, 12]) and np.all(y[:, 13] == y[0, 13])  # the lag states frozen


@pytest.mark.parametrize("effect", EFFECTS)
def test_effect_switched_on_matches_the_python_simulator(raw_module, vr, effects_off, effect):
    params = dict(TRUTH[effect])
    y, media, _, variant = fly_open_loop(raw_module, vr, params)
    # a parameter error is still the paper's model, and a command delay acts on its inputs
    assert variant == (0 if effect in ("parameter_error", "command_delay") else 1)
    ys, media_sim = fly_simulator(params)
    assert np.array_equal(media, media_sim)
    pos = np.max(np.abs(y[:, 0:3] - ys[:, 0:3]))
    att = np.max(_angle_error(y[:, 3:6], ys[:, 3:6]))
    assert pos < TOL and att < TOL, (effect, pos, att)
    # and the effect matters: at least 5 mm somewhere in the flight
    assert np.max(np.abs(y[:, 0:3] - effects_off[0][:, 0:3])) > 5e-3
    if effect == "motor_lag":
        assert np.max(np.abs(np.diff(y[:, 12]))) > 0  # the motor state moves
        assert np.max(np.abs(y[:, 12] - ys[:, 12])) < 1e-6 * 1000  # rad/s, nominal 1000


@pytest.mark.parametrize("effect", ["motor_lag", "partial_submersion"])
def test_effect_switched_on_matches_the_tight_reference(raw_module, vr, effect):
    """The FMU with an effect on against scipy (DOP853, rtol 1e-10) on the plant's rhs."""
    spec = default_spec()
    params = dict(TRUTH[effect])
    p = [params.get(v.name, v.start) for v in spec.table.of_kind("param")]
    n = int(round(T_END / DT))
    ref = simulate_reference(spec, p, Y0, np.array([schedule(k * DT) for k in range(n)]), DT)
    y, media, _, _ = fly_open_loop(raw_module, vr, params)
    assert np.array_equal(media, ref.medium)
    assert np.max(np.abs(y[:, 0:3] - ref.y[:, 0:3])) < TOL
    assert np.max(_angle_error(y[:, 3:6], ref.y[:, 3:6])) < TOL
    assert np.max(np.abs(y[:, 12] - ref.x[:, 13])) < 1e-3  # Omega[1], rad/s


def test_selector_switches_the_plant_on_and_off_again(raw, vr):
    """Quadratic damping switched on between communication steps, then off again: the variant
    follows (1, then 0), the lag states stay frozen, and a run where the effect is switched on
    and straight off again before any step equals one where it never was, to the last bit."""
    ins = _inputs(vr)
    effect = TRUTH["quadratic_damping"]
    names = list(effect)
    refs = vrs(vr[n] for n in names)

    def run(plan):
        c = raw.instantiate(CS)
        assert raw.f.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
        assert raw.f.fmi2SetReal(c, vrs([vr["z_start"]]), 1, doubles([-0.3])) == 0
        assert raw.f.fmi2SetReal(c, vrs(ins), 11, doubles(schedule(0.0))) == 0
        assert raw.f.fmi2EnterInitializationMode(c) == 0 and raw.f.fmi2ExitInitializationMode(c) == 0
        variants, rhs, ys = [], [], []
        for k in range(400):
            for values in plan.get(k, ()):
                assert raw.f.fmi2SetReal(c, refs, len(names), doubles(values)) == 0, raw.last_error()
            variants.append(_integer(raw, c, vr["solver.rhs_variant"]))
            n0 = raw.get_real(c, [vr["solver.n_rhs"]])[0]
            assert raw.f.fmi2SetReal(c, vrs(ins), 11, doubles(schedule(k * DT))) == 0
            assert raw.f.fmi2DoStep(c, k * DT, DT, 1) == 0, raw.last_error()
            rhs.append(raw.get_real(c, [vr["solver.n_rhs"]])[0] - n0)
            ys.append(raw.get_real(c, [vr[n] for n in EULER + ("Omega[1]",)]))
        raw.f.fmi2FreeInstance(c)
        return np.array(variants), np.array(rhs), np.array(ys)

    on, off = [effect[n] for n in names], [0.0] * len(names)
    never = run({})
    toggled = run({0: (on, off), 200: (on, off)})  # on and straight off again
    switched = run({100: (on,), 250: (off,)})  # on over [1, 2.5) s
    assert set(never[0]) == {0} and set(toggled[0]) == {0}
    assert np.array_equal(toggled[2].view(np.uint64), never[2].view(np.uint64))
    assert np.array_equal(toggled[1], never[1])
    v = switched[0]
    assert set(v[:100]) == {0} and set(v[100:250]) == {1} and set(v[250:]) == {0}
    assert np.array_equal(switched[2][:100], never[2][:100])  # identical until switched on
    assert np.max(np.abs(switched[2][260:, 0:3] - never[2][260:, 0:3])) > 1e-3  # the damping acted
    assert np.all(switched[2][:, 12] == switched[2][0, 12])  # no lag on: Omega[1] frozen throughout
    # back on the fast variant: as many evaluations a step as without the effect (7, one step)
    assert np.median(switched[1][260:]) == np.median(never[1][260:]) == 7


def test_selector_in_model_exchange_event_mode(raw, vr):
    """A tunable effect parameter set in event mode: the derivatives of the lag states follow."""
    c = raw.initialized(ME, start={"z_start": -0.5}, vr=vr)
    info = EventInfo()
    assert raw.f.fmi2NewDiscreteStates(c, ctypes.byref(info)) == 0
    ins = _inputs(vr)
    assert raw.f.fmi2SetReal(c, vrs(ins), 11, doubles(schedule(0.0))) == 0
    der = [vr[f"der(Omega[{i}])"] for i in range(1, 5)]
    assert raw.get_real(c, der) == [0.0] * 4 and _integer(raw, c, vr["solver.rhs_variant"]) == 0
    assert raw.f.fmi2SetReal(c, vrs([vr["tau_m_air"]]), 1, doubles([0.04])) == 0  # motor lag on
    assert _integer(raw, c, vr["solver.rhs_variant"]) == 1
    omega = raw.get_real(c, [vr[f"Omega[{i}]"] for i in range(1, 5)])
    got = raw.get_real(c, der)
    want = [(schedule(0.0)[i] - omega[i]) / 0.04 for i in range(4)]  # the first-order lag
    assert np.allclose(got, want, rtol=1e-12) and max(map(abs, got)) > 1.0
    assert raw.f.fmi2SetReal(c, vrs([vr["tau_m_air"]]), 1, doubles([0.0])) == 0  # off again
    assert raw.get_real(c, der) == [0.0] * 4 and _integer(raw, c, vr["solver.rhs_variant"]) == 0
    raw.f.fmi2FreeInstance(c)


def test_lag_states_start_at_the_first_inputs_or_at_their_start_values(raw, vr):
    ins = _inputs(vr)
    u0 = schedule(0.0)
    lag = [vr[f"Omega[{i}]"] for i in range(1, 5)] + [vr["beta_a"]]
    c = raw.instantiate(CS)
    assert raw.f.fmi2SetReal(c, vrs(ins), 11, doubles(u0)) == 0
    assert raw.f.fmi2EnterInitializationMode(c) == 0 and raw.f.fmi2ExitInitializationMode(c) == 0
    assert raw.get_real(c, lag) == list(u0[0:5])  # default: at the inputs given during initialisation
    raw.f.fmi2FreeInstance(c)
    start = {"lags_start_at_inputs": 0.0, "Omega_start[2]": 300.0, "tau_m_air": 0.04}
    c = raw.instantiate(CS)
    assert raw.f.fmi2SetReal(c, vrs(vr[n] for n in start), len(start), doubles(start.values())) == 0
    assert raw.f.fmi2SetReal(c, vrs(ins), 11, doubles(u0)) == 0
    assert raw.f.fmi2EnterInitializationMode(c) == 0 and raw.f.fmi2ExitInitializationMode(c) == 0
    assert raw.get_real(c, lag) == [0.0, 300.0, 0.0, 0.0, math.pi / 2]  # Omega_start[i], beta_a_start
    assert raw.f.fmi2DoStep(c, 0.0, 0.1, 1) == 0
    spun = raw.get_real(c, lag[0:1])[0]
    assert abs(spun - u0[0] * (1 - math.exp(-0.1 / 0.04))) < 1e-2  # spin-up through the lag (rad/s)
    raw.f.fmi2FreeInstance(c)
