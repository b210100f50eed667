"""Whole segments of the log: the units of training, hold-out and cross-validation.

The log is cut into segments of about ``length`` seconds, with the cuts moved at least
``clearance`` seconds away from every medium switch (a surface crossing is never split). Each
segment belongs to one of ``n_folds`` cross-validation folds (in turn, so every fold spans
the whole flight), or to the extrapolation hold-out: the fastest segment lying wholly in air
and the fastest lying wholly in water, never trained on, where a look-alike term fitted inside
the training range shows itself. A guard of half the residuals' test function is left out at
both ends of every segment, so no held-out residual sees a training sample.

Long logs: if the segments hold more than ``max_samples`` intervals, an evenly spread subset
of whole segments (never parts of them) is used for the fits and scores.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .prepare import Prepared

__all__ = ["FoldQueries", "Segments", "make_segments"]


class FoldQueries:
    """The queries on segments' ``start`` and ``fold`` arrays (fold -1: the extrapolation
    hold-out, -2: not used) that every set of segments answers alike: one flight's
    (:class:`Segments`) or a fleet's (:class:`~analysis.gap.fleet.pooled.PooledSegments`)."""

    start: np.ndarray
    fold: np.ndarray

    def __len__(self) -> int:
        return len(self.start)

    @property
    def used(self) -> np.ndarray:
        """Segments taking part in fits or scores."""
        return self.fold >= -1

    @property
    def extrapolation(self) -> np.ndarray:
        """Indices of the extrapolation hold-out segments."""
        return np.flatnonzero(self.fold == -1)

    def training(self, fold: int | None = None) -> np.ndarray:
        """Segments trained on: all cross-validation segments, or all but fold ``fold``."""
        cv = self.fold >= 0
        return np.flatnonzero(cv if fold is None else cv & (self.fold != fold))

    def of_fold(self, fold: int) -> np.ndarray:
        """The cross-validation segments of fold ``fold``."""
        return np.flatnonzero(self.fold == fold)


@dataclass
class Segments(FoldQueries):
    """Segments as ranges of interval indices.

    Attributes
    ----------
    start, stop : ndarray of int
        Interval index range ``[start, stop)`` of each segment.
    fold : ndarray of int
        Fold of each segment; -1 for the extrapolation hold-out, -2 for a segment not used.
    guard : int
        Intervals left out at each end for scoring.
    zone : ndarray of int
        Dominant zone (0 air, 1 transition, 2 water) of each segment.
    speed : ndarray
        90th percentile of the speed |(u, v, w)| in each segment (m/s).
    n_folds : int
    purity : ndarray
        Share of each segment's intervals in its dominant zone.
    """

    start: np.ndarray
    stop: np.ndarray
    fold: np.ndarray
    guard: int
    zone: np.ndarray
    speed: np.ndarray
    n_folds: int
    purity: np.ndarray | None = None

    def rows(self, seg: int, guarded: bool = True) -> np.ndarray:
        """Interval indices of a segment (without the guards by default)."""
        g = self.guard if guarded else 0
        return np.arange(self.start[seg] + g, max(self.start[seg] + g, self.stop[seg] - g))

    def eval_rows(self) -> np.ndarray:
        """All intervals of the used segments, in order."""
        return np.concatenate([np.arange(self.start[s], self.stop[s]) for s in np.flatnonzero(self.used)])


def _cuts(t: np.ndarray, switches: np.ndarray, length: float, clearance: float) -> list[float]:
    cuts = []
    for c in np.arange(t[0] + length, t[-1] - 0.5 * length, length):
        near = switches[np.abs(switches - c) < clearance]
        if len(near):
            lo, hi = near.min() - clearance, near.max() + clearance
            c = lo if c - lo <= hi - c else hi
        if (not cuts or c - cuts[-1] >= 0.5 * length) and t[0] + 0.5 * length <= c <= t[-1] - 0.5 * length:
            cuts.append(float(c))
    return cuts


def make_segments(prep: Prepared, length: float = 5.0, n_folds: int = 5, clearance: float = 1.0,
                  max_samples: int = 150_000, extrapolation: bool = True) -> Segments:
    """Cut a prepared log into segments and assign folds (see the module docstring).

    Parameters
    ----------
    prep : Prepared
    length : float
        Nominal segment length (s).
    n_folds : int
        Cross-validation folds.
    clearance : float
        Least distance of a cut from a medium switch (s).
    max_samples : int
        Most intervals used in fits and scores (long logs: a spread subset of segments).
    extrapolation : bool
        Keep the fastest air and water segments as the extrapolation hold-out.
    """
    tm = prep.t_mid
    sw = np.flatnonzero(prep.medium[:-1] != prep.medium[1:])
    cuts = _cuts(prep.t, tm[sw] if len(sw) else np.array([]), length, clearance)
    edges = np.searchsorted(tm, cuts)
    start = np.concatenate([[0], edges]).astype(int)
    stop = np.concatenate([edges, [len(tm)]]).astype(int)
    n = len(start)
    zone = np.empty(n, dtype=int)
    purity = np.empty(n)
    speed = np.empty(n)
    vel = np.linalg.norm(prep.y_smooth[:-1, 6:9], axis=1)
    zones = prep.zone[:-1]
    for i in range(n):
        z = np.bincount(zones[start[i]:stop[i]], minlength=3)
        zone[i] = int(np.argmax(z))
        purity[i] = z.max() / max(z.sum(), 1)
        speed[i] = float(np.percentile(vel[start[i]:stop[i]], 90))
    fold = np.zeros(n, dtype=int)
    if extrapolation:
        for zn in (0, 2):
            pure = np.flatnonzero((zone == zn) & (purity >= 0.999))
            if len(pure) >= 4:
                fold[pure[int(np.argmax(speed[pure]))]] = -1
    used = np.ones(n, dtype=bool)
    total = int((stop - start).sum())
    if total > max_samples:
        keep = max(2 * n_folds, int(n * max_samples / total))
        chosen = np.unique(np.linspace(0, n - 1, keep).round().astype(int))
        used[:] = False
        used[chosen] = True
        used[fold == -1] = True
    # segments touching the surface zone first, in turn, so the rare surface crossings land in
    # different folds; then the others, continuing the turn
    cv = np.flatnonzero(used & (fold != -1))
    surface = np.array([np.any(zones[start[i]:stop[i]] == 1) for i in cv], dtype=bool)
    order = np.concatenate([cv[surface], cv[~surface]])
    fold[order] = np.arange(len(order)) % n_folds
    fold[~used] = -2
    guard = len(prep.kernel) // 2 + 1
    return Segments(start, stop, fold, guard, zone, speed, n_folds, purity)
