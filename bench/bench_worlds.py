"""Benchmark of the test worlds: ``foreign_flight_s``, one 100-s flight of the foreign world.

The foreign plant (``tests/foreign/``) is plain-float Python integrated by RK4; its control
flight (the standard mission, 100 Hz control, 2.5-ms steps) is flown once cold in a fresh
subprocess. It was a wall-clock assertion of ``test_foreign_world.py`` (issue 21, item 6: a
time is a benchmark, not a test). Target 20 s on this 2-core machine.
"""

from __future__ import annotations

import json
import subprocess
import sys

_CHILD = r"""
import json, time
t0 = time.perf_counter()
from tests.foreign.catalogue import case, flight_of
flight_of(case("control").flight, 9001)
print(json.dumps({"wall_s": time.perf_counter() - t0}))
"""


def run() -> list[dict]:
    proc = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True, check=True)
    wall = json.loads(proc.stdout.strip().splitlines()[-1])["wall_s"]
    return [{"name": "foreign_flight_s", "value": float(wall), "unit": "s", "target": 20.0, "meets": wall <= 20.0,
             "baseline": None, "ratio": None}]


if __name__ == "__main__":
    for row in run():
        print(json.dumps(row))
