"""Residuals and their noise floor: the floor estimated from the data is calibrated."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.gap.plant.engine import Engine, euler_to_quat_np, plant_states
from analysis.gap.log.flightlog import FlightLog
from analysis.gap.evidence.prepare import prepare
from analysis.gap.evidence.residuals import residuals
from analysis.gap.plant.media import derive_medium
from analysis.gap.evidence.where import where_map
from model import functions
from model.parameters import Parameters
from coloured import ar1


def test_noise_sigma_recovers_white_noise_on_a_smooth_signal():
    rng = np.random.default_rng(0)
    t = np.arange(20000) * 0.01
    sigma = np.array([0.01, 0.002] * 6)
    y = np.column_stack([np.sin(0.7 * t), 3 * np.cos(0.2 * t)] * 6) + rng.normal(0, sigma, (len(t), 12))
    assert np.allclose(FlightLog(t, y, np.zeros((len(t), 5))).noise_sigma(), sigma, rtol=0.05)


def test_engine_matches_the_model_function():
    rng = np.random.default_rng(2)
    P = Parameters().replace(X_uu=3.0, tau_m_air=0.05)
    y = rng.normal(0, 0.3, (50, 12))
    x = plant_states(y, rng.uniform(0, 1200, (50, 4)), rng.uniform(-1.5, 1.5, 50))
    u = np.column_stack([x[:, 13:17] * 1.01, x[:, 17]])
    medium = rng.integers(0, 3, 50).astype(float)
    a = Engine().acc(x, u, P.vector(), medium)
    f = functions.get("plant_rhs")
    for k in (0, 17, 49):
        u11 = np.r_[u[k], np.zeros(6)]
        ref = np.array(f(x[k], u11, P.vector(), medium[k])).ravel()[7:13]
        assert np.allclose(a[k], ref, rtol=1e-12, atol=1e-12)


def test_engine_jacobian_columns_are_the_full_jacobians():
    """Each set of columns has its own compiled Jacobian, its entries the full Jacobian's: any
    order, repeats, with the accelerations of :meth:`Engine.acc` to the last bit."""
    import casadi as ca

    from model.parameters import NAMES

    rng = np.random.default_rng(3)
    P = Parameters().replace(X_uu=3.0, tau_m_air=0.05, eta_in=0.4, w_surf=0.03)
    n = 4100  # a full chunk and a padded one
    y = rng.normal(0, 0.3, (n, 12))
    x = plant_states(y, rng.uniform(0, 1200, (n, 4)), rng.uniform(-1.5, 1.5, n))
    u = np.column_stack([x[:, 13:17] * 1.01, x[:, 17]])
    medium = rng.integers(0, 3, n).astype(float)
    names = ("Z_ww", "X_uu", "eta_in", "X_uu", "m")
    cols = [NAMES.index(c) for c in names]
    engine = Engine()
    a, J = engine.acc_jac(x, u, P.vector(), medium, cols)
    assert J.shape == (n, 6, len(cols))
    assert np.array_equal(a, engine.acc(x, u, P.vector(), medium))
    assert np.array_equal(J[:, :, 1], J[:, :, 3])
    f = functions.get("plant_rhs")
    xs, us, ps, ms = ca.SX.sym("x", 18), ca.SX.sym("u", 11), ca.SX.sym("p", len(NAMES)), ca.SX.sym("m")
    jac = ca.Function("full_jacobian", [xs, us, ps, ms], [ca.jacobian(f(xs, us, ps, ms)[7:13], ps)])
    for k in (0, 17, 4099):
        ref = np.array(jac(x[k], np.r_[u[k], np.zeros(6)], P.vector(), medium[k]))[:, cols]
        assert np.allclose(J[k], ref, rtol=1e-12, atol=1e-12)


def test_euler_quaternion_round_trip():
    from analysis.gap.log.quat import euler_of_quat

    eul = np.array([[0.1, -0.2, 2.5], [-1.0, 0.4, -3.0]])
    assert np.allclose(euler_of_quat(euler_to_quat_np(eul)), eul)


def test_derive_medium_hysteresis():
    P = Parameters()
    z = np.array([-0.1, 0.0, 0.03, 0.06, 0.045, 0.041, 0.0, -0.005, -0.011])
    assert derive_medium(z, P).tolist() == [0, 1, 1, 2, 2, 1, 1, 1, 0]


@pytest.mark.parametrize("over", [{}, {"z_hyst": 0.0}, {"z_hyst": 0.03, "z_delta": 0.02}, {"z_hyst": 0.08}])
def test_derive_medium_steps_the_models_switching_logic(over):
    """The vectorised sequence equals :func:`model.media.next_medium` (the CasADi expression of
    (15)) stepped sample after sample, from the first depth's medium or from a given one,
    hysteresis bands overlapping or not."""
    from model.media import medium_of_depth, next_medium

    P = Parameters().replace(**over)
    rng = np.random.default_rng(3)
    for trial in range(4):
        d = np.cumsum(rng.normal(0, 0.01, 600)) + rng.uniform(-0.05, 0.1)
        start = None if trial % 2 == 0 else int(rng.integers(0, 3))
        cur = int(medium_of_depth(d[0], P)) if start is None else start
        ref = []
        for z in d:
            cur = int(next_medium(cur, z, P))
            ref.append(cur)
        assert derive_medium(d, P, start).tolist() == ref


@pytest.fixture(scope="module")
def nominal_log():
    from analysis.gap.log.synth import synth

    return synth((), seed=3, duration=40.0)


@pytest.fixture(scope="module")
def nominal_flights():
    """Three noise-free flights of the nominal plant (seeds 3, 4, 5)."""
    from analysis.gap.log.synth import synth

    return [synth((), seed=s) for s in (3, 4, 5)]


@pytest.mark.parametrize("colour", ["white", "coloured 0.15 s"])
def test_floor_is_calibrated_where_the_model_is_right(nominal_flights, colour):
    """No effect: pooled over three 100-s flights (about 13 000 samples a zone, so the RMS
    of z has a standard deviation near 2 %), the residual in units of its floor has unit RMS
    within 8 % (4 standard deviations) in air and water, for white noise and for first-order
    filtered noise of the same RMS; and the residual map finds no significant bin."""
    rng = np.random.default_rng(41)
    z2 = {0: [], 2: []}
    for flight in nominal_flights:
        truth = flight.flight.y
        sig = np.asarray(flight.log.y - truth).std(axis=0)
        n = rng.standard_normal(truth.shape) if colour == "white" else ar1(truth.shape, 0.15, 0.01, rng)
        log = FlightLog(flight.log.t, truth + n * sig, flight.log.cmd, {}, colour)
        prep = prepare(log)
        res = residuals(prep, Engine())
        z = res.r / res.floor
        for zone in (0, 2):
            sel = res.usable & (prep.zone[:-1] == zone)
            z2[zone].append(z[sel] ** 2)
        assert not where_map(prep, res).significant
    for zone, parts in z2.items():
        rms = np.sqrt(np.concatenate(parts).mean(axis=0))
        assert np.all(np.abs(rms - 1.0) < 0.08), (zone, rms)


def test_noise_levels_estimated_from_the_log(nominal_log):
    prep = prepare(nominal_log.log)
    true = nominal_log.meta["noise"]
    assert prep.sigma[6:9] == pytest.approx(true["velocity"], rel=0.1)
    assert prep.sigma[9:12] == pytest.approx(true["rate"], rel=0.1)
    assert prep.sigma[3:5] == pytest.approx(true["angle"], rel=0.15)


def test_too_sparse_log_is_not_diagnosed_silently():
    log = FlightLog(np.arange(10.0), np.zeros((10, 12)), np.zeros((10, 5)))
    from analysis.gap.log.validate import validate
    from analysis.gap.errors import ShortLogError

    with pytest.raises(ShortLogError):
        validate(log)
