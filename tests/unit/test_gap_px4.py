"""PX4 ULogs of older and newer firmware generations: mapped onto the CONTRACTS columns with the
documented fallbacks, every choice named; refused in one line naming what was looked for.

The ULogs are written by ``tests/px4_layouts.py`` from a known flight, with their own
conversions (scipy rotations, PWM, rpm), so the expected columns are the flight itself.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from analysis.cli import main
from analysis.gap.errors import ChannelError, NoSourceError
from analysis.gap.log.flightlog import SIGMA_COLUMNS, FlightLog
from analysis.gap.log.ulog import read_ulog
from analysis.gap.log.ulogwrite import ULogWriter
from model.parameters import Parameters
from px4_layouts import GENERATIONS, GYR_NOISE, GYRO_BIAS, VAR_POS, VAR_QUAT, VAR_ROT, VAR_VEL, write_px4

PWM = (1075.0, 1950.0)
#: resolution of a 1-us PWM step: motor speed (rad/s) and tilt (rad), and half of each
D_OMEGA = 2500.0 / (PWM[1] - PWM[0]) / 2 + 1e-6
D_BETA = math.pi / (PWM[1] - PWM[0]) / 2 + 1e-6


def _flight(n: int = 2001, dt: float = 0.01) -> FlightLog:
    """A known flight: smooth motions in every column, tilt and motors sweeping their ranges."""
    t = np.arange(n) * dt
    y = np.column_stack([
        np.sin(0.3 * t), 0.5 * np.cos(0.2 * t), -1.0 + 0.8 * np.sin(0.4 * t),
        0.2 * np.sin(1.1 * t), 0.15 * np.cos(0.7 * t), (0.5 * t + 3.0) % (2 * math.pi) - math.pi,
        0.3 * np.cos(0.3 * t), -0.1 * np.sin(0.2 * t), 0.32 * np.cos(0.4 * t),
        0.22 * np.cos(1.1 * t), -0.1 * np.sin(0.7 * t), 0.5 + 0.05 * np.sin(t),
    ])
    omega = np.column_stack([1200 + 600 * np.sin(0.5 * t + k) for k in range(4)])
    beta = 1.2 * np.sin(0.25 * t)
    meas = {f"omega_meas{k + 1}": omega[:, k] - 5.0 for k in range(4)}
    return FlightLog(t, y, np.column_stack([omega, beta]), meas, "known")


@pytest.fixture(scope="module")
def flight():
    return _flight()


def _write(tmp_path, flight, generation, name=None, **kw):
    path = tmp_path / (name or f"{generation}.ulg")
    write_px4(flight, path, generation, pwm=PWM, **kw)
    return path


def _sources(log) -> dict:
    return {m["columns"]: (m["source"], m["conversion"]) for m in log.meta["mapping"]}


EXPECTED = {  # generation -> (rates source, motors source, tilt source) named in the mapping
    "v1.8": ("sensor_combined.gyro_rad[0..2]", "actuator_outputs.output[0,1,2,3]", "actuator_outputs.output[4]"),
    "v1.12": ("vehicle_angular_velocity.xyz[0..2]", "actuator_outputs.output[0,1,2,3]", "actuator_outputs.output[4]"),
    "v1.14": ("vehicle_angular_velocity.xyz[0..2]", "actuator_motors.control[0..3]", "actuator_servos.control[0]"),
    "v1.15": ("vehicle_angular_velocity.xyz[0..2]", "actuator_motors.control[0..3]", "actuator_servos.control[0]"),
}


@pytest.mark.parametrize("generation", GENERATIONS)
def test_each_generation_maps_onto_the_flight(tmp_path, flight, generation):
    pwm_outputs = generation in ("v1.8", "v1.12")
    log = read_ulog(_write(tmp_path, flight, generation), tilt_channel=5 if pwm_outputs else None)
    assert np.allclose(log.t, flight.t, atol=1e-9, rtol=0)
    # states in float32 (the older generations' rates come from the raw gyro minus the bias)
    assert np.abs(log.y - flight.y).max() < 2e-6 * 10
    d_omega, d_beta = (D_OMEGA, D_BETA) if pwm_outputs else (2e-4, 1e-6)
    assert np.abs(log.cmd[:, :4] - flight.cmd[:, :4]).max() <= d_omega
    assert np.abs(log.cmd[:, 4] - flight.cmd[:, 4]).max() <= d_beta
    meas = np.column_stack([log.extra[f"omega_meas{k}"] for k in range(1, 5)])
    assert np.abs(meas - flight.cmd[:, :4] + 5.0).max() <= 0.5 * 2 * math.pi / 60 + 1e-6  # rpm rounded
    src = _sources(log)
    rates, motors, tilt = EXPECTED[generation]
    assert src["p q r"][0] == rates and src["omega1..4"][0] == motors and src["beta"][0].startswith(tilt)
    if generation == "v1.8":
        assert "sensor_bias.gyro_x/y/z_bias" in src["p q r"][1] and "PWM_MIN/PWM_MAX" in src["omega1..4"][1]
    if generation == "v1.12":  # channel 4 has its own range, the others the global one
        assert "MAIN 4: 1000..2000 us (PWM_MAIN_MIN4/PWM_MAIN_MAX4)" in src["omega1..4"][1]
        assert "MAIN 1: 1075..1950 us (PWM_MAIN_MIN/PWM_MAIN_MAX)" in src["omega1..4"][1]
    assert set(SIGMA_COLUMNS) <= set(log.extra)


def test_rates_fall_back_to_the_gyro_minus_the_estimators_bias(tmp_path, flight):
    log = read_ulog(_write(tmp_path, flight, "v1.12", drop=("vehicle_angular_velocity",)), tilt_channel=5)
    src = _sources(log)["p q r"]
    assert src[0] == "sensor_combined.gyro_rad[0..2]" and "estimator_sensor_bias.gyro_bias[0..2]" in src[1]
    assert np.abs(log.y[:, 9:12] - flight.y[:, 9:12]).max() < 1e-6
    # without the bias the rates are the raw gyro, and the mapping says so
    raw = read_ulog(_write(tmp_path, flight, "v1.12", "nobias.ulg", drop=("vehicle_angular_velocity",
                                                                         "estimator_sensor_bias")), tilt_channel=5)
    assert "not bias-corrected" in _sources(raw)["p q r"][1]
    assert np.allclose(raw.y[:, 9:12] - flight.y[:, 9:12], GYRO_BIAS, atol=1e-6)
    # no gyro at all (v1.8): the estimator's rates in vehicle_attitude
    att = read_ulog(_write(tmp_path, flight, "v1.8", "att.ulg", drop=("sensor_combined",)), tilt_channel=5)
    assert _sources(att)["p q r"][0] == "vehicle_attitude.rollspeed pitchspeed yawspeed"
    assert np.abs(att.y[:, 9:12] - flight.y[:, 9:12]).max() < 1e-6


def test_pwm_motors_found_by_their_output_functions(tmp_path, flight):
    # v1.14 without the allocator's topics: motors 1..4 on MAIN 7 8 5 6 (PWM_MAIN_FUNCn), the servo on MAIN 1
    path = _write(tmp_path, flight, "v1.14", drop=("actuator_motors", "actuator_servos"))
    log = read_ulog(path, tilt_channel=1)
    src = _sources(log)
    assert src["omega1..4"][0] == "actuator_outputs.output[6,7,4,5]" and "PWM_MAIN_FUNCn" in src["omega1..4"][1]
    assert np.abs(log.cmd[:, :4] - flight.cmd[:, :4]).max() <= D_OMEGA
    assert np.abs(log.cmd[:, 4] - flight.cmd[:, 4]).max() <= D_BETA
    with pytest.raises(ChannelError, match="--tilt-channel 7 is the channel of motor 1"):
        read_ulog(path, tilt_channel=7)


@pytest.mark.parametrize("lag_us", [0, 2000, 4900])
def test_each_row_takes_the_command_in_force_over_its_interval(tmp_path, flight, lag_us):
    """PX4 publishes the outputs after the estimate they follow from: a row's command is the one
    in force at the middle of its interval, not the one before the row's timestamp."""
    log = read_ulog(_write(tmp_path, flight, "v1.14", lag_us=lag_us))
    assert np.abs(log.cmd[:, :4] - flight.cmd[:, :4]).max() < 2e-4


