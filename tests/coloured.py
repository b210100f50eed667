"""Estimator-like noise for the tests, drawn apart from the code under test."""

from __future__ import annotations

import math

from scipy.signal import lfilter


def ar1(shape, tau: float, dt: float, rng):
    """Unit-variance first-order filtered (AR(1)) noise of time constant ``tau`` (s), sampled
    every ``dt`` (s), along axis 0: an estimator's output."""
    a = math.exp(-dt / tau)
    return lfilter([math.sqrt(1 - a * a)], [1, -a], rng.standard_normal(shape), axis=0)
