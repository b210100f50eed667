"""``alioth fleet`` on fleets of the foreign world (``tests/foreign/fleets.py``): logs the project's
own formulas did not make, each fleet with its answer from physics.

* ``two_effects``: one vehicle with an air drag (seen in its two air flights) and a hull drag (seen
  in its two dives): the fleet names both, with the physical equivalents within 25 %; no single
  flight can name both (each sees one);
* ``clean``: no effect: the fleet and every flight ``no_gap``, no change;
* ``new_propeller``: 10 % less thrust from the third flight on: the change point of ``K_0T`` lands
  at the third flight, and nowhere else;
* the same fleet on a real Dask cluster (a scheduler and two workers on 127.0.0.1) gives the JSON
  of the run in this process, but for the timings and the store;
* a refused flight is reported with its one line and skipped; an interrupted fleet resumes.

The fleets are flown at :data:`SEED`, a seed no development run used (development: 9001-9009;
the single-flight foreign tests use 9463).
"""

from __future__ import annotations

import hashlib
import json
import zipfile

import pytest

from analysis.cli import main
from tests.foreign.fleets import THRUST_CHANGE, fleet, make_fleet

SEED = 9371


@pytest.fixture(scope="session")
def fleet_dir(tmp_path_factory):
    """``fleet_dir(name) -> Path``: the folder of a foreign fleet's logs at :data:`SEED` (once)."""
    root = tmp_path_factory.mktemp("fleets")
    return lambda name: make_fleet(name, SEED, root)


@pytest.fixture(scope="session")
def fleet_json(fleet_dir, tmp_path_factory):
    """``fleet_json(name) -> dict``: ``alioth fleet`` of a fleet in this process (once)."""
    out = tmp_path_factory.mktemp("fleet_json")
    cache: dict = {}

    def run(name: str) -> dict:
        if name not in cache:
            path = out / f"{name}.json"
            assert main(["fleet", str(fleet_dir(name)), "--json", str(path), "--workers", "0", "--no-progress"]) == 0
            cache[name] = json.loads(path.read_text())
        return cache[name]

    return run


def _without_timings(obj):
    if isinstance(obj, dict):
        return {k: _without_timings(v) for k, v in obj.items() if k not in ("timings_s", "store", "diagnosis")}
    if isinstance(obj, list):
        return [_without_timings(v) for v in obj]
    return obj


@pytest.mark.slow
def test_two_effects_in_different_flights_are_both_named_by_the_fleet(fleet_json):
    case = fleet("two_effects")
    d = fleet_json("two_effects")
    v = d["vehicle"]
    assert set(v["causes"]) == case.causes, (v["causes"], v["notes"])
    assert v["verdict"] in ("explained", "partly_explained")
    fitted = v["model"]["params"]
    for name, value, tol in case.params:
        assert abs(fitted[name] - value) <= tol * abs(value), (name, fitted[name], value)
    # each flight sees one effect: no single flight names both
    for f in d["flights"]:
        assert not case.causes <= set(f["causes"]), f
    assert {c for f in d["flights"] for c in f["causes"]} <= case.causes
    # each flight predicted by the causes fitted on the others
    assert all(g["shrink"] >= 0.5 for g in v["flight_gap"]), v["flight_gap"]
    assert v["gap"]["after"] < 0.5 * v["gap"]["before"]
    assert d["changes"] == []


@pytest.mark.slow
def test_the_standard_errors_shrink_as_flights_are_added(fleet_json):
    v = fleet_json("two_effects")["vehicle"]
    rows = {r["n_flights"]: r for r in v["by_flights"]}
    assert sorted(rows) == [2, 3, 4]
    # Z_ww is identified by the dives only (flights 3 and 4): from three flights on, and tighter
    # with both dives than with one
    assert rows[4]["params_se"]["Z_ww"] < rows[3]["params_se"]["Z_ww"] or rows[3]["params_se"]["Z_ww"] == 0.0
    assert rows[4]["params"] == pytest.approx(v["model"]["params"])
    assert rows[4]["params_se"] == pytest.approx(v["model"]["params_se"])


def test_a_clean_vehicle_gets_no_gap_and_no_change(fleet_json):
    d = fleet_json("clean")
    assert d["vehicle"]["verdict"] == "no_gap" and d["vehicle"]["causes"] == [], d["vehicle"]["notes"]
    assert [f["verdict"] for f in d["flights"]] == ["no_gap"] * len(fleet("clean").flights)
    assert d["changes"] == []
    assert set(d) >= {"flights", "vehicle", "changes"}
    assert set(d["vehicle"]) >= {"verdict", "where", "cause", "causes", "candidates", "gap"}
    assert all(set(f) >= {"name", "verdict", "cause", "causes", "shrink", "refused"} for f in d["flights"])