def test_rows_without_every_source_are_cut_and_the_mapping_says_so(tmp_path, flight):
    log = read_ulog(_write(tmp_path, flight, "v1.14", outputs_from=150))
    assert len(log) == len(flight) - 150
    assert np.allclose(log.y, flight.y[150:], atol=2e-5)
    assert np.abs(log.cmd[:, :4] - flight.cmd[150:, :4]).max() < 2e-4
    assert "1.500..20.000 s after the first attitude sample" in _sources(log)["t"][1]


def test_a_fixed_tilt_and_disarmed_motors(tmp_path, flight):
    log = read_ulog(_write(tmp_path, flight, "v1.8"), beta=0.3)
    assert np.all(log.cmd[:, 4] == 0.3) and _sources(log)["beta"] == ("--beta (given)", "fixed 0.3 rad")
    disarmed = FlightLog(flight.t, flight.y, flight.cmd.copy(), {}, "x")
    path = _write(tmp_path, disarmed, "v1.14", "nan.ulg")
    # actuator_motors with NaN (disarmed: motors stopped) for the first 40 samples
    from pyulog import ULog

    u = ULog(str(path))
    d = u.get_dataset("actuator_motors").data
    for k in range(4):
        d[f"control[{k}]"][:40] = np.nan
    u.write_ulog(str(tmp_path / "nan2.ulg"))
    log = read_ulog(tmp_path / "nan2.ulg")
    assert np.all(log.cmd[:39, :4] == 0.0) and np.abs(log.cmd[41:, :4] - flight.cmd[41:, :4]).max() < 2e-4
    assert "NaN (disarmed, motors stopped) -> 0 in 40 sample(s)" in _sources(log)["omega1..4"][1]


