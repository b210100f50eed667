"""The FMU through fmpy: validation, both interfaces, events, parameters, switching bound."""

from __future__ import annotations

import ctypes
import math

import numpy as np
from fmpy import simulate_fmu
from conftest import doubles, vrs
from fmpy.validation import validate_fmu

G = 9.80665
T_DROP = math.sqrt(2 * 0.5 / G)  # free fall from z = -0.5 m to the surface


def test_validate_fmu_reports_no_problem(fmu_path):
    assert validate_fmu(str(fmu_path)) == []


def test_interfaces_and_capabilities(model_description):
    md = model_description
    assert md.fmiVersion == "2.0" and md.guid.startswith("{")
    assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier == "MirsAlioth"
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.providesDirectionalDerivative and md.modelExchange.providesDirectionalDerivative
    assert md.numberOfEventIndicators == 4
    assert len(md.derivatives) == 18  # the plant's states, in order: the paper's 13, the lags' 5
    names = [d.variable.derivative.name for d in md.derivatives]
    assert names[:4] == ["x", "y", "z", "qw"]
    assert names[13:] == ["Omega[1]", "Omega[2]", "Omega[3]", "Omega[4]", "beta_a"]


def test_drop_switches_medium_at_the_crossing_co_simulation(fmu_path):
    res = simulate_fmu(str(fmu_path), stop_time=1.0, output_interval=0.01, start_values={"z_start": -0.5},
                       output=["z", "medium", "t_switch", "n_switch"])
    first = np.flatnonzero(res["medium"] == 1)[0]
    # with 10 ms communication steps the switch is located inside the step (tolerance 1 ms)
    assert abs(res["t_switch"][first] - T_DROP) < 1e-3
    assert abs(res["t_switch"][first] - T_DROP) < 1e-8  # in fact to the event tolerance
    assert res["time"][first - 1] < T_DROP <= res["time"][first]
    assert res["medium"][-1] == 2 and res["n_switch"][-1] == 2  # then into the water


def test_drop_model_exchange_with_cvode_events(fmu_path):
    res = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", solver="CVode", stop_time=1.0,
                       output_interval=0.01, relative_tolerance=1e-8, start_values={"z_start": -0.5},
                       output=["z", "medium", "t_switch"])
    first = np.flatnonzero(res["medium"] == 1)[0]
    assert abs(res["t_switch"][first] - T_DROP) < 1e-3  # CVode's event location (tolerance 1 ms)
    assert res["medium"][-1] == 2


def _inputs(t_end=3.0):
    """An open-loop schedule: motors on, a tilt and a yaw moment, steps at 0.5 s."""
    t = np.arange(0.0, t_end + 1e-9, 0.5)
    dtype = [("time", float)] + [(f"omega[{i}]", float) for i in range(1, 5)] + [("beta", float), ("tau_ext[6]", float)]
    rows = []
    for k, tk in enumerate(t):
        w = 600.0 + 80.0 * (k % 3)
        rows.append((tk, w, w * 1.02, w * 0.98, w, 0.3 * math.sin(k), 0.002 * (k % 2)))
    # hold each value until the next sample (repeat the time stamp: a step, not a ramp)
    held = []
    for a, b in zip(rows[:-1], rows[1:]):
        held.append(a)
        held.append((b[0],) + a[1:])
    held.append(rows[-1])
    return np.array(held, dtype=dtype)


def test_model_exchange_agrees_with_co_simulation(fmu_path):
    opts = dict(stop_time=3.0, output_interval=0.01, start_values={"z_start": -0.3}, input=_inputs(),
                output=["x", "y", "z", "phi", "theta", "psi", "w", "medium"])
    cs = simulate_fmu(str(fmu_path), **opts)
    me = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, **opts)
    assert set(cs["medium"]) >= {0, 1}  # the run crosses the surface
    # compare at common times (ME also records event instants)
    for name, tol in (("z", 1e-5), ("x", 1e-5), ("phi", 1e-5), ("psi", 1e-5), ("w", 1e-4)):
        me_on_cs = np.interp(cs["time"], me["time"], me[name])
        assert np.max(np.abs(cs[name] - me_on_cs)) < tol, name


#: Parameters that act only together with others: what to switch on around them.
COMPANIONS = {
    "w_surf": {"eta_in": 0.4, "eta_out": 0.25},  # the band of a thrust loss
    "lags_start_at_inputs": {"tau_m_air": 0.04, "tau_m_water": 0.12, "tau_servo": 0.2},
    **{f"Omega_start[{i}]": {"lags_start_at_inputs": 0.0, "tau_m_air": 0.04, "tau_m_water": 0.12} for i in range(1, 5)},
    "beta_a_start": {"lags_start_at_inputs": 0.0, "tau_servo": 0.2},
}