@pytest.mark.slow
def test_a_change_point_lands_at_the_flight_where_it_was_placed(fleet_json):
    case = fleet("new_propeller")
    d = fleet_json("new_propeller")
    param, index = case.change
    names = [f["name"] for f in d["flights"]]
    found = {c["param"]: c for c in d["changes"]}
    assert param in found, d["changes"]
    c = found[param]
    assert c["flight"] == names[index] and c["index"] == index
    assert c["after"] / c["before"] == pytest.approx(THRUST_CHANGE, rel=0.03)
    assert all(ch["index"] == index for ch in d["changes"]), d["changes"]
    assert set(c) >= {"param", "flight", "before", "after"}


@pytest.mark.slow
def test_a_dask_cluster_on_localhost_gives_the_local_json(fleet_dir, fleet_json, tmp_path):
    from distributed import LocalCluster

    local = fleet_json("new_propeller")
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                      dashboard_address=":0") as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        out = tmp_path / "dask.json"
        assert main(["fleet", str(fleet_dir("new_propeller")), "--json", str(out), "--scheduler",
                     cluster.scheduler_address, "--no-progress"]) == 0
    remote = json.loads(out.read_text())
    assert _without_timings(remote) == _without_timings(local)


def test_a_refused_flight_is_reported_and_skipped(fleet_dir, tmp_path, capsys):
    import pandas as pd

    from tests.foreign import faults

    src = fleet_dir("clean")
    logs = sorted(src.glob("*.csv"))
    bad = tmp_path / "00-altitude.csv"
    faults.altitude(pd.read_csv(logs[0])).to_csv(bad, index=False)
    out = tmp_path / "fleet.json"
    assert main(["fleet", str(bad), *map(str, logs), "--json", str(out), "--workers", "0", "--no-progress"]) == 0
    d = json.loads(out.read_text())
    first = d["flights"][0]
    assert first["name"] == bad.name and first["verdict"] is None
    assert "refused (position_kinematics)" in first["refused"] and "\n" not in first["refused"]
    assert [f["refused"] for f in d["flights"][1:]] == [None] * len(logs)
    assert d["vehicle"]["flights_used"] == [p.name for p in logs]
    assert d["fleet"]["refused"] == 1
    assert f"{bad.name}: refused" in capsys.readouterr().err


def test_an_interrupted_fleet_resumes_where_it_stopped(fleet_dir, fleet_json, tmp_path, monkeypatch):
    from analysis.gap.fleet import flight as F
    from analysis.gap.fleet import run_fleet

    logs = sorted(fleet_dir("clean").glob("*.csv"))
    real = F.diagnose_flight
    calls = []

    def interrupted(job):
        calls.append(job.name)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(job)

    monkeypatch.setattr(F, "diagnose_flight", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_fleet(logs, store=tmp_path / "store", workers=0, progress=False)
    assert len(list((tmp_path / "store" / "flights").glob("*.json"))) == 1
    monkeypatch.setattr(F, "diagnose_flight", real)
    res = run_fleet(logs, store=tmp_path / "store", workers=0, progress=False)
    assert (res.ran, res.stored, res.vehicle_stored) == (len(logs) - 1, 1, False)
    again = run_fleet(logs, store=tmp_path / "store", workers=0, progress=False)
    assert (again.ran, again.vehicle_stored) == (0, True)
    assert _without_timings(again.json) == _without_timings(res.json) == _without_timings(fleet_json("clean"))


def test_the_report_and_the_fmu_name_the_flights(fleet_dir, tmp_path):
    logs = sorted(fleet_dir("clean").glob("*.csv"))[:2]
    out, html, fmu = tmp_path / "f.json", tmp_path / "f.html", tmp_path / "f.fmu"
    assert main(["fleet", *map(str, logs), "--json", str(out), "--report", str(html), "--fmu-out", str(fmu),
                 "--workers", "0", "--no-progress"]) == 0
    d = json.loads(out.read_text())
    assert d["report"] == str(html) and "<html>" in html.read_text()
    xml = zipfile.ZipFile(fmu).read("modelDescription.xml").decode()
    for p in logs:
        assert p.name in xml and hashlib.sha256(p.read_bytes()).hexdigest() in xml
    assert d["fmu"]["provenance"].startswith("calibrated by alioth fleet on 2 flights")


def test_bad_input_is_refused_with_one_line(tmp_path, capsys):
    assert main(["fleet", str(tmp_path / "missing.csv"), str(tmp_path / "other.csv"), "--json",
                 str(tmp_path / "o.json")]) == 2
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "a.csv").write_text("t\n")
    assert main(["fleet", str(tmp_path / "a.csv"), "--json", str(tmp_path / "o.json")]) == 2
    assert "at least two flight logs" in capsys.readouterr().err
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["fleet", str(empty), "--json", str(tmp_path / "o.json")]) == 2
    assert "holds no flight log" in capsys.readouterr().err
