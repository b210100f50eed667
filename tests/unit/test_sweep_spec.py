"""Sweep specs: parsing, defaults, and errors that name the problem (no FMU needed)."""

from __future__ import annotations

import math

import pytest

from analysis.sweep.distributions import Z_MAX, Choice, Fixed, Grid, LogNormal, Normal, Uniform
from analysis.sweep.errors import SpecError
from analysis.sweep.plan import make_plan
from analysis.sweep.spec import load_spec, parse_spec

SCHEDULE = [{"t": 0.0, "omega": 1200.0, "beta": 1.5707963}]


def spec(**sections):
    data = {"sweep": {"runs": 4, "seed": 1}, "inputs": {"schedule": SCHEDULE}}
    for k, v in sections.items():
        data[k] = {**data.get(k, {}), **v} if isinstance(v, dict) else v
    data["sweep"] = {k: v for k, v in data["sweep"].items() if v is not None}  # runs=None: no runs key
    return parse_spec(data)


def error(**sections) -> str:
    with pytest.raises(SpecError) as exc:
        spec(**sections)
    return str(exc.value)


def test_defaults_and_distribution_kinds():
    s = spec(parameters={
        "m": 0.72,
        "K_0T": {"dist": "uniform", "low": 1.0e-6, "high": 1.2e-6},
        "Z_w": {"dist": "normal", "rel_std": 0.1},
        "B": {"dist": "lognormal", "sigma": 0.02},
        "psi_start": {"dist": "choice", "values": [0.0, 1.0], "weights": [3, 1]},
        "z_start": {"dist": "grid", "low": -1.5, "high": -0.5, "n": 2},
    }, sweep={"runs": 4})
    v = s.variables()
    assert isinstance(v["m"], Fixed) and v["m"].constant == 0.72
    assert isinstance(v["K_0T"], Uniform)
    assert isinstance(v["Z_w"], Normal) and v["Z_w"].mean == 10.2610 and math.isclose(v["Z_w"].std, 1.0261)
    assert isinstance(v["B"], LogNormal) and v["B"].median == 7.03  # median defaults to Table I
    assert isinstance(v["psi_start"], Choice)
    assert isinstance(v["z_start"], Grid) and v["z_start"].values == (-1.5, -0.5)
    assert (s.duration, s.step, s.trajectories, s.inputs.mode, s.inputs.interp) == (10.0, 0.05, False, "open_loop", "hold")
    assert set(s.varied()) == {"K_0T", "Z_w", "B", "psi_start", "z_start"}


def test_unknown_parameter_is_named():
    msg = error(parameters={"mass": 0.7})
    assert msg.startswith("parameters.mass: unknown FMU parameter 'mass'")


def test_impossible_fixed_value_is_named():
    msg = error(parameters={"m": -0.7})
    assert "parameters.m" in msg and "'m'" in msg and "expected > 0" in msg


def test_normal_that_can_draw_impossible_values_is_rejected():
    # N(1.1e-6, 0.2e-6) can reach mean - 8.3 std < 0: the thrust coefficient must be > 0
    msg = error(parameters={"K_0T": {"dist": "normal", "mean": 1.1e-6, "std": 0.2e-6}})
    assert msg.startswith("parameters.K_0T:") and "expected > 0" in msg and "truncate" in msg
    # truncated, it is accepted and never draws outside [low, high]
    s = spec(parameters={"K_0T": {"dist": "normal", "mean": 1.1e-6, "std": 0.2e-6, "low": 0.5e-6}})
    d = s.variables()["K_0T"]
    assert d.value(2.0**-54) >= 0.5e-6 and d.value(0.5) > 1.1e-6  # the truncation raises the median
    assert Normal(1.1e-6, 0.2e-6).value(0.5) == pytest.approx(1.1e-6, rel=1e-12)
    assert Z_MAX == pytest.approx(8.29, abs=0.01)


@pytest.mark.parametrize("raw, text", [
    ({"dist": "uniform", "low": 2.0, "high": 1.0}, "low < high"),
    ({"dist": "gauss", "mean": 1.0}, "'dist' must be one of"),
    ({"dist": "normal", "mean": 0.7, "sd": 0.1}, "unknown key(s) 'sd'"),
    ({"dist": "normal", "mean": 0.7, "std": -0.1}, "standard deviation > 0"),
    ({"dist": "choice", "values": [0.6, 0.7], "weights": [1.0]}, "one entry per value"),
    ({"dist": "lognormal", "median": 0.7}, "needs 'sigma'"),
    ({"dist": "grid", "low": 0.6, "high": 0.8, "n": 1}, "integer >= 2"),
    ("heavy", "must be a number"),
])
def test_bad_distributions_are_named(raw, text):
    msg = error(parameters={"m": raw})
    assert msg.startswith("parameters.m:") and text in msg


