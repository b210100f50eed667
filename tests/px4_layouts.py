"""PX4 ULogs in the layouts of several firmware generations, written from a known flight.

Written for the tests, independently of the reader (``analysis/gap/log/px4.py``): the topics and
fields of each generation are listed here as PX4's message definitions give them (trimmed to
what matters plus a few fields the reader must skip), and the conversions (quaternions, NED
velocities, PWM, rpm) are computed here with scipy's rotations, not the project's. Only the
byte-level writer (``analysis.gap.log.ulogwrite``) is shared, and pyulog reads the result.

Generations:

* ``v1.8``: no ``vehicle_angular_velocity``, rates in ``vehicle_attitude.rollspeed..`` and the
  gyro in ``sensor_combined.gyro_rad`` with the bias in ``sensor_bias.gyro_x_bias..``; motors
  and the tilt servo on ``actuator_outputs`` (PWM, ``PWM_MIN``/``PWM_MAX`` global, the
  per-channel ``PWM_MAIN_MINn`` at -1 = unset); variances in ``estimator_status.covariances``;
* ``v1.12``: ``vehicle_angular_velocity``; ``actuator_outputs`` with ``PWM_MAIN_MIN``/``MAX``
  and one per-channel override; ``estimator_states`` (24 states); ``estimator_sensor_bias``;
* ``v1.14``: ``actuator_motors``, ``actuator_servos`` (and ``actuator_outputs`` with
  ``PWM_MAIN_FUNCn``); ``estimator_states`` (24 states);
* ``v1.15``: as v1.14 with the 25-state EKF (``states[25]``, rotation-error covariances).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from analysis.gap.log.ulogwrite import ULogWriter

GENERATIONS = ("v1.8", "v1.12", "v1.14", "v1.15")
#: A gyro bias (rad/s) the raw gyro of the older layouts carries, and the estimator reports.
GYRO_BIAS = np.array([0.02, -0.015, 0.01])
#: Covariance diagonals written (position m^2, velocity (m/s)^2, attitude) and the gyro noise.
VAR_POS = (4e-4, 9e-4, 2.5e-5)
VAR_VEL = (1e-4, 4e-4, 2.25e-4)
VAR_QUAT = (1e-7, 4e-6, 9e-6, 1.6e-5)
VAR_ROT = (4e-6, 9e-6, 2.5e-5)
GYR_NOISE = 0.015


def quaternions(euler: np.ndarray) -> np.ndarray:
    """Hamilton ``[w x y z]`` body FRD -> NED of ZYX Euler angles (scipy's rotations)."""
    xyzw = Rotation.from_euler("ZYX", euler[:, ::-1]).as_quat()
    return np.column_stack([xyzw[:, 3], xyzw[:, :3]])


def ned_velocity(euler: np.ndarray, v_body: np.ndarray) -> np.ndarray:
    # a copy: scipy's rotations refuse a read-only buffer (a FlightLog's arrays are read-only)
    return Rotation.from_euler("ZYX", euler[:, ::-1]).apply(np.array(v_body))


def pwm_of(u, lo, hi):
    """PWM (us, rounded as PX4's outputs are) of a normalised command in [0, 1]."""
    return np.round(lo + np.clip(u, 0.0, 1.0) * (hi - lo))


def write_px4(log, path, generation: str, *, tilt_channel: int = 5, omega_scale: float = 2500.0,
              lag_us: int = 2000, pwm: tuple = (1075.0, 1950.0), drop=(), params=None, covariances=True,
              outputs_from: int = 0) -> None:
    """Write ``log`` (a FlightLog) as a ULog of ``generation``.

    Parameters
    ----------
    tilt_channel : int
        MAIN channel of the tilt servo where the generation logs it on ``actuator_outputs``.
    lag_us : int
        The outputs' timestamps follow the attitude's by this much (PX4 publishes them after
        the estimate they follow from).
    pwm : (float, float)
        The PWM range of the outputs (``PWM_MIN``/``PWM_MAX`` or their successors).
    drop : sequence of str
        Topics to leave out.
    params : dict, optional
        Extra parameters.
    covariances : bool
        Write the estimator's covariances (else only ``eph epv evh evv``).
    outputs_from : int
        The actuator topics start at this sample (as when the logger starts before arming).
    """
    if generation not in GENERATIONS:
        raise ValueError(generation)
    n = len(log.t)
    t_us = np.round((log.t - log.t[0]) * 1e6).astype(np.int64) + 5_000_000
    t_out = t_us + lag_us
    eul = log.y[:, 3:6]
    q = quaternions(eul)
    v_ned = ned_velocity(eul, log.y[:, 6:9])
    rates = log.y[:, 9:12]
    u = log.cmd[:, :4] / omega_scale
    c_tilt = log.cmd[:, 4] / (math.pi / 2)
    w = ULogWriter()
    T = ("uint64_t", "timestamp")
    old = generation == "v1.8"
    new = generation in ("v1.14", "v1.15")
    topics = {}
    # attitude
    att = [T] + ([("float", "rollspeed"), ("float", "pitchspeed"), ("float", "yawspeed")] if old else []) + [
        ("float[4]", "q"), ("float[4]", "delta_q_reset"), ("uint8_t", "quat_reset_counter")]
    topics["vehicle_attitude"] = (att, t_us, {"q": q, **({"rollspeed": rates[:, 0], "pitchspeed": rates[:, 1],
                                                          "yawspeed": rates[:, 2]} if old else {})})
    lp = [T, ("bool", "xy_valid"), ("bool", "z_valid"), ("float", "x"), ("float", "y"), ("float", "z"),
          ("float", "vx"), ("float", "vy"), ("float", "vz"), ("float", "eph"), ("float", "epv"), ("float", "evh"),
          ("float", "evv")]
    topics["vehicle_local_position"] = (lp, t_us, {
        "x": log.y[:, 0], "y": log.y[:, 1], "z": log.y[:, 2], "vx": v_ned[:, 0], "vy": v_ned[:, 1],
        "vz": v_ned[:, 2], "eph": np.full(n, 0.03), "epv": np.full(n, 0.05), "evh": np.full(n, 0.02),
        "evv": np.full(n, 0.015)})
    # rates and gyro
    sc = [T, ("float[3]", "gyro_rad"), ("uint32_t", "gyro_integral_dt"), ("int32_t", "accelerometer_timestamp_relative"),
          ("float[3]", "accelerometer_m_s2")]
    topics["sensor_combined"] = (sc, t_us, {"gyro_rad": rates + GYRO_BIAS, "gyro_integral_dt": np.full(n, 4000)})
    if old:
        topics["sensor_bias"] = ([T, ("float", "accel_x_bias"), ("float", "accel_y_bias"), ("float", "accel_z_bias"),
                                  ("float", "gyro_x_bias"), ("float", "gyro_y_bias"), ("float", "gyro_z_bias")],
                                 t_us[::50], {f"gyro_{a}_bias": np.full(len(t_us[::50]), GYRO_BIAS[i])
                                              for i, a in enumerate("xyz")})
    else:
        topics["vehicle_angular_velocity"] = ([T, ("uint64_t", "timestamp_sample"), ("float[3]", "xyz")], t_us,
                                              {"xyz": rates})
        topics["estimator_sensor_bias"] = ([T, ("uint32_t", "gyro_device_id"), ("float[3]", "gyro_bias"),
                                            ("float", "gyro_bias_limit")], t_us[::50],
                                           {"gyro_bias": np.tile(GYRO_BIAS, (len(t_us[::50]), 1))})
    # actuators
    lo, hi = pwm
    out = np.zeros((n, 16))
    out[:, :4] = pwm_of(u, lo, hi)
    p = dict(params or {})
    if old:
        p.update({"PWM_MIN": int(lo), "PWM_MAX": int(hi), **{f"PWM_MAIN_MIN{i}": -1 for i in range(1, 9)},
                  **{f"PWM_MAIN_MAX{i}": -1 for i in range(1, 9)}})
        out[:, tilt_channel - 1] = np.round(lo + (c_tilt + 1) / 2 * (hi - lo))
    elif generation == "v1.12":
        # channel 4 has its own range; the others the global one
        p.update({"PWM_MAIN_MIN": int(lo), "PWM_MAIN_MAX": int(hi), "PWM_MAIN_MIN4": 1000, "PWM_MAIN_MAX4": 2000,
                  **{f"PWM_MAIN_MIN{i}": -1 for i in (1, 2, 3, 5, 6, 7, 8)}})
        out[:, 3] = pwm_of(u[:, 3], 1000, 2000)
        out[:, tilt_channel - 1] = np.round(lo + (c_tilt + 1) / 2 * (hi - lo))
    else:
        # motors on MAIN 5..8 in the order 3 4 1 2, the servo on MAIN 1 (PWM_MAIN_FUNCn)
        order = {5: 3, 6: 4, 7: 1, 8: 2}
        out[:] = 0
        for ch, k in order.items():
            p[f"PWM_MAIN_FUNC{ch}"] = 100 + k
            p[f"PWM_MAIN_MIN{ch}"], p[f"PWM_MAIN_MAX{ch}"] = int(lo), int(hi)
            out[:, ch - 1] = pwm_of(u[:, k - 1], lo, hi)
        p["PWM_MAIN_FUNC1"] = 201
        p["PWM_MAIN_MIN1"], p["PWM_MAIN_MAX1"] = int(lo), int(hi)
        out[:, 0] = np.round(lo + (c_tilt + 1) / 2 * (hi - lo))
        topics["actuator_motors"] = ([T, ("uint64_t", "timestamp_sample"), ("uint16_t", "reversible_flags"),
                                      ("float[12]", "control")], t_out, {"control": np.column_stack(
                                          [u, np.full((n, 8), np.nan)])})
        topics["actuator_servos"] = ([T, ("uint64_t", "timestamp_sample"), ("float[8]", "control")], t_out,
                                     {"control": np.column_stack([c_tilt, np.full((n, 7), np.nan)])})
    topics["actuator_outputs"] = ([T, ("uint32_t", "noutputs"), ("float[16]", "output")], t_out,
                                  {"noutputs": np.full(n, 8), "output": out})
    # ESC telemetry, when the log has measured speeds
    if "omega_meas1" in log.extra:
        rpm = {f"esc[{i}].esc_rpm": np.round(log.extra[f"omega_meas{i + 1}"] * 60 / (2 * math.pi)) for i in range(4)}
        w.add_format("esc_report", [T, ("int32_t", "esc_rpm"), ("float", "esc_voltage"), ("uint8_t", "esc_address")])
        topics["esc_status"] = ([T, ("uint16_t", "counter"), ("uint8_t", "esc_count"), ("esc_report[8]", "esc")],
                                t_us, {"esc_count": np.full(n, 4), **rpm})
    # the estimator
    if covariances:
        cov = np.zeros((n, 24))
        if generation == "v1.15":
            cov[:, 0:3], cov[:, 3:6], cov[:, 6:9] = VAR_ROT, VAR_VEL, VAR_POS
            states = 25
        else:
            cov[:, 0:4], cov[:, 4:7], cov[:, 7:10] = VAR_QUAT, VAR_VEL, VAR_POS
            states = 24
        if old:
            topics["estimator_status"] = ([T, ("float[24]", "states"), ("uint8_t", "n_states"), ("float[3]", "vibe"),
                                           ("float[24]", "covariances")], t_us[::10], {"covariances": cov[::10]})
        else:
            topics["estimator_states"] = ([T, ("uint64_t", "timestamp_sample"), (f"float[{states}]", "states"),
                                           ("uint8_t", "n_states"), ("float[24]", "covariances")], t_us[::10],
                                          {"covariances": cov[::10]})
    p["EKF2_GYR_NOISE"] = GYR_NOISE
    for name, (fields, ts, values) in topics.items():
        if name in drop:
            continue
        if name.startswith("actuator_") and outputs_from:
            ts = ts[outputs_from:]
            values = {k: np.asarray(v)[outputs_from:] for k, v in values.items()}
        w.add_format(name, fields)
        w.add_data(name, ts, values)
        if name == "actuator_outputs":  # a second instance (AUX), never the one read
            w.add_data(name, ts, {"noutputs": np.full(len(ts), 8), "output": np.full((len(ts), 16), 1500.0)},
                       multi_id=1)
    for k, v in p.items():
        w.add_parameter(k, v)
    w.write(path)
