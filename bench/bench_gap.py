"""Benchmarks of the gap diagnosis: ``diagnose_100s_s``, ``diagnose_1h_s``, ``diagnose_1h_peak_gb``.

Each diagnosis runs as ``alioth diagnose LOG --json OUT`` in a fresh subprocess (so the times
include reading the CSV, and the peak memory is that process's own ``ru_maxrss``), after one
warm-up run that fills the compiled-function cache. The logs are made once and kept in
``out/bench_cache/``:

* 100 s: ``alioth synth --effect motor_lag --seed 1``: the standard mission at 100 Hz;
* 1 hour: ``alioth synth --effect quadratic_damping --seed 5 --repeat 36``: the standard mission
  flown 36 times back to back (each flight starting where the last ended, its own dither),
  360 001 samples at 100 Hz.

Targets (issue 17): 100 s log <= 12 s; 1-hour log <= 3 min and <= 4 GB peak memory.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

CACHE = Path("out") / "bench_cache"

_CHILD = r"""
import json, resource, sys, time
t0 = time.perf_counter()
from analysis.cli import main
code = main(["diagnose", sys.argv[1], "--json", sys.argv[2]])
wall = time.perf_counter() - t0
peak_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"code": code, "wall_s": wall, "peak_gb": peak_kb / 1024**2}))
"""


def _log(name: str, effect: str, seed: int, repeat: int = 1) -> Path:
    CACHE.mkdir(parents=True, exist_ok=True)
    path = CACHE / f"{name}.csv"
    if not path.exists():
        from analysis.cli import main

        args = ["synth", "--effect", effect, "--out", str(path), "--seed", str(seed), "--repeat", str(repeat)]
        if main(args) != 0:
            raise RuntimeError(f"alioth synth {' '.join(args)} failed")
    return path


def _diagnose(log: Path) -> dict:
    """Wall time (s) of ``alioth diagnose`` in a subprocess, and its peak memory (GB)."""
    out = log.with_suffix(".diagnosis.json")
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", _CHILD, str(log), str(out)], capture_output=True, text=True,
                          check=False)
    outer = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"alioth diagnose {log} failed: {proc.stderr[-2000:]}")
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    if res["code"] != 0:
        raise RuntimeError(f"alioth diagnose {log} exited with {res['code']}: {proc.stderr[-2000:]}")
    res["process_s"] = outer
    res["verdict"] = json.loads(out.read_text())["verdict"]
    return res


def _row(name, value, unit, target, meets):
    return {"name": name, "value": float(value), "unit": unit, "target": target, "meets": bool(meets),
            "baseline": None, "ratio": None}


def run() -> list[dict]:
    short = _log("synth_100s_motor_lag", "motor_lag", 1)
    hour = _log("synth_1h_quadratic_damping", "quadratic_damping", 5, 36)
    _diagnose(short)  # warm-up: compiled functions into the disk cache
    r100 = _diagnose(short)
    r1h = _diagnose(hour)
    print(f"[bench_gap] 100 s: {r100['process_s']:.1f} s ({r100['verdict']}); 1 h: {r1h['process_s']:.1f} s, "
          f"{r1h['peak_gb']:.2f} GB ({r1h['verdict']})", file=sys.stderr)
    return [
        _row("diagnose_100s_s", r100["process_s"], "s", 12.0, r100["process_s"] <= 12.0),
        _row("diagnose_1h_s", r1h["process_s"], "s", 180.0, r1h["process_s"] <= 180.0),
        _row("diagnose_1h_peak_gb", r1h["peak_gb"], "GB", 4.0, r1h["peak_gb"] <= 4.0),
    ]


if __name__ == "__main__":
    for row in run():
        print(json.dumps(row))
