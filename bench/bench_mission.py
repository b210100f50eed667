"""The closed-loop mission as one FMU (issue 20): ``mission_container_ms``.

* ``mission_container_ms``: the standard 100-s mission through the container FMU
  (``MirsAliothMission.fmu``: plant and pilot FMUs, 10 ms steps) under ``fmpy.simulate_fmu``,
  wall time, median of 3. Measured in the same run beside it: ``alioth mission``'s wall time
  (``fly_fmu``: fmpy's ``FMU2Slave`` with the Python controller in the loop; the baseline, the
  ratio is value / baseline; the target is not to be slower) and ``fmu_inside_ms`` (the time
  inside the plant FMU alone over the same mission, through the profiling shim of
  :mod:`fmu_build.profile`), with the ratio to it. The FMUs are built for linux64 alone.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
import zipfile
from pathlib import Path

__all__ = ["run"]


def _median_ms(fn, n: int = 3) -> tuple[float, list[float]]:
    runs = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        runs.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(runs), runs


def run() -> list[dict]:
    from fmpy import simulate_fmu

    from analysis.mission import standard_mission
    from analysis.mission.cli import fly_fmu
    from fmu_build.package import build_fmu
    from fmu_build.pilot import pilot_spec
    from fmu_build.profile import Shim, profiled_copy
    from fmu_build.sampled_package import build_sampled_fmu
    from fmu_build.system import write_container

    mission = standard_mission()
    with tempfile.TemporaryDirectory(prefix="bench-mission-") as tmp:
        tmp = Path(tmp)
        plant = build_fmu(tmp / "MirsAlioth.fmu", platforms=("linux64",)).path
        pilot = build_sampled_fmu(tmp / "MirsAliothPilot.fmu", pilot_spec(), platforms=("linux64",)).path
        container = write_container(tmp / "MirsAliothMission.fmu", plant, pilot)

        def through_container():
            r = simulate_fmu(str(container), stop_time=mission.duration, step_size=0.01, output_interval=0.01)
            assert len(r) == 10001 and r["medium"].max() == 2

        container_ms, container_runs = _median_ms(through_container)
        mission_ms, mission_runs = _median_ms(lambda: fly_fmu(plant, mission))

        plain = tmp / "plain"
        with zipfile.ZipFile(plant) as zf:
            zf.extractall(plain)
        shim = Shim(profiled_copy(plain, tmp / "profiled"))
        inside = []
        for _ in range(3):
            shim.reset()
            fly_fmu(plant, mission, unzipped=str(tmp / "profiled"), before_step=shim.null)
            inside.append(shim.inside_s * 1e3)
        inside_ms = statistics.median(inside)
    return [{
        "name": "mission_container_ms", "value": container_ms, "unit": "ms", "target": mission_ms,
        "meets": container_ms <= mission_ms, "baseline": mission_ms, "ratio": container_ms / mission_ms,
        "baseline_is": "alioth mission's wall time (fly_fmu: fmpy FMU2Slave, the Python controller in the loop)",
        "runs_ms": container_runs, "alioth_mission_runs_ms": mission_runs, "fmu_inside_ms": inside_ms,
        "ratio_to_fmu_inside": container_ms / inside_ms, "load_avg": os.getloadavg()[0], "steps": 10000,
    }]
