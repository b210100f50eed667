"""The residual map of a fleet: the flights' joint bins summed, and their significance pooled.

Each flight's map (:mod:`analysis.gap.evidence.where`) sums the energy ``z^2 - 1`` of its usable
intervals in joint bins DOF x zone x commanded tilt x speed; a bin counts at ``Z_CELL`` standard
deviations of the noise's chi-square. A gap too weak to stand out in any one flight may stand out
in the fleet: the fleet's bin sums every flight's excess ``sum (z^2 - 1)`` and samples ``n``; under
noise alone its ``sum z^2`` has mean ``sum n_i`` and variance ``sum 2 kappa_i n_i`` (each flight's
``kappa`` with its floor's own uncertainty, :meth:`~analysis.gap.evidence.residuals.Residuals.kappa_eff`:
the flights' floors are estimated apart, so their uncertainties add as variances), the moments of
``kappa`` times a chi-square of ``sum n_i / kappa`` degrees of freedom with
``kappa = sum kappa_i n_i / sum n_i``; its tail probability is the Gaussian ``z`` of the same
probability, as for one flight.

The intervals whose excess counts in the fleet's explained shares are those in a bin significant
in the fleet, or in the flight's own map (:func:`flight_mask`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2, norm

from ..evidence.where import Z_CELL, where_shares
from .pooled import PooledWhere

__all__ = ["BinStats", "bin_stats", "pooled_map", "flight_mask", "flight_energy"]

N_BINS = 48


@dataclass
class BinStats:
    """One flight's joint bins: samples ``n`` (48,), excess ``ex`` (6, 48), and ``kn`` (6, 48),
    ``kappa_eff n`` (so that the variance of the bin's ``sum z^2`` is ``2 kn``)."""

    n: np.ndarray
    ex: np.ndarray
    kn: np.ndarray
    max_z: float


def bin_stats(ev) -> BinStats:
    """The joint bins of a flight's evidence (its usable intervals, as its own map)."""
    res, wm = ev.res, ev.where
    rows = np.flatnonzero(res.usable)
    key = wm.bins[rows]
    n = np.bincount(key, minlength=N_BINS).astype(float)
    z2 = (res.r[rows] / res.floor[rows]) ** 2 - 1.0
    ex = np.stack([np.bincount(key, weights=z2[:, d], minlength=N_BINS) for d in range(6)])
    kn = np.zeros((6, N_BINS))
    for d in range(6):
        for k in np.flatnonzero(n):
            kn[d, k] = float(res.kappa_eff(k // 16, d, n[k])) * n[k]
    return BinStats(n, ex, kn, float(wm.max_z))


def _significance(excess: float, n: float, kappa: float) -> float:
    """Gaussian-equivalent significance of ``excess`` over ``n`` samples (as the flight's map)."""
    p = float(chi2.sf((excess + n) / kappa, n / kappa))
    if p <= 0.0:
        return max(excess / math.sqrt(2 * kappa * n), 38.0)
    return float(norm.isf(p))


def pooled_map(stats: list) -> tuple[np.ndarray, float]:
    """The fleet's significant bins (6, 48) of bool and its largest significance."""
    n = np.sum([s.n for s in stats], axis=0)
    ex = np.sum([s.ex for s in stats], axis=0)
    kn = np.sum([s.kn for s in stats], axis=0)
    sig = np.zeros((6, N_BINS), dtype=bool)
    max_z = 0.0
    for d in range(6):
        for k in np.flatnonzero(n):
            z = _significance(float(ex[d, k]), float(n[k]), float(kn[d, k] / n[k]))
            max_z = max(max_z, z)
            sig[d, k] = z > Z_CELL
    return sig, float(max_z)


def flight_mask(ev, sig: np.ndarray) -> np.ndarray:
    """The intervals and DOFs (N - 1, 6) whose excess counts for the fleet: in a bin significant
    in the fleet (``sig``) or in the flight's own map."""
    wm, usable = ev.where, ev.res.usable
    mask = wm.mask.copy()
    rows = np.flatnonzero(usable)
    mask[rows] |= sig[:, wm.bins[rows]].T
    return mask


def flight_energy(ev, mask: np.ndarray) -> np.ndarray:
    """Excess ``sum (z^2 - 1)`` (6, 3) by DOF and zone in a flight's counted intervals."""
    res, zone = ev.res, ev.prep.zone[:-1]
    z2 = np.where(res.usable[:, None], (res.r / res.floor) ** 2 - 1.0, 0.0)
    out = np.zeros((6, 3))
    for zn in range(3):
        m = (zone == zn)[:, None] & mask
        out[:, zn] = np.where(m, z2, 0.0).sum(axis=0)
    return out


def fleet_where(energies: list, max_z: float, any_flight: bool) -> PooledWhere:
    """The fleet's ``where`` (CONTRACTS: ``dof, medium, share``, largest first) from the flights'
    excess in their counted intervals; significant if a bin is, pooled or in a flight."""
    energy = np.sum(energies, axis=0)
    return PooledWhere(where_shares(energy), bool(max_z > Z_CELL or any_flight), float(max_z), energy)
