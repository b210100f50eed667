"""Sweeps through the real FMU: same results everywhere, errors before any run, failures
recorded, resume after an interruption, the CLI and its report, closed loop.

The FMU is built once for this module (in a temporary folder). Results are compared exactly
(bit for bit) except ``wall_s`` and ``worker``, the two columns that depend on where and when a
run ran.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from analysis.cli import main as alioth
from analysis.sweep import SpecError, StaleResultsError, load_spec, make_plan, run_sweep

ROOT = Path(__file__).resolve().parents[2]
TIMING = ["wall_s", "worker"]

DROP = """
[sweep]
runs = {runs}
seed = 11
duration = {duration}
step = {step}
trajectories = {trajectories}

[parameters]
m = {{ dist = "normal", mean = 0.7, std = 0.01 }}
Z_w = {{ dist = "normal", rel_std = 0.1 }}
z_start = {{ dist = "uniform", low = -1.0, high = -0.6 }}
phi_start = {{ dist = "normal", mean = 0.0, std = 0.02 }}
{extra}

[[inputs.schedule]]
t = 0.0
omega = 1200.0
beta = 1.5707963

[[inputs.schedule]]
t = {{ dist = "uniform", low = 0.3, high = 0.6 }}
omega = 0.0
"""


def write_spec(folder: Path, name="drop", runs=24, duration=4.0, step=0.05, trajectories=False, extra="") -> Path:
    path = folder / f"{name}.toml"
    path.write_text(DROP.format(runs=runs, duration=duration, step=step, trajectories=str(trajectories).lower(),
                                extra=extra))
    return path


@pytest.fixture(scope="module")
def fmu(tmp_path_factory) -> Path:
    from fmu_build.package import build_fmu

    return build_fmu(tmp_path_factory.mktemp("fmu") / "MirsAlioth.fmu").path


def results(res) -> pd.DataFrame:
    return res.summary.drop(columns=TIMING)


def test_same_results_in_process_embedded_and_on_a_two_worker_local_cluster(fmu, tmp_path):
    from distributed import LocalCluster

    spec = load_spec(write_spec(tmp_path))  # the test's own LocalCluster, as the issue names it
    alone = run_sweep(spec, tmp_path / "inproc", fmu=fmu, workers=0, progress=False, report=False)
    embedded = run_sweep(spec, tmp_path / "embedded", fmu=fmu, progress=False, report=False)  # default: LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      scheduler_kwargs={"dashboard": False}) as cluster:
        remote = run_sweep(spec, tmp_path / "cluster", fmu=fmu, scheduler=cluster.scheduler_address, batch=2,
                           progress=False, report=False)
    # one worker process with two threads: each thread has its own FMU instance
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=":0",
                      scheduler_kwargs={"dashboard": False}) as cluster:
        threads = run_sweep(spec, tmp_path / "threads", fmu=fmu, scheduler=cluster.scheduler_address, batch=1,
                            progress=False, report=False)
    pd.testing.assert_frame_equal(results(alone), results(threads), check_exact=True)
    assert alone.workers == 0 and remote.workers == 2 and embedded.workers >= 1
    assert remote.summary["worker"].nunique() == 2  # batches of 2 runs went to both workers
    assert (alone.summary["status"] == "ok").all() and len(alone.summary) == 24
    pd.testing.assert_frame_equal(results(alone), results(embedded), check_exact=True)
    pd.testing.assert_frame_equal(results(alone), results(remote), check_exact=True)
    # the runs differ from each other (the draws reach the FMU)
    assert alone.summary["max_depth"].nunique() == 24


def test_impossible_parameter_is_rejected_before_any_run(fmu, tmp_path, capsys):
    spec = write_spec(tmp_path, extra='K_0T = { dist = "uniform", low = -1.0e-6, high = 1.0e-6 }')
    out = tmp_path / "out"
    assert alioth(["sweep", str(spec), "--out", str(out), "--fmu", str(fmu)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("alioth sweep: error: parameters.K_0T:") and "'K_0T'" in err and "expected > 0" in err
    assert len(err.splitlines()) == 1 and not out.exists()  # nothing ran, nothing written
    # a combination impossible in some runs only: named by its run, before any run
    spec2 = write_spec(tmp_path, name="heavy_units", extra='m_p = { dist = "uniform", low = 0.1, high = 0.19 }')
    with pytest.raises(SpecError, match=r"^run \d+: parameter 'm_p'"):
        run_sweep(load_spec(spec2), tmp_path / "out2", fmu=fmu, workers=0)
    assert not (tmp_path / "out2").exists()


def test_diverging_and_failing_runs_are_recorded_and_the_sweep_finishes(fmu, tmp_path):
    # K_0T 20 times Table I: the vehicle shoots up beyond the speed bound (diverged); motors at
    # 1e160 rad/s from t = 0.5 s: a non-finite right-hand side, the FMU's step fails (failed)
    path = tmp_path / "bad.toml"
    path.write_text("""
