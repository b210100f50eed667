"""Where the gap lies: residual energy above the noise floor by DOF x medium x beta x speed.

The energy of a sample is ``z^2 - 1`` with ``z = r / floor`` the residual in units of its
noise floor (:mod:`analysis.gap.evidence.residuals`): zero on average where the model is right. It is
summed in joint bins of degree of freedom (u v w p q r) x zone (air, transition = the surface
zone, water) x commanded tilt beta x speed |(u, v, w)| (beta and speed are correlated in real
flights, so they are binned together, never one after the other). A bin counts only if its
excess is significant at ``Z_CELL`` standard deviations: ``sum z^2`` of ``n`` correlated
samples is, under noise alone, ``kappa`` times a chi-square of ``n / kappa`` degrees of
freedom (mean ``n``, variance ``2 kappa n``; ``kappa`` the correlation length of ``z^2`` that
the test function gives the noise, by DOF and medium, from the noise model estimated from the
data, and widened by that model's own uncertainty:
:meth:`analysis.gap.evidence.residuals.Residuals.kappa_eff`), and its tail probability is expressed as the Gaussian ``z`` of the same probability: a small
bin's skewed chi-square is not mistaken for a gap. The ``where`` list of CONTRACTS sums the
significant bins by DOF and medium, as shares of the total.

Spectra: the residual's power spectral density (Welch) per DOF and zone, over contiguous runs
of at least 4 s; a narrow peak well above the median level is periodic forcing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.signal import welch
from scipy.stats import chi2, norm

from .noise import runs
from .prepare import Prepared
from .residuals import DOFS, Residuals

__all__ = ["ZONES", "BETA_EDGES", "SPEED_EDGES", "Z_CELL", "WhereMap", "where_map", "where_shares", "bin_key", "run_spectrum",
           "significance"]

ZONES = ("air", "transition", "water")
BETA_EDGES = (-math.pi / 2 - 1e-6, -math.pi / 4, 0.0, math.pi / 4, math.pi / 2 + 1e-6)
SPEED_EDGES = (0.0, 0.1, 0.3, 1.0, math.inf)
#: Significance (in standard deviations of the noise's chi-square) for a bin to count.
Z_CELL = 4.0


@dataclass
class WhereMap:
    """The residual map.

    Attributes
    ----------
    cells : list of dict
        Every joint bin with samples: ``dof, medium, beta (lo, hi), speed (lo, hi), n,
        excess, z``.
    where : list of dict
        CONTRACTS' ``{"dof", "medium", "share"}``, largest share first (significant bins only).
    energy : ndarray (6, 3)
        Significant excess by DOF and zone.
    total_excess : float
        Sum of the significant excess.
    max_z : float
        Largest bin significance.
    kappa : ndarray (3, 6)
        Correlation length of ``z^2`` by zone and DOF.
    spectra : dict
        ``(dof, medium) -> {"f", "psd", "peak_hz", "peak_ratio"}``.
    mask : ndarray (N - 1, 6) of bool
        The significant bins, by interval and DOF.
    bins : ndarray (N - 1,) of int
        The joint bin of every interval (:func:`bin_key`; :meth:`cell` says its ranges).
    """

    cells: list
    where: list
    energy: np.ndarray
    total_excess: float
    max_z: float
    kappa: np.ndarray
    spectra: dict = field(default_factory=dict)
    mask: np.ndarray | None = field(default=None, repr=False)
    bins: np.ndarray | None = field(default=None, repr=False)

    @property
    def significant(self) -> bool:
        """True if any bin is significantly above the noise floor."""
        return self.max_z > Z_CELL

    @staticmethod
    def cell(k: int) -> dict:
        """The zone, tilt and speed ranges of joint bin ``k`` (:func:`bin_key`)."""
        zn, b, s = k // 16, (k // 4) % 4, k % 4
        return {"medium": ZONES[zn], "beta": [BETA_EDGES[b], BETA_EDGES[b + 1]],
                "speed": [SPEED_EDGES[s], SPEED_EDGES[s + 1]]}


def significance(excess: float, n: int, kappa: float) -> float:
    """Gaussian-equivalent significance of a bin's excess ``sum (z^2 - 1)`` over ``n`` samples
    (module docstring): ``excess / sqrt(2 kappa n)`` for large bins, the chi-square tail for
    small ones."""
    dof = n / kappa
    p = float(chi2.sf((excess + n) / kappa, dof))
    if p <= 0.0:  # beyond double precision: the large-bin value is a lower bound
        return max(excess / math.sqrt(2 * kappa * n), 38.0)
    return float(norm.isf(p))


def _bin(values, edges):
    return np.clip(np.searchsorted(edges, values, side="right") - 1, 0, len(edges) - 2)


def bin_key(prep: Prepared, rows: np.ndarray) -> np.ndarray:
    """The joint bin (zone x commanded tilt x speed, 0..47) of each interval in ``rows``:
    ``(zone * 4 + beta bin) * 4 + speed bin`` (:meth:`WhereMap.cell` gives its ranges)."""
    bb = _bin(prep.cmd[rows, 4], BETA_EDGES)
    sb = _bin(np.linalg.norm(prep.y_smooth[rows, 6:9], axis=1), SPEED_EDGES)
    return (prep.zone[rows] * 4 + bb) * 4 + sb


def where_shares(energy: np.ndarray) -> list:
    """CONTRACTS' ``where``: ``{"dof", "medium", "share"}`` of each DOF x zone with a positive
    excess ``energy`` (6 x 3), as a share of their sum, largest first."""
    total = float(np.maximum(energy, 0.0).sum())
    where = []
    if total > 0:
        for d, dof in enumerate(DOFS):
            for zn in range(3):
                if energy[d, zn] > 0:
                    where.append({"dof": dof, "medium": ZONES[zn], "share": float(energy[d, zn] / total)})
        where.sort(key=lambda e: -e["share"])
    return where


def where_map(prep: Prepared, res: Residuals, rows: np.ndarray | None = None) -> WhereMap:
    """The residual map of the usable intervals (or of ``rows``)."""
    rows = np.flatnonzero(res.usable) if rows is None else rows[res.usable[rows]]
    kappa = res.kappa
    z2 = (res.r[rows] / res.floor[rows]) ** 2 - 1.0
    key = bin_key(prep, rows)
    n = np.bincount(key, minlength=48)
    cells = []
    energy = np.zeros((6, 3))
    max_z = 0.0
    mask = np.zeros((len(res.r), 6), dtype=bool)
    for d, dof in enumerate(DOFS):
        ex = np.bincount(key, weights=z2[:, d], minlength=48)
        sig = np.zeros(48, dtype=bool)
        for k in np.flatnonzero(n):
            zn = k // 16
            zscore = significance(ex[k], n[k], float(res.kappa_eff(zn, d, n[k])))
            max_z = max(max_z, zscore)
            cells.append({"dof": dof, **WhereMap.cell(k), "n": int(n[k]), "excess": float(ex[k]), "z": float(zscore)})
            if zscore > Z_CELL:
                energy[d, zn] += ex[k]
                sig[k] = True
        mask[rows, d] = sig[key]
    total = float(energy.sum())
    where = where_shares(energy)
    wm = WhereMap(cells, where, energy, total, float(max_z), kappa, mask=mask,
                  bins=bin_key(prep, np.arange(prep.n - 1)))
    wm.spectra = _spectra(prep, res, wm)
    return wm


def run_spectrum(x: np.ndarray, mask: np.ndarray, dt: float, min_run: float, max_segment: int):
    """Welch spectrum of ``x`` over the runs of ``mask`` of at least ``min_run`` seconds,
    averaged with the runs' lengths as weights; ``(f, psd)``, or None without such a run."""
    long_runs = [(a, b) for a, b in runs(mask) if (b - a) * dt >= min_run]
    if not long_runs:
        return None
    nper = int(min(max_segment, min(b - a for a, b in long_runs)))
    psds, weights = [], []
    for a, b in long_runs:
        f, p = welch(x[a:b], fs=1.0 / dt, nperseg=nper)
        psds.append(p)
        weights.append(b - a)
    return f, np.average(psds, axis=0, weights=weights)


def _spectra(prep: Prepared, res: Residuals, wm: WhereMap, min_run: float = 4.0) -> dict:
    out = {}
    dt = float(np.median(prep.h))
    for entry in wm.where[:4]:
        d, zn = DOFS.index(entry["dof"]), ZONES.index(entry["medium"])
        spec = run_spectrum(res.r[:, d], res.usable & (prep.zone[:-1] == zn), dt, min_run, 1024)
        if spec is None:
            continue
        f, psd = spec
        band = (f > 0.1) & (f < 10.0)
        if not band.any():
            continue
        i = int(np.flatnonzero(band)[np.argmax(psd[band])])
        ratio = float(psd[i] / max(np.median(psd[band]), 1e-300))
        out[(entry["dof"], entry["medium"])] = {"f": f, "psd": psd, "peak_hz": float(f[i]), "peak_ratio": ratio}
    return out
