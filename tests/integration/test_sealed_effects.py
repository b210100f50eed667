"""Each physics of the sealed world changes the flight where it should, and only there.

Closed loop, same seed and excitation: a flight with one effect against the nominal flight.
An effect that acts only where the body is wet leaves the flight untouched (to 1e-12) until
the hull reaches the surface (the plunge starts at 13 s; the first contact is near 15.1 s), and
moves a state by at least ``least`` afterwards; an effect acting in air moves it before the
surface. Surface effects are measured over a take-off (the mission from 62 s, at rest on its
reference under water: the exit near 71.5 s). The ``least`` amounts are about half the ones
measured at seed 11.

Then the instantaneous terms of some effects against their formulas. No test asserts what the
diagnosis says of the sealed world.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.sealed.catalogue import AIR_, DELAY, HULL, LOSS, MOTORS, SERVO, SWITCH, TABLE, UNITS, WETTING
from tests.sealed.config import PlantConfig
from tests.sealed.outside import Battery, Current, HeldWater
from tests.sealed.plant import Plant
from tests.sealed.propellers import Damage, Inflow
from tests.sealed.state import HELD_WATER, initial_state
from tests.sealed.surface import ClingBand, ShallowSwitch
from tests.sealed.vehicle import TABLE_I, water_density
from tests.sealed.world import STATES, Flight, fly

SEED = 11
COL = {c: i for i, c in enumerate(STATES)}

#: effect -> (plant, the time before which nothing may change, state, least change after it)
WET_ONLY = {
    "hull_drag": (HULL, 14.5, "z", 0.02),
    "unit_hydro": (UNITS, 14.5, "z", 0.02),
    "servo": (SERVO, 14.5, "w", 0.015),
    "wetting": (WETTING, 14.5, "z", 0.02),
    "thrust_loss": (LOSS, 14.5, "w", 0.008),
    "current": (dict(current=Current()), 14.5, "x", 0.05),
    "damage": (dict(damage=Damage()), 14.5, "x", 0.01),
}
#: effect -> (plant, state, least change before the surface, in [0, 13) s)
IN_AIR = {
    "air_drag": (AIR_, "x", 0.3),
    "motors": (MOTORS, "w", 0.012),
    "delay": (DELAY, "w", 0.015),
    "table": (TABLE, "z", 0.3),
    "battery": (dict(battery=Battery()), "z", 0.2),
    "inflow": (dict(inflow=Inflow()), "w", 0.02),
}
#: effect -> (plant, state, least change over a take-off)
TAKE_OFF = {
    "switching": (SWITCH, "w", 0.3),
    "cling": (dict(switching=ClingBand()), "w", 0.8),
    "shallow": (dict(switching=ShallowSwitch()), "w", 0.8),
    "held_water": (dict(held_water=HeldWater()), "z", 0.05),
    "wetting": (WETTING, "z", 0.3),
}


def _states(config, duration, start=0.0):
    r = fly(Flight(config=config, duration=duration, start=start), SEED)
    return r.log["t"].to_numpy(), r.log[STATES].to_numpy(), r


@pytest.fixture(scope="module")
def nominal_entry():
    return _states(PlantConfig(), 20.0)


@pytest.fixture(scope="module")
def nominal_take_off():
    return _states(PlantConfig(), 20.0, start=62.0)


@pytest.mark.parametrize("name", WET_ONLY)
def test_a_wet_effect_changes_the_flight_only_from_the_surface_on(name, nominal_entry):
    kw, quiet, col, least = WET_ONLY[name]
    t, y0, _ = nominal_entry
    _, y, _ = _states(PlantConfig(**kw), 20.0)
    d = np.abs(y - y0)
    assert d[t < quiet].max() < 1e-12
    assert d[t >= quiet, COL[col]].max() > least


@pytest.mark.parametrize("name", IN_AIR)
def test_an_air_effect_changes_the_flight_before_the_surface(name, nominal_entry):
    kw, col, least = IN_AIR[name]
    t, y0, _ = nominal_entry
    _, y, _ = _states(PlantConfig(**kw), 13.0)
    assert np.abs(y - y0[: len(y)])[:, COL[col]].max() > least


@pytest.mark.parametrize("name", TAKE_OFF)
def test_a_surface_effect_changes_the_take_off(name, nominal_take_off):
    kw, col, least = TAKE_OFF[name]
    t, y0, r0 = nominal_take_off
    _, y, _ = _states(PlantConfig(**kw), 20.0, start=62.0)
    exit_ = t[np.argmax(r0.truth["medium"].to_numpy() < 2)]  # the propellers leave the water
    assert 70.0 < exit_ < 73.0
    d = np.abs(y - y0)[:, COL[col]]
    assert d[t < exit_ - 1.0].max() < (1e-12 if name != "wetting" else 1.0)
    assert d.max() > least


def test_held_water_appears_at_the_exit_and_drains():
    plant = Plant(PlantConfig(held_water=HeldWater()))
    s = initial_state([0, 0, 0.005, 0, 0, 0, 0, 0, -0.5, 0, 0, 0], [0.0] * 4, math.pi / 2, 0.0)
    d = plant.initial_discrete(s)
    assert d[0] == 1
    cmd = [0.0, 0.0, 0.0, 0.0, math.pi / 2]
    t = 0.0
    while d[0] != 0:
        s, d = plant.step(t, s, d, cmd, 0.005)
        t += 0.005
    # set where the band ends (z = -z_hyst), drained for the rest of the 5-ms step since
    assert s[HELD_WATER] == pytest.approx(HeldWater().mass, rel=3e-3) and s[HELD_WATER] < HeldWater().mass
    assert -TABLE_I["z_hyst"] - 0.005 * 0.6 < s[2] < -TABLE_I["z_hyst"]
    w_dot = plant.deriv(t, s, cmd, d)[9]
    assert w_dot == pytest.approx(TABLE_I["g"], rel=0.02)  # falls at g (it is all weight, held water too)
    s2, _ = plant.advance(t, s, d, cmd, HeldWater().tau, 0.01)
    assert s2[HELD_WATER] == pytest.approx(s[HELD_WATER] / math.e, rel=1e-6)  # falling through air, still draining


def _wrench(config, y12, cmd, medium_z=None):
    """``M nu'`` of a plant at a state: the generalised force of every term (for checks)."""
    plant = Plant(config)
    s = plant.settle(initial_state(y12, cmd[:4], cmd[4], 0.0), cmd)
    d = plant.initial_discrete(s)
    acc = np.array(plant.deriv(0.0, s, cmd, d)[7:13])
    return plant.mass_matrix(cmd[4], 1.0 if d[0] else 0.0) @ acc


