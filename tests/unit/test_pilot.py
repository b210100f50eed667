"""The pilot's CasADi expressions (``analysis.mission.pilot``, the source of the pilot FMU) equal
the Python controller (``analysis.mission.controller``) to round-off: along the whole standard
mission flown on the Python simulator, and at random inputs and memories in every medium.

Round-off is measured on the motor inputs ``omega^2`` (what the allocation computes; a square
root near zero amplifies it), relative to the medium's ``omega_max^2``, and on beta.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.mission import Controller, standard_mission
from analysis.mission.flight import fly
from analysis.mission.pilot import (MAX_WAYPOINTS, MEMORY, MissionTableError, PilotTwin, mission_params,
                                    pilot_functions, pilot_params)
from analysis.mission.standard import Mission, Waypoint
from model.parameters import LIMITS, Parameters

P = Parameters()
HALF = math.pi / 2
ROUND_OFF = 1e-13  # of omega_max^2 (the motor inputs), and rad for beta


class _ExactCache(dict):
    """The controller's cache without its 1e-6 rad grid: B(beta) at the beta asked for (the
    grid returns the coefficients of a beta up to 5e-7 rad away, a difference far above
    round-off); the reference coefficients stay cached."""

    def get(self, key, default=None):
        return super().get(key, default) if key[0] == "ref" else default


def _exact_controller(mission=None) -> Controller:
    c = Controller(P, mission)
    c._cache = _ExactCache()
    return c


def _assert_same_commands(a, b, medium):
    cap2 = np.where(np.asarray(medium) == 2, LIMITS["omega_max_water"], LIMITS["omega_max_air"]) ** 2
    du = np.abs(np.asarray(a)[..., :4] ** 2 - np.asarray(b)[..., :4] ** 2) / np.reshape(cap2, (-1, 1))
    assert du.max() < ROUND_OFF, du.max()
    assert np.max(np.abs(np.asarray(a)[..., 4] - np.asarray(b)[..., 4])) < ROUND_OFF


@pytest.fixture(scope="module")
def flight():
    return fly(_exact_controller(), P)


def test_twin_equals_the_controller_along_the_whole_mission(flight):
    twin = PilotTwin(P)
    out = np.array([twin(t, y, int(m)) for t, y, m in zip(flight.t, flight.y, flight.medium)])
    assert set(flight.medium) == {0, 1, 2}  # every branch of the media is exercised
    _assert_same_commands(out, flight.u[:, :5], flight.medium)
    # the wet tilt is mirrored and slewed somewhere in the mission: those branches run too
    assert np.any(out[:, 4] < 0) and np.any((out[:, 4] > 0) & (flight.medium == 2))


def _set_memory(c: Controller, m) -> None:
    """The Python controller's state from a pilot memory vector (MEMORY order)."""
    started = m[0] > 0.5
    c._t_last = m[1] if started else None
    c._wet_last = bool(m[2] > 0.5) if started else None
    c._beta = m[3] if started else None
    c._sign = None if m[4] == 0 else float(m[4])
    c._mirror_since = m[5]
    c._integral = np.array(m[6:9], dtype=float)


def test_twin_equals_the_controller_at_random_inputs_and_memories():
    rng = np.random.default_rng(7)
    mission = standard_mission()
    twin = PilotTwin(P, mission)
    c = _exact_controller(mission)
    outs, refs, media = [], [], []
    for _ in range(300):
        t = rng.uniform(-1.0, 105.0)
        medium = int(rng.integers(0, 3))
        p_ref = mission.reference(t)[0]
        y = np.concatenate([p_ref + rng.normal(0, 0.3, 3), rng.normal(0, 0.2, 3), rng.normal(0, 0.4, 3),
                            rng.normal(0, 0.5, 3)])
        started = float(rng.integers(0, 2))
        memory = np.array([started, t - rng.uniform(0.0, 0.2), float(rng.integers(0, 2)),
                           rng.uniform(-HALF, HALF), float(rng.integers(-1, 2)), t - rng.uniform(0.0, 4.0),
                           *rng.normal(0, 0.3, 3)])
        twin.memory = memory.copy()
        _set_memory(c, memory)
        outs.append(twin(t, y, medium))
        refs.append(c(t, y, medium))
        media.append(medium)
        # the memories after the step agree too
        assert twin.memory[1] == t and twin.memory[4] == (c._sign or 0.0)
        assert abs(twin.memory[3] - c._beta) < ROUND_OFF and abs(twin.memory[5] - c._mirror_since) < ROUND_OFF
        assert np.max(np.abs(twin.memory[6:9] - c._integral)) < ROUND_OFF
    _assert_same_commands(np.array(outs), np.array(refs), media)


