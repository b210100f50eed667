"""The flight log in memory: :class:`FlightLog` and the column names of CONTRACTS.

The first stage object of the diagnosis: the log as read, immutable (a frozen dataclass whose
arrays are read-only views), handed to every later stage. Shared by the readers and writers
(:mod:`.csvlog` for CSV, :mod:`.ulog` for PX4 ULog, :mod:`.validate`), which import it and
never each other's internals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..errors import MissingColumnError

__all__ = ["STATE_COLUMNS", "COMMAND_COLUMNS", "REQUIRED", "KNOWN_EXTRA", "SIGMA_COLUMNS", "MEDIUM_NAMES",
           "FlightLog"]

STATE_COLUMNS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
COMMAND_COLUMNS = ("omega1", "omega2", "omega3", "omega4", "beta")
REQUIRED = ("t",) + STATE_COLUMNS + COMMAND_COLUMNS
#: Extra columns the diagnosis uses when present: the medium (0 air, 1 transition, 2 water, or
#: the names) and the measured motor speeds (rad/s, signed) and tilt (rad).
KNOWN_EXTRA = ("medium", "omega_meas1", "omega_meas2", "omega_meas3", "omega_meas4", "beta_meas")
#: Extra columns a PX4 ULog may add: the estimator's own standard deviation of each state column
#: (``sigma_x`` m ... ``sigma_r`` rad/s), where the log has its variances (docs/diagnosis.md).
SIGMA_COLUMNS = tuple(f"sigma_{c}" for c in STATE_COLUMNS)
MEDIUM_NAMES = ("air", "transition", "water")


def _read_only(a):
    """A read-only view of an array (anything else as it is)."""
    if not isinstance(a, np.ndarray):
        return a
    v = a.view()
    v.flags.writeable = False
    return v


@dataclass(frozen=True)
class FlightLog:
    """A flight log in SI units, immutable: its arrays are read-only views (derive a changed log
    with :func:`dataclasses.replace`).

    Attributes
    ----------
    t : ndarray (N,)
        Time (s), strictly increasing.
    y : ndarray (N, 12)
        ``x y z phi theta psi u v w p q r`` (m, rad, m/s, rad/s).
    cmd : ndarray (N, 5)
        Commanded ``omega1..omega4`` (rad/s, signed) and ``beta`` (rad), held until the next row.
    extra : dict of str to ndarray
        Every other column, in the order given.
    source : str
        Where the log came from (a path, ``"synth"``...).
    meta : dict
        What the reader knows beyond the columns (a ULog's ``mapping``: topic.field -> column).
    """

    t: np.ndarray
    y: np.ndarray
    cmd: np.ndarray
    extra: dict = field(default_factory=dict)
    source: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("t", "y", "cmd"):
            object.__setattr__(self, name, _read_only(getattr(self, name)))
        object.__setattr__(self, "extra", {k: _read_only(v) for k, v in self.extra.items()})

    def __len__(self) -> int:
        return len(self.t)

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` (s)."""
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    def column(self, name: str) -> np.ndarray:
        """A column by name (required or extra)."""
        if name == "t":
            return self.t
        if name in STATE_COLUMNS:
            return self.y[:, STATE_COLUMNS.index(name)]
        if name in COMMAND_COLUMNS:
            return self.cmd[:, COMMAND_COLUMNS.index(name)]
        try:
            return self.extra[name]
        except KeyError:
            raise MissingColumnError(f"the log has no column {name!r}") from None

    def noise_sigma(self) -> np.ndarray:
        """White-noise standard deviation (12,) of each state column from its third differences.

        For white noise of variance s^2 the third difference has variance 20 s^2; a smooth signal
        sampled fast contributes nearly nothing, and the median absolute deviation ignores the
        few steps (medium switches).
        """
        d3 = np.diff(self.y, 3, axis=0)
        return 1.4826 * np.median(np.abs(d3 - np.median(d3, axis=0)), axis=0) / math.sqrt(20.0)

    def has(self, *names: str) -> bool:
        """True if every column named is present."""
        return all(n in REQUIRED or n in self.extra for n in names)

    def to_frame(self) -> pd.DataFrame:
        """The log as a DataFrame with the CONTRACTS columns first, then the extra ones."""
        data = {"t": self.t}
        data.update({c: self.y[:, i] for i, c in enumerate(STATE_COLUMNS)})
        data.update({c: self.cmd[:, i] for i, c in enumerate(COMMAND_COLUMNS)})
        data.update(self.extra)
        return pd.DataFrame(data)

    def slice(self, start: int, stop: int) -> "FlightLog":
        """Rows ``start:stop`` as a new log."""
        return FlightLog(self.t[start:stop].copy(), self.y[start:stop].copy(), self.cmd[start:stop].copy(),
                         {k: v[start:stop].copy() for k, v in self.extra.items()}, self.source, dict(self.meta))
