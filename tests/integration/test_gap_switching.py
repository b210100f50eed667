"""The switching band: where plausible switching laws disagree, the model's medium is unknown.

A plant that switches its propellers at z_delta without the model's 1-cm hysteresis band (a
real vehicle has none: the band is a simulator's device) used to dominate the whole residual
map with a few hundredths of a second at the surface. The diagnosis must leave that band out,
and say which law the flight fits, yet trust the band where the model's own law holds.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.gap.diagnose import diagnose
from analysis.gap.evidence.prepare import SWITCH_MARGIN, switching_ambiguous
from analysis.gap.log.synth import synth
from model.parameters import Parameters


@pytest.fixture(scope="module")
def without_band():
    return diagnose(synth((), seed=131, plant={"z_hyst": 0.0}).log)


def test_a_plant_without_the_band_seen_once_is_an_unexplained_gap_at_the_surface(without_band):
    """One take-off: the flight says the model's law is wrong there, but a law seen at one
    crossing cannot be checked on a held-out one: the gap at the surface is unexplained, no
    cause named (not ``no_gap``: there is a gap)."""
    d = without_band
    assert d.verdict == "unexplained" and d.causes == [], d.attribution.notes
    assert d.evidence.where.where[0]["medium"] == "transition"
    switching = d.evidence.switching
    assert not switching.trusted
    assert switching.best != "model"
    assert switching.chi2["model"] > switching.chi2[switching.best] + 25
    assert any("a gap at the surface" in n for n in d.attribution.notes)


def test_a_plant_without_the_band_flown_twice_is_named_surface_switching():
    """Two take-offs: the law is found on one and checked on the other: ``surface_switching``
    named alone, its hysteresis gone (truth 0), the propellers' depth within 6 mm of the model's
    (the plausible laws step by 5 mm), the held-out simulation gap at least halved. (Measured at
    this seed: the law ``z_delta +5 mm, no hysteresis``, 74 % of the held-out excess: the
    crossings' own intervals are not in the weak-form residuals, so ``partly_explained``.)"""
    d = diagnose(synth((), seed=133, plant={"z_hyst": 0.0}, repeat=2).log)
    assert d.causes == ["surface_switching"] and d.verdict in ("explained", "partly_explained"), d.attribution.notes
    p = d.fitted_parameters()
    assert p["z_hyst"] < 0.002 and abs(p["z_delta"] - Parameters()["z_delta"]) < 0.006, p
    assert d.gap()["shrink"] >= 0.5


def test_the_model_own_law_is_trusted():
    d = diagnose(synth((), seed=132).log)
    assert d.verdict == "no_gap"
    assert d.evidence.switching.trusted and d.evidence.switching.intervals > 0


def test_the_band_lies_where_the_laws_disagree_and_nowhere_else():
    """Level vehicle: the band is z within [-z_hyst - m, m] (the body) and [z_delta - z_hyst - m,
    z_delta + m] (the propellers, on the CoB or on their own hubs, z_t above it); a vehicle
    pitched 20 deg, fully under water by the CoB law (z = z_delta + 2 cm), has its front
    propellers above the surface: ambiguous too."""
    P = Parameters()
    zd, zh, m = P["z_delta"], P["z_hyst"], SWITCH_MARGIN
    z = np.array([-0.5, -zh - m - 1e-3, -zh - m + 1e-3, 0.0, m + 1e-3, zd - zh - m - 1e-3, zd, zd + m + 1e-3, 0.5])
    y = np.zeros((len(z), 12))
    y[:, 2] = z
    medium = np.where(z >= zd, 2, np.where(z >= 0, 1, 0))
    amb = switching_ambiguous(y, P, medium)
    assert amb.tolist() == [False, False, True, True, False, False, True, False, False]
    tilted = np.zeros((1, 12))
    tilted[0, 2], tilted[0, 4] = zd + 0.02, np.radians(20)
    assert switching_ambiguous(tilted, P, np.array([2]))[0]
    tilted[0, 4] = 0.0
    assert not switching_ambiguous(tilted, P, np.array([2]))[0]
