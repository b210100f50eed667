"""Sweep metrics on synthetic trajectories, and the result store (no FMU needed)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.sweep.errors import StaleResultsError
from analysis.sweep.metrics import Trajectory, compute, expand_switches
from analysis.sweep.store import SweepStore, expand_ranges, ranges


def dive():
    """Air at z = -1, down to 0.8 m deep at t = 4 s, back to the surface and out by t = 10 s."""
    t = np.linspace(0.0, 10.0, 101)
    z = np.where(t <= 5, -1.0 + 1.8 * np.sin(np.pi * t / 10.0) ** 2, 0.8 - 0.36 * (t - 5))
    y = np.zeros((len(t), 12))
    y[:, 2] = z
    y[:, 3] = 0.1 * np.sin(t)  # roll up to 0.1
    y[:, 4] = -0.2 * (t == 3.0)  # one pitch sample of -0.2
    y[:, 8] = 0.5
    med = np.where(z > 0.06, 2, np.where(z > 0.0, 1, 0))
    switches = []
    for k in range(1, len(t)):
        if med[k] != med[k - 1]:
            switches += expand_switches(t[k] - 0.05, int(med[k - 1]), int(med[k]), abs(int(med[k]) - int(med[k - 1])))
    return Trajectory(t, y, med, switches, len(switches))


def test_metrics_of_a_dive():
    tr = dive()
    m = compute(tr, np.tile([0.0, 0.0, 0.5], (len(tr.t), 1)))
    assert m["t_end"] == 10.0 and m["max_depth"] == pytest.approx(0.8, abs=1e-9)
    assert m["max_altitude"] == pytest.approx(1.0)
    assert 0.0 < m["t_first_wet"] < m["t_first_water"] < m["t_surface"] < m["t_first_air"] <= 10.0
    assert m["n_switches"] == 4 and m["final_medium"] == 0
    assert m["max_roll"] == pytest.approx(0.1, abs=1e-3) and m["max_pitch"] == pytest.approx(0.2)
    assert m["max_tilt"] == pytest.approx(math.acos(math.cos(0.2) * math.cos(0.1 * math.sin(3.0))))
    assert m["max_speed"] == 0.5 and m["max_rate"] == 0.0
    assert m["depth_overshoot"] == pytest.approx(0.3, abs=1e-9)  # 0.8 against a 0.5 m reference
    assert m["final_z"] == pytest.approx(-1.0) and m["final_position_error"] == pytest.approx(1.5)


def test_metrics_without_reference_or_water():
    t = np.array([0.0, 1.0])
    y = np.zeros((2, 12))
    y[:, 2] = -1.0
    m = compute(Trajectory(t, y, np.array([0, 0]), [], 0))
    assert math.isnan(m["t_first_wet"]) and math.isnan(m["t_surface"]) and math.isnan(m["depth_overshoot"])
    assert math.isnan(m["final_position_error"]) and m["n_switches"] == 0
    started_wet = compute(Trajectory(t, y, np.array([2, 2]), [], 0))
    assert started_wet["t_first_wet"] == 0.0 and started_wet["t_first_water"] == 0.0


@pytest.mark.parametrize("before, after, count, path", [
    (0, 1, 1, [0, 1]),
    (0, 2, 2, [0, 1, 2]),
    (0, 0, 2, [0, 1, 0]),
    (2, 1, 3, [2, 1, 2, 1]),
    (2, 0, 2, [2, 1, 0]),
])
def test_several_switches_in_one_step(before, after, count, path):
    events = expand_switches(1.5, before, after, count)
    assert [e[1] for e in events] + [events[-1][2]] == path and all(e[0] == 1.5 for e in events)


def test_ranges_round_trip():
    idx = [0, 1, 2, 5, 7, 8]
    assert ranges(idx) == [[0, 2], [5, 5], [7, 8]] and expand_ranges(ranges(idx)) == idx


def part(runs):
    return pd.DataFrame({"run": runs, "t": [0.1 * k for k in range(len(runs))], "status": "ok"})


def test_store_resumes_drops_orphans_and_refuses_another_spec(tmp_path):
    info = {"name": "s", "fmu_guid": "{g}", "spec": {"seed": 1, "variables": {"m": 0.7}}}
    st = SweepStore(tmp_path, "hash-a", info)
    st.write_part([0, 1, 2], part([0, 1, 2]))
    st.write_part([3, 4], part([3, 4]), part([3, 3, 4]), 0.1)
    (tmp_path / "parts" / "summary-000099.parquet").write_bytes(b"half-written")  # killed mid-write
    again = SweepStore(tmp_path, "hash-a", info)
    assert again.done() == {0, 1, 2, 3, 4}
    assert not (tmp_path / "parts" / "summary-000099.parquet").exists()
    assert again.summary(4)["run"].tolist() == [0, 1, 2, 3]
    assert again.trajectories([4])["run"].tolist() == [4]
    other = {**info, "spec": {"seed": 2, "variables": {"m": 0.7}}}
    with pytest.raises(StaleResultsError, match=r"changed: seed.*--restart"):
        SweepStore(tmp_path, "hash-b", other)
    fresh = SweepStore(tmp_path, "hash-b", other, restart=True)
    assert fresh.done() == set() and not list((tmp_path / "parts").iterdir())
