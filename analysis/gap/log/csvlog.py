"""The flight-log CSV of CONTRACTS: read into a :class:`~.flightlog.FlightLog`, and written.

A header row and one row per sample: ``t``, the states ``x y z phi theta psi u v w p q r`` and
the commands ``omega1..omega4 beta`` (see :data:`~.flightlog.REQUIRED`). Any other column is
kept in :attr:`FlightLog.extra`, in order, and written back by :func:`write_csv`; the diagnosis
uses those it knows (:data:`~.flightlog.KNOWN_EXTRA`). A missing column, a cell that is not a
number or a ``medium`` that is not one is refused here, naming the row and the column; the
rest is :func:`~.validate.validate`'s.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import LogFormatError, MediumError, MissingColumnError, NonNumericError
from .flightlog import COMMAND_COLUMNS, MEDIUM_NAMES, REQUIRED, STATE_COLUMNS, FlightLog

__all__ = ["row_label", "read_csv", "from_frame", "write_csv"]


def row_label(i: int) -> str:
    """Row ``i`` of the data as the CSV's reader counts it."""
    return f"data row {i + 1} (line {i + 2})"


def read_csv(path) -> FlightLog:
    """Read the CSV of CONTRACTS (not validated beyond the columns and numbers: see :func:`validate`)."""
    try:
        frame = pd.read_csv(path, engine="pyarrow")
    except Exception:  # noqa: BLE001 - pyarrow's errors are terse: let the C parser explain
        try:
            frame = pd.read_csv(path)
        except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as exc:
            raise LogFormatError(f"{path}: not a CSV flight log ({exc})") from None
    return from_frame(frame, str(path))


def from_frame(frame: pd.DataFrame, source: str = "") -> FlightLog:
    """A :class:`FlightLog` of a DataFrame with the CONTRACTS columns (names are stripped)."""
    frame = frame.rename(columns=lambda c: str(c).strip())
    missing = [c for c in REQUIRED if c not in frame.columns]
    if missing:
        raise MissingColumnError(
            f"{source or 'log'}: missing column(s) {', '.join(missing)}; required: {' '.join(REQUIRED)}"
        )
    numeric = {}
    for c in REQUIRED:
        numeric[c] = _numeric(frame[c], c, source)
    extra = {}
    for c in frame.columns:
        if c in REQUIRED:
            continue
        col = frame[c]
        if c == "medium" and not pd.api.types.is_numeric_dtype(col):
            extra[c] = _medium_codes(col, source)
        elif pd.api.types.is_numeric_dtype(col):
            extra[c] = col.to_numpy(dtype=float)
        else:
            extra[c] = col.to_numpy()
    y = np.column_stack([numeric[c] for c in STATE_COLUMNS])
    cmd = np.column_stack([numeric[c] for c in COMMAND_COLUMNS])
    return FlightLog(numeric["t"], y, cmd, extra, source)


def _numeric(col: pd.Series, name: str, source: str) -> np.ndarray:
    if pd.api.types.is_numeric_dtype(col):
        return col.to_numpy(dtype=float)
    values = pd.to_numeric(col, errors="coerce")
    bad = values.isna() & col.notna() & ~col.astype(str).str.strip().str.lower().isin(["nan", "inf", "-inf", ""])
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise NonNumericError(f"{source or 'log'}: {row_label(i)}, column {name!r}: {col.iloc[i]!r} is not a number")
    return values.to_numpy(dtype=float)


def _medium_codes(col: pd.Series, source: str) -> np.ndarray:
    names = {n: float(i) for i, n in enumerate(MEDIUM_NAMES)}
    out = np.empty(len(col))
    for i, v in enumerate(col.astype(str).str.strip().str.lower()):
        if v in names:
            out[i] = names[v]
        else:
            try:
                out[i] = float(v)
            except ValueError:
                raise MediumError(
                    f"{source or 'log'}: {row_label(i)}, column 'medium': {v!r} is not a medium "
                    f"(expected 0/1/2 or {'/'.join(MEDIUM_NAMES)})"
                ) from None
    return out


def write_csv(log: FlightLog, path) -> None:
    """Write a log as the CSV of CONTRACTS (full float precision), extra columns after."""
    log.to_frame().to_csv(path, index=False, float_format="%.9g")
