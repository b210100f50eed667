"""Refusal checks (analysis/gap/checks/refusals.py) on analytic logs written apart from the model: right
logs pass with stated margins, whatever their noise and timing faults; wrong-frame logs are
refused with the mistake named.

The analytic flight: smooth position and ZYX Euler angles, the body velocities ``R^T p_dot`` and
rates ``T^-1 Theta_dot`` from their closed-form derivatives (the rotation written here, not taken
from model/); in air the commanded speeds hold ``m (g - z_ddot)`` up, in water they are slow.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest

from analysis.gap.errors import FrameError, GravityError, KinematicsError, RefusedLogError
from analysis.gap.log.flightlog import FlightLog
from analysis.gap.checks.refusals import CHECKS, Refusals, check_log, parse_skip, refuse
from model.parameters import Parameters

P = Parameters()
SIGMA = np.array([0.005] * 3 + [1e-3, 1e-3, 2e-3] + [0.01] * 6)  # the synth's white noise
THRESHOLD = Refusals().max_residual_ratio


def _rot(phi, theta, psi):
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    return np.stack([np.stack([cp * ct, cp * st * sf - sp * cf, sp * sf + cp * cf * st], -1),
                     np.stack([sp * ct, sp * st * sf + cp * cf, -cp * sf + sp * cf * st], -1),
                     np.stack([-st, ct * sf, ct * cf], -1)], 1)


def flight(rate=100.0, duration=40.0, seed=0, sigma=SIGMA, tau=0.0):
    """The analytic flight: air -> 1.5 m under water -> air, moving and turning throughout."""
    t, y, cmd = _flight(rate, duration, seed, tuple(sigma), tau)
    return FlightLog(t.copy(), y.copy(), cmd.copy(), {}, "analytic")


@lru_cache(maxsize=None)
def _flight(rate, duration, seed, sigma, tau):
    sigma = np.asarray(sigma)
    t = np.arange(0.0, duration, 1.0 / rate)
    w0 = 2 * math.pi / duration
    pos = np.column_stack([3 * np.sin(0.3 * t), 2 * np.sin(0.25 * t + 1), -1.5 + 1.5 * (1 - np.cos(w0 * t))])
    vel = np.column_stack([0.9 * np.cos(0.3 * t), 0.5 * np.cos(0.25 * t + 1), 1.5 * w0 * np.sin(w0 * t)])
    zdd = 1.5 * w0**2 * np.cos(w0 * t)
    eul = np.column_stack([0.1 * np.sin(0.7 * t), 0.1 * np.sin(0.5 * t + 0.3), 0.8 * np.sin(0.2 * t)])
    deul = np.column_stack([0.07 * np.cos(0.7 * t), 0.05 * np.cos(0.5 * t + 0.3), 0.16 * np.cos(0.2 * t)])
    f, th = eul[:, 0], eul[:, 1]
    rates = np.column_stack([deul[:, 0] - np.sin(th) * deul[:, 2],
                             np.cos(f) * deul[:, 1] + np.sin(f) * np.cos(th) * deul[:, 2],
                             -np.sin(f) * deul[:, 1] + np.cos(f) * np.cos(th) * deul[:, 2]])
    body = np.einsum("nji,nj->ni", _rot(*eul.T), vel)
    y = np.column_stack([pos, eul, body, rates])
    air = pos[:, 2] < 0
    hold = P["m"] * (P["g"] - zdd) / (P["K_0T"] * np.cos(f) * np.cos(th))
    omega = np.where(air, np.sqrt(np.maximum(hold, 0) / 4), 30.0)
    cmd = np.column_stack([omega] * 4 + [np.where(air, math.pi / 2, 0.0)])
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal(y.shape)
    if tau > 0:  # first-order filtered (an estimator's output), the same RMS
        a = math.exp(-1.0 / (rate * tau))
        for k in range(1, len(noise)):
            noise[k] = a * noise[k - 1] + math.sqrt(1 - a * a) * noise[k]
    y = y + noise * sigma
    y[:, 5] = (y[:, 5] + math.pi) % (2 * math.pi) - math.pi
    return t, y, cmd


def _with(log, y=None, t=None, cmd=None, keep=None):
    y = log.y.copy() if y is None else y
    t = log.t.copy() if t is None else t
    cmd = log.cmd.copy() if cmd is None else cmd
    if keep is not None:
        t, y, cmd = t[keep], y[keep], cmd[keep]
    return FlightLog(t, y, cmd, {}, log.source)


def _delayed(log, seconds):
    """State groups logged late relative to the commands, by 0..50 ms."""
    y = log.y.copy()
    for cols, d in (((0, 1, 2), seconds[0]), ((3, 4, 5), seconds[1]), ((6, 7, 8), seconds[2]), ((9, 10, 11), seconds[3])):
        for j in cols:
            src = np.unwrap(log.y[:, j]) if j == 5 else log.y[:, j]
            y[:, j] = np.interp(log.t - d, log.t, src)
    return _with(log, y)


def _stats(results):
    return {r.name: r for r in results}


RIGHT = {
    "white 100 Hz": lambda: flight(),
    "white 250 Hz": lambda: flight(rate=250.0),
    "coloured 0.15 s": lambda: flight(tau=0.15),
    "coloured, 4 x the noise": lambda: flight(tau=0.15, sigma=4 * SIGMA),
    "states 20-50 ms late": lambda: _delayed(flight(), (0.04, 0.02, 0.03, 0.05)),
    "jitter 1.5 ms": lambda: _with(flight(), t=flight().t + np.clip(np.random.default_rng(1).normal(0, 1.5e-3, 4000),
                                                                       -0.004, 0.004)),
    "2 % rows dropped": lambda: _with(flight(), keep=np.random.default_rng(2).random(4000) > 0.02),
}


@pytest.mark.parametrize("case", sorted(RIGHT))
def test_right_logs_pass_with_margins(case):
    res = _stats(check_log(RIGHT[case]()))
    assert all(res[c].passed is not False for c in CHECKS), {c: res[c].error for c in CHECKS}
    for c in ("position_kinematics", "attitude_kinematics"):
        # no correction comes near: every one leaves more residual than the log itself
        assert res[c].statistics["residual_ratio"] > 1.2, (c, res[c].statistics)
    assert 0.9 < res["air_thrust"].statistics["ratio"] < 1.1
    assert res["water_thrust"].statistics["median_mg"] < 0.5


def test_pure_noise_is_not_refused():
    """A vehicle standing still: any amount of noise (here 20 times the synth's, coloured) gives
    residual ratios near 1, far from the threshold."""
    log, clean = flight(tau=0.15, sigma=20 * SIGMA), flight(sigma=0 * SIGMA)
    noise = log.y - clean.y
    noise[:, 5] = (noise[:, 5] + math.pi) % (2 * math.pi) - math.pi
    y = clean.y[0] + noise  # the noise alone, around the first (hovering) state
    res = _stats(check_log(_with(log, y=y, cmd=np.tile(clean.cmd[0], (len(y), 1)))))
    for c in ("position_kinematics", "attitude_kinematics"):
        assert res[c].passed and 0.6 < res[c].statistics["residual_ratio"] < 1.7, res[c].statistics


def _negate(*cols):
    idx = [("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r").index(c) for c in cols]

    def f(y):
        y[:, idx] = -y[:, idx]
        return y
    return f


def _enu(y):
    y[:, [0, 1]] = y[:, [1, 0]]
    y[:, 2] = -y[:, 2]
    y[:, 5] = math.pi / 2 - y[:, 5]
    return y


def _earth(y):
    y[:, 6:9] = np.einsum("nij,nj->ni", _rot(*y[:, 3:6].T), y[:, 6:9])
    return y


WRONG = {  # mistake -> (change, likely mistake named, words of the message)
    "altitude": (_negate("z"), "altitude", "z looks up-positive (an altitude)"),
    # z and w flipped together differ from a right log only by the attitude terms of (R nu)_z: the
    # kinematics see it weakly (and not at all in level flight); the gravity checks always do
    "z and w": (_negate("z", "w"), "altitude_climb", "z and w look up-positive"),
    "ENU": (_enu, "enu", "East-North-Up"),
    "FLU body": (_negate("v", "w", "q", "r", "theta", "psi"), "flu", "forward-left-up"),
    "FLU velocities and rates": (_negate("v", "w", "q", "r"), "flu_body", "forward-left-up"),
    "earth-frame velocities": (_earth, "earth_velocity", "earth-frame (NED) velocities"),
    "x and y swapped": (lambda y: y.__setitem__((slice(None), [0, 1]), y[:, [1, 0]]) or y, "swap_xy", "x and y"),
}


@pytest.mark.parametrize("case", sorted(WRONG))
@pytest.mark.parametrize("tau", [0.0, 0.15])
def test_wrong_frames_are_refused_naming_the_mistake(case, tau):
    change, likely, words = WRONG[case]
    log = flight(tau=tau)
    y = log.y.copy()
    y[:, 5] = np.unwrap(y[:, 5])
    y = change(y)
    y[:, 5] = (y[:, 5] + math.pi) % (2 * math.pi) - math.pi
    with pytest.raises(FrameError) as err:
        refuse(_with(log, y))
    msg = str(err.value)
    assert "\n" not in msg and words in msg and f"--skip-check {err.value.check}" in msg, msg
    assert err.value.statistics["likely"] == likely
    if err.value.check.endswith("kinematics"):  # the correction fits 10 (z and w: 2) times better
        margin = 2 if case == "z and w" else 10
        assert err.value.statistics["residual_ratio"] < THRESHOLD / margin, err.value.statistics
    if case == "z and w":  # and the vehicle hovers in air with idle motors, always
        res = _stats(check_log(_with(log, y), settings=Refusals(skip=("position_kinematics",))))
        assert res["air_idle"].passed is False and abs(res["air_idle"].statistics["fall_g"]) < 0.05
        assert res["air_thrust"].statistics["ratio"] < 0.01 and res["water_thrust"].statistics["median_mg"] > 300


@pytest.mark.parametrize("factor,hint", [(3.281, "feet"), (100.0, "cm")])
def test_position_in_other_units_is_a_unit_scale(factor, hint):
    log = flight()
    y = log.y.copy()
    y[:, 0:3] *= factor
    with pytest.raises(KinematicsError, match=rf"unit scale \(x {factor:.4g}: {hint}\?\)") as err:
        refuse(_with(log, y), settings=Refusals(skip=("air_idle", "air_thrust", "water_thrust")))
    assert err.value.check == "position_kinematics"


def test_velocities_in_cm_per_s_are_a_unit_scale():
    log = flight()
    y = log.y.copy()
    y[:, 6:9] *= 100.0
    with pytest.raises(KinematicsError, match=r"x 0.01: velocities in cm/s"):
        refuse(_with(log, y))


def test_motor_speeds_in_rpm_are_refused_by_the_thrust_balance():
    log = flight()
    cmd = log.cmd.copy()
    cmd[:, :4] *= 30 / math.pi
    with pytest.raises(GravityError, match="rpm") as err:
        refuse(_with(log, cmd=cmd))
    assert err.value.check == "air_thrust"
    assert abs(err.value.statistics["ratio"] - (30 / math.pi) ** 2) < 5  # 91 = (60 / 2 pi)^2


def _drop(duration=30.0, rate=100.0, scale=1.0, tau=0.0):
    """Standing on a deck (motors off) 0-5 s, hovering, then motors idle 10-11.5 s (a free fall),
    twice the weight 11.5-13 s (stopping), hovering: level, in air throughout."""
    t = np.arange(0.0, duration, 1 / rate)
    g = P["g"]
    a = np.where((t >= 10) & (t < 11.5), g, np.where((t >= 11.5) & (t < 13), -g, 0.0))
    w = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) / rate)])
    z = -60 + np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) / rate)])
    y = np.zeros((len(t), 12))
    y[:, 2], y[:, 8] = z, w
    hover = math.sqrt(P["m"] * g / (4 * P["K_0T"]))
    omega = np.where(t < 5, 0.0, np.where(a > 0, 0.0, np.where(a < 0, math.sqrt(2) * hover, hover)))
    noise = np.random.default_rng(3).standard_normal(y.shape)
    if tau > 0:
        a = math.exp(-1.0 / (rate * tau))
        for k in range(1, len(noise)):
            noise[k] = a * noise[k - 1] + math.sqrt(1 - a * a) * noise[k]
    y += noise * SIGMA * scale
    return FlightLog(t, y, np.column_stack([omega] * 4 + [np.full(len(t), math.pi / 2)]), {}, "drop")


@pytest.mark.parametrize("scale,tau", [(1.0, 0.0), (4.0, 0.15)])
def test_a_free_fall_with_idle_motors_passes_and_standing_on_a_deck_is_left_out(scale, tau):
    res = _stats(check_log(_drop(scale=scale, tau=tau)))
    assert res["air_idle"].passed, res["air_idle"].statistics
    assert res["air_idle"].statistics["fall_g"] > 0.6  # the threshold is 0.3 g; free fall is 1 g
    assert res["air_idle"].statistics["idle_s"] < 2.0  # the 5 s on the deck are not "idle in air"
    assert 0.8 < res["air_thrust"].statistics["ratio"] < 1.25


def test_falling_upward_with_idle_motors_is_refused():
    log = _drop()
    y = log.y.copy()
    y[:, 2] = -100 - y[:, 2]  # mirrored about z = -50 m: still in air, now accelerating up
    y[:, 8] = -y[:, 8]
    with pytest.raises(GravityError, match="falls upward") as err:
        refuse(_with(log, y))
    assert err.value.check == "air_idle" and err.value.statistics["fall_g"] < -0.6


def test_hovering_with_idle_motors_is_refused():
    log = _drop()
    cmd = log.cmd.copy()
    cmd[:, :4] = 0.0
    y = log.y.copy()
    y[:, 2], y[:, 8] = -60 + 0.3 * np.sin(0.5 * log.t), 0.15 * np.cos(0.5 * log.t)
    with pytest.raises(RefusedLogError, match="does not fall") as err:
        refuse(_with(log, y, cmd=cmd))
    assert err.value.check == "air_idle" and abs(err.value.statistics["fall_g"]) < 0.05


def test_skipping_checks():
    log = flight()
    y = log.y.copy()
    y[:, 2] = -y[:, 2]
    wrong = _with(log, y)
    with pytest.raises(FrameError) as err:
        refuse(wrong, settings=Refusals(skip=("position_kinematics",)))
    assert err.value.check != "position_kinematics"
    res = refuse(wrong, settings=Refusals(skip=CHECKS))
    assert all(r.passed is None and r.statistics == {"skipped": True} for r in res)
    assert parse_skip(["air_idle,air_thrust", "air_idle"]) == ("air_idle", "air_thrust")
    with pytest.raises(ValueError, match="unknown check 'gravity'; known: position_kinematics"):
        parse_skip(["gravity"])
