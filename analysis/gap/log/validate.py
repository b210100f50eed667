"""Validation of a flight log, CSV or ULog: :func:`validate` raises an error naming the problem,
the row and the column: a NaN or Inf, time that does not increase strictly, angles that look
like degrees, a log whose pieces between gaps longer than ``Checks.max_gap`` are all shorter
than :data:`MIN_PIECE_S` (gaps themselves are breaks: :func:`with_pieces`), samples sparser than
``Checks.min_rate``, a log shorter than ``Checks.min_duration`` and a ``medium`` column that
contradicts the depth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import (
    DegreesError,
    MediumError,
    NonFiniteError,
    SampleGapError,
    SampleRateError,
    ShortLogError,
    TimeOrderError,
)
from .csvlog import row_label
from .flightlog import MEDIUM_NAMES, REQUIRED, STATE_COLUMNS, FlightLog

__all__ = ["Checks", "validate"]

@dataclass(frozen=True)
class Checks:
    """Thresholds of :func:`validate`.

    Attributes
    ----------
    max_gap : float
        Longest allowed time between two consecutive samples (s).
    min_rate : float
        Lowest allowed median sampling rate (Hz): the residuals need 20 Hz or more.
    min_duration : float
        Shortest log (s): the diagnosis holds out whole 5-s segments.
    min_samples : int
        Fewest rows.
    degrees : bool
        Run the degree checks (range and kinematic consistency).
    """

    max_gap: float = 0.1
    min_rate: float = 20.0
    min_duration: float = 20.0
    min_samples: int = 200
    degrees: bool = True


#: A piece between two gaps is diagnosed if it lasts this long (s): a segment of the folds.
MIN_PIECE_S = 5.0


def pieces(t: np.ndarray, max_gap: float) -> list[tuple[float, float]]:
    """``(start, end)`` times of the pieces of a log between its gaps longer than ``max_gap``."""
    cut = np.flatnonzero(np.diff(t) > max_gap)
    starts = np.concatenate([[0], cut + 1])
    ends = np.concatenate([cut, [len(t) - 1]])
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends)]


def with_pieces(log: FlightLog, checks: Checks | None = None) -> FlightLog:
    """The log, with its pieces and the gap that parts them in ``meta`` (``pieces``, ``max_gap``)
    where it has gaps longer than ``checks.max_gap``: the diagnosis treats each gap as a break."""
    checks = checks or Checks()
    if not (np.diff(log.t) > checks.max_gap).any():
        return log
    return replace(log, meta={**log.meta, "pieces": pieces(log.t, checks.max_gap), "max_gap": checks.max_gap})


def validate(log: FlightLog, checks: Checks | None = None) -> None:
    """Check a log; raise the first problem found, naming it (see the module docstring)."""
    checks = checks or Checks()
    src = log.source or "log"
    n = len(log.t)
    if n < 2:
        raise ShortLogError(f"{src}: {n} row(s); the diagnosis needs at least {checks.min_samples}")
    for name in REQUIRED:
        values = log.column(name)
        bad = ~np.isfinite(values)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            what = "NaN" if np.isnan(values[i]) else "infinite"
            raise NonFiniteError(f"{src}: {row_label(i)}, column {name!r}: value is {what} "
                                 f"({int(bad.sum())} such row(s))")
    dt = np.diff(log.t)
    if (dt <= 0).any():
        i = int(np.flatnonzero(dt <= 0)[0])
        raise TimeOrderError(
            f"{src}: time does not increase strictly at {row_label(i + 1)}: t = {log.t[i + 1]:.6g} s after "
            f"t = {log.t[i]:.6g} s"
        )
    if n < checks.min_samples or log.duration < checks.min_duration:
        raise ShortLogError(
            f"{src}: the log is too short ({n} rows, {log.duration:.3g} s); the diagnosis needs at least "
            f"{checks.min_samples} rows and {checks.min_duration:g} s"
        )
    median = float(np.median(dt))
    if median > 1.0 / checks.min_rate:
        raise SampleRateError(
            f"{src}: the median sample spacing is {median:.3g} s ({1 / median:.3g} Hz); the diagnosis needs "
            f"at least {checks.min_rate:g} Hz"
        )
    if (dt > checks.max_gap).any():
        spans = pieces(log.t, checks.max_gap)
        if not any(b - a >= MIN_PIECE_S for a, b in spans):
            i = int(np.argmax(dt > checks.max_gap))
            raise SampleGapError(
                f"{src}: no piece of the log between its gaps longer than {checks.max_gap:g} s lasts "
                f"{MIN_PIECE_S:g} s (the first gap, of {dt[i]:.4g} s, between {row_label(i)} and {row_label(i + 1)}, "
                f"t = {log.t[i]:.6g} to {log.t[i + 1]:.6g} s)"
            )
    if checks.degrees:
        _check_degrees(log, src)
    if "medium" in log.extra:
        _check_medium_column(log, src)


#: How far (rad) an angle may lie outside its range before it is taken for degrees: an
#: estimator's noise added after the angle was wrapped (a roll through +-pi, a pitch at +-pi/2)
#: leaves it a little outside; a log in degrees, with any motion, far outside (the kinematics
#: check below catches small angles in degrees).
ANGLE_SLACK = 0.02


def _check_degrees(log: FlightLog, src: str) -> None:
    """Range checks of the angles and the tilt, then the Euler kinematics (6) against the rates."""
    y = log.y
    limits = {"phi": math.pi, "theta": math.pi / 2}
    for name, lim in limits.items():
        a = y[:, STATE_COLUMNS.index(name)]
        bad = np.abs(a) > lim + ANGLE_SLACK
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise DegreesError(
                f"{src}: {row_label(i)}, column {name!r} = {a[i]:.6g} is outside [-{lim:.4g}, {lim:.4g}] rad: "
                f"the angles look like degrees"
            )
    beta = log.cmd[:, 4]
    bad = np.abs(beta) > math.pi / 2 + 1e-3
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DegreesError(
            f"{src}: {row_label(i)}, column 'beta' = {beta[i]:.6g} is outside [-pi/2, pi/2] rad: the tilt looks "
            f"like degrees"
        )
    _check_kinematics(log, src)


def _smooth_derivative(t, a, window=0.2):
    """Derivative of ``a`` by a local linear fit over ``window`` seconds (noise-robust)."""
    from scipy.ndimage import uniform_filter1d

    dt = float(np.median(np.diff(t)))
    n = max(3, int(round(window / dt)) | 1)
    grad = np.gradient(a, t)
    return uniform_filter1d(grad, n, mode="nearest")


def _check_kinematics(log: FlightLog, src: str) -> None:
    """The Euler-angle rates must match ``T(phi, theta) [p q r]`` of (2): in degrees they are
    57 times larger; rates in deg/s make them 57 times smaller. Only checked on an angle whose
    kinematic rate moves well above the noise."""
    from scipy.ndimage import uniform_filter1d

    y, t = log.y, log.t
    phi, theta = y[:, 3], y[:, 4]
    p, q, r = y[:, 9], y[:, 10], y[:, 11]
    cf, sf, ct = np.cos(phi), np.sin(phi), np.maximum(np.cos(theta), 1e-3)
    tt = np.tan(np.clip(theta, -1.5, 1.5))
    kin = {
        "phi": p + sf * tt * q + cf * tt * r,
        "theta": cf * q - sf * r,
        "psi": (sf * q + cf * r) / ct,
    }
    dt = float(np.median(np.diff(t)))
    n = max(3, int(round(0.2 / dt)) | 1)
    for name, k in kin.items():
        a = y[:, STATE_COLUMNS.index(name)]
        # unwrap with the period of the unit the data might be in: a jump near 360 or 2 pi
        jumps = np.abs(np.diff(a))
        period = 360.0 if jumps.max(initial=0) > 300 else 2 * math.pi
        a = np.unwrap(a, period=period)
        da = _smooth_derivative(t, a)
        ks = uniform_filter1d(k, n, mode="nearest")
        strong = np.abs(ks) > 0.05  # rad/s: well above the noise of a smoothed gyro
        if strong.sum() < 50:
            continue
        slope = float(np.dot(da[strong], ks[strong]) / np.dot(ks[strong], ks[strong]))
        if 15.0 < slope < 200.0:
            raise DegreesError(
                f"{src}: column {name!r} changes {slope:.3g} times faster than the rates p q r imply "
                f"(expected 1): the angles look like degrees (x 57.3)"
            )
        if 0.005 < slope < 0.07:
            raise DegreesError(
                f"{src}: column {name!r} changes {1 / slope:.3g} times slower than the rates p q r imply "
                f"(expected 1): the rates look like deg/s"
            )


def _check_medium_column(log: FlightLog, src: str, margin: float = 0.15) -> None:
    """A given ``medium`` must be a code 0/1/2 and agree with the depth within ``margin`` (m)."""
    m = np.asarray(log.extra["medium"], dtype=float)
    bad = ~np.isin(m, (0.0, 1.0, 2.0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise MediumError(f"{src}: {row_label(i)}, column 'medium' = {m[i]!r}: the medium cannot be derived "
                          f"(expected 0 air, 1 transition, 2 water)")
    z = log.y[:, 2]
    wrong = ((m == 2) & (z < -margin)) | ((m == 0) & (z > margin))
    if wrong.any():
        i = int(np.flatnonzero(wrong)[0])
        raise MediumError(
            f"{src}: {row_label(i)}: column 'medium' says {MEDIUM_NAMES[int(m[i])]} at depth z = {z[i]:.3g} m: "
            f"the medium cannot be derived (it contradicts the depth by more than {margin} m)"
        )
