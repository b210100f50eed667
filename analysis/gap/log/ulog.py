"""PX4 ULog flight logs: read (pyulog) into the columns of CONTRACTS, and write them back.

:func:`read_ulog` loads the topics with pyulog and maps them with :mod:`analysis.gap.log.px4`
(the sources of every column and their order of preference across PX4 generations are there
and in docs/diagnosis.md); the mapping used is in ``log.meta["mapping"]``. :func:`write_ulog`
writes a log in the layout of PX4 v1.13 and later (``vehicle_angular_velocity``,
``actuator_motors``, ``actuator_servos``), as ``alioth synth --out LOG.ulg`` does, with
:class:`analysis.gap.log.ulogwrite.ULogWriter`.

Motor order is PX4's quad-X (the CONTRACTS order), so no remapping. ``omega_scale`` (default
:data:`OMEGA_SCALE`) is the speed of a full motor command; it depends on the ESC setup.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import LogFormatError
from .flightlog import FlightLog
from .px4 import OMEGA_SCALE, READ_TOPICS, Options, Topics, build_log
from .quat import rot_of_quat
from .ulogwrite import ULogWriter

__all__ = ["OMEGA_SCALE", "read_topics", "read_ulog", "write_ulog"]


def read_topics(path) -> Topics:
    """The topics (instance 0; ``actuator_outputs`` every instance) and initial parameters of a ULog.

    Raises
    ------
    LogFormatError
        If pyulog cannot parse the file.
    """
    from pyulog import ULog

    try:
        ulog = ULog(str(path), list(READ_TOPICS))
    except Exception as exc:  # noqa: BLE001 - pyulog raises several kinds
        raise LogFormatError(f"{path}: not a readable ULog ({exc})") from None
    data, outputs = {}, {}
    for d in ulog.data_list:
        if d.name == "actuator_outputs":
            outputs[d.multi_id] = d.data
        if d.multi_id == 0:
            data[d.name] = d.data
    params = {k: float(v) for k, v in ulog.initial_parameters.items()}
    return Topics(data, outputs, params, str(path))


def read_ulog(path, omega_scale: float = OMEGA_SCALE, beta: float | None = None,
              tilt_channel: int | None = None) -> FlightLog:
    """Read a PX4 ULog into a :class:`FlightLog` (not validated: see :func:`analysis.gap.log.validate.validate`).

    Parameters
    ----------
    path : str or Path
    omega_scale : float
        Motor speed (rad/s) of a full motor command.
    beta : float, optional
        A fixed tilt (rad), for a log without a tilt signal.
    tilt_channel : int, optional
        The ``actuator_outputs`` channel (1-based) of the tilt servo.

    Raises
    ------
    LogFormatError
        If pyulog cannot parse the file.
    NoSourceError
        If a column has no source in the log (what was looked for is named).
    ChannelError
        For a ``tilt_channel`` the log does not have.
    """
    return build_log(read_topics(path), Options(omega_scale, beta, tilt_channel))


def write_ulog(log: FlightLog, path, omega_scale: float = OMEGA_SCALE) -> None:
    """Write a log as a PX4 ULog in the layout of v1.13 on (float32 fields).

    The inverse of :func:`read_ulog` up to float32 precision: the body velocities are written
    as NED velocities ``R v``, the commands as normalised ``control`` values; measured motor
    speeds ``omega_meas1..4``, if the log has them, as ``esc_status`` rpm.
    """
    from ..plant.engine import euler_to_quat_np

    t_us = np.round((log.t - log.t[0]) * 1e6).astype(np.int64) + 1_000_000
    q = euler_to_quat_np(log.y[:, 3:6])
    v_ned = np.einsum("nij,nj->ni", rot_of_quat(q), log.y[:, 6:9])
    w = ULogWriter()
    w.add_format("vehicle_attitude", [("uint64_t", "timestamp"), ("float[4]", "q")])
    w.add_format("vehicle_local_position", [("uint64_t", "timestamp")] + [("float", c) for c in
                                                                           ("x", "y", "z", "vx", "vy", "vz")])
    w.add_format("vehicle_angular_velocity", [("uint64_t", "timestamp"), ("float[3]", "xyz")])
    w.add_format("actuator_motors", [("uint64_t", "timestamp"), ("float[12]", "control")])
    w.add_format("actuator_servos", [("uint64_t", "timestamp"), ("float[8]", "control")])
    w.add_data("vehicle_attitude", t_us, {"q": q})
    w.add_data("vehicle_local_position", t_us, {"x": log.y[:, 0], "y": log.y[:, 1], "z": log.y[:, 2],
                                                "vx": v_ned[:, 0], "vy": v_ned[:, 1], "vz": v_ned[:, 2]})
    w.add_data("vehicle_angular_velocity", t_us, {"xyz": log.y[:, 9:12]})
    w.add_data("actuator_motors", t_us, {"control": log.cmd[:, :4] / omega_scale})
    w.add_data("actuator_servos", t_us, {"control": log.cmd[:, 4:5] / (math.pi / 2)})
    meas = [f"omega_meas{i}" for i in range(1, 5)]
    if all(m in log.extra for m in meas):
        w.add_format("esc_report", [("uint64_t", "timestamp"), ("int32_t", "esc_rpm")])
        w.add_format("esc_status", [("uint64_t", "timestamp"), ("uint8_t", "esc_count"), ("esc_report[8]", "esc")])
        rpm = {f"esc[{i}].esc_rpm": np.round(np.asarray(log.extra[m], dtype=float) * 60 / (2 * math.pi))
               for i, m in enumerate(meas)}
        w.add_data("esc_status", t_us, {"esc_count": np.full(len(t_us), 4), **rpm})
    w.write(path)