def test_hull_drag_opposes_the_flow_in_water_and_is_absent_in_air():
    wet = [0, 0, 1.0, 0, 0, 0, 0.2, -0.1, 0.3, 0, 0, 0]
    cmd = [0.0, 0.0, 0.0, 0.0, -0.6]
    d = _wrench(PlantConfig(**HULL), wet, cmd) - _wrench(PlantConfig(), wet, cmd)
    v = np.array(wet[6:9])
    assert d[:3] @ v < 0 and np.all(np.sign(d[:3]) == -np.sign(v))
    lin = np.array([TABLE_I["X_u"], TABLE_I["Y_v"], TABLE_I["Z_w"]]) * v
    assert np.all(np.abs(d[:3]) > 0.04 * np.abs(lin))  # a few per cent of the linear damping at least
    dry = [0, 0, -2.0, 0, 0, 0, 2.0, -1.0, 0.3, 0.2, 0.1, -0.1]
    up = [1250.0] * 4 + [math.pi / 2]
    assert np.abs(_wrench(PlantConfig(**HULL), dry, up) - _wrench(PlantConfig(), dry, up)).max() < 1e-12


def test_air_drag_opposes_the_flight_in_air_and_is_absent_in_water():
    dry = [0, 0, -2.0, 0, 0, 0, 2.0, 0, 0, 0, 0, 0]
    up = [1250.0] * 4 + [math.pi / 2]
    d = _wrench(PlantConfig(**AIR_), dry, up) - _wrench(PlantConfig(), dry, up)
    rotor = 4 * AIR_["air_drag"].rotor * 1250.0 * 2.0
    assert d[0] < -rotor and d[0] > -rotor - 0.2  # rotors' H-force plus a small parasitic drag
    assert d[4] > 0  # it acts above the CoB: nose up
    wet = [0, 0, 1.0, 0, 0, 0, 0.2, 0, 0, 0, 0, 0]
    cmd = [40.0] * 4 + [-0.6]
    assert np.abs(_wrench(PlantConfig(**AIR_), wet, cmd) - _wrench(PlantConfig(), wet, cmd)).max() < 1e-12


