"""Segments: whole, away from the surface crossings, folds spread, guards, extrapolation."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.gap.evidence.prepare import prepare
from analysis.gap.evidence.segments import make_segments


@pytest.fixture(scope="module")
def prep():
    from analysis.gap.log.synth import synth

    return prepare(synth((), seed=4).log)


def test_cuts_stay_away_from_medium_switches(prep):
    seg = make_segments(prep, clearance=1.0)
    tm = prep.t_mid
    switches = tm[np.flatnonzero(prep.medium[:-1] != prep.medium[1:])]
    for s in seg.start[1:]:
        assert np.min(np.abs(switches - tm[s])) >= 1.0 - 0.011
    assert seg.start[0] == 0 and seg.stop[-1] == len(tm)
    assert np.all(seg.start[1:] == seg.stop[:-1])


def test_folds_spread_the_surface_segments_and_hold_out_the_fastest(prep):
    seg = make_segments(prep)
    surface = [s for s in range(len(seg)) if np.any(prep.zone[seg.start[s]:seg.stop[s]] == 1) and seg.fold[s] >= 0]
    assert len({seg.fold[s] for s in surface}) == len(surface)  # the crossings land in different folds
    ex = seg.extrapolation
    assert 1 <= len(ex) <= 2
    for s in ex:  # the fastest of the segments wholly in its zone
        same = [k for k in range(len(seg)) if seg.zone[k] == seg.zone[s] and seg.purity[k] >= 0.999]
        assert seg.speed[s] == max(seg.speed[k] for k in same)
    for f in range(seg.n_folds):
        assert not set(seg.training(f)) & set(seg.of_fold(f))
        assert not set(seg.training(f)) & set(ex)


def test_guard_keeps_held_out_rows_out_of_reach_of_training(prep):
    seg = make_segments(prep)
    half = len(prep.kernel) // 2
    for s in range(len(seg)):
        rows = seg.rows(s)
        assert rows.min() - seg.start[s] > half - 1 and seg.stop[s] - 1 - rows.max() > half - 1


def test_long_logs_use_a_spread_subset_of_whole_segments(prep):
    seg = make_segments(prep, length=2.0, max_samples=3000)
    used = np.flatnonzero(seg.used)
    assert (seg.stop[used] - seg.start[used]).sum() <= 3000 + 3 * 250
    assert used.min() < len(seg) // 4 and used.max() > 3 * len(seg) // 4
