"""Plausible ranges of the library's parameters: what is flagged, and the log's own bound."""

from __future__ import annotations

import numpy as np

from analysis.gap.causes.library import EDGE, LIBRARY, PLAUSIBLE, implausible, plausible_ranges
from model.effects import EFFECT_PARAMS
from model.parameters import Parameters


def test_every_library_parameter_has_a_documented_range():
    for cand in LIBRARY.values():
        for name in cand.linear + cand.profiled:
            lo, hi, why = PLAUSIBLE[name]
            assert lo < hi and why, name


def test_inside_passes_outside_and_edges_are_flagged():
    r = PLAUSIBLE
    ok = {"tau_m_air": 0.04, "X_uu": 6.0, "eta_out": 0.25, "K_0T": Parameters()["K_0T"] * 1.1}
    assert implausible(ok, r) == []
    assert [f["name"] for f in implausible({"tau_m_water": 0.838}, r)] == ["tau_m_water"]  # beyond 300 ms
    assert [f["name"] for f in implausible({"eta_out": 1.0}, r)] == ["eta_out"]  # at the upper edge
    assert [f["name"] for f in implausible({"tau_servo": 0.01 + 0.5 * EDGE * 0.99}, r)] == ["tau_servo"]
    # a non-negative coefficient's 0 is the effect off, never an edge
    assert implausible({"X_uu": 0.0, "X_uu_air": 0.0, "c_unit": 0.0}, r) == []


def test_the_water_torque_limit_must_hold_the_speeds_commanded_at_rest():
    """The log commands 60 rad/s at rest under water: a limit below K_1M 60^2 is flagged."""

    class Prep:  # the three arrays plausible_ranges reads
        medium = np.full(500, 2)
        y_smooth = np.zeros((500, 12))
        cmd = np.column_stack([np.full((500, 4), 60.0), np.zeros(500)])

    r = plausible_ranges(Prep())
    k1m = Parameters()["K_1M"]
    assert abs(r["Q_max_water"][0] - k1m * 60.0**2) < 1e-12
    assert implausible({"Q_max_water": 0.5 * k1m * 60.0**2}, r)
    assert not implausible({"Q_max_water": 2.0 * k1m * 60.0**2}, r)


def test_effect_parameters_of_the_library_are_the_effects_own():
    for name, cand in LIBRARY.items():
        assert set(cand.linear + cand.profiled) <= set(EFFECT_PARAMS[name]), name
