"""The sealed world's log faults (``tests/sealed/faults.py``) do what they say."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from tests.sealed import faults
from tests.sealed.state import quaternion_from_euler, rotation

N, DT = 6000, 0.01


def _log():
    t = np.arange(N) * DT
    cols = {"t": t}
    for i, c in enumerate(faults.STATES):
        cols[c] = 0.1 * np.sin(0.3 * (i + 1) * t) + (0.01 * t if c == "x" else 0.0)
    cols["psi"] = faults.wrap(0.4 * t)  # turning: wraps
    for i in range(4):
        cols[f"omega{i + 1}"] = 1000.0 + i + np.sin(t)
    cols["beta"] = 0.5 + 0.1 * np.sin(0.2 * t)
    return pd.DataFrame(cols)


def _lag1(x):
    x = x - x.mean()
    return float(x[1:] @ x[:-1] / (x @ x))


def _noise(out, log, c):
    return faults.wrap(out[c].to_numpy() - log[c].to_numpy())


def test_white_noise_has_its_sigma_no_correlation_and_leaves_the_commands():
    log = _log()
    out = faults.white(log, np.random.default_rng(1))
    n = _noise(out, log, "z")
    assert np.std(n) == pytest.approx(faults.SENSOR["z"], rel=0.05)
    assert abs(_lag1(n)) < 0.04
    assert np.std(_noise(out, log, "psi")) == pytest.approx(faults.SENSOR["psi"], rel=0.05)  # across the wrap
    cmds = faults.COMMANDS
    assert out[cmds].equals(log[cmds])


def test_coloured_noise_has_exactly_the_rms_and_its_bandwidth():
    log = _log()
    out = faults.coloured(log, np.random.default_rng(2), bandwidth=1.5)
    n = _noise(out, log, "u")
    assert math.sqrt(np.mean(n * n)) == pytest.approx(faults.SENSOR["u"], rel=1e-9)
    a = math.exp(-2 * math.pi * 1.5 * DT)
    # lag-1 autocorrelation of two cascaded first-order stages: 2a / (1 + a^2)
    assert _lag1(n) == pytest.approx(2 * a / (1 + a * a), abs=0.01)


def test_drift_wanders_like_a_random_walk():
    log = _log()
    ends = []
    for seed in range(40):
        out = faults.drift(log, np.random.default_rng(seed))
        b = _noise(out, log, "x")
        ends.append(b[-1] - b[0])
    q = faults.DRIFT["x"]
    # the walk's increment over 60 s has a standard deviation q sqrt(60)
    assert np.std(ends) == pytest.approx(q * math.sqrt(60.0), rel=0.3)


def test_altitude_flips_only_the_depth():
    log = _log()
    out = faults.altitude(log)
    assert np.array_equal(out["z"], -log["z"])
    assert out.drop(columns="z").equals(log.drop(columns="z"))


def _level_log():
    log = _log().iloc[:3].copy()
    for c in ("phi", "theta", "psi"):
        log[c] = 0.0
    return log


def test_enu_swaps_north_and_east_and_turns_the_attitude():
    log = _log()
    out = faults.enu(log)
    assert np.array_equal(out["x"], log["y"]) and np.array_equal(out["y"], log["x"])
    assert np.array_equal(out["z"], -log["z"])
    assert out[["u", "v", "w", "p", "q", "r"]].equals(log[["u", "v", "w", "p", "q", "r"]])
    lev = faults.enu(_level_log())
    # a level vehicle facing north: FRD body in ENU is upside down (z down vs up) and faces +y (90 deg)
    assert np.abs(np.abs(lev["phi"]) - math.pi).max() < 1e-12
    assert np.abs(lev["psi"] - math.pi / 2).max() < 1e-12
    # the rotation logged is T R
    k = 1234
    R = np.reshape(rotation(*quaternion_from_euler(*log.loc[k, ["phi", "theta", "psi"]])), (3, 3))
    R2 = np.reshape(rotation(*quaternion_from_euler(*out.loc[k, ["phi", "theta", "psi"]])), (3, 3))
    T = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1.0]])
    assert np.allclose(R2, T @ R, atol=1e-12)


def test_flu_negates_the_right_and_down_body_axes():
    log = _log()
    out = faults.flu(log)
    for c in ("v", "w", "q", "r"):
        assert np.array_equal(out[c], -log[c])
    assert out[["x", "y", "z", "u", "p"]].equals(log[["x", "y", "z", "u", "p"]])
    lev = faults.flu(_level_log())
    assert np.abs(np.abs(lev["phi"]) - math.pi).max() < 1e-12 and np.abs(lev["psi"]).max() < 1e-12
    k = 2000
    R = np.reshape(rotation(*quaternion_from_euler(*log.loc[k, ["phi", "theta", "psi"]])), (3, 3))
    R2 = np.reshape(rotation(*quaternion_from_euler(*out.loc[k, ["phi", "theta", "psi"]])), (3, 3))
    assert np.allclose(R2, R @ np.diag([1.0, -1.0, -1.0]), atol=1e-12)


def test_depth_offset_moves_the_origin():
    log = _log()
    out = faults.depth_offset(log, -0.8)
    assert np.allclose(out["z"] - log["z"], 0.8)
    assert out.drop(columns="z").equals(log.drop(columns="z"))


def test_states_late_and_commands_late_shift_one_side_only():
    log = _log()
    out = faults.states_late(log, 0.03)
    assert np.allclose(out["y"].to_numpy()[3:], log["y"].to_numpy()[:-3], atol=1e-12)
    assert out[faults.COMMANDS].equals(log[faults.COMMANDS])
    out = faults.commands_late(log, 2)
    assert np.array_equal(out["omega2"].to_numpy()[2:], log["omega2"].to_numpy()[:-2])
    assert out["beta"].iloc[0] == log["beta"].iloc[0] == out["beta"].iloc[1]
    assert out[faults.STATES].equals(log[faults.STATES])


def test_decimate_dropouts_and_jitter():
    log = _log()
    assert np.allclose(np.diff(faults.decimate(log, 4)["t"]), 0.04)
    out = faults.dropouts(log, np.random.default_rng(3), count=6, lengths=(0.1, 0.5))
    gaps = np.diff(out["t"].to_numpy())
    big = gaps[gaps > 1.5 * DT]
    assert len(big) == 6
    assert big.min() > 0.1 - DT and big.max() < 0.5 + 2 * DT
    assert out["t"].iloc[0] == 0.0 and out["t"].iloc[-1] == log["t"].iloc[-1]
    out = faults.jitter(log, np.random.default_rng(4), sigma=1.5e-3)
    dt = out["t"].to_numpy() - log["t"].to_numpy()
    assert np.std(dt) == pytest.approx(1.5e-3, rel=0.1)
    assert np.all(np.diff(out["t"]) > 0)
    assert out.drop(columns="t").equals(log.drop(columns="t"))
