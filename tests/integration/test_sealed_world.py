"""The sealed world (``tests/sealed``) against the project's model, with every effect off.

Two independent computations of the paper's model must agree:

- ``dz``, ``z_b``, ``z_g`` and the inertia about the CoG equal ``alioth inspect`` at seven tilts,
  and the plant's mass matrix equals the model's ``mass_matrix`` (1e-12);
- released with fixed commands, the sealed plant (RK4, 10 ms) and the model's ``rhs_euler``
  (DOP853, rtol 1e-11) agree to 1e-6 on every output over 3 s, in air and in water at two
  tilts (measured: 8e-8);
- flown closed loop by the project's controller without excitation, the sealed world and the
  project's own simulator (``analysis.mission.flight.fly``) agree to 1e-5 over the first 25 s
  (air, the plunge through the surface, the dive; measured: 2.3e-7 over the whole 100 s).

The sealed world only measures: no test here or anywhere asserts what the diagnosis says of it.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp

from analysis.linear.inspect import inspect
from analysis.mission import Controller, standard_mission
from analysis.mission.flight import fly as project_fly
from model import functions
from model.parameters import Parameters
from tests.sealed import rigid
from tests.sealed.catalogue import CASES, COLUMNS, case_seed, make_log
from tests.sealed.excitation import Excitation
from tests.sealed.plant import Plant
from tests.sealed.state import initial_state, outputs
from tests.sealed.vehicle import TABLE_I
from tests.sealed.world import STATES, Flight, fly

BETAS = (-math.pi / 2, -1.0, -0.4, 0.0, 0.3, 1.1, math.pi / 2)


def _wrap(a):
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


def test_table_i_typed_from_the_paper_equals_the_project_parameters():
    P = Parameters()
    for name, value in TABLE_I.items():
        assert P[name] == pytest.approx(value, rel=1e-15), name


@pytest.mark.parametrize("beta", BETAS)
def test_geometry_and_mass_matrix_equal_the_project(beta):
    p = dict(TABLE_I)
    ref = inspect(beta)
    z_b, z_g, dz = rigid.heights(p, beta)
    assert (z_b, z_g, dz) == pytest.approx((ref["z_b"], ref["z_g"], ref["dz"]), abs=1e-14)
    assert np.allclose(rigid.mass_properties(p, beta)[1:], ref["inertia"], rtol=1e-12, atol=0)
    mass = functions.get("mass_matrix")
    plant = Plant()
    for medium, f in ((0, 0.0), (2, 1.0)):
        want = np.array(mass(beta, Parameters().vector(), medium))
        assert np.allclose(plant.mass_matrix(beta, f), want, rtol=1e-12, atol=1e-15)


def _project_response(y0, cmd, medium, T, n):
    f = functions.get("rhs_euler")
    p = Parameters().vector()
    u = [*cmd, 0, 0, 0, 0, 0, 0]
    sol = solve_ivp(lambda t, x: np.array(f(x, u, p, medium)).ravel(), (0, T), y0, method="DOP853",
                    rtol=1e-11, atol=1e-12, t_eval=np.linspace(0, T, n))
    return sol.y.T


def _sealed_response(y0, cmd, T, n, h=0.01):
    plant = Plant()
    s = plant.settle(initial_state(y0, cmd[:4], cmd[4]), cmd)
    d = plant.initial_discrete(s)
    steps = int(round(T / h))
    every = steps // (n - 1)
    out = [outputs(s)]
    for k in range(steps):
        s, d = plant.step(k * h, s, d, cmd, h)
        if (k + 1) % every == 0:
            out.append(outputs(s))
    return np.array(out), d


FREE = {
    "air": ([0, 0, -6, 0.3, -0.2, 0.4, 0.5, -0.3, 0.2, 0.2, -0.1, 0.3], [1300, 1200, 1250, 1280, math.pi / 2], 0),
    "water_down": ([0, 0, 1.5, 0.35, -0.25, 0.4, 0.2, -0.1, 0.1, 0.1, -0.2, 0.15], [60, 40, 55, 50, -math.pi / 4], 2),
    "water_0.3": ([0, 0, 1.5, -0.3, 0.2, 2.0, 0.1, 0.2, -0.1, -0.1, 0.2, 0.1], [30, 70, 50, 45, 0.3], 2),
}


@pytest.mark.parametrize("name", FREE)
def test_free_response_agrees_with_the_project_model(name):
    y0, cmd, medium = FREE[name]
    ref = _project_response(y0, cmd, medium, 3.0, 31)
    mine, d = _sealed_response(y0, cmd, 3.0, 31)
    assert d[0] == medium and np.all(np.sign(mine[:, 2]) == np.sign(y0[2]))  # it stayed in its medium
    diff = np.abs(mine - ref)
    diff[:, 3:6] = np.abs(_wrap(mine[:, 3:6] - ref[:, 3:6]))
    assert diff.max() < 1e-6, diff.max(axis=0)
    assert np.abs(ref - ref[0]).max() > 0.3  # it did move


def test_closed_loop_flight_agrees_with_the_project_simulator():
    dur = 25.0
    mine = fly(Flight(duration=dur, excitation=Excitation(enabled=False)), 1)
    P = Parameters()
    ref = project_fly(Controller(P, standard_mission()), P, duration=dur)
    y = mine.log[STATES].to_numpy()
    diff = np.abs(y - ref.y)
    diff[:, 3:6] = np.abs(_wrap(y[:, 3:6] - ref.y[:, 3:6]))
    assert diff.max() < 1e-5, diff.max(axis=0)
    assert np.array_equal(mine.truth["medium"].to_numpy(), ref.medium)
    assert {0, 1, 2} <= set(ref.medium.tolist())  # the surface was crossed
    assert np.abs(mine.log[["omega1", "omega2", "omega3", "omega4"]].to_numpy() - ref.u[:, :4]).max() < 1e-3


def test_flights_are_reproducible_from_their_seed():
    f = Flight(duration=3.0)
    a, b, c = fly(f, 7).log, fly(f, 7).log, fly(f, 8).log
    assert a.equals(b)
    assert not a.equals(c)


def test_make_log_writes_the_contracts_columns_with_the_sensor_noise(tmp_path):
    control = next(c for c in CASES if c.name == "control")
    short = type(control)(control.name, control.category, control.expected, control.media,
                          Flight(duration=4.0))
    path = make_log(short, 3, tmp_path)
    log = pd.read_csv(path)
    assert list(log.columns) == COLUMNS
    assert len(log) == 401 and log["t"].iloc[-1] == pytest.approx(4.0)
    clean = fly(short.flight, case_seed(3, "control")).log
    assert np.std(log["z"].to_numpy() - clean["z"].to_numpy()) == pytest.approx(0.003, rel=0.15)
    assert np.abs(log["omega1"].to_numpy() - clean["omega1"].to_numpy()).max() < 1e-5  # commands untouched