def test_unit_hydrodynamics_vanish_at_the_reference_tilt_only():
    y = [0, 0, 1.0, 0, 0, 0, 0.1, -0.1, 0.3, 0.1, -0.1, 0.2]
    for beta, zero in ((0.0, True), (-math.pi / 3, False), (math.pi / 2, False)):
        cmd = [30.0] * 4 + [beta]
        plant, nominal = Plant(PlantConfig(**UNITS)), Plant(PlantConfig())
        s = initial_state(y, cmd[:4], beta, 0.0)
        d = plant.initial_discrete(s)
        a, b = np.array(plant.deriv(0, s, cmd, d)[7:13]), np.array(nominal.deriv(0, s, cmd, d)[7:13])
        assert (np.abs(a - b).max() < 1e-12) == zero, beta
    # at beta = -pi/3 the units' added mass in heave is 4 mu sin^2(beta) more than at beta_ref
    u = UNITS["unit_hydro"]
    mu = u.c_added * 8 / 3 * water_density(TABLE_I) * 0.038 ** 3
    ctx = Plant(PlantConfig(**UNITS)).context(0.0, initial_state(y, [30.0] * 4, -math.pi / 3, 0.0),
                                                [30.0] * 4 + [-math.pi / 3], (2, (0, 0, 0, 0), True))
    assert u.mass(ctx)[2, 2] == pytest.approx(4 * mu * 0.75, rel=1e-12)


def test_a_wetting_hull_holds_half_its_buoyancy_with_its_centroid_at_the_surface():
    cfg = PlantConfig(**WETTING)
    plant = Plant(cfg)
    beta = -math.pi / 3
    rh = plant.geometry(beta)[5]
    for z, share in ((-rh[2], 0.5), (0.2, 1.0), (-0.2, 0.0)):
        s = initial_state([0, 0, z, 0, 0, 0, 0, 0, 0, 0, 0, 0], [0.0] * 4, beta, 0.0)
        ctx = plant.context(0.0, s, [0.0] * 4 + [beta], plant.initial_discrete(s))
        f, _, F, M = cfg.wetting.state(ctx)
        assert f == pytest.approx(share, abs=1e-12)
        if share == 1.0:  # all wet: the buoyancy B at the CoB
            assert F[2] == pytest.approx(-TABLE_I["B"], rel=1e-12) and np.abs(M).max() < 1e-15
    # tilted half-wet hull: the wet half's centroid moves to the low side, a righting moment
    s = initial_state([0, 0, -rh[2], 0.2, 0, 0, 0, 0, 0, 0, 0, 0], [0.0] * 4, beta, 0.0)
    ctx = plant.context(0.0, s, [0.0] * 4 + [beta], plant.initial_discrete(s))
    _, _, _, M = cfg.wetting.state(ctx)
    assert M[0] < 0  # rolled right (phi > 0): buoyancy on the right side rolls it back left
