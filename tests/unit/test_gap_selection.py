"""The forward selection of the causes (analysis/gap/causes/attribution._select) on stand-ins:
the fits, the acceptance tests and the re-simulation replaced by tables, so that the rules of
the selection itself are what is checked: a candidate with its own held-out test (the switching
law, judged on the crossings) competes in every round, a candidate that the re-simulation
rejected on one base is judged again once a cause is named, and no fit whose values (its own, or
those of the causes refitted beside it) leave their plausible ranges is named, the first too; a
round tries the candidates that promise most by the latest share measured of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from analysis.gap.causes import attribution as A


@dataclass
class _Cand:
    effects: tuple
    n_params: int = 1

    @property
    def name(self):
        return "+".join(self.effects)


@dataclass
class _Fit:
    candidate: _Cand
    removed: float  # share of the held-out excess the fit removes (excess 1)

    point: tuple = ()
    theta: dict = None
    #: effects whose fitted value this fit pushes out of its plausible range
    out_of_range: tuple = ()

    @property
    def name(self):
        return self.candidate.name

    @property
    def params(self):  # one value per effect: 2 outside its plausible range (0, 1), 0.5 inside
        return {f"v_{e}": 2.0 if e in self.out_of_range else 0.5 for e in self.candidate.effects}

    @property
    def held_out_explained(self):
        return self.removed

    @property
    def chi0_ho(self):
        return np.array([1.0])

    @property
    def chi_ho(self):
        return np.array([1.0 - self.removed])

    @property
    def excess_ho(self):
        return 1.0


class _Resim:
    """``increment`` from a table ``(joint effects, base effects) -> shrink``."""

    def __init__(self, table):
        self.table, self.asked = table, []

    def increment(self, joint, base=None):
        key = (frozenset(joint.candidate.effects), frozenset(base.candidate.effects) if base else frozenset())
        self.asked.append(key)
        return self.table[key]


def _select(monkeypatch, singles, joint_shares, shrinks, given=(), out_of_range=None, on_base=None):
    """Run the selection with the singles' shares, the joint fits' shares and the shrinks
    (``out_of_range``: fit -> the effects whose value it pushes out of its plausible range)."""
    bad = {frozenset(k.split("+")): tuple(v) for k, v in (out_of_range or {}).items()}
    fits = {frozenset(e.split("+")): _Fit(_Cand(tuple(e.split("+"))), s, out_of_range=bad.get(frozenset(e.split("+")), ()))
            for e, s in joint_shares.items()}
    monkeypatch.setattr(A, "combine", lambda base, point, theta, other: _Cand(base.effects + other.effects))
    monkeypatch.setattr(A, "fit_candidate", lambda ctx, cand: fits[frozenset(cand.effects)])
    monkeypatch.setattr(A, "plausible_ranges", lambda prep: {})
    monkeypatch.setattr(A, "implausible", lambda values, ranges: [
        {"name": n, "value": v} for n, v in values.items() if not 0.0 < v < 1.0])
    monkeypatch.setattr(A, "LIBRARY", {n: _Cand((n,)) for n in singles} | {"x": _Cand(("x",))})
    monkeypatch.setattr(A, "EFFECT_PARAMS", {n: (f"v_{n}",) for n in singles})

    def accept_all(ctx, res, base, need):  # tests 1-4 pass wherever the increment reaches the need
        share = float(((base.chi_ho if base is not None else res.chi0_ho) - res.chi_ho).sum())
        return A.Test(res.name, share, 9.0, 0.0, None, share >= need, "accepted" if share >= need else "small")

    monkeypatch.setattr(A, "test", accept_all)

    class _Ctx:
        prep = None

    single_fits = [_Fit(_Cand((n,)), s, out_of_range=bad.get(frozenset((n,)), ())) for n, s in singles.items()]
    given_tests = {n: A.Test(n, singles[n], 9.0, 0.0, None, True, "its own held-out test") for n in given}
    if on_base is not None:  # the own test judged again on top of the causes named so far
        given_tests = {n: (lambda base, t=t: t if base is None else
                           A.Test(t.name, t.share, 9.0, 0.0, None, on_base(base), "on top of the causes"))
                       for n, t in given_tests.items()}
    resim = _Resim({(frozenset(j.split("+")), frozenset(b.split("+")) if b else frozenset()): v
                    for (j, b), v in shrinks.items()})
    tests, notes = [], []
    stages = A._select(_Ctx(), sorted(single_fits, key=lambda r: -r.removed), resim, tests, notes, {}, {},
                       dictionary=False, given=given_tests)
    return [s.candidate.effects for s in stages], resim


def test_a_cause_the_resimulation_rejected_is_judged_again_on_the_next_base(monkeypatch):
    # round 1: the thrust loss explains most but is re-simulated under the wrong switching law
    # (shrink < CAUSE_SHRINK); the law is named; round 2: the thrust loss again, on top of it
    stages, resim = _select(
        monkeypatch,
        singles={"loss": 0.8, "law": 0.4},
        joint_shares={"loss": 0.8, "law": 0.4, "law+loss": 0.7},
        shrinks={("loss", None): -0.3, ("law", None): 0.4, ("law+loss", "law"): 0.5},
        given=("law",))
    assert stages == [("law",), ("law", "loss")]
    assert (frozenset({"law", "loss"}), frozenset({"law"})) in resim.asked


def test_a_candidate_with_its_own_test_is_tried_in_every_round_below_the_screen(monkeypatch):
    # the law's share on the residuals (0.9 %) is far below SCREEN_SHARE: it is still tried once
    # the others are named, and named on its own re-simulation
    assert 0.009 < A.SCREEN_SHARE
    stages, _ = _select(
        monkeypatch,
        singles={"pe": 0.6, "drag": 0.34, "law": 0.009},
        joint_shares={"pe": 0.6, "drag": 0.34, "law": 0.009, "pe+drag": 0.93, "pe+law": 0.61,
                      "pe+drag+law": 0.94},
        shrinks={("pe", None): 0.25, ("pe+drag", "pe"): 0.8, ("pe+drag+law", "pe+drag"): 0.4},
        given=("law",))
    assert stages == [("pe",), ("pe", "drag"), ("pe", "drag", "law")]


def test_without_its_own_test_a_candidate_below_the_screen_is_not_tried(monkeypatch):
    stages, _ = _select(
        monkeypatch,
        singles={"pe": 0.6, "drag": 0.34, "law": 0.009},
        joint_shares={"pe": 0.6, "drag": 0.34, "law": 0.009, "pe+drag": 0.93},
        shrinks={("pe", None): 0.25, ("pe+drag", "pe"): 0.8})
    assert stages == [("pe",), ("pe", "drag")]


@pytest.mark.parametrize("shrink", [A.CAUSE_SHRINK - 0.01, -0.5])
def test_a_candidate_rejected_on_every_base_is_never_named(monkeypatch, shrink):
    stages, _ = _select(
        monkeypatch,
        singles={"a": 0.7, "b": 0.5},
        joint_shares={"a": 0.7, "b": 0.5, "a+b": 0.9},
        shrinks={("a", None): 0.6, ("b", None): shrink, ("a+b", "a"): shrink})
    assert stages == [("a",)]


def test_a_first_cause_fitted_out_of_physics_is_not_named(monkeypatch):
    # the flexible term explains most alone, its values pushed out of their plausible ranges
    # (absorbing the two others): the damping is named first, then the lag beside it
    stages, _ = _select(
        monkeypatch,
        singles={"pe": 0.85, "drag": 0.4, "lag": 0.3},
        joint_shares={"pe": 0.85, "drag": 0.4, "lag": 0.3, "drag+pe": 0.5, "drag+lag": 0.8, "drag+lag+pe": 0.82},
        shrinks={("pe", None): 0.9, ("drag", None): 0.6, ("drag+lag", "drag"): 0.5},
        out_of_range={"pe": ["pe"], "drag+pe": ["pe"], "drag+lag+pe": ["pe"]})
    assert stages == [("drag",), ("drag", "lag")]


def test_an_addition_that_pushes_a_named_cause_out_of_physics_is_not_named(monkeypatch):
    # the delay, refitted with the damping and the lag, drives the damping's value out of its
    # range: it is absorbing a misfit, not adding a cause
    stages, _ = _select(
        monkeypatch,
        singles={"drag": 0.6, "lag": 0.4, "delay": 0.3},
        joint_shares={"drag": 0.6, "lag": 0.4, "delay": 0.3, "drag+lag": 0.9, "drag+delay": 0.62,
                      "drag+lag+delay": 0.97},
        shrinks={("drag", None): 0.6, ("drag+lag", "drag"): 0.5, ("drag+lag+delay", "drag+lag"): 0.4},
        out_of_range={"drag+lag+delay": ["drag"]})
    assert stages == [("drag",), ("drag", "lag")]


def test_a_candidate_never_tried_is_not_kept_out_by_look_alikes_that_added_nothing(monkeypatch):
    # the parameter error and the tilt damping are look-alikes of the lag (their single shares
    # are the lag's gap): tried beside it they add nothing. The next round ranks them by that
    # increment, not by their single share, so the servo lag, never tried, gets its trial
    assert A.MAX_TRIALS == 3
    stages, _ = _select(
        monkeypatch,
        singles={"lag": 0.6, "pe": 0.55, "qd": 0.5, "bh": 0.45, "delay": 0.4, "servo": 0.18},
        joint_shares={"lag": 0.6, "pe": 0.55, "qd": 0.5, "bh": 0.45, "delay": 0.4, "servo": 0.18,
                      "lag+pe": 0.61, "lag+qd": 0.8, "lag+bh": 0.62,
                      "lag+qd+pe": 0.8, "lag+qd+bh": 0.8, "lag+qd+delay": 0.81, "lag+qd+servo": 0.93},
        shrinks={("lag", None): 0.7, ("lag+qd", "lag"): 0.5, ("lag+qd+servo", "lag+qd"): 0.4})
    assert stages == [("lag",), ("lag", "qd"), ("lag", "qd", "servo")]


@pytest.mark.parametrize("holds", [True, False])
def test_a_law_is_added_only_if_it_still_beats_the_models_beside_the_causes(monkeypatch, holds):
    # the law passes its own test alone; beside the servo lag, its test is made again with the
    # lag in the model: where the lag was what the law made up for at the crossings, not added
    stages, _ = _select(
        monkeypatch,
        singles={"servo": 0.6, "law": 0.01},
        joint_shares={"servo": 0.6, "law": 0.01, "servo+law": 0.61},
        shrinks={("servo", None): 0.5, ("servo+law", "servo"): 0.4},
        given=("law",), on_base=lambda base: holds)
    assert stages == ([("servo",), ("servo", "law")] if holds else [("servo",)])