REFUSALS = {
    "no tilt": (dict(generation="v1.8"), {}, NoSourceError,
                "no source for beta: looked for actuator_servos.control[0], an actuator_outputs channel "
                "(--tilt-channel N), a fixed tilt (--beta VALUE)"),
    "no motors": (dict(generation="v1.14", drop=("actuator_motors", "actuator_outputs")), {}, NoSourceError,
                  "no source for omega1..4: looked for actuator_motors.control[0..3], actuator_outputs.output[]"),
    "no rates": (dict(generation="v1.12", drop=("vehicle_angular_velocity", "sensor_combined")),
                 {"tilt_channel": 5}, NoSourceError,
                 "no source for p q r: looked for vehicle_angular_velocity.xyz[0..2], sensor_combined.gyro_rad[0..2]"),
    "no position": (dict(generation="v1.14", drop=("vehicle_local_position",)), {}, NoSourceError,
                    "no source for x y z u v w: ULog topic 'vehicle_local_position' missing"),
    "channel too high": (dict(generation="v1.8"), {"tilt_channel": 17}, ChannelError,
                         "--tilt-channel 17: actuator_outputs has channels 1..16"),
    "channel zero": (dict(generation="v1.8"), {"tilt_channel": 0}, ChannelError,
                     "--tilt-channel must be a channel number 1, 2, ... but was 0"),
    "motor channel": (dict(generation="v1.8"), {"tilt_channel": 3}, ChannelError,
                      "--tilt-channel 3 is the channel of motor 3"),
    "unused channel": (dict(generation="v1.8"), {"tilt_channel": 9}, ChannelError,
                       "channel not in use (the log's actuator_outputs has noutputs = 8)"),
    "empty channel": (dict(generation="v1.8"), {"tilt_channel": 6}, ChannelError,
                      "actuator_outputs.output[5] holds no PWM values"),
    "both tilts": (dict(generation="v1.8"), {"tilt_channel": 5, "beta": 0.1}, ValueError,
                   "--beta and --tilt-channel both given"),
    "tilt in degrees": (dict(generation="v1.8"), {"beta": 30.0}, ValueError, "--beta must be a tilt in [-pi/2, pi/2]"),
}


@pytest.mark.parametrize("case", sorted(REFUSALS))
def test_refusals_name_what_was_looked_for_in_one_line(tmp_path, flight, case):
    layout, options, error, message = REFUSALS[case]
    layout = dict(layout)
    path = _write(tmp_path, flight, layout.pop("generation"), **layout)
    with pytest.raises(error) as info:
        read_ulog(path, **options)
    assert message in str(info.value) and "\n" not in str(info.value)


def _rot(flight):
    return Rotation.from_euler("ZYX", flight.y[:, 3:6][:, ::-1])


