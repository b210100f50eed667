"""The foreign test world (``tests/foreign``) against the project's model, and its effects.

Validation (two independent computations of the paper's model, all effects off, the
project's switching law):

- Table I as typed in ``tests/foreign/params.py`` equals ``model.parameters.Parameters()``;
- ``dz``, ``z_b``, ``z_g`` and the inertia about the CoG from the foreign rigid sum equal
  ``alioth inspect`` to 1e-12 at seven tilts; the mass matrix equals ``mass_matrix`` to 1e-12;
- hover and dive trims (motor speeds) agree with ``analysis.linear.trim`` to 1e-6 relative;
- released from a tilt with fixed commands, the foreign plant (RK4, 1 ms) and the project's
  ``rhs_euler`` (DOP853, rtol 1e-11) agree to 1e-6 on every output over 2 s, in air and in
  water at two tilts (measured: 1e-9).

Effects (each changes the plant by what its docstring says):

- the instantaneous generalised force of each force effect equals its formula (1e-9);
- second-order motors follow the analytic step response; the servo is rate-limited and stops
  ``deadband`` short; the sphere hull's fraction is 1/2 at the surface; ventilation has its
  hysteresis; waves move the surface by their amplitude;
- over a short open-loop response each effect moves the state by at least a documented
  amount (``CHANGE`` below).

Flights: one 100-s flight of the control case (cached for the session), reproducible
from its seed (seeds 9101-9199 here; ``alioth synth``'s tests use 1-23).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

from analysis.linear.inspect import inspect
from analysis.linear.linearise import linearise
from analysis.linear.trim import trim
from model import functions
from model.parameters import Parameters
from tests.foreign import geometry
from tests.foreign.catalogue import CASES, case, flight_of, make_log
from tests.foreign.config import PlantConfig
from tests.foreign.effects import (AirDrag, BatterySag, Current, GroundEffect, HullDrag, MotorDynamics, ServoRate,
                                   SphereHull, UnitDrag, Ventilation, Waves, loading_share, sphere_fraction)
from tests.foreign.params import TABLE_I, water_density
from tests.foreign.plant import Plant, state_from_euler
from tests.foreign.surface import MediumMemory, Switching
from tests.foreign.world import Flight, fly

PROJECT = PlantConfig(switching=Switching("project"))
BETAS = (-math.pi / 2, -1.0, -0.4, 0.0, 0.3, 1.1, math.pi / 2)


def _wrap(a):
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


# -- validation against the project's model --------------------------------------------------

def test_table_i_typed_from_the_paper_equals_the_project_parameters():
    P = Parameters()
    for name, value in TABLE_I.items():
        assert P[name] == pytest.approx(value, rel=1e-15), name


@pytest.mark.parametrize("beta", BETAS)
def test_geometry_equals_alioth_inspect(beta):
    p = dict(TABLE_I)
    ref = inspect(beta)
    z_b, z_g, dz = geometry.heights(p, beta)
    assert (z_b, z_g, dz) == pytest.approx((ref["z_b"], ref["z_g"], ref["dz"]), abs=1e-14)
    I = geometry.inertia_about_cog(p, beta)
    assert np.allclose(np.diag(I), ref["inertia"], rtol=1e-12, atol=0)
    assert np.abs(I - np.diag(np.diag(I))).max() < 1e-15  # the mirror planes kill the products
    mass = functions.get("mass_matrix")
    plant = Plant(PROJECT)
    for medium, fb in ((0, 0.0), (2, 1.0)):
        assert np.allclose(plant.mass_matrix(beta, fb), np.array(mass(beta, Parameters().vector(), medium)),
                           rtol=1e-10, atol=1e-13)


def _my_trim(y12, beta, guess):
    plant = Plant(PROJECT)

    def residual(om):
        plant.reset()
        d = plant.deriv(0.0, state_from_euler(y12, om, beta), [*om, beta])
        return d[7:13]

    sol = least_squares(residual, [guess] * 4, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.abs(sol.fun).max() < 1e-10
    return sol.x


@pytest.mark.parametrize("point,beta,speed", [("hover", None, None), ("dive", None, None),
                                              ("dive", -1.0, 0.3), ("dive", 0.8, -0.3)])
def test_trims_agree_with_the_project(point, beta, speed):
    ref = trim(point, beta=beta, speed=speed)
    assert ref.exists
    mine = _my_trim(list(ref.state), ref.beta, float(np.mean(ref.omega)))
    assert np.allclose(mine, ref.omega, rtol=1e-6, atol=0)


def _project_response(y0, cmd, medium, T=2.0, n=201):
    f = functions.get("rhs_euler")
    p = Parameters().vector()
    u = [*cmd, 0, 0, 0, 0, 0, 0]
    sol = solve_ivp(lambda t, x: np.array(f(x, u, p, medium)).ravel(), (0, T), y0, method="DOP853",
                    rtol=1e-11, atol=1e-12, t_eval=np.linspace(0, T, n))
    return sol.y.T


def _foreign_response(config, y0, cmd, T=2.0, n=201, h=0.001, omega0=None, t0=0.0):
    plant = Plant(config)
    s = state_from_euler(y0, cmd[:4] if omega0 is None else omega0, cmd[4])
    steps = int(round(T / h))
    every = steps // (n - 1)
    out, states = [plant.outputs(s)], [s]
    for k in range(steps):
        s = plant.step(t0 + k * h, s, cmd, h)
        if (k + 1) % every == 0:
            out.append(plant.outputs(s))
            states.append(s)
    return np.array(out), np.array(states)


FREE = {
    "air": ([0, 0, -2, 0.3, -0.2, 0.4, 0.5, -0.3, 0.2, 0.2, -0.1, 0.3], [1300, 1200, 1250, 1280, math.pi / 2], 0),
    "water_dn": ([0, 0, 1.5, 0.35, -0.25, 0.4, 0.2, -0.1, 0.1, 0.1, -0.2, 0.15], [60, 40, 55, 50, -math.pi / 4], 2),
    "water_0.3": ([0, 0, 1.5, -0.3, 0.2, 2.0, 0.1, 0.2, -0.1, -0.1, 0.2, 0.1], [30, 70, 50, 45, 0.3], 2),
}


@pytest.mark.parametrize("name", FREE)
def test_free_response_from_a_tilt_agrees_with_the_project_model(name):
    y0, cmd, medium = FREE[name]
    ref = _project_response(y0, cmd, medium)
    mine, _ = _foreign_response(PROJECT, y0, cmd)
    d = np.abs(mine - ref)
    d[:, 3:6] = np.abs(_wrap(mine[:, 3:6] - ref[:, 3:6]))
    assert d.max() < 1e-6, d.max(axis=0)
    assert np.abs(ref - ref[0]).max() > 0.3  # it did move


# -- the switching laws ------------------------------------------------------------------------

def test_project_law_has_its_hysteresis_and_the_foreign_law_switches_each_propeller():
    zd, zh = TABLE_I["z_delta"], TABLE_I["z_hyst"]
    mem = MediumMemory(zd, zh)
    assert [mem.update(z) for z in (-0.1, 0.0, zd - 1e-4, zd, zd - 0.005, zd - zh - 1e-4, -0.005, -zh - 1e-4)] \
        == [0, 1, 1, 2, 2, 1, 1, 0]
    own = Plant(PlantConfig(switching=Switching("loading")))
    radius = Switching("loading").radius
    zt = TABLE_I["z_t"]
    # a vertical disc (beta = 0, level): the surface cuts it over its whole diameter
    for d, want in ((0.0, 0.5), (radius / 2, loading_share(0.5)), (-radius / 2, 1 - loading_share(0.5)),
                    (1.01 * radius, 1.0), (-1.01 * radius, 0.0)):
        fb, s = own.wetness(0.0, state_from_euler([0, 0, zt + d, 0, 0, 0, 0, 0, 0, 0, 0, 0]), beta=0.0)
        assert s == pytest.approx([want] * 4), d
    # a level disc (thrust up): it switches at once as its hub crosses
    for d, want in ((1e-4, 1.0), (-1e-4, 0.0)):
        _, s = own.wetness(0.0, state_from_euler([0, 0, zt + d, 0, 0, 0, 0, 0, 0, 0, 0, 0]), beta=math.pi / 2)
        assert s == [want] * 4
    rolled = [0, 0, zd, 0.2, 0, 0, 0, 0, 0, 0, 0, 0]  # right side down: motors 1 and 4 wet
    _, s = own.wetness(0.0, state_from_euler(rolled), beta=math.pi / 2)
    assert s == [1.0, 0.0, 0.0, 1.0]
    depths = own.propeller_depths(0.0, state_from_euler(rolled))
    side = TABLE_I["l"] * math.sqrt(0.5) * math.sin(0.2)
    assert depths[0] == pytest.approx(zd - TABLE_I["z_t"] * math.cos(0.2) + side, abs=1e-12)


def test_the_loading_share_integrates_the_loading_over_the_immersed_disc():
    """The share against a Monte Carlo integral of the loading ``r`` over the disc below the
    surface line (1e5 points, 3 standard errors), and its symmetry ``F(-u) = 1 - F(u)``."""
    rng = np.random.default_rng(9330)
    r = np.sqrt(rng.random(100_000))  # uniform over the unit disc
    y = r * np.sin(rng.uniform(0, 2 * math.pi, r.size))
    for u in (-0.7, -0.2, 0.3, 0.8):
        mc = float(np.sum(r * (y <= u)) / np.sum(r))
        assert loading_share(u) == pytest.approx(mc, abs=3 * 0.5 / math.sqrt(r.size) + 2e-4), u
        assert loading_share(-u) == pytest.approx(1 - loading_share(u), abs=1e-9)


# -- each effect changes the plant by its formula ----------------------------------------------

WET = [0, 0, 1.0, 0.1, -0.05, 0.3, 0.25, -0.15, 0.3, 0.2, 0.1, -0.15]
DRY = [0, 0, -2.0, 0.05, -0.1, 0.3, 2.0, -1.0, 0.3, 0.2, 0.1, -0.15]
CMD_WET = [40, 30, 35, 45, -0.6]
CMD_DRY = [1250, 1240, 1260, 1245, math.pi / 2]


def _delta_wrench(config, y12, cmd):
    s = state_from_euler(y12, cmd[:4], cmd[4])
    return Plant(config).wrench(0.0, s, cmd) - Plant(PlantConfig()).wrench(0.0, s, cmd)


def test_hull_drag_acts_along_the_flow_with_the_direction_weighted_area():
    y = [0, 0, 1.0, 0, 0, 0, 0.2, -0.1, 0.3, 0, 0, 0]
    d = _delta_wrench(PlantConfig(hull_drag=HullDrag()), y, [0, 0, 0, 0, -0.6])
    rho, v = water_density(TABLE_I), np.array([0.2, -0.1, 0.3])
    cda, sp = np.array(HullDrag().cda), np.linalg.norm(v)
    units = -4 * 0.5 * rho * HullDrag().cda_unit * sp * v
    want = -0.5 * rho * (cda @ v**2) / sp * v + units
    assert np.allclose(d[:3], want, rtol=1e-9)
    # pure translation: the units' drags act z_t above the CoB
    assert np.allclose(d[3:], np.cross([0, 0, -TABLE_I["z_t"]], units), rtol=1e-9, atol=1e-15)
    assert np.allclose(d[:3] / np.linalg.norm(d[:3]), -v / sp, atol=0.1)  # close to the flow, not equal


def test_air_drag_is_bluff_body_plus_rotor_drag():
    y = [0, 0, -2.0, 0, 0, 0, 2.0, 0, 0, 0, 0, 0]
    om = 1250.0
    d = _delta_wrench(PlantConfig(air_drag=AirDrag()), y, [om, om, om, om, math.pi / 2])
    a = AirDrag()
    thrust = 4 * TABLE_I["K_0T"] * om * om
    assert d[0] == pytest.approx(-0.5 * a.rho_air * a.cda * 4.0 - a.c_rotor * thrust * 2.0, rel=1e-9)
    assert d[4] == pytest.approx(TABLE_I["z_t"] * a.c_rotor * thrust * 2.0, rel=1e-9)  # above the CoB: nose up
    assert np.abs(d[[1, 2, 3, 5]]).max() < 1e-12


@pytest.mark.parametrize("beta", [0.0, -math.pi / 2, -0.6])
def test_unit_drag_is_a_flat_plate_across_each_units_axis(beta):
    y = [0, 0, 1.0, 0, 0, 0, 0.2, -0.1, 0.3, 0.1, -0.2, 0.3]
    d = _delta_wrench(PlantConfig(unit_drag=UnitDrag()), y, [0, 0, 0, 0, beta])
    ud, rho = UnitDrag(), water_density(TABLE_I)
    want = np.zeros(6)
    v, w = np.array(y[6:9]), np.array(y[9:12])
    for i in range(4):
        t = geometry.thrust_axis(i, beta)
        r = np.array([*(a * TABLE_I["l"] * math.sqrt(0.5) for a in geometry.ARM[i]), -TABLE_I["z_t"]])
        vn = float(t @ (v + np.cross(w, r)))
        f = -0.5 * rho * ud.cd * ud.area * vn * abs(vn) * t
        want += np.r_[f, np.cross(r, f)]
    assert np.allclose(d, want, rtol=1e-9, atol=1e-14)


def test_current_and_ground_effect_and_battery_sag_act_as_stated():
    c = Current()
    at_rest = _delta_wrench(PlantConfig(current=c), [0, 0, 1.0, 0, 0, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0.0])
    assert at_rest[:2] == pytest.approx([TABLE_I["X_u"] * c.velocity[0], TABLE_I["Y_v"] * c.velocity[1]], rel=1e-9)
    assert np.linalg.norm(at_rest[:2]) > 0.9  # N
    ge, om = GroundEffect(), 1200.0
    zt = TABLE_I["z_t"]
    low = _delta_wrench(PlantConfig(ground_effect=ge), [0, 0, -0.13, 0, 0, 0, 0, 0, 0, 0, 0, 0],
                        [om] * 4 + [math.pi / 2])
    h = 0.13 + zt
    assert -low[2] == pytest.approx(4 * TABLE_I["K_0T"] * om * om * (1 / (1 - (ge.radius / (4 * h)) ** 2) - 1), rel=1e-9)
    plant, s = Plant(PlantConfig(battery_sag=BatterySag())), state_from_euler([0, 0, -2.0] + [0] * 9, [om] * 4, math.pi / 2)
    nom = Plant(PlantConfig()).wrench(100.0, s, [om] * 4 + [math.pi / 2])[2] - TABLE_I["m"] * TABLE_I["g"]
    sag = plant.wrench(100.0, s, [om] * 4 + [math.pi / 2])[2] - TABLE_I["m"] * TABLE_I["g"]
    assert sag / nom == pytest.approx((1 - BatterySag().rate * 100.0) ** 2, rel=1e-9)


def test_motors_follow_the_second_order_step_response():
    md = MotorDynamics()
    cfg = PlantConfig(motor_dynamics=md)
    cmd = [1000.0, 1000.0, 1000.0, 1000.0, math.pi / 2]
    _, states = _foreign_response(cfg, [0, 0, -50, 0, 0, 0, 0, 0, 0, 0, 0, 0], cmd, T=0.3, n=31,
                                  omega0=[600.0] * 4)
    t = np.linspace(0, 0.3, 31)
    wn, z = md.wn_air, md.zeta_air
    wd = wn * math.sqrt(1 - z * z)
    want = 1000 - 400 * np.exp(-z * wn * t) * (np.cos(wd * t) + z * wn / wd * np.sin(wd * t))
    assert np.allclose(states[:, 13], want, atol=0.05)
    assert states[:, 13].max() > 1000 + 0.01 * 400  # overshoot: second order, not first


def test_servo_is_rate_limited_and_stops_at_its_deadband():
    sv = ServoRate()
    cfg = PlantConfig(servo_rate=sv)
    plant = Plant(cfg)
    s = state_from_euler(WET, [0.0] * 4, 0.0)
    cmd = [0.0, 0.0, 0.0, 0.0, 0.6]
    t, h, trace = 0.0, 0.001, []
    for _ in range(1000):
        s = plant.step(t, s, cmd, h)
        t += h
        trace.append(s[21])
    assert trace[99] == pytest.approx(sv.rate * 0.1, abs=1e-9)  # 2 rad/s
    assert trace[-1] == pytest.approx(0.6 - sv.deadband, abs=1e-4)


def test_sphere_hull_fraction_and_buoyancy():
    r = SphereHull().radius
    assert sphere_fraction(0.0, r) == pytest.approx(0.5)
    assert sphere_fraction(-r, r) == 0.0 and sphere_fraction(r, r) == pytest.approx(1.0, abs=1e-15)
    assert sphere_fraction(r / 2, r) == pytest.approx(27 / 32)
    d = _delta_wrench(PlantConfig(sphere_hull=SphereHull()), [0, 0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0.5])
    assert d[2] == pytest.approx(0.5 * TABLE_I["B"], rel=1e-12)  # half the buoyancy missing at z = 0


def test_ventilation_has_hysteresis():
    v = Ventilation()
    plant = Plant(PlantConfig(ventilation=v, switching=Switching("loading")))
    zt = TABLE_I["z_t"]

    def at(depth):
        s = state_from_euler([0, 0, zt + depth, 0, 0, 0, 0, 0, 0, 0, 0, 0])
        plant.update_discrete(0.0, s)
        return list(plant.ventilated)

    assert at(-0.01) == [True] * 4
    assert at(1.4 * v.radius) == [True] * 4  # entering: still ventilated
    assert at(1.6 * v.radius) == [False] * 4
    assert at(0.6 * v.radius) == [False] * 4  # leaving: wet until shallower than 0.5 R
    assert at(0.4 * v.radius) == [True] * 4
    s = state_from_euler([0, 0, zt + 0.03, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    cmd = [50.0] * 4 + [-math.pi / 2]
    plant.ventilated = [True] * 4
    vent = plant.wrench(0.0, s, cmd)[2]
    plant.ventilated = [False] * 4
    wet = plant.wrench(0.0, s, cmd)[2]
    nominal = Plant(PlantConfig(switching=Switching("loading"))).wrench(0.0, s, cmd)[2]
    buoy = (TABLE_I["m"] * TABLE_I["g"] - TABLE_I["B"])
    thrust = nominal - buoy
    assert vent - buoy == pytest.approx(v.phi_ventilated * thrust, rel=1e-9)
    assert wet - buoy == pytest.approx((1 - v.surface_loss * math.exp(-0.03 / v.radius)) * thrust, rel=1e-9)


def test_waves_move_the_surface_and_the_water():
    w = Waves()
    plant = Plant(PlantConfig(waves=w))
    om = 2 * math.pi / w.period
    assert plant.surface_height(0.0, 0.0, 0.0) == pytest.approx(w.amplitude)
    assert plant.surface_height(w.period / 2, 0.0, 0.0) == pytest.approx(-w.amplitude)
    k = om * om / TABLE_I["g"]
    assert 2 * math.pi / k == pytest.approx(3.06, abs=0.01)
    # at rest 0.2 m deep under a crest: the orbital flow is horizontal (damped relative flow),
    # the water accelerates downwards (Froude-Krylov plus added mass)
    d = _delta_wrench(PlantConfig(waves=w), [0, 0, 0.2, 0, 0, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0.0])
    amp = w.amplitude * om * math.exp(-k * 0.2)
    rv = TABLE_I["B"] / TABLE_I["g"]
    assert d[0] == pytest.approx(TABLE_I["X_u"] * amp * math.cos(w.heading), rel=1e-9)
    assert d[1] == pytest.approx(TABLE_I["Y_v"] * amp * math.sin(w.heading), rel=1e-9)
    assert d[2] == pytest.approx((rv - TABLE_I["Z_wdot"]) * om * amp, rel=1e-9)
    assert d[2] > 0.35  # N


def test_parameter_error_case_changes_table_i():
    c = case("parameter_error")
    p = c.flight.config.params
    assert p["m"] == pytest.approx(0.679) and p["K_1T"] == pytest.approx(1.12 * TABLE_I["K_1T"])


#: least change each effect makes over a short open-loop response (state index, amount)
CHANGE = {
    "hull_drag": (WET, CMD_WET, 1.5, 8, 0.05),  # heave speed, m/s (measured 0.073)
    "air_drag": (DRY, CMD_DRY, 0.3, 6, 0.2),  # surge speed, m/s
    "unit_drag": (WET, CMD_WET, 1.5, 8, 0.01),  # heave speed, m/s
    "current": (WET, CMD_WET, 1.5, 6, 0.05),  # surge speed, m/s
    "battery_sag": (DRY, CMD_DRY, 1.5, 2, 0.002),  # depth, m (measured 0.0043: 0.1 % thrust by 1.5 s)
    "motor_dynamics": (DRY, CMD_DRY, 1.5, 2, 0.3),  # depth, m (speeds start at half)
    "waves": ([0, 0, 0.1, 0, 0, 0, 0, 0, 0, 0, 0, 0], [20, 20, 20, 20, -0.6], 1.5, 8, 0.06),  # heave speed
}


@pytest.mark.parametrize("name", CHANGE)
def test_each_effect_changes_a_short_response(name):
    y0, cmd, T, col, least = CHANGE[name]
    om0 = [c * 0.5 for c in cmd[:4]] if name == "motor_dynamics" else None
    a, _ = _foreign_response(PlantConfig(), y0, cmd, T=T, n=31, h=0.0025, omega0=om0)
    b, _ = _foreign_response(PlantConfig().with_effects(name), y0, cmd, T=T, n=31, h=0.0025, omega0=om0)
    assert np.abs(a[:, col] - b[:, col]).max() > least


# -- flights ---------------------------------------------------------------------------------

@pytest.fixture(scope="session")
def control_flight():
    return flight_of(case("control").flight, 9101), None


def test_control_flight_flies_the_mission(control_flight):
    """(Its wall time is a benchmark: ``foreign_flight_s`` of ``make bench``.)"""
    r, _ = control_flight
    log = r.log
    assert len(log) == 10001 and log["t"].iloc[-1] == pytest.approx(100.0)
    assert log["z"].max() > 1.8 and log["z"].iloc[-1] == pytest.approx(-1.5, abs=0.1)
    assert np.hypot(log["x"].iloc[-1], log["y"].iloc[-1]) < 0.3
    om = log[["omega1", "omega2", "omega3", "omega4"]].to_numpy()
    assert om.min() >= 0.0 and om.max() <= 2500.0
    wet = r.actual["belief"].to_numpy() == 2
    assert om[wet].max() <= 150.0 and wet.mean() > 0.5
    assert set(np.unique(r.actual[["s1", "s2", "s3", "s4"]].to_numpy())) == {0.0, 1.0}  # the project's law


def test_flights_are_reproducible_from_their_seed():
    f = Flight(duration=3.0)
    a, b, c = fly(f, 9102).log, fly(f, 9102).log, fly(f, 9103).log
    assert a.equals(b)
    assert not a.equals(c)


def test_make_log_writes_the_contracts_columns(tmp_path, control_flight):
    path = make_log("control", 9101, tmp_path)
    import pandas as pd

    log = pd.read_csv(path)
    assert list(log.columns) == ["t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                                 "omega1", "omega2", "omega3", "omega4", "beta"]
    noise = log["z"].to_numpy() - control_flight[0].log["z"].to_numpy()
    assert np.std(noise) == pytest.approx(0.004, rel=0.1)
    assert len({c.name for c in CASES}) == len(CASES)


@pytest.mark.parametrize("beta", BETAS)
def test_plant_morphing_equals_the_explicit_rigid_sum(beta):
    dz, Ixx, Iyy, Izz = Plant(PROJECT).morph(beta)
    I = geometry.inertia_about_cog(dict(TABLE_I), beta)
    assert (Ixx, Iyy, Izz) == pytest.approx(tuple(np.diag(I)), rel=1e-14)
    assert dz == pytest.approx(geometry.heights(dict(TABLE_I), beta)[2], rel=1e-15)


def _euler_rhs(plant, y12, cmd):
    """The foreign plant's derivative in the 12-state Euler form (positions, ZYX angles)."""
    s = state_from_euler(y12, cmd[:4], cmd[4])
    d = plant.deriv(0.0, s, list(cmd))
    phi, theta = y12[3], y12[4]
    p, q, r = y12[9:12]
    angles = [p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(theta),
              q * math.cos(phi) - r * math.sin(phi),
              (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta)]
    return np.array([*d[0:3], *angles, *d[7:13]])


@pytest.mark.parametrize("point", ["hover", "dive"])
def test_linearisation_agrees_with_the_project(point):
    ref = trim(point)
    plant = Plant(PROJECT)
    plant.reset()
    plant.memory.update(float(ref.state[2]))
    x0, cmd = np.array(ref.state, dtype=float), [*ref.omega, ref.beta]
    A = np.empty((12, 12))
    for j in range(12):
        e = np.zeros(12)
        e[j] = 1e-6
        A[:, j] = (_euler_rhs(plant, x0 + e, cmd) - _euler_rhs(plant, x0 - e, cmd)) / 2e-6
    A_ref = np.asarray(linearise(ref).A)
    assert np.abs(A - A_ref).max() < 1e-6 * max(1.0, np.abs(A_ref).max())
    if point == "dive":  # (hover's A is nilpotent: its eigenvalues are too sensitive to compare)
        mine, theirs = np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(np.linalg.eigvals(A_ref))
        assert np.allclose(mine, theirs, atol=1e-6)
