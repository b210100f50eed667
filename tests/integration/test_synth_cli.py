"""``alioth synth``: reproducible logs with the CONTRACTS columns, the truth sidecar, ULog output."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from analysis.cli import main
from analysis.gap.log.flightlog import REQUIRED
from analysis.gap.log.read import read_log
from analysis.gap.log.synth import Noise, synth
from model.effects import TRUTH


def test_synth_writes_the_contract_columns_reproducibly(tmp_path):
    a, b, c = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "c.csv"
    assert main(["synth", "--effect", "servo_lag", "--out", str(a), "--seed", "7"]) == 0
    assert main(["synth", "--effect", "servo_lag", "--out", str(b), "--seed", "7"]) == 0
    assert main(["synth", "--effect", "servo_lag", "--out", str(c), "--seed", "8"]) == 0
    fa, fb, fc = (pd.read_csv(p) for p in (a, b, c))
    assert list(fa.columns) == list(REQUIRED)
    assert len(fa) == 10001 and np.allclose(np.diff(fa["t"]), 0.01)
    pd.testing.assert_frame_equal(fa, fb)  # same seed, same log, bit for bit
    assert not np.allclose(fa["u"], fc["u"])
    side = json.loads((tmp_path / "a.csv.truth.json").read_text())
    assert side["effects"] == ["servo_lag"] and side["truth"] == dict(TRUTH["servo_lag"])
    read_log(a)  # and it validates


def test_synth_noise_and_commands_are_as_stated():
    r = synth(("motor_lag",), seed=1, duration=30.0)
    sig = Noise().sigmas()
    err = r.log.y - r.flight.y
    err[:, 5] = (err[:, 5] + np.pi) % (2 * np.pi) - np.pi
    assert np.allclose(err.std(axis=0), sig, rtol=0.1)
    # the log holds the COMMANDED speeds (with the dither), not the lagged actual ones
    assert np.array_equal(r.log.cmd, r.flight.u[:, :5])
    assert not np.allclose(r.flight.x[:, 13:17], r.flight.u[:, :4], atol=1.0)


def test_dither_excites_the_commands():
    a = synth((), seed=2, duration=10.0)
    steady = a.log.cmd[100:400, 0]  # hover: the controller alone would hold it nearly constant
    assert 10.0 < steady.std() < 40.0  # rad/s: the 20 rad/s RMS multi-sine


def test_synth_ulog_output(tmp_path):
    out = tmp_path / "log.ulg"
    assert main(["synth", "--effect", "none", "--out", str(out), "--seed", "1"]) == 0
    log = read_log(out)
    assert len(log) == 10001


@pytest.mark.parametrize("effect,message", [("wind", "unknown effect 'wind'"), ("", "give 'none'"),
                                            ("air_drag,air_drag", "repeated")])
def test_synth_rejects_bad_effect_names(tmp_path, capsys, effect, message):
    assert main(["synth", "--effect", effect, "--out", str(tmp_path / "x.csv")]) == 2
    assert message in capsys.readouterr().err


def test_repeat_flies_the_mission_back_to_back():
    r = synth((), seed=3, repeat=2, duration=20.0)
    assert len(r.log) == 4001 and np.all(np.diff(r.log.t) > 0)
    jump = np.abs(np.diff(r.flight.y[:, :3], axis=0)).max()
    assert jump < 0.05  # the second flight starts where the first ended


def test_measured_actuator_signals_are_logged_kept_and_used(tmp_path):
    """``--measured`` logs omega_meas1..4 and beta_meas; the diagnosis keeps them and fits the
    lags command to measurement (servo within 2 %, air motor lag within 10 %, water motor lag and
    torque limit within 20 %: the medium near the water entries is uncertain)."""
    log, out = tmp_path / "m.csv", tmp_path / "m.json"
    assert main(["synth", "--effect", "motor_lag,servo_lag", "--out", str(log), "--seed", "4", "--measured"]) == 0
    frame = pd.read_csv(log)
    assert list(frame.columns[-5:]) == ["omega_meas1", "omega_meas2", "omega_meas3", "omega_meas4", "beta_meas"]
    assert main(["diagnose", str(log), "--json", str(out), "--no-ceiling"]) == 0
    m = json.loads(out.read_text())["measured"]
    assert m["servo_lag"]["tau_servo"] == pytest.approx(TRUTH["servo_lag"]["tau_servo"], rel=0.02)
    ml = m["motor_lag"]
    assert ml["tau_m_air"] == pytest.approx(TRUTH["motor_lag"]["tau_m_air"], rel=0.1)
    assert ml["tau_m_water"] == pytest.approx(TRUTH["motor_lag"]["tau_m_water"], rel=0.2)
    assert ml["Q_max_water"] == pytest.approx(TRUTH["motor_lag"]["Q_max_water"], rel=0.2)
    assert ml["rms_fit_error"] < 0.2 * ml["rms_command_error"]