def test_changing_any_parameter_changes_the_simulation(fmu_path, model_description):
    """Every parameter (Table I, the effects', the initial state and its options) changes the
    simulation: near the surface or under water, with its companions of COMPANIONS on."""
    base = dict(stop_time=1.2, output_interval=0.05, input=_inputs(1.2), output=["x", "y", "z", "phi", "theta", "psi",
                                                                                   "u", "w", "p", "q", "r"])
    scenarios = ({"z_start": -0.08, "theta_start": 0.2, "phi_start": 0.1, "u_start": 0.5, "r_start": 0.3},
                 {"z_start": 0.4, "theta_start": 0.2, "phi_start": 0.1, "u_start": 0.5, "r_start": 0.3})
    refs = {}
    unchanged = []
    for v in model_description.modelVariables:
        if v.causality != "parameter" or v.name.startswith("solver."):
            continue
        value = float(v.start)
        new = value * 1.1 if value != 0.0 else 0.05
        if v.max is not None and new > float(v.max):
            new = 0.5 * (value + float(v.min))
        changed = False
        for k, start in enumerate(scenarios):
            extra = COMPANIONS.get(v.name, {})
            key = (k, tuple(sorted(extra.items())))
            if key not in refs:
                refs[key] = simulate_fmu(str(fmu_path), start_values={**start, **extra}, **base)
            sim = simulate_fmu(str(fmu_path), start_values={**start, **extra, v.name: new}, **base)
            if max(np.max(np.abs(sim[n] - refs[key][n])) for n in base["output"]) > 1e-9:
                changed = True
                break
        if not changed:
            unchanged.append(v.name)
    assert unchanged == []


def test_switches_per_second_bounded_at_the_surface(fmu_path):
    """Held at the surface: thrust half the weight keeps the vehicle bobbing across z = 0
    (in air it sinks, in the transition its buoyancy lifts it). Bound: between two medium
    changes z travels at least z_hyst, so switches <= 1 + T max|dz/dt| / z_hyst."""
    k0t, m = 1.0989e-6, 0.7
    omega = math.sqrt(0.5 * m * G / 4 / k0t)  # four motors give half the weight
    dt, T = 0.001, 5.0
    t = np.array([0.0, T])
    sig = np.array([(ti, omega, omega, omega, omega, math.pi / 2) for ti in t],
                   dtype=[("time", float)] + [(f"omega[{i}]", float) for i in range(1, 5)] + [("beta", float)])
    res = simulate_fmu(str(fmu_path), stop_time=T, output_interval=dt, start_values={"z_start": -0.02}, input=sig,
                       output=["z", "w", "medium", "n_switch"])
    n = res["n_switch"][-1]
    z_hyst = 0.01
    vmax = np.max(np.abs(res["w"]))  # level attitude: dz/dt = w
    bound = 1 + T * vmax / z_hyst
    assert n >= 4  # it does keep crossing the surface
    assert n <= bound
    assert n / T < 10.0  # stated bound: fewer than 10 switches per second here
    assert np.all(res["z"] > -0.05) and np.all(res["z"] < 0.05)  # held at the surface


def test_no_hysteresis_chatters_and_is_reported_not_hung(raw, vr):
    """With z_hyst = 0 the same situation is Zeno (the bobbing shrinks geometrically, the
    switches accelerate without bound); the FMU stops with fmi2Discard, names the problem,
    reports the time reached and asks to terminate, instead of hanging."""
    k0t, m = 1.0989e-6, 0.7
    omega = math.sqrt(0.5 * m * G / 4 / k0t)
    c = raw.initialized(start={"z_start": -0.02, "z_hyst": 0.0}, vr=vr)
    refs = [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]]
    assert raw.f.fmi2SetReal(c, vrs(refs), 5, doubles([omega] * 4 + [math.pi / 2])) == 0
    t, status = 0.0, 0
    for _ in range(3000):
        status = raw.f.fmi2DoStep(c, t, 0.01, 1)
        if status != 0:
            break
        t += 0.01
    assert status == 2  # fmi2Discard
    assert "medium changes in one communication step" in raw.last_error()
    reached, terminated = ctypes.c_double(), ctypes.c_int()
    assert raw.f.fmi2GetRealStatus(c, 2, ctypes.byref(reached)) == 0 and t <= reached.value < t + 0.01
    assert raw.f.fmi2GetBooleanStatus(c, 3, ctypes.byref(terminated)) == 0 and terminated.value == 1
    assert raw.f.fmi2Terminate(c) == 0
    raw.f.fmi2FreeInstance(c)
