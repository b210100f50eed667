"""The parts of ``alioth fleet`` that need no flight: the change-point test, the pooled segments
(the folds are the flights), the fleet's residual map (significance pooled over flights), the
store and the fleet's options.

The expected answers are written from the definitions (docs/fleet.md), on numbers drawn here,
not taken from the code under test."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import chi2, norm

from analysis.gap.fleet.changes import MIN_RELATIVE, Z_CHANGE, change_points
from analysis.gap.fleet.options import FleetOptions
from analysis.gap.fleet.pooled import FlightData, PooledSegments
from analysis.gap.fleet.pooledmap import BinStats, pooled_map
from analysis.gap.fleet.store import FleetStore, fleet_digest


def _entries(values, ses, identified=None):
    identified = identified or [True] * len(values)
    return [{"flight": f"f{i}", "value": v, "se": s, "identified": ok}
            for i, (v, s, ok) in enumerate(zip(values, ses, identified))]


def test_a_step_is_found_at_its_flight_with_the_groups_means():
    rng = np.random.default_rng(11)
    values = np.r_[1.0 + 0.01 * rng.standard_normal(3), 0.8 + 0.01 * rng.standard_normal(4)]
    out = change_points({"K": _entries(values, [0.01] * 7)})
    assert len(out) == 1
    c = out[0]
    assert (c["param"], c["flight"], c["index"]) == ("K", "f3", 3)
    assert c["before"] == pytest.approx(values[:3].mean(), abs=1e-12)  # equal errors: plain means
    assert c["after"] == pytest.approx(values[3:].mean(), abs=1e-12)
    se_a = 0.01 / math.sqrt(3) * max(1.0, math.sqrt(np.sum((values[:3] - values[:3].mean()) ** 2) / 0.01**2 / 2))
    assert c["before_se"] == pytest.approx(se_a, rel=1e-9)
    assert c["z"] > Z_CHANGE


def test_no_change_without_a_step_nor_for_a_step_within_the_errors():
    rng = np.random.default_rng(12)
    flat = 2.0 + 0.05 * rng.standard_normal(8)
    assert change_points({"a": _entries(flat, [0.05] * 8)}) == []
    # a 30 % step, but each flight's error as large as the step: z = 0.3 / (0.3 sqrt(2/4)) < 5
    step = np.r_[[1.0] * 4, [1.3] * 4]
    assert change_points({"b": _entries(step, [0.3] * 8)}) == []


def test_a_significant_step_smaller_than_the_least_relative_change_is_not_a_change():
    values = np.r_[[1.0] * 3, [1.0 + 0.5 * MIN_RELATIVE] * 3]
    assert change_points({"c": _entries(values, [1e-4] * 6)}) == []


def test_scatter_beyond_the_errors_widens_a_group_so_that_no_change_is_claimed():
    # the flights scatter by 0.1 each way, their own errors say 0.001: with the Birge ratio the
    # groups' errors grow to the scatter, and a 0.1 difference of the means is not significant
    values = np.array([1.0, 1.2, 1.0, 1.2, 1.1, 1.3, 1.1, 1.3])
    assert change_points({"d": _entries(values, [0.001] * 8)}) == []


def test_flights_that_do_not_identify_a_parameter_are_left_out_of_its_test():
    values = [5.0, 0.0, 5.0, 0.0, 9.0, 9.0]
    ident = [True, False, True, False, True, True]
    out = change_points({"e": _entries(values, [0.1] * 6, ident)})
    assert [(c["flight"], c["index"]) for c in out] == [("f4", 4)]


def _flight(name, n_seg, folds, n=1000):
    start = np.linspace(0, n - 1, n_seg + 1).astype(int)[:-1]
    stop = np.r_[start[1:], n - 1]
    z = np.zeros(n_seg)
    return FlightData(name, start, stop, np.array(folds), 3, np.zeros(n_seg, dtype=int), [], [], z, z, z, z,
                      np.zeros((3, 6, 3)), np.ones((3, 6)), np.zeros((3, 6)), np.ones(n - 1, dtype=bool),
                      np.arange(n) * 0.01, np.full(n - 1, 0.01), np.zeros((n, 12)), np.zeros((n, 5)),
                      np.zeros(n, dtype=int), np.zeros(n, dtype=int))


def test_the_folds_of_a_fleet_are_its_flights():
    a = _flight("a", 4, [0, 1, -1, 0])
    b = _flight("b", 3, [2, -2, 1], n=800)
    seg = PooledSegments([a, b], [0, 1000])
    assert seg.n_folds == 2
    assert seg.fold.tolist() == [0, 0, -1, 0, 1, -2, 1]
    assert seg.of_fold(1).tolist() == [4, 6] and seg.training(1).tolist() == [0, 1, 3]
    assert seg.extrapolation.tolist() == [2]
    assert seg.own_fold.tolist() == [0, 1, -1, 0, 2, -2, 1]
    # flight b's intervals follow flight a's samples; the guards are each flight's own
    assert seg.rows(4)[0] == 1000 + b.start[0] + 3
    assert seg.rows(6)[-1] == 1000 + b.stop[2] - 3 - 1


def test_two_flights_below_the_threshold_make_a_significant_bin_together():
    n, kappa = 400.0, 2.0
    # each flight: an excess at 3 standard deviations of 2 kappa n (not significant alone)
    ex = 3.0 * math.sqrt(2 * kappa * n)
    one = BinStats(np.r_[n, np.zeros(47)], np.zeros((6, 48)), np.zeros((6, 48)), 3.0)
    one.ex[2, 0] = ex
    one.kn[:, 0] = kappa * n
    sig1, z1 = pooled_map([one])
    sig4, z4 = pooled_map([one] * 4)
    assert not sig1.any() and 2.5 < z1 < 4.0
    assert sig4[2, 0] and sig4.sum() == 1
    # four flights: excess 4 ex over 4 n samples, kappa unchanged: the scaled chi-square's tail
    expected = norm.isf(chi2.sf((4 * ex + 4 * n) / kappa, 4 * n / kappa))
    assert z4 == pytest.approx(expected, rel=1e-9)


def test_the_store_keeps_parts_by_key_and_forgets_them_on_restart(tmp_path):
    st = FleetStore(tmp_path / "s")
    st.put_flight("k1", {"name": "a"})
    st.put_fleet("d1", {"vehicle": None, "changes": []})
    (tmp_path / "s" / "flights" / ".k2.json.tmp").write_text("half")
    again = FleetStore(tmp_path / "s")
    assert again.flight("k1") == {"name": "a"} and again.flight("k2") is None
    assert not (tmp_path / "s" / "flights" / ".k2.json.tmp").exists()
    assert again.fleet("d1") == {"vehicle": None, "changes": []}
    assert FleetStore(tmp_path / "s", restart=True).flight("k1") is None
    assert fleet_digest(["a", "b"], "x") != fleet_digest(["b", "a"], "x")


def test_options_name_a_bad_parameter_and_change_the_digest():
    with pytest.raises(ValueError, match="unknown parameter"):
        FleetOptions(params={"nope": 1.0})
    assert FleetOptions().digest() != FleetOptions(params={"m": 0.75}).digest()
    assert FleetOptions().digest() == FleetOptions().digest()
    assert FleetOptions().fleet_digest() != FleetOptions(max_windows=100).fleet_digest()
