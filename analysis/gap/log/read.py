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

__all__ = ["is_ulog", "read_log"]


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
