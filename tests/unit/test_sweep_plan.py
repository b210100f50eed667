"""Sweep plans: per-run seeds, reproducible draws, grids, the spec hash; input schedules."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from analysis.sweep.plan import draw, make_plan, run_seed
from analysis.sweep.schedule import build_input_plan
from analysis.sweep.spec import parse_spec

SCHEDULE = [{"t": 0.0, "omega": 1200.0, "beta": 1.5707963},
            {"t": {"dist": "uniform", "low": 0.5, "high": 1.5}, "omega": 0.0}]


def spec(runs=50, seed=3, **parameters):
    return parse_spec({"sweep": {"runs": runs, "seed": seed}, "parameters": parameters,
                       "inputs": {"schedule": SCHEDULE}})


PARAMS = {"m": {"dist": "normal", "mean": 0.7, "std": 0.01},
          "z_start": {"dist": "uniform", "low": -1.2, "high": -0.8}}


def test_a_run_is_reproducible_alone_and_independent_of_the_number_of_runs():
    s = spec(**PARAMS)
    plan = make_plan(s)
    for i in (0, 17, 49):
        alone = draw(s, i)
        for name in s.varied():
            assert alone[name] == plan.table.loc[i, name]
    longer = make_plan(dataclasses.replace(s, runs=80))
    assert longer.table.iloc[:50].equals(plan.table)
    assert plan.table["seed"].tolist() == [run_seed(3, i) for i in range(50)]


def test_adding_a_variable_leaves_the_other_draws_unchanged_and_the_seed_matters():
    a = make_plan(spec(**PARAMS)).table
    b = make_plan(spec(**PARAMS, B={"dist": "uniform", "low": 6.9, "high": 7.1})).table
    assert a["m"].equals(b["m"]) and a["z_start"].equals(b["z_start"])
    c = make_plan(spec(seed=4, **PARAMS)).table
    assert not np.allclose(a["m"], c["m"])


def test_draws_follow_their_distributions():
    s = spec(runs=4000, m={"dist": "normal", "mean": 0.7, "std": 0.01, "high": 0.705},
             z_start={"dist": "uniform", "low": -1.2, "high": -0.8},
             psi_start={"dist": "choice", "values": [0.0, 1.0], "weights": [3, 1]},
             B={"dist": "lognormal", "median": 7.0, "sigma": 0.05})
    t = make_plan(s).table
    # 4000 draws: the standard error of a uniform's mean is 0.4/sqrt(12*4000) = 0.0018
    assert t["z_start"].between(-1.2, -0.8).all() and abs(t["z_start"].mean() + 1.0) < 0.01
    assert t["m"].max() <= 0.705  # truncated
    assert abs((t["psi_start"] == 1.0).mean() - 0.25) < 0.03  # weight 1 of 4, 4 standard errors
    assert abs(np.median(t["B"]) - 7.0) < 0.03 and abs(np.log(t["B"]).std() - 0.05) < 0.005


def test_grid_points_cycle_in_order():
    s = spec(runs=12, m={"dist": "grid", "values": [0.6, 0.7, 0.8]}, B={"dist": "grid", "values": [7.0, 7.1]})
    t = make_plan(s).table
    assert list(zip(t["m"], t["B"]))[:6] == [(0.6, 7.0), (0.6, 7.1), (0.7, 7.0), (0.7, 7.1), (0.8, 7.0), (0.8, 7.1)]
    assert list(zip(t["m"], t["B"]))[6:] == list(zip(t["m"], t["B"]))[:6]


def test_z_delta_follows_z_t_and_every_table_value_is_set():
    s = spec(z_t={"dist": "uniform", "low": 0.05, "high": 0.06})
    cfg = make_plan(s).config(3)
    assert cfg.params["z_delta"] == cfg.params["z_t"] and 0.05 <= cfg.params["z_t"] <= 0.06
    assert cfg.params["z_start"] == -1.0 and cfg.params["m"] == 0.7


def test_spec_hash_covers_results_not_runs():
    s = spec(**PARAMS)
    h = s.hash("{guid}")
    assert dataclasses.replace(s, runs=999, name="other").hash("{guid}") == h
    assert s.hash("{another guid}") != h
    assert spec(m={"dist": "normal", "mean": 0.7, "std": 0.02}, z_start=PARAMS["z_start"]).hash("{guid}") != h
    assert dataclasses.replace(s, step=0.01).hash("{guid}") != h


def test_hold_schedule_switches_exactly_at_its_points_and_only_sets_changes():
    ip = build_input_plan({"omega[1]": ((0.0, 100.0), (1.234, 0.0)), "beta": ((0.0, 1.0),)}, 3.0, 0.5, "hold",
                          {"omega[1]": 0.0, "beta": 0.0})
    assert 1.234 in ip.times.tolist() and ip.times[0] == 0.0 and ip.times[-1] == 3.0
    k = ip.times.tolist().index(1.234)
    col = ip.names.index("omega[1]")
    assert ip.values[k - 1, col] == 100.0 and ip.values[k, col] == 0.0
    assert ip.changed == {k: [col]}  # only the motor, only at its switch


def test_linear_schedule_holds_the_midpoint_value():
    ip = build_input_plan({"omega[1]": ((1.0, 0.0), (2.0, 100.0))}, 3.0, 0.25, "linear", {"omega[1]": 7.0})
    v = dict(zip(ip.times[:-1].tolist(), ip.values[:, 0].tolist()))
    assert v[0.0] == 7.0 and v[0.75] == 7.0  # before its first point: the FMU's start value
    assert v[1.0] == pytest.approx(12.5) and v[1.75] == pytest.approx(87.5)  # midpoints 1.125, 1.875
    assert v[2.5] == 100.0


def test_guided_batch_sizes_cover_the_runs_large_first():
    from analysis.sweep.engine import batch_sizes

    for n, w in [(1000, 2), (7, 4), (100000, 64), (1, 1)]:
        sizes = batch_sizes(n, w)
        assert sum(sizes) == n and max(sizes) <= 250 and sizes[:-1] == sorted(sizes[:-1], reverse=True)
        assert sizes[-1] >= min(sizes[:-1] or sizes)  # the remainder joins the last task
    assert batch_sizes(10, 2, batch=4) == [4, 4, 2]
    assert batch_sizes(1000, 2)[-2] <= 1000 / (16 * 2) + 1  # small tasks at the end