[sweep]
runs = 16
seed = 5
duration = 2.0
[parameters]
K_0T = { dist = "choice", values = [1.0989e-6, 2.0e-5] }
[[inputs.schedule]]
t = 0.0
omega = 1200.0
beta = 1.5707963
[[inputs.schedule]]
t = 0.5
omega = { dist = "choice", values = [1200.0, 1.0e160] }
[bounds]
speed = 10.0
""")
    spec = load_spec(path)
    res = run_sweep(spec, tmp_path / "out", fmu=fmu, workers=0, progress=False, batch=4)
    s = res.summary.set_index("run")
    assert len(s) == 16 and res.ran == 16
    plan = make_plan(spec).table
    for i, row in plan.iterrows():
        r = s.loc[i]
        if row["K_0T"] == 2.0e-5:
            assert r["status"] == "diverged" and r["diverged"] and "speed |(u, v, w)|" in r["message"]
            assert "beyond the bound 10 m/s" in r["message"] and r["t_end"] < 0.5
        elif row["schedule[2].omega"] == 1.0e160:
            assert r["status"] == "failed" and not r["diverged"] and "fmi2DoStep" in r["message"]
            assert "not finite" in r["message"] and r["t_end"] == pytest.approx(0.5)
        else:
            assert r["status"] == "ok" and r["message"] == "" and r["t_end"] == 2.0
    assert set(s["status"]) == {"ok", "diverged", "failed"}  # all three occur among the 16 draws
    report = (tmp_path / "out" / "report.md").read_text()
    assert "Diverged and failed runs" in report and "not finite" in report


def test_a_task_that_fails_as_a_whole_is_retried_run_by_run(fmu, tmp_path, monkeypatch):
    # run_batch itself raising (as when a worker dies) for any batch holding run 5: the batch is
    # split, its other runs succeed alone, run 5 is recorded as failed; an in-thread cluster
    # shares the patched function
    from distributed import Client, LocalCluster

    import analysis.sweep.execute as ex

    real = ex.run_batch

    def flaky(data, sha, st, spec, rows):
        if any(index == 5 for index, _ in rows):
            raise RuntimeError("worker lost")
        return real(data, sha, st, spec, rows)

    monkeypatch.setattr(ex, "run_batch", flaky)
    spec = load_spec(write_spec(tmp_path, runs=12, duration=1.0))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0",
                      scheduler_kwargs={"dashboard": False}) as cluster, \
            Client(cluster) as client:
        res = run_sweep(spec, tmp_path / "out", fmu=fmu, scheduler=client, batch=4, progress=False, report=False)
    s = res.summary.set_index("run")
    assert len(s) == 12 and s.loc[5, "status"] == "failed"
    assert s.loc[5, "message"] == "the task failed on its worker: RuntimeError: worker lost"
    assert (s.drop(index=5)["status"] == "ok").all()


def _parts(out: Path) -> list:
    try:
        return json.loads((out / "manifest.json").read_text())["parts"]
    except (FileNotFoundError, json.JSONDecodeError):
        return []


def test_resume_after_a_kill_skips_the_finished_runs(fmu, tmp_path):
    # 40 runs of 3 s at a 2 ms step, 2 runs per batch (about 0.1 s a batch), in one process
    spec_path = write_spec(tmp_path, runs=40, duration=3.0, step=0.002)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "analysis.cli", "sweep", str(spec_path), "--out", str(out), "--fmu", str(fmu),
           "--workers", "0", "--batch", "2", "--no-report", "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 90
    while len(_parts(out)) < 3 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)  # no clean-up at all
    _, err = proc.communicate()
    parts = _parts(out)
    stored = {i for p in parts for a, b in p["runs"] for i in range(a, b + 1)}
    assert 6 <= len(stored) < 40, f"the kill came too late or too early: {len(stored)} runs stored; {err.decode()}"
    before = pd.concat([pd.read_parquet(out / p["summary"]) for p in parts]).set_index("run")

    spec = load_spec(spec_path)
    res = run_sweep(spec, out, fmu=fmu, workers=0, progress=False, report=False)
    assert res.skipped == len(stored) and res.ran == 40 - len(stored)
    after = res.summary.set_index("run")
    assert len(after) == 40
    # the finished runs were not run again: their rows (wall time included) are the stored ones
    pd.testing.assert_frame_equal(after.loc[sorted(stored)], before.loc[sorted(stored)][after.columns])
    fresh = run_sweep(spec, tmp_path / "fresh", fmu=fmu, workers=0, progress=False, report=False)
    pd.testing.assert_frame_equal(results(res), results(fresh), check_exact=True)


def test_resume_of_a_partial_sweep_more_runs_and_a_changed_spec(fmu, tmp_path):
    path = write_spec(tmp_path, runs=12, duration=2.0)
    spec = load_spec(path)
    out = tmp_path / "out"
    first = run_sweep(spec, out, fmu=fmu, workers=0, only=range(5), progress=False, report=False)
    assert (first.ran, first.skipped, len(first.summary)) == (5, 0, 5)
    rest = run_sweep(spec, out, fmu=fmu, workers=0, progress=False, report=False)
    assert (rest.ran, rest.skipped, len(rest.summary)) == (7, 5, 12)
    more = load_spec(write_spec(tmp_path, runs=20, duration=2.0))  # more runs of the same spec
    extended = run_sweep(more, out, fmu=fmu, workers=0, progress=False, report=False)
    assert (extended.ran, extended.skipped) == (8, 12)
    changed = load_spec(write_spec(tmp_path, runs=12, duration=3.0))
    with pytest.raises(StaleResultsError, match=r"changed: duration.*--restart"):
        run_sweep(changed, out, fmu=fmu, workers=0, progress=False)
    again = run_sweep(changed, out, fmu=fmu, workers=0, progress=False, report=False, restart=True)
    assert (again.ran, again.skipped) == (12, 0)


def test_cli_writes_summary_trajectories_and_report_and_reproduces_a_run_alone(fmu, tmp_path, capsys):
    spec = write_spec(tmp_path, runs=6, duration=2.0, trajectories=True)
    out = tmp_path / "out"
    assert alioth(["sweep", str(spec), "--out", str(out), "--fmu", str(fmu), "--workers", "0", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["runs"] == 6 and info["status"] == {"ok": 6, "diverged": 0, "failed": 0}
    for name in ("summary.parquet", "plan.parquet", "report.md", "report.html", "plots/max_depth.png"):
        assert (out / name).is_file(), name
    summary = pd.read_parquet(out / "summary.parquet")
    traj = pd.read_parquet(out / "trajectories")
    # 2 s at 0.05 s with both ends, and the motor cut-off time of each run
    assert len(summary) == 6 and traj.groupby("run").size().tolist() == [42] * 6
    assert list(traj.columns) == ["run", "t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                                  "medium"]
    solo = tmp_path / "solo"
    assert alioth(["sweep", str(spec), "--out", str(solo), "--fmu", str(fmu), "--workers", "0", "--only", "3",
                   "--no-report"]) == 0
    one = pd.read_parquet(solo / "summary.parquet")
    pd.testing.assert_frame_equal(one.drop(columns=TIMING), summary[summary.run == 3].drop(columns=TIMING)
                                  .reset_index(drop=True), check_exact=True)
    t3 = pd.read_parquet(solo / "trajectories").reset_index(drop=True)
    pd.testing.assert_frame_equal(t3, traj[traj.run == 3].sort_values("t").reset_index(drop=True), check_exact=True)


def test_closed_loop_runs_the_mission_controller(fmu, tmp_path):
    path = tmp_path / "cl.toml"
    path.write_text("""
[sweep]
runs = 3
seed = 2
duration = 4.0
step = 0.01
[parameters]
m = { dist = "normal", rel_std = 0.03 }
[inputs]
mode = "closed_loop"
believed = "plant"
offset = { z = { dist = "uniform", low = -0.1, high = 0.1 } }
[[inputs.schedule]]
t = 2.0
tau_ext = [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]
""")
    spec = load_spec(path)
    res = run_sweep(spec, tmp_path / "out", fmu=fmu, workers=0, progress=False, report=False)
    s = res.summary
    assert (s["status"] == "ok").all()
    # hovering at the (offset) start point for the first 4 s of the standard mission; the gust of
    # 0.2 N pushes it against the position loop's stiffness m wn^2 = 0.7 * 1.2^2 N/m: about 0.2 m
    assert s["final_position_error"].between(0.1, 0.3).all() and (s["max_depth"] < -1.2).all()
    assert s["max_pitch"].gt(0.0).all()  # the gust along body x tilts it
