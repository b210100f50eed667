"""PX4 ULog topics -> the flight-log columns of CONTRACTS, across PX4 generations.

Each group of columns has sources tried in a fixed order; the first the log has is used, and
every choice is recorded as a :class:`MapEntry` (topic.field -> columns, conversion), kept in
``FlightLog.meta["mapping"]`` and printed by ``alioth convert``. A log with no usable source
for a group is refused with one line listing what was looked for (:class:`NoSourceError`).

=====================  ==============================================================  =============
columns                sources, in order                                               conversion
=====================  ==============================================================  =============
``t``                  ``vehicle_attitude.timestamp``, where every source has data      us -> s
``phi theta psi``      ``vehicle_attitude.q[0..3]``                                     -> ZYX Euler
``x y z``, ``u v w``   ``vehicle_local_position.x y z vx vy vz``                        NED; R^T v
``p q r``              1. ``vehicle_angular_velocity.xyz[0..2]``                        rad/s
                       2. ``sensor_combined.gyro_rad[0..2]`` (``gyro_rad_s`` before      minus the
                          v1.7) minus ``estimator_sensor_bias.gyro_bias[0..2]``, else      estimator's
                          ``sensor_bias.gyro_bias[0..2]`` or ``gyro_x/y/z_bias``          bias
                       3. ``vehicle_attitude.rollspeed pitchspeed yawspeed``
``omega1..4``          1. ``actuator_motors.control[0..3]`` (NaN: disarmed -> 0)        x omega_scale
                       2. ``actuator_outputs.output[]`` (PWM, us) of the motor           (pwm - min) /
                          channels: ``PWM_MAIN_FUNCn`` = 101..104 where the log has        (max - min)
                          them, else MAIN 1..4                                            x omega_scale
``beta``               1. ``--beta VALUE`` or ``--tilt-channel N`` (an option wins)
                       2. ``actuator_servos.control[0]``                                x pi/2
                       (channel N: ``actuator_outputs.output[N-1]``, PWM -> [-1, 1] x pi/2)
``omega_meas1..4``     ``esc_status.esc[0..3].esc_rpm`` (optional)                      x 2 pi / 60
``sigma_*``            the estimator's variances (:mod:`analysis.gap.log.px4var`)
=====================  ==============================================================  =============

PWM ranges per channel ``n``: ``PWM_MAIN_MINn``/``PWM_MAIN_MAXn`` (v1.13 on; before: -1 or
absent for unset), else ``PWM_MAIN_MIN``/``PWM_MAIN_MAX`` (v1.12), else ``PWM_MIN``/``PWM_MAX``
(v1.11 and older), else PX4's defaults 1000/2000 us; the mapping says which. Commands are
zero-order held, each row taking the command in force at the middle of its interval (PX4
publishes its outputs just after the estimate they follow from); states are linearly
interpolated onto the kept ``vehicle_attitude`` samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ChannelError, NoSourceError
from .flightlog import FlightLog
from .px4var import estimator_sigmas
from .quat import euler_of_quat, rot_of_quat

__all__ = ["OMEGA_SCALE", "PWM_DEFAULT", "READ_TOPICS", "Options", "MapEntry", "Topics", "build_log"]

#: Motor speed (rad/s) of a full motor command (``control`` 1, or the PWM maximum).
OMEGA_SCALE = 2500.0
#: PX4's default PWM range (us) where the log has no PWM parameters.
PWM_DEFAULT = (1000.0, 2000.0)
#: Every topic the mapping may use (for pyulog's filter).
READ_TOPICS = ("vehicle_attitude", "vehicle_local_position", "vehicle_angular_velocity", "sensor_combined",
               "estimator_sensor_bias", "sensor_bias", "actuator_motors", "actuator_outputs", "actuator_servos",
               "esc_status", "estimator_states", "estimator_status")
Q_FIELDS = tuple(f"q[{i}]" for i in range(4))
LP_FIELDS = ("x", "y", "z", "vx", "vy", "vz")


@dataclass(frozen=True)
class Options:
    """Choices the log cannot make itself.

    Attributes
    ----------
    omega_scale : float
        Motor speed (rad/s) of a full motor command.
    beta : float or None
        A fixed tilt (rad) for a log without a tilt signal.
    tilt_channel : int or None
        The ``actuator_outputs`` channel (1-based, PX4's MAIN numbering) carrying the tilt servo.
    """

    omega_scale: float = OMEGA_SCALE
    beta: float | None = None
    tilt_channel: int | None = None


@dataclass(frozen=True)
class MapEntry:
    """One line of the mapping: which topic fields became which columns, and how."""

    columns: str
    source: str
    conversion: str

    def to_json(self) -> dict:
        return {"columns": self.columns, "source": self.source, "conversion": self.conversion}

    def line(self) -> str:
        return f"{self.columns:<16} <- {self.source}: {self.conversion}"


@dataclass
class Topics:
    """What a ULog holds: each topic's fields (instance 0), ``actuator_outputs`` by instance, the
    initial parameters."""

    data: dict
    outputs: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    source: str = "ULog"

    def has(self, topic: str, *fields: str) -> bool:
        return topic in self.data and all(f in self.data[topic] for f in fields)

    def times(self, topic: str) -> np.ndarray:
        return self.data[topic]["timestamp"].astype(np.int64)

    def columns(self, topic: str, fields) -> np.ndarray:
        return np.column_stack([self.data[topic][f].astype(float) for f in fields])


@dataclass
class _Signal:
    """Values (N, k) at times (us), held or interpolated onto the log's time base."""

    times: np.ndarray | None
    values: np.ndarray
    hold: bool
    entry: MapEntry

    def at(self, t_us: np.ndarray) -> np.ndarray:
        if self.times is None:  # a constant
            return np.broadcast_to(self.values, (len(t_us), self.values.shape[-1])).copy()
        tt = self.times.astype(float)
        if self.hold:
            i = np.clip(np.searchsorted(self.times, t_us, side="right") - 1, 0, len(self.times) - 1)
            return self.values[i]
        return np.column_stack([np.interp(t_us.astype(float), tt, v) for v in self.values.T])


def _param(tp: Topics, *names: str):
    """The first of ``names`` set in the log (a per-channel PWM value of -1 means unset)."""
    for n in names:
        v = tp.params.get(n)
        if v is not None and v >= 0:
            return n, float(v)
    return None, None


def _pwm_range(tp: Topics, n: int) -> tuple[float, float, str]:
    lo_name, lo = _param(tp, f"PWM_MAIN_MIN{n}", "PWM_MAIN_MIN", "PWM_MIN")
    hi_name, hi = _param(tp, f"PWM_MAIN_MAX{n}", "PWM_MAIN_MAX", "PWM_MAX")
    lo = PWM_DEFAULT[0] if lo is None else lo
    hi = PWM_DEFAULT[1] if hi is None else hi
    if hi <= lo:
        raise ChannelError(f"{tp.source}: output channel {n}: PWM maximum {hi:g} us is not above the minimum "
                           f"{lo:g} us ({lo_name or 'default'}, {hi_name or 'default'})")
    where = f"{lo_name or 'PX4 default'}/{hi_name or 'PX4 default'}"
    return lo, hi, f"{lo:g}..{hi:g} us ({where})"


def _rates(tp: Topics) -> _Signal:
    if tp.has("vehicle_angular_velocity", "xyz[0]", "xyz[1]", "xyz[2]"):
        return _Signal(tp.times("vehicle_angular_velocity"),
                       tp.columns("vehicle_angular_velocity", [f"xyz[{i}]" for i in range(3)]), False,
                       MapEntry("p q r", "vehicle_angular_velocity.xyz[0..2]", "body FRD rad/s, linear interpolation"))
    for gyro in ("gyro_rad", "gyro_rad_s"):
        fields = [f"{gyro}[{i}]" for i in range(3)]
        if tp.has("sensor_combined", *fields):
            tg = tp.times("sensor_combined")
            g = tp.columns("sensor_combined", fields)
            bias, name = _gyro_bias(tp)
            if bias is None:
                conv = "body FRD rad/s; the log has no estimator gyro bias: not bias-corrected"
            else:
                g = g - bias.at(tg)
                conv = f"body FRD rad/s minus the estimator's bias {name} (held)"
            return _Signal(tg, g, False, MapEntry("p q r", f"sensor_combined.{gyro}[0..2]", conv + ", linear interpolation"))
    att = ("rollspeed", "pitchspeed", "yawspeed")
    if tp.has("vehicle_attitude", *att):
        return _Signal(tp.times("vehicle_attitude"), tp.columns("vehicle_attitude", att), False,
                       MapEntry("p q r", "vehicle_attitude.rollspeed pitchspeed yawspeed",
                                "body FRD rad/s (bias-corrected by the estimator)"))
    raise NoSourceError(
        f"{tp.source}: no source for p q r: looked for vehicle_angular_velocity.xyz[0..2], "
        f"sensor_combined.gyro_rad[0..2] (or gyro_rad_s), vehicle_attitude.rollspeed/pitchspeed/yawspeed")


def _gyro_bias(tp: Topics):
    for topic, fields in (("estimator_sensor_bias", [f"gyro_bias[{i}]" for i in range(3)]),
                          ("sensor_bias", [f"gyro_bias[{i}]" for i in range(3)]),
                          ("sensor_bias", ["gyro_x_bias", "gyro_y_bias", "gyro_z_bias"])):
        if tp.has(topic, *fields):
            name = f"{topic}.{fields[0][:-3]}[0..2]" if "[" in fields[0] else f"{topic}.gyro_x/y/z_bias"
            return _Signal(tp.times(topic), tp.columns(topic, fields), True, MapEntry("", name, "")), name
    return None, None


def _motor_channels(tp: Topics) -> tuple[list[int], str]:
    """The MAIN channels (1-based) of motors 1..4: from ``PWM_MAIN_FUNCn`` (v1.13 on), else 1..4."""
    funcs = {n: tp.params.get(f"PWM_MAIN_FUNC{n}") for n in range(1, 17)}
    funcs = {n: int(v) for n, v in funcs.items() if v is not None}
    if not funcs:
        return [1, 2, 3, 4], "MAIN 1..4 (no PWM_MAIN_FUNCn in the log)"
    chans = []
    for k in range(1, 5):
        hit = [n for n, f in funcs.items() if f == 100 + k]
        if not hit:
            raise NoSourceError(f"{tp.source}: no output channel for motor {k}: no PWM_MAIN_FUNCn = {100 + k} "
                                f"(Motor {k}) in the log's parameters")
        chans.append(hit[0])
    return chans, "from PWM_MAIN_FUNCn = 101..104"


def _outputs_field(n: int) -> str:
    return f"output[{n - 1}]"


def _motors(tp: Topics, opt: Options) -> tuple[_Signal, list[int]]:
    scale = float(opt.omega_scale)
    if not math.isfinite(scale) or scale <= 0:
        raise ValueError(f"--omega-scale must be a positive number of rad/s but was {opt.omega_scale!r}")
    fields = [f"control[{i}]" for i in range(4)]
    if tp.has("actuator_motors", *fields):
        c = tp.columns("actuator_motors", fields)
        nan = int(np.isnan(c).any(axis=1).sum())
        c = np.where(np.isnan(c), 0.0, c)
        conv = f"normalised thrust command x {scale:g} rad/s, held"
        if nan:
            conv += f"; NaN (disarmed, motors stopped) -> 0 in {nan} sample(s)"
        return _Signal(tp.times("actuator_motors"), c * scale, True,
                       MapEntry("omega1..4", "actuator_motors.control[0..3]", conv)), []
    out = tp.outputs.get(0)
    chans, how = _motor_channels(tp)
    if out is not None and all(_outputs_field(n) in out for n in chans):
        cols, ranges = [], []
        for n in chans:
            lo, hi, text = _pwm_range(tp, n)
            cols.append(np.clip((out[_outputs_field(n)].astype(float) - lo) / (hi - lo), 0.0, 1.0))
            ranges.append(f"MAIN {n}: {text}")
        conv = (f"PWM -> (pwm - min) / (max - min) clipped to [0, 1], x {scale:g} rad/s, held; channels {how}; "
                + "; ".join(ranges))
        src = "actuator_outputs.output[" + ",".join(str(n - 1) for n in chans) + "]"
        return _Signal(out["timestamp"].astype(np.int64), np.column_stack(cols) * scale, True,
                       MapEntry("omega1..4", src, conv)), chans
    raise NoSourceError(f"{tp.source}: no source for omega1..4: looked for actuator_motors.control[0..3], "
                        f"actuator_outputs.output[] (PWM) of the motor channels ({how})")


def _tilt(tp: Topics, opt: Options, motor_channels: list[int]) -> _Signal:
    if opt.beta is not None and opt.tilt_channel is not None:
        raise ValueError("--beta and --tilt-channel both given: give one (a fixed tilt or the servo's channel)")
    if opt.beta is not None:
        b = float(opt.beta)
        if not math.isfinite(b) or abs(b) > math.pi / 2 + 1e-9:
            raise ValueError(f"--beta must be a tilt in [-pi/2, pi/2] rad but was {opt.beta!r}")
        return _Signal(None, np.array([b]), True, MapEntry("beta", "--beta (given)", f"fixed {b:.6g} rad"))
    if opt.tilt_channel is not None:
        return _tilt_channel(tp, opt.tilt_channel, motor_channels)
    if tp.has("actuator_servos", "control[0]"):
        c = tp.data["actuator_servos"]["control[0]"].astype(float)
        good = np.isfinite(c)
        if not good.any():
            raise NoSourceError(f"{tp.source}: actuator_servos.control[0] is NaN throughout: no tilt signal; "
                                f"give --tilt-channel N or --beta VALUE")
        nan = int((~good).sum())
        idx = np.maximum.accumulate(np.where(good, np.arange(len(c)), 0))
        first = int(np.argmax(good))
        c = np.where(np.arange(len(c)) < first, c[first], c[idx])
        conv = "x pi/2 rad, held"
        if nan:
            conv += f"; NaN (disarmed) -> the last value in {nan} sample(s)"
        return _Signal(tp.times("actuator_servos"), c[:, None] * (math.pi / 2), True,
                       MapEntry("beta", "actuator_servos.control[0]", conv))
    raise NoSourceError(f"{tp.source}: no source for beta: looked for actuator_servos.control[0], an "
                        f"actuator_outputs channel (--tilt-channel N), a fixed tilt (--beta VALUE)")


def _tilt_channel(tp: Topics, n, motor_channels: list[int]) -> _Signal:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ChannelError(f"--tilt-channel must be a channel number 1, 2, ... but was {n!r}")
    out = tp.outputs.get(0)
    if out is None:
        raise ChannelError(f"{tp.source}: --tilt-channel {n}: the log has no actuator_outputs topic")
    width = sum(1 for k in out if k.startswith("output["))
    if _outputs_field(n) not in out:
        raise ChannelError(f"{tp.source}: --tilt-channel {n}: actuator_outputs has channels 1..{width}")
    if "noutputs" in out and int(np.max(out["noutputs"])) < n:
        raise ChannelError(f"{tp.source}: --tilt-channel {n}: channel not in use (the log's actuator_outputs has "
                           f"noutputs = {int(np.max(out['noutputs']))})")
    if n in motor_channels:
        raise ChannelError(f"{tp.source}: --tilt-channel {n} is the channel of motor {motor_channels.index(n) + 1}")
    pwm = out[_outputs_field(n)].astype(float)
    if not (np.isfinite(pwm) & (pwm > 0)).any():
        raise ChannelError(f"{tp.source}: --tilt-channel {n}: actuator_outputs.output[{n - 1}] holds no PWM values "
                           f"(all zero or NaN)")
    lo, hi, text = _pwm_range(tp, n)
    c = np.clip(2.0 * (pwm - lo) / (hi - lo) - 1.0, -1.0, 1.0)
    return _Signal(out["timestamp"].astype(np.int64), c[:, None] * (math.pi / 2), True,
                   MapEntry("beta", f"actuator_outputs.output[{n - 1}] (MAIN {n}, --tilt-channel)",
                            f"PWM {text} -> [-1, 1] x pi/2 rad, held"))


def _esc(tp: Topics) -> tuple[dict, list]:
    if "esc_status" not in tp.data:
        return {}, []
    es = tp.data["esc_status"]
    count = int(np.max(es["esc_count"])) if "esc_count" in es else 4
    keys = [f"esc[{i}].esc_rpm" for i in range(min(4, count)) if f"esc[{i}].esc_rpm" in es]
    if not keys or not any(np.any(es[k] != 0) for k in keys):
        return {}, []
    sig = _Signal(tp.times("esc_status"), tp.columns("esc_status", keys) * (2 * math.pi / 60), True, None)
    cols = {f"omega_meas{i + 1}": k for i, k in enumerate(keys)}
    return {"signal": sig, "columns": list(cols)}, [
        MapEntry(" ".join(cols), f"esc_status.esc[0..{len(keys) - 1}].esc_rpm", "rpm x 2 pi / 60 rad/s, held")]


def _require(tp: Topics, topic: str, fields, needed: str) -> None:
    if topic not in tp.data:
        raise NoSourceError(f"{tp.source}: no source for {needed}: ULog topic {topic!r} missing")
    missing = [f for f in fields if f not in tp.data[topic]]
    if missing:
        raise NoSourceError(f"{tp.source}: no source for {needed}: {topic} has no field(s) {', '.join(missing)}")


def build_log(tp: Topics, opt: Options | None = None) -> FlightLog:
    """The flight log of a ULog's topics (see the module docstring).

    Raises
    ------
    NoSourceError
        A group of columns has no source in the log (what was looked for is listed).
    ChannelError
        ``--tilt-channel`` names a channel the log does not have or that holds no signal.
    """
    opt = opt or Options()
    _require(tp, "vehicle_attitude", Q_FIELDS, "t, phi theta psi")
    _require(tp, "vehicle_local_position", LP_FIELDS, "x y z u v w")
    rates = _rates(tp)
    motors, chans = _motors(tp, opt)
    tilt = _tilt(tp, opt, chans)
    ta = tp.times("vehicle_attitude")
    tl = tp.times("vehicle_local_position")
    # a command holds over its row's interval: take the one in force at the interval's middle
    # (PX4 publishes the outputs just after the estimate they follow from)
    half = np.diff(ta) // 2
    t_mid = ta + np.concatenate([half, [int(np.median(half)) if len(half) else 0]])
    keep = (ta >= max(tl[0], rates.times[0])) & (ta <= min(tl[-1], rates.times[-1]))
    for s in (motors, tilt):
        if s.times is not None:  # a held command is known from its first sample to one period after its last
            period = int(np.median(np.diff(s.times))) if len(s.times) > 1 else 0
            keep &= (t_mid >= s.times[0]) & (t_mid <= s.times[-1] + period)
    if keep.sum() < 2:
        raise NoSourceError(f"{tp.source}: the topics used do not overlap in time (attitude, position, "
                            f"{rates.entry.source}, {motors.entry.source}, {tilt.entry.source})")
    t_us, t_cmd = ta[keep], t_mid[keep]
    t = (t_us - t_us[0]) * 1e-6
    q = tp.columns("vehicle_attitude", Q_FIELDS)[keep]
    lp = _Signal(tp.times("vehicle_local_position"), tp.columns("vehicle_local_position", LP_FIELDS), False, None)
    pos_vel = lp.at(t_us)
    R = rot_of_quat(q)
    v_body = np.einsum("nji,nj->ni", R, pos_vel[:, 3:6])
    y = np.column_stack([pos_vel[:, 0:3], euler_of_quat(q), v_body, rates.at(t_us)])
    cmd = np.column_stack([motors.at(t_cmd), tilt.at(t_cmd)[:, 0]])
    mapping = [
        MapEntry("t", "vehicle_attitude.timestamp",
                 f"us -> s from {int(t_us[0])} us: {len(t)} samples, {(t_us[0] - ta[0]) * 1e-6:.3f}.."
                 f"{(t_us[-1] - ta[0]) * 1e-6:.3f} s after the first attitude sample, where every source has data"),
        MapEntry("phi theta psi", "vehicle_attitude.q[0..3]", "Hamilton [w x y z] body FRD -> NED, to ZYX Euler"),
        MapEntry("x y z", "vehicle_local_position.x y z", "NED m (z = 0 the estimator's origin), linear interpolation"),
        MapEntry("u v w", "vehicle_local_position.vx vy vz", "NED -> body R^T v (m/s), linear interpolation"),
        rates.entry, motors.entry, tilt.entry,
    ]
    extra = {}
    esc, entries = _esc(tp)
    if esc:
        vals = esc["signal"].at(t_us)
        for i, c in enumerate(esc["columns"]):
            extra[c] = vals[:, i]
        mapping += entries
    sig, entries = estimator_sigmas(tp, t_us, q, R)
    extra.update(sig)
    mapping += [MapEntry(*e) for e in entries]
    return FlightLog(t, y, cmd, extra, tp.source, {"format": "ulog", "mapping": [m.to_json() for m in mapping]})
