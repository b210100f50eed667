"""The medium sequence of (15) along a log: each sample's medium (0 air, 1 transition, 2 water)
from the depth, with the hysteresis of :func:`model.media.next_medium`.

Used by the surface estimate (a candidate surface level's media), the preparation of the
evidence (the nominal media) and a candidate with other switching depths (its own media).
"""

from __future__ import annotations

import numpy as np

__all__ = ["derive_medium"]


def derive_medium(z_smooth: np.ndarray, P, start: int | None = None) -> np.ndarray:
    """The medium sequence of (15) with hysteresis, as :func:`model.media.next_medium` applied
    sample after sample from ``start`` (default: the memoryless medium of the first depth).

    The recursion ``m_i = min(max(m_i-1, deeper_i), shallower_i)`` is evaluated without a loop:
    ``m_i >= k`` (k = 1, 2) is a latch set where ``deeper_i >= k`` and reset where
    ``shallower_i < k`` (never both, as ``deeper <= shallower``), and ``m_i`` is the number of
    latches set.
    """
    zd, zh = P["z_delta"], P["z_hyst"]
    z = np.asarray(z_smooth, dtype=float)
    deeper = (z >= 0).astype(int) + (z >= zd).astype(int)
    shallower = (z >= -zh).astype(int) + (z >= zd - zh).astype(int)
    first = int(deeper[0]) if start is None else min(max(int(start), int(deeper[0])), int(shallower[0]))
    idx = np.arange(len(z))
    out = np.zeros(len(z), dtype=int)
    for k in (1, 2):
        latch = np.where(deeper >= k, 1, np.where(shallower < k, 0, -1))  # -1: held
        latch[0] = int(first >= k)
        last = np.maximum.accumulate(np.where(latch >= 0, idx, 0))  # the latest sample that decided
        out += latch[last]
    return out
