"""The noise model of the logged states: white and coloured noise recovered from a log.

The flights are noise-free flights of the nominal plant; the noise is drawn here, by a
different generator than the estimator's model (``scipy.signal.lfilter`` of white noise), so
the expected values are the generator's settings, not the estimator's output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.gap.evidence.kinematics import kinematic_increments
from analysis.gap.evidence.noise import estimate, floor_uncertainty
from coloured import ar1

SIGMA = np.array([0.005] * 3 + [0.001, 0.001, 0.002] + [0.01] * 6)
DT = 0.01


@pytest.fixture(scope="module")
def synthetic():
    """A nominal flight (seed 17) and its noisy log."""
    from analysis.gap.log.synth import synth

    return synth((), seed=17)


@pytest.fixture(scope="module")
def flight(synthetic):
    return synthetic.flight


def _fit(flight, noise):
    """The model estimated from the flight with ``noise`` (unit variance per column) added;
    the increment errors are the velocity noise differenced (a model without error)."""
    y = flight.y + noise * SIGMA
    e = np.diff(noise[:, 6:12] * SIGMA[6:12], axis=0)
    return estimate(flight.t, y, e, np.ones(len(e), dtype=bool))


def test_kinematic_residuals_vanish_on_a_noise_free_flight(flight):
    """The kinematic residual of a flight without noise is the trapezoid rule's error only: an
    RMS below 1e-5 (m, rad) per 10-ms interval, and at most 5e-4 m where the vehicle bursts
    out of the water (the noise differenced is 1.4e-3 rad and 7e-3 m)."""
    k = kinematic_increments(flight.t, flight.y)
    assert np.sqrt(np.mean(k**2, axis=0)).max() < 1e-5
    assert np.abs(k[:, :3]).max() < 5e-4
    assert np.abs(k[:, 3:]).max() < 1e-4


def test_white_noise_is_white(flight):
    rng = np.random.default_rng(5)
    m = _fit(flight, rng.standard_normal(flight.y.shape))
    assert np.allclose(m.white, SIGMA, rtol=0.06)
    assert np.all(m.coloured == 0.0), m.coloured


def test_coloured_noise_is_recovered_with_its_time_constant(flight):
    """First-order filtered noise, 0.15 s: each column's standard deviation within 8 % and
    its time constant within 20 %; a white part of at most 5 % of the variance."""
    rng = np.random.default_rng(6)
    m = _fit(flight, ar1(flight.y.shape, 0.15, DT, rng))
    assert np.allclose(m.sigma, SIGMA, rtol=0.08)
    assert np.allclose(m.tau, 0.15, rtol=0.2), m.tau
    assert np.all(m.white**2 < 0.05 * SIGMA**2)


def test_white_plus_coloured_noise_is_split(flight):
    """Half the variance white, half coloured with 0.3 s: the totals within 10 % and both parts
    within 20 %, except for roll and pitch (totals within 20 %, split not checked): their
    integrated rate noise, ten times their own per second, blurs them."""
    rng = np.random.default_rng(7)
    noise = (rng.standard_normal(flight.y.shape) + ar1(flight.y.shape, 0.3, DT, rng)) / math.sqrt(2)
    m = _fit(flight, noise)
    half = SIGMA / math.sqrt(2)
    split = np.array([0, 1, 2, 5, 6, 7, 8, 9, 10, 11])
    assert np.allclose(m.sigma[split], SIGMA[split], rtol=0.1)
    assert np.allclose(m.sigma[3:5], SIGMA[3:5], rtol=0.2)
    assert np.allclose(m.white[split], half[split], rtol=0.2)
    assert np.allclose(m.coloured[split], half[split], rtol=0.2)
    assert np.all((m.tau > 0.2) & (m.tau < 0.6)), m.tau


def test_velocity_colour_is_seen_through_the_positions(flight):
    """Coloured velocity and rate noise (0.2 s) under white position and angle noise: the
    colour of the velocities comes from their integral in the positions and from their
    spectrum; the positions stay essentially white."""
    rng = np.random.default_rng(8)
    noise = rng.standard_normal(flight.y.shape)
    noise[:, 6:] = ar1((len(flight.y), 6), 0.2, DT, rng)
    m = _fit(flight, noise)
    assert np.allclose(m.coloured[6:], SIGMA[6:], rtol=0.1)
    assert np.allclose(m.tau[6:], 0.2, rtol=0.25), m.tau
    assert np.allclose(m.white[:3], SIGMA[:3], rtol=0.06)


def test_floor_uncertainty_is_small_for_white_noise_and_larger_for_coloured(flight):
    rng = np.random.default_rng(9)
    kernel = np.hanning(33)[1:-1]
    kernel /= kernel.sum()
    out = []
    for noise in (rng.standard_normal(flight.y.shape), ar1(flight.y.shape, 0.15, DT, rng)):
        y = flight.y + noise * SIGMA
        e = np.diff(noise[:, 6:12] * SIGMA[6:12], axis=0)
        out.append(floor_uncertainty(flight.t, y, e, np.ones(len(e), dtype=bool), kernel))
    white, coloured = out
    assert white.max() < 0.06
    assert 0.01 < coloured.max() < 0.2


def test_the_estimators_own_variances_set_the_floor(synthetic):
    """With the log's ``sigma_*`` columns twice the true noise, ``noise_source="log"`` doubles
    the floor (the prediction noise aside, within 3 %); the data's own estimate stays the truth
    (within 6 %), so the report can compare the two."""
    from analysis.gap.plant.engine import Engine
    from analysis.gap.log.flightlog import STATE_COLUMNS, FlightLog
    from analysis.gap.evidence.prepare import prepare
    from analysis.gap.evidence.residuals import residuals

    s = synthetic
    truth = s.log.y - s.flight.y
    sig = truth.std(axis=0)
    extra = {f"sigma_{c}": np.full(len(s.log.t), 2 * sig[j]) for j, c in enumerate(STATE_COLUMNS)}
    log = FlightLog(s.log.t, s.log.y, s.log.cmd, extra, "synth with variances")
    prep = prepare(log)
    data, own = residuals(prep, Engine(), "data"), residuals(prep, Engine(), "log")
    assert np.allclose(own.noise.sigma, 2 * sig, rtol=1e-9)
    assert np.allclose(own.data_noise.sigma, sig, rtol=0.06)
    ratio = own.floor[data.usable, 3:] / data.floor[data.usable, 3:]  # the rates: no prediction noise
    assert np.allclose(np.median(ratio, axis=0), 2.0, rtol=0.03)
