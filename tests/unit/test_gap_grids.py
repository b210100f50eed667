"""No search grid of the diagnosis holds a synthetic truth (issue 21, item 4).

The own world's logs (``alioth synth``) are flown at the truths of :data:`model.effects.TRUTH`;
a profile grid that held one of them would find it by construction, and the own-world table
would measure the grid, not the search. Every grid of the library and every plausible switching
law is at least :data:`CLEAR` (relative) from every truth of the same parameter, and 3 mm from a
truth depth.
"""

from __future__ import annotations

import pytest

from analysis.gap.causes import library
from analysis.gap.evidence import switching
from model.effects import TRUTH
from model.parameters import Parameters

CLEAR = 0.08
_K1M = Parameters()["K_1M"]


def _truths(name):
    return [v[name] for v in TRUTH.values() if name in v]


GRIDS = {
    "tau_m_air": library.TAU_GRID, "tau_m_water": library.TAU_GRID, "tau_servo": library.TAU_GRID,
    "Q_max_water": tuple(_K1M * w**2 for w in library.LIMIT_GRID if w > 0),
    "h_sub": library.H_GRID, "w_surf": library.W_GRID, "w_switch": library.WSW_GRID + switching.LAW_BLENDS,
    "delay_s": library.DELAY_GRID,
}


@pytest.mark.parametrize("name", sorted(GRIDS))
def test_no_grid_value_is_a_truth(name):
    truths = _truths(name)
    assert truths, name
    for t in truths:
        nearest = min(GRIDS[name], key=lambda v: abs(v / t - 1))
        assert abs(nearest / t - 1) > CLEAR, (name, t, nearest)


def test_no_grid_depth_is_a_truth_depth():
    for t in _truths("d_switch"):
        assert min(abs(d - t) for d in library.DSW_GRID) > 0.003, t