def test_mission_table_reference_equals_the_mission():
    import casadi as ca

    from analysis.mission.pilot import _reference

    mission = standard_mission()

    t = ca.SX.sym("t")
    q = ca.SX.sym("q", len(pilot_params()))
    pos, vel, psi, beta = _reference(t, q)
    ref = ca.Function("ref", [t, q], [ca.vertcat(*pos, *vel, psi, beta)])
    qv = [r.value for r in pilot_params(mission)]
    times = np.concatenate([np.linspace(-2, 104, 1061), [w.t for w in mission.waypoints]])
    for tk in times:
        pos, vel, psi, beta = mission.reference(float(tk))
        got = np.asarray(ref(tk, qv)).ravel()
        np.testing.assert_allclose(got, [*pos, *vel, psi, beta], rtol=0, atol=1e-14)


def test_a_shorter_mission_fills_the_table_and_is_flown_as_given():
    mission = Mission((Waypoint(0.0, (0.0, 0.0, -1.0), 0.0, -1.0, -0.5), Waypoint(5.0, (1.0, 0.0, -1.0), 0.5, -1.0)),
                      5.0, (0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    rows = {r.name: r.value for r in mission_params(mission)}
    assert rows["mission.n"] == 2 and rows[f"mission.t[{MAX_WAYPOINTS}]"] > rows["mission.t[2]"]
    assert rows["mission.beta_end[1]"] == -0.5 and rows["mission.beta_end[2]"] == -1.0
    twin, c = PilotTwin(P, mission), _exact_controller(mission)
    y = np.array([0.1, 0.0, -0.9, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    for t, medium in ((0.0, 0), (1.0, 0), (2.5, 2), (7.0, 2)):
        _assert_same_commands(twin(t, y, medium)[None], c(t, y, medium)[None], [medium])


def test_check_names_the_first_bad_row():
    check = pilot_functions()["check"]
    q = np.array([r.value for r in pilot_params()])
    names = [r.name for r in pilot_params()]
    assert float(check(q)) == 0.0
    bad = q.copy()
    bad[names.index("mission.t[5]")] = bad[names.index("mission.t[4]")]
    assert float(check(bad)) == 5.0
    unused = q.copy()
    unused[names.index("mission.t[20]")] = -10.0  # beyond mission.n: not checked
    assert float(check(unused)) == 0.0
    for n in (0.0, MAX_WAYPOINTS + 1.0, 2.5):
        off = q.copy()
        off[names.index("mission.n")] = n
        assert float(check(off)) == -1.0


def test_mission_params_refuse_what_the_table_cannot_hold():
    wp = Waypoint(0.0, (0.0, 0.0, -1.0), 0.0, -1.0)
    too_many = Mission(tuple(Waypoint(float(k), wp.pos, 0.0, -1.0) for k in range(MAX_WAYPOINTS + 1)), 30.0)
    with pytest.raises(MissionTableError, match=f"1 to {MAX_WAYPOINTS} waypoints but the mission has"):
        mission_params(too_many)
    backwards = Mission((wp, Waypoint(0.0, (1.0, 0.0, -1.0), 0.0, -1.0)), 1.0)
    with pytest.raises(MissionTableError, match="waypoint 2 at t = 0.0 s is not after waypoint 1"):
        mission_params(backwards)


def test_memory_and_parameter_names_are_unique_and_complete():
    names = [r.name for r in pilot_params()]
    assert len(names) == len(set(names))
    vrs = [r.vr for r in pilot_params()]
    assert len(vrs) == len(set(vrs))
    assert len(MEMORY) == pilot_functions()["step"].size1_in(3)
    assert {"air.wn_pos", "wet.ki_pos", "beta_rate", "omega_max_water", "mission.n", "mission.z[16]"} <= set(names)
