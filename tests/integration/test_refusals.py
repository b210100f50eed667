"""Refusals on synthetic flights (``alioth synth``): right logs pass with margins through every
fault real data has (coloured noise, late state channels, jitter, dropped rows, 100 and 250 Hz,
CSV and ULog); each wrong-frame variant is refused in one line naming the mistake, by the CLI
with exit code 2. The faults and the wrong frames are those of ``log_variants.py``, whose script
prints the margins of docs/diagnosis.md.
"""

from __future__ import annotations

import json

import pytest

from analysis.cli import main
from analysis.gap.errors import RefusedLogError
from analysis.gap.log.csvlog import write_csv
from analysis.gap.log.read import read_log
from analysis.gap.checks.refusals import CHECKS, Refusals, check_log, refuse
from analysis.gap.log.synth import synth
from analysis.gap.log.ulog import write_ulog
from log_variants import ERROR, EXPECTED, WRONG, faulty, summary, wrong

THRESHOLD = Refusals().max_residual_ratio


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """Right logs, each synthesised once: CSV and ULog round trips, every fault, 250 Hz."""
    root = tmp_path_factory.mktemp("refusals")
    r = synth(("motor_lag",), seed=31, measured=True)
    csv, ulg = root / "ml.csv", root / "ml.ulg"
    write_csv(r.log, csv)
    write_ulog(r.log, ulg)
    fast = synth((), seed=32, dt=0.004, duration=40.0)
    return root, {"csv": read_log(csv), "ulog": read_log(ulg), "faults 100 Hz": faulty(r, 33),
                  "250 Hz": fast.log, "faults 250 Hz": faulty(fast, 34)}


@pytest.mark.parametrize("case", ["csv", "ulog", "faults 100 Hz", "250 Hz", "faults 250 Hz"])
def test_right_logs_pass_with_margins(logs, case):
    results = check_log(logs[1][case])
    s = summary(results)
    assert s["outcome"] == "pass", [str(r.error) for r in results if r.error]
    assert s["residual_ratio"] > 8 * THRESHOLD  # no correction comes near
    assert s["min_correlation"] > 0.9 and s["max_slope_dev"] < 0.2  # slopes 0.82..1.22
    assert 0.9 < s["thrust_ratio"] < 1.1  # allowed: 0.33..3
    assert s["water_mg"] < 1.0  # allowed: 50


@pytest.mark.parametrize("mistake", sorted(WRONG))
@pytest.mark.parametrize("case", ["csv", "faults 100 Hz", "faults 250 Hz"])
def test_wrong_frames_are_refused_naming_the_mistake(logs, mistake, case):
    checks, likely, words = EXPECTED[mistake]
    with pytest.raises(ERROR[mistake]) as err:
        refuse(wrong(logs[1][case], mistake))
    e = err.value
    assert e.check in checks.split() and e.statistics["likely"] == likely, (e.check, e.statistics)
    assert words in str(e) and "\n" not in str(e)
    if e.check.endswith("kinematics") and mistake != "flip_z_w":
        # earth-frame velocities show only where the vehicle moves heading away from north (the
        # 40-s flight has little of it: 0.12); the other mistakes: 0.0004..0.01
        assert e.statistics["residual_ratio"] < THRESHOLD / (2 if mistake == "earth_velocity" else 10)


def test_cli_refuses_in_one_line_with_exit_2(logs, capsys):
    root, by = logs
    bad = root / "altitude.csv"
    write_csv(wrong(by["csv"], "altitude"), bad)
    assert main(["diagnose", str(bad), "--json", str(root / "a.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("alioth diagnose: error:")
    assert "refused (position_kinematics): z looks up-positive (an altitude)" in err
    assert "the CSV needs NED depth, z > 0 under water" in err and not (root / "a.json").exists()
    # an expert skips the kinematics: gravity still refuses it
    assert main(["diagnose", str(bad), "--skip-check", "position_kinematics", "--checks-only"]) == 2
    assert "refused (air_idle)" in capsys.readouterr().err
    out = root / "checks.json"
    assert main(["diagnose", str(bad), "--skip-check", ",".join(CHECKS), "--checks-only", "--json", str(out)]) == 0
    assert all(c["passed"] is None for c in json.loads(out.read_text())["checks"])
    assert main(["diagnose", str(bad), "--skip-check", "gravity"]) == 2
    assert "unknown check 'gravity'" in capsys.readouterr().err


def test_checks_only_gives_the_statistics(logs):
    root, _ = logs
    out = root / "ok.json"
    assert main(["diagnose", str(root / "ml.ulg"), "--checks-only", "--json", str(out)]) == 0
    checks = {c["name"]: c for c in json.loads(out.read_text())["checks"]}
    assert list(checks) == list(CHECKS)
    assert checks["position_kinematics"]["passed"] and checks["position_kinematics"]["statistics"]["residual_ratio"] > 2
    assert 0.9 < checks["air_thrust"]["statistics"]["ratio"] < 1.1
    assert checks["air_idle"]["passed"] is None  # the mission never idles its motors well above the surface


def test_refusal_carries_the_check_and_its_numbers(logs):
    with pytest.raises(RefusedLogError) as err:
        refuse(wrong(logs[1]["ulog"], "enu"))
    assert err.value.check == "position_kinematics"
    assert err.value.statistics["best_correction"] == "enu" and err.value.statistics["residual_ratio"] < 0.01
