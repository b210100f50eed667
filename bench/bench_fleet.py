"""Benchmarks of ``alioth fleet``: ``fleet_10x100s_s`` and ``fleet_efficiency``.

A fleet of 10 flights of 100 s (``alioth synth --effect motor_lag --seed 101..110``: the
standard mission at 100 Hz, one vehicle, each flight its own dither and noise), kept in
``out/bench_cache/fleet10/``:

* ``fleet_10x100s_s``: ``alioth fleet DIR --workers 2`` in a fresh subprocess, wall time
  (target 90 s on this 2-core machine, issue 18);
* ``fleet_efficiency``: the 10 flights diagnosed one after another by ``alioth diagnose`` in one
  fresh subprocess (the same run), against twice the fleet's wall time (2 workers):
  ``serial / (2 fleet)``, target 0.8. The fleet also fits the flights together and refits each
  flight's causes, which the single diagnoses do not: the ratio counts that as overhead.

Both after a warm-up diagnosis of one flight that fills the compiled-function cache.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

CACHE = Path("out") / "bench_cache" / "fleet10"
N_FLIGHTS = 10
WORKERS = 2

_FLEET = r"""
import json, sys, time
t0 = time.perf_counter()
from analysis.cli import main
code = main(["fleet", sys.argv[1], "--json", sys.argv[2], "--workers", sys.argv[3], "--no-progress",
             "--store", sys.argv[4]])
print(json.dumps({"code": code, "wall_s": time.perf_counter() - t0}))
"""

_SERIAL = r"""
import json, sys, time
from pathlib import Path
t0 = time.perf_counter()
from analysis.cli import main
codes = [main(["diagnose", str(p), "--json", str(Path(sys.argv[2]) / (p.stem + ".json"))])
         for p in sorted(Path(sys.argv[1]).glob("*.csv"))]
print(json.dumps({"codes": codes, "wall_s": time.perf_counter() - t0}))
"""


def _fleet_logs() -> Path:
    from analysis.cli import main

    CACHE.mkdir(parents=True, exist_ok=True)
    for k in range(N_FLIGHTS):
        path = CACHE / f"{k + 1:02d}.csv"
        if not path.exists():
            args = ["synth", "--effect", "motor_lag", "--seed", str(101 + k), "--out", str(path)]
            if main(args) != 0:
                raise RuntimeError(f"alioth synth {' '.join(args)} failed")
    return CACHE


def _child(code: str, *args) -> dict:
    proc = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def run() -> list[dict]:
    logs = _fleet_logs()
    work = Path("out") / "bench_cache" / "fleet_work"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    warm = work / "warm"
    warm.mkdir()
    shutil.copy(logs / "01.csv", warm / "01.csv")
    _child(_SERIAL, warm, work)  # warm-up: one flight fills the compiled-function cache
    serial = _child(_SERIAL, logs, work)
    if any(c != 0 for c in serial["codes"]):
        raise RuntimeError(f"alioth diagnose failed on the fleet's logs: {serial['codes']}")
    fleet = _child(_FLEET, logs, work / "fleet.json", WORKERS, work / "store")
    if fleet["code"] != 0:
        raise RuntimeError(f"alioth fleet exited {fleet['code']}")
    wall, one_by_one = fleet["wall_s"], serial["wall_s"]
    eff = one_by_one / (WORKERS * wall)
    return [
        {"name": "fleet_10x100s_s", "value": float(wall), "unit": "s", "target": 90.0, "meets": wall <= 90.0,
         "baseline": float(one_by_one), "ratio": float(wall / one_by_one)},
        {"name": "fleet_efficiency", "value": float(eff), "unit": "", "target": 0.8, "meets": eff >= 0.8,
         "baseline": float(one_by_one), "ratio": float(eff)},
    ]


if __name__ == "__main__":
    for row in run():
        print(json.dumps(row))
