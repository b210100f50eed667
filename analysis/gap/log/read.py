"""Reading a flight log: the CSV of CONTRACTS or a PX4 ULog (told apart by the ULog's magic
bytes), into one validated :class:`~.flightlog.FlightLog`. A new log format is read here: its
reader returns a FlightLog, and :func:`read_log` dispatches to it.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import LogNotFoundError
from .csvlog import read_csv
from .flightlog import FlightLog
from .ulogwrite import MAGIC
from .validate import Checks, validate, with_pieces

__all__ = ["is_ulog", "read_log", "read_any"]


def is_ulog(path) -> bool:
    """True if ``path`` exists and starts with the ULog magic bytes."""
    path = Path(path)
    if not path.exists():
        return False
    with open(path, "rb") as fh:
        return fh.read(7) == MAGIC


def read_log(path, checks: Checks | None = None) -> FlightLog:
    """Read and validate a flight log, CSV or PX4 ULog (by its magic bytes).

    Parameters
    ----------
    path : str or Path
        The file.
    checks : Checks, optional
        Validation thresholds (default :class:`Checks`).

    Returns
    -------
    FlightLog

    Raises
    ------
    LogError
        A subclass naming the problem (:func:`~.validate.validate`); :class:`LogNotFoundError`
        if the file does not exist.
    """
    path = Path(path)
    if not path.exists():
        raise LogNotFoundError(f"flight log {str(path)!r} does not exist")
    with open(path, "rb") as fh:
        magic = fh.read(7)
    if magic == MAGIC:
        from .ulog import read_ulog

        log = read_ulog(path)
    else:
        log = read_csv(path)
    validate(log, checks)
    return with_pieces(log, checks)


def read_any(path, checks: Checks | None = None, omega_scale: float | None = None, beta: float | None = None,
             tilt_channel: int | None = None, validated: bool = True) -> tuple[FlightLog, str]:
    """Read a CSV or a PX4 ULog with the options of ``alioth diagnose``; returns the log and its
    kind, ``"ulog"`` or ``"csv"``.

    Parameters
    ----------
    path : str or Path
    checks : Checks, optional
    omega_scale, beta, tilt_channel : optional
        ULog only (:func:`~.ulog.read_ulog`): the motor speed of a full command (default
        :data:`~.px4.OMEGA_SCALE`), a fixed tilt, the tilt's ``actuator_outputs`` channel.
    validated : bool
        Validate a ULog (a CSV always is).

    Raises
    ------
    LogError
        As :func:`read_log`; a ``ValueError`` if a ULog option is given for a CSV.
    """
    from .px4 import OMEGA_SCALE
    from .ulog import read_ulog

    path = Path(path)
    if is_ulog(path):
        scale = OMEGA_SCALE if omega_scale is None else omega_scale
        log = read_ulog(path, omega_scale=scale, beta=beta, tilt_channel=tilt_channel)
        if validated:
            validate(log, checks)
            log = with_pieces(log, checks)
        return log, "ulog"
    given = [o for o, v in (("--omega-scale", omega_scale), ("--beta", beta), ("--tilt-channel", tilt_channel))
             if v is not None]
    if given:
        raise ValueError(f"{', '.join(given)} appl{'y' if len(given) > 1 else 'ies'} to PX4 ULog files only "
                         f"({path} is not one)")
    return read_log(path, checks), "csv"
