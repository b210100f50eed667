"""The sealed world's catalogue is consistent, and its judge applies its rules.

These test the measuring instrument, never the diagnosis: the outcomes here are made up.
"""

from __future__ import annotations

import pytest

from tests.sealed.catalogue import CASES, CATEGORIES, Case, case, case_seed
from tests.sealed.judge import Outcome, judge
from tests.sealed.table import Row, markdown, summary, summary_line

LIBRARY = {"quadratic_damping", "air_drag", "beta_hydrodynamics", "motor_lag", "servo_lag", "partial_submersion",
           "surface_thrust_loss", "surface_switching", "command_delay", "parameter_error"}


def test_cases_are_unique_and_cover_every_category_and_library_name():
    names = [c.name for c in CASES]
    assert len(names) == len(set(names))
    assert 30 <= len(CASES) <= 40
    assert {c.category for c in CASES} == set(CATEGORIES)
    singles = set().union(*(c.expected for c in CASES if c.category == "one"))
    assert singles == LIBRARY
    assert sum(c.category == "outside" for c in CASES) >= 4
    assert all(len(c.expected) in (2, 3) for c in CASES if c.category == "several")
    assert {c.expected for c in CASES if c.category == "control"} == {"none", "refuse"}


@pytest.mark.parametrize("c", CASES, ids=lambda c: c.name)
def test_each_case_expects_what_its_plant_holds(c: Case):
    cfg = c.flight.config
    if c.category == "outside":
        assert c.expected == "outside" and cfg.outside_names() and not cfg.library_names()
    elif c.expected in ("none", "refuse") or c.name == "estimator-latency":
        assert cfg.is_nominal()  # the control flights, and a log whose fault is a logged delay
    else:
        assert set(c.expected) == cfg.library_names() and not cfg.outside_names()
        assert set(c.media) <= {"air", "transition", "water"} and c.media


def test_case_seeds_depend_on_the_seed_and_the_name_only():
    assert case_seed(1, "control") == case_seed(1, "control")
    assert case_seed(1, "control") != case_seed(2, "control") != case_seed(1, "control-25Hz")
    with pytest.raises(KeyError, match="unknown sealed case 'nope'"):
        case("nope")


def _o(verdict, *causes, refused=False, failed=False):
    return Outcome(refused=refused, verdict=verdict, causes=list(causes), failed=failed)


@pytest.mark.parametrize("expected,outcome,want", [
    ({"motor_lag"}, _o("explained", "motor_lag"), "right"),
    ({"motor_lag"}, _o("partly_explained", "motor_lag"), "right"),
    ({"motor_lag", "air_drag"}, _o("explained", "air_drag", "motor_lag"), "right"),
    ({"motor_lag", "air_drag"}, _o("partly_explained", "motor_lag"), "partial"),
    ({"motor_lag"}, _o("unexplained"), "honest"),
    ({"motor_lag"}, _o("no_gap"), "wrong"),
    ({"motor_lag"}, _o("explained", "motor_lag", "air_drag"), "wrong"),
    ({"motor_lag"}, _o("explained", "servo_lag"), "wrong"),
    ({"motor_lag"}, _o(None, refused=True), "wrong"),
    ({"motor_lag"}, _o(None, failed=True), "wrong"),
    ("none", _o("no_gap"), "right"),
    ("none", _o("unexplained"), "wrong"),
    ("none", _o("explained", "motor_lag"), "wrong"),
    ("none", _o(None, refused=True), "wrong"),
    ("outside", _o("unexplained"), "right"),
    ("outside", _o("no_gap"), "wrong"),
    ("outside", _o("partly_explained", "quadratic_damping"), "wrong"),
    ("refuse", _o(None, refused=True), "right"),
    ("refuse", _o("no_gap"), "wrong"),
])
def test_judge(expected, outcome, want):
    assert judge(expected, outcome) == want


def test_outcome_reads_the_contracts_keys():
    o = Outcome.from_json({"verdict": "unexplained", "causes": [], "gap": {"shrink": 0.1},
                           "where": [{"dof": "w", "medium": "water", "share": 0.7}],
                           "remainder": [{"dependence": "time", "form": "t", "dof": "w", "medium": "water",
                                          "share": 0.5}]})
    assert (o.verdict, o.shrink, o.dependence, o.where) == ("unexplained", 0.1, "time", "water")
    assert Outcome.from_json({"verdict": "no_gap", "causes": []}).dependence is None


def test_summary_and_markdown_count_by_category():
    rows = [Row("a", "one", "motor_lag", "air", "explained", "motor_lag", 0.5, "-", "air", "right", 1.0),
            Row("b", "one", "air_drag", "air", "no_gap", "-", 0.0, "-", "-", "wrong", 1.0),
            Row("c", "control", "none", "-", "no_gap", "-", 0.0, "-", "-", "right", 1.0)]
    s = summary(rows)
    assert s["one"] == {"right": 1, "partial": 0, "honest": 0, "wrong": 1}
    assert s["all"]["right"] == 2
    assert "one 1/0/0/1" in summary_line(rows)
    md = markdown(rows, 42, 60.0)
    assert "seed 42" in md and md.count("\n| ") >= 3 + 3
