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


def test_a_plant_without_the_band_has_no_gap(without_band):
    d = without_band
    assert d.verdict == "no_gap", d.evidence.where.where[:3]
    switching = d.evidence.switching
    assert not switching.trusted
    assert switching.best != "model"
    assert switching.chi2["model"] > switching.chi2[switching.best] + 25
    assert any("switching law" in n for n in d.attribution.notes)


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