def test_unknown_sections_and_keys():
    with pytest.raises(SpecError, match=r"unknown section\(s\) 'sweeps'"):
        parse_spec({"sweeps": {}})
    assert "sweep: unknown key(s) 'run'" in error(sweep={"run": 3})
    msg = error(inputs={"schedule": [{"t": 0.0, "omgea": 100.0}]})
    assert msg.startswith("inputs.schedule[1]: unknown key(s) 'omgea'")


def test_schedule_checks():
    assert "tilt in [-pi/2, pi/2]" in error(inputs={"schedule": [{"t": 0.0, "beta": 2.0}]})
    msg = error(inputs={"schedule": [{"t": 1.0, "omega": 0.0}, {"t": 0.5, "omega": 1.0}]})
    assert msg.startswith("inputs.schedule[2].t: points must be in time order")
    msg = error(inputs={"schedule": [{"t": {"dist": "uniform", "low": 0.0, "high": 2.0}, "omega": 0.0},
                                     {"t": 1.0, "omega": 1.0}]})
    assert "time order" in msg  # the first point's time can come after the second's
    assert "sweep.duration" in error(inputs={"schedule": [{"t": 11.0, "omega": 0.0}]})
    assert "a list of 4 values" in error(inputs={"schedule": [{"t": 0.0, "omega": [1.0, 2.0]}]})
    assert "list of 6 values" in error(inputs={"schedule": [{"t": 0.0, "tau_ext": 1.0}]})
    assert "sets no input" in error(inputs={"schedule": [{"t": 0.0}]})


def test_closed_loop_rules():
    s = spec(inputs={"mode": "closed_loop", "schedule": [{"t": 1.0, "tau_ext": [0.1, 0, 0, 0, 0, 0]}],
                     "offset": {"z": {"dist": "uniform", "low": -0.1, "high": 0.1}}})
    assert s.inputs.closed_loop and "offset.z" in s.varied() and "schedule[1].tau_ext[1]" in s.variables()
    assert "controller sets omega and beta" in error(inputs={"mode": "closed_loop"})
    assert "inputs.offset: only for inputs.mode = 'closed_loop'" in error(inputs={"offset": {"z": 0.1}})
    assert "inputs.believed" in error(inputs={"mode": "closed_loop", "schedule": [], "believed": "truth"})


def test_runs_and_grid():
    s = spec(sweep={"runs": None}, parameters={"m": {"dist": "grid", "values": [0.6, 0.7, 0.8]},
                                                "B": {"dist": "grid", "values": [7.0, 7.1]}})
    assert s.runs == 6
    assert "not a multiple of the grid's 6 points" in error(sweep={"runs": 7}, parameters={
        "m": {"dist": "grid", "values": [0.6, 0.7, 0.8]}, "B": {"dist": "grid", "values": [7.0, 7.1]}})
    with pytest.raises(SpecError, match="sweep.runs: the number of runs is required"):
        parse_spec({"sweep": {}, "inputs": {"schedule": SCHEDULE}})


def test_impossible_combination_is_rejected_when_planning_naming_the_run():
    # each value alone is in its domain, but four units of 0.2 kg outweigh a 0.7 kg vehicle
    s = spec(parameters={"m_p": {"dist": "uniform", "low": 0.18, "high": 0.2}})
    with pytest.raises(SpecError) as exc:
        make_plan(s)
    assert str(exc.value).startswith("run 0: parameter 'm_p'") and "m_p = " in str(exc.value)


def test_load_spec_errors(tmp_path):
    with pytest.raises(SpecError, match="no such spec file"):
        load_spec(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\nruns = 3\n")
    with pytest.raises(SpecError, match="not valid TOML"):
        load_spec(bad)
    ok = tmp_path / "drop.toml"
    ok.write_text('[sweep]\nruns = 2\nfmu = "x/M.fmu"\n[[inputs.schedule]]\nt = 0.0\nomega = 0.0\n')
    s = load_spec(ok)
    assert s.name == "drop" and s.fmu == tmp_path / "x" / "M.fmu"


def test_example_specs_are_valid():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "examples" / "sweeps"
    files = sorted(root.glob("*.toml"))
    assert len(files) >= 2
    for f in files:
        make_plan(load_spec(f))


def test_the_complete_example_of_the_docs_is_valid():
    import re
    import tomllib
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "sweep.md").read_text()
    block = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    s = parse_spec(tomllib.loads(block))
    assert s.runs == 1000 and len(s.inputs.schedule) == 2 and s.grid()
    make_plan(s)


def test_only_option_parses_run_ranges():
    from analysis.sweep.cli import parse_runs

    assert parse_runs("0-3,7, 9-9") == [0, 1, 2, 3, 7, 9]
    with pytest.raises(SpecError, match="run indices like 0-9,17"):
        parse_runs("a-3")
    with pytest.raises(SpecError, match="not a range"):
        parse_runs("5-2")
