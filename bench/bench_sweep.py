"""Benchmark: a Monte Carlo sweep of 1000 runs of 10 s through the FMU (``alioth sweep``).

The spec is ``examples/sweeps/drop.toml``: an open-loop drop test (hover in air, motors cut at
an uncertain time, a fall through the surface, the float back up) over uncertain mass,
buoyancy, heave damping and added mass, start height and roll; every run computes all metrics
and stores its summary row (Parquet, batch by batch).

* ``sweep_1000_s``: wall time of ``run_sweep`` as ``alioth sweep`` runs it by default: the
  embedded LocalCluster started (one worker per core, two here), planning, the 1000 runs,
  storing, the report with its plots, the cluster closed. Target <= 60 s. ``baseline`` is
  the same sweep on one worker (its run phase plus this run's fixed costs), ``ratio`` the
  speed-up.
* ``sweep_efficiency``: ``T1 / (2 T2)``, with ``T1`` and ``T2`` the run phase (first batch
  submitted to last batch stored) of the same 1000 runs on an already started LocalCluster
  of one and of two workers, measured in this run: both clusters up, measured in turn, best
  of 5 each (the workers have imported the sweep code; sending, unzipping and instantiating
  the FMU are inside the timed phase). Target >= 0.8. On a machine shared with other work
  the two-worker phase suffers most: ``load_1min_before`` records the load when it started.
* ``sweep_run_ms``: mean wall time of one run on a worker (informational).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from analysis.sweep import load_spec, run_sweep
from analysis.sweep.execute import local_cluster

SPEC = Path(__file__).resolve().parent.parent / "examples" / "sweeps" / "drop.toml"
FMU = Path("build/MirsAlioth.fmu")


def _fmu(tmp: Path) -> Path:
    if FMU.is_file():
        return FMU
    from fmu_build.package import build_fmu

    return build_fmu(tmp / "MirsAlioth.fmu").path


def _run_phases(spec, fmu, tmp: Path, repeats: int = 5) -> tuple[float, float]:
    """Best run phase on one and on two workers: two clusters up at once, measured in turn."""
    from distributed import Client

    best = {1: float("inf"), 2: float("inf")}
    with local_cluster(1) as c1, Client(c1) as one, local_cluster(2) as c2, Client(c2) as two:
        for client in (one, two):
            client.run(__import__, "analysis.sweep.runner")
        for k in range(repeats):
            for n, client in ((1, one), (2, two)):
                res = run_sweep(spec, tmp / f"w{n}-{k}", fmu=fmu, scheduler=client, progress=False, report=False)
                assert res.ran == spec.runs and res.status.get("ok") == spec.runs, res.status
                best[n] = min(best[n], res.run_seconds)
    return best[1], best[2]


def run() -> list[dict]:
    spec = load_spec(SPEC)
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        tmp = Path(tmp)
        fmu = _fmu(tmp)
        load = os.getloadavg()[0]
        full = run_sweep(spec, tmp / "default", fmu=fmu, workers=2, progress=False)
        assert full.ran == spec.runs and full.status.get("ok") == spec.runs, full.status
        t1, t2 = _run_phases(spec, fmu, tmp)
        per_run_ms = 1e3 * float(full.summary["wall_s"].mean())
    efficiency = t1 / (2.0 * t2)
    fixed = full.seconds - full.run_seconds
    return [
        {"name": "sweep_1000_s", "value": full.seconds, "unit": "s", "target": 60.0, "meets": full.seconds <= 60.0,
         "baseline": fixed + t1, "ratio": (fixed + t1) / full.seconds, "runs": spec.runs,
         "simulated_s_per_run": spec.duration, "workers": full.workers, "run_phase_s": full.run_seconds,
         "load_1min_before": load},
        {"name": "sweep_efficiency", "value": efficiency, "unit": "1", "target": 0.8, "meets": efficiency >= 0.8,
         "baseline": t1, "ratio": t1 / t2, "run_phase_1_worker_s": t1, "run_phase_2_workers_s": t2,
         "load_1min_before": load},
        {"name": "sweep_run_ms", "value": per_run_ms, "unit": "ms", "target": None, "meets": None},
    ]


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