def test_estimator_variances_become_sigma_columns(tmp_path, flight):
    log = read_ulog(_write(tmp_path, flight, "v1.12"), tilt_channel=5)
    for i, c in enumerate(("sigma_x", "sigma_y", "sigma_z")):
        assert np.allclose(log.extra[c], math.sqrt(VAR_POS[i]), rtol=1e-5)
    # velocity: the NED variances rotated into the body frame, R^T diag(C) R
    R = _rot(flight).as_matrix()
    body = np.einsum("nji,j,nji->ni", R, np.array(VAR_VEL), R)
    for i, c in enumerate(("sigma_u", "sigma_v", "sigma_w")):
        assert np.allclose(log.extra[c], np.sqrt(body[:, i]), rtol=1e-4)
    # attitude: Monte Carlo of the quaternion variances through scipy's Euler angles at a few samples
    rng = np.random.default_rng(0)
    for k in (0, 700, 1500):
        q = Rotation.from_euler("ZYX", flight.y[k, 3:6][::-1]).as_quat()  # x y z w
        wxyz = np.array([q[3], q[0], q[1], q[2]])
        draws = wxyz + rng.standard_normal((40000, 4)) * np.sqrt(VAR_QUAT)
        eul = Rotation.from_quat(np.column_stack([draws[:, 1:], draws[:, 0]])).as_euler("ZYX")[:, ::-1]
        ref = (eul - flight.y[k, 3:6] + math.pi) % (2 * math.pi) - math.pi
        for i, c in enumerate(("sigma_phi", "sigma_theta", "sigma_psi")):
            assert log.extra[c][k] == pytest.approx(ref[:, i].std(), rel=0.03)
    assert np.all(log.extra["sigma_p"] == np.float32(GYR_NOISE))
    # the 25-state EKF: rotation-error variances
    new = read_ulog(_write(tmp_path, flight, "v1.15"))
    for i, c in enumerate(("sigma_phi", "sigma_theta", "sigma_psi")):
        assert np.allclose(new.extra[c], math.sqrt(VAR_ROT[i]), rtol=1e-5)
    assert np.allclose(new.extra["sigma_z"], math.sqrt(VAR_POS[2]), rtol=1e-5)
    # without covariances: the accuracies of vehicle_local_position
    acc = read_ulog(_write(tmp_path, flight, "v1.14", "acc.ulg", covariances=False))
    assert np.allclose(acc.extra["sigma_x"], 0.03 / math.sqrt(2), rtol=1e-6)
    assert np.allclose(acc.extra["sigma_z"], 0.05, rtol=1e-6)
    assert "sigma_phi" not in acc.extra and _sources(acc)["sigma_x sigma_y sigma_z"][0] == "vehicle_local_position.eph epv"


def test_convert_round_trip_prints_the_mapping_and_keeps_every_column(tmp_path, flight, capsys):
    path = _write(tmp_path, flight, "v1.8")
    out = tmp_path / "v18.csv"
    assert main(["convert", str(path), "--out", str(out), "--tilt-channel", "5", "--surface-z", "-0.25"]) == 0
    text = capsys.readouterr().out
    assert "p q r            <- sensor_combined.gyro_rad[0..2]" in text
    assert "beta             <- actuator_outputs.output[4] (MAIN 5, --tilt-channel)" in text
    assert "surface: z = -0.2500 m in the log's frame (given); z -> z - (-0.2500 m)" in text
    frame = pd.read_csv(out)
    direct = read_ulog(path, tilt_channel=5)
    assert list(frame.columns[:18]) == ["t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                                        "omega1", "omega2", "omega3", "omega4", "beta"]
    assert set(SIGMA_COLUMNS) | {f"omega_meas{k}" for k in range(1, 5)} <= set(frame.columns)
    assert np.allclose(frame["z"], direct.y[:, 2] + 0.25, atol=1e-8)
    assert np.allclose(frame["x"], direct.y[:, 0], atol=1e-8)
    assert np.allclose(frame[["omega1", "omega2", "omega3", "omega4", "beta"]], direct.cmd, atol=1e-6)
    assert np.allclose(frame["sigma_w"], direct.extra["sigma_w"], rtol=1e-7)


def test_convert_writes_a_log_that_will_not_diagnose_and_says_why(tmp_path, capsys):
    path = _write(tmp_path, _flight(n=150), "v1.14")
    out = tmp_path / "short.csv"
    assert main(["convert", str(path), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "warning: the surface was not estimated" in text and "too short" in text
    assert "warning: the CSV will not diagnose as it is" in text
    assert np.allclose(pd.read_csv(out)["z"], _flight(n=150).y[:, 2], atol=1e-6)  # z left in the estimator's frame


def test_options_for_ulogs_only_are_refused_on_a_csv(tmp_path, flight, capsys):
    from analysis.gap.log.csvlog import write_csv

    csv = tmp_path / "f.csv"
    write_csv(flight, csv)
    assert main(["diagnose", str(csv), "--tilt-channel", "5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--tilt-channel applies to PX4 ULog files only" in err
    assert main(["convert", str(csv), "--out", str(tmp_path / "x.csv")]) == 2
    assert "alioth convert reads PX4 ULog files" in capsys.readouterr().err
    assert main(["diagnose", str(_write(tmp_path, flight, "v1.8"))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no source for beta: looked for actuator_servos.control[0]" in err


def test_the_writer_refuses_unknown_types_and_undefined_topics(tmp_path):
    w = ULogWriter()
    with pytest.raises(ValueError, match="unknown type 'float128'"):
        w.add_format("x", [("uint64_t", "timestamp"), ("float128", "a")])
    with pytest.raises(ValueError, match="has no format"):
        w.add_data("y", [1, 2], {})
