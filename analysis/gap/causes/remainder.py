"""What the causes leave: the remainder of the gap, and what it shows.

:func:`periodic_remainder` looks for a narrow spectral peak in the residual the causes leave,
against the spectrum noise alone would give it (the noise model's correlation through the test
function): a periodic forcing outside the library (waves, a vibration), said in the notes and
keeping the verdict from ``explained`` (:func:`~.judgement.judge`).
"""

from __future__ import annotations

import math

import numpy as np

from ..evidence.evidence import Evidence
from ..evidence.residuals import DOFS
from ..evidence.where import ZONES

__all__ = ["PERIODIC_LEVEL", "PERIODIC_NARROW", "periodic_remainder"]

#: A remainder whose spectrum, against the noise's own, peaks in 0.1-5 Hz above PERIODIC_LEVEL
#: and PERIODIC_NARROW times its neighbours (2-6 bins away) is periodic forcing left unexplained.
PERIODIC_LEVEL, PERIODIC_NARROW = 10.0, 5.0


def periodic_remainder(ev: Evidence, z: np.ndarray, pairs, min_run: float = 4.0) -> list:
    """Narrow spectral peaks of a residual ``z`` (in floor units) above the noise's own
    spectrum (from its correlation, :attr:`~analysis.gap.evidence.residuals.Residuals.corr`),
    for the ``(dof, zone)`` pairs given: ``[{"dof", "medium", "peak_hz", "level", "local"}]`` of
    those that pass :data:`PERIODIC_LEVEL` and :data:`PERIODIC_NARROW`."""
    dt = float(np.median(ev.prep.h))
    res = ev.res
    out = []
    for dof, zone in pairs:
        d, zn = DOFS.index(dof), ZONES.index(zone)
        spec = ev.spectrum(z[:, d], zn, min_run, 512)
        if spec is None:
            continue
        f, psd = spec
        corr = res.corr[min(zn, 2), d]
        lags = np.arange(len(corr)) - len(corr) // 2
        expected = 2 * dt * np.real(np.exp(-2j * np.pi * np.outer(f, lags) * dt) @ corr)
        band = (f > 0.1) & (f < 5.0) & (expected > 1e-3 * expected.max())
        if band.sum() < 5:
            continue
        ratio = psd[band] / expected[band]
        i = int(np.argmax(ratio))
        # narrow: against its neighbours a few bins away (a drift's red spectrum is not), and
        # not at the band's low edge
        near = np.r_[ratio[max(i - 6, 0):max(i - 1, 0)], ratio[i + 2:i + 7]]
        local = float(np.median(near)) if len(near) else math.inf
        if i >= 2 and ratio[i] > PERIODIC_LEVEL and ratio[i] > PERIODIC_NARROW * local:
            out.append({"dof": dof, "medium": zone, "peak_hz": float(f[band][i]), "level": float(ratio[i]),
                        "local": local})
    return out
