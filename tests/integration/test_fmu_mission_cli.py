"""``alioth mission``: the standard mission through the FMU, a flight log and plots."""

from __future__ import annotations

import csv

import numpy as np

from analysis.cli import main


def test_mission_cli_writes_log_and_plots(fmu_path, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["mission", "--fmu", str(fmu_path), "--out", str(out), "--duration", "25"]) == 0
    with open(out / "mission.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[:13] == ["t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
    assert header[13:] == ["omega1", "omega2", "omega3", "omega4", "beta", "medium"]
    data = np.array(rows[1:], dtype=float)
    assert len(data) == 2501 and np.all(np.diff(data[:, 0]) > 0)
    assert set(data[:, -1].astype(int)) == {0, 1, 2}  # the first 25 s reach the water
    assert abs(data[-1, 3] - 1.5) < 0.3  # diving towards 1.5 m at t = 25 s
    for name in ("position", "attitude", "motors", "beta"):
        png = out / f"mission_{name}.png"
        assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"
    assert "air -> transition -> water" in capsys.readouterr().out


def test_mission_cli_reports_a_missing_fmu(tmp_path, capsys):
    assert main(["mission", "--fmu", str(tmp_path / "none.fmu"), "--out", str(tmp_path)]) == 2
    assert "no such file" in capsys.readouterr().err
