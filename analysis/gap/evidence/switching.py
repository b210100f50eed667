"""Does the model's own switching law hold at the surface of this flight?

Near the surface the model's medium hangs on its switching law (15): the CoB depth, ``z_delta``
and a hysteresis band that is a simulator's device. Plausible laws (no band, a few millimetres
off ``z_delta``, each propeller on its own depth, a short blend) disagree there, and where they
do, a propeller spinning at air speed gets 640 times the thrust under one law and not under the
other: the residual in that band measures the switching law, not the physics
(:func:`analysis.gap.evidence.prepare.switching_ambiguous`).

The band is left out of the diagnosis unless the flight says the model's law holds there:
the increment errors of the band's intervals, summed over 50-ms chunks, are scored under every
plausible law (the
model's; no hysteresis; ``z_delta`` moved by the margin, with and without hysteresis; each
propeller on its own hub depth, a sharp or a 1-cm blend). If none fits clearly better than the
model's own (by :data:`TRUST_PER_ROOT` times the root of the number of chunks in chi-square), and the model's law misfits the band no
more than :data:`BAND_FACTOR` times the trusted intervals, the band is trusted and used like any
other data, and effects that act right at the surface (a thrust loss, a partly wet hull) stay
visible. Else it is left out and the law that fits best is reported (JSON ``switching``): it is
not a cause, since within the band no law can be told from the noise of the depth, but the user
may want to know.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..plant.engine import Engine
from .prepare import SWITCH_MARGIN, Prepared

__all__ = ["TRUST_PER_ROOT", "BAND_FACTOR", "THRESHOLDS", "SwitchingCheck", "check_switching"]

#: A plausible law must beat the model's own by TRUST_PER_ROOT sqrt(n) in chi-square (``n`` the
#: band's chunks) for the band to be left out: the scatter of a difference of two chi-squares of
#: ``6 n`` terms grows as ``sqrt(n)`` (10 at the 25 chunks of the standard mission's band).
TRUST_PER_ROOT = 2.0
#: The band is left out too where the model's law misfits it by more than BAND_FACTOR times
#: the misfit of the trusted intervals (no plausible law is right there either).
BAND_FACTOR = 2.0
#: Length (s) of the chunks over which the increment errors are summed.
CHUNK_S = 0.05
#: The thresholds of the check, by name (in the JSON's ``thresholds``).
THRESHOLDS = {"switching_trust_per_root": TRUST_PER_ROOT, "switching_band_factor": BAND_FACTOR,
              "switching_chunk_s": CHUNK_S}


#: Half widths (m) of the propellers' own blends among the plausible laws: a sharp one (a level
#: disc crossing at once) and one over most of a blade's radius.
LAW_BLENDS = (0.0015, 0.02)


def _laws(P) -> dict:
    """Name -> parameter overrides of each plausible switching law."""
    zd, zh, m = P["z_delta"], P["z_hyst"], SWITCH_MARGIN
    laws = {"model": {}}
    laws["no hysteresis"] = {"z_hyst": 0.0}
    for dz in (-m, m):
        laws[f"z_delta {dz * 1e3:+.0f} mm"] = {"z_delta": zd + dz}
        laws[f"z_delta {dz * 1e3:+.0f} mm, no hysteresis"] = {"z_delta": zd + dz, "z_hyst": 0.0}
    for w in LAW_BLENDS:
        for d in (-m, 0.0, m):
            laws[f"own depths, blend +-{w * 1e3:.0f} mm at {d * 1e3:+.0f} mm"] = {"w_switch": w, "d_switch": d}
    return laws


@dataclass
class SwitchingCheck:
    """The outcome: ``trusted`` (the band used), the chi-square of each law on the band's
    intervals, and the best law."""

    trusted: bool
    intervals: int
    chi2: dict = field(default_factory=dict)
    best: str = "model"
    per_interval: float = 0.0
    reference: float = 0.0
    margin: float = 0.0
    #: law -> chi-square of each chunk (the cross-validation of a law named as a cause)
    chunk_chi2: dict = field(default_factory=dict, repr=False)
    #: the first interval of each chunk
    chunk_rows: np.ndarray | None = field(default=None, repr=False)
    #: law -> its parameter overrides
    laws: dict = field(default_factory=dict, repr=False)
    #: the chunks (interval indices of each) and the noise scale of their sums (6,)
    chunks: list = field(default_factory=list, repr=False)
    sig: np.ndarray | None = field(default=None, repr=False)

    def chunk_chi2_with(self, prep: Prepared, engine: Engine, P) -> dict:
        """Law -> chi-square of each chunk with the plant ``P`` (the nominal model and the
        causes named so far) under that law: the crossings judged on top of the causes."""
        if not self.chunks:
            return {name: np.zeros(0) for name in self.laws}
        rows = np.concatenate(self.chunks)
        return {name: _chunk_chi2(prep, prep.increments(P.replace(**over), engine, rows=rows), rows, self.chunks,
                                  self.sig) for name, over in self.laws.items()}

    def to_json(self) -> dict:
        return {"trusted": self.trusted, "intervals": self.intervals, "best_law": self.best,
                "chi2": {k: float(v) for k, v in self.chi2.items()}, "trust_margin": float(self.margin),
                "chi2_per_chunk": float(self.per_interval), "reference_per_chunk": float(self.reference),
                "band_factor": BAND_FACTOR, "chunk_s": CHUNK_S}


def _chunks(rows: np.ndarray, length: int) -> list:
    """``rows`` (sorted interval indices) cut into contiguous pieces of at most ``length``."""
    if len(rows) == 0:
        return []
    runs = np.split(rows, np.flatnonzero(np.diff(rows) > 1) + 1)
    return [run[i:i + length] for run in runs for i in range(0, len(run), length)]


def _chunk_chi2(prep: Prepared, pred: np.ndarray, rows: np.ndarray, chunks: list, sig: np.ndarray) -> np.ndarray:
    """Chi-square of each chunk's summed increment errors: over a chunk the velocity noise
    telescopes (its variance stays that of two samples) while a model error adds up, so the
    statistic does not lose power as the sampling rate rises."""
    err = prep.dnu[rows] - pred
    pos = {int(r): i for i, r in enumerate(rows)}
    sums = np.array([err[[pos[int(r)] for r in c]].sum(axis=0) for c in chunks])
    return np.sum((sums / sig) ** 2, axis=1)


def check_switching(prep: Prepared, engine: Engine) -> tuple[Prepared, SwitchingCheck]:
    """Score the plausible laws on the band and return the Prepared to diagnose with (the band
    trusted or not) and the check. The statistic sums the increment errors over chunks of
    :data:`CHUNK_S` (:func:`_chunk_chi2`)."""
    if prep.band is None or not prep.band.any():
        return prep, SwitchingCheck(True, 0)
    valid_t, _ = prep.band_trusted
    rows = np.flatnonzero(valid_t & ~prep.valid)
    if len(rows) == 0:
        return prep.trusting_band(), SwitchingCheck(True, 0)
    length = max(1, int(round(CHUNK_S / float(np.median(prep.h)))))
    chunks = _chunks(rows, length)
    sig = np.maximum(np.sqrt(2.0) * prep.sigma[6:12], 1e-9)  # two samples' white noise
    chi2, per = {}, {}
    laws = _laws(prep.params)
    for name, over in laws.items():
        pred = prep.increments(prep.params.replace(**over), engine, rows=rows)
        per[name] = _chunk_chi2(prep, pred, rows, chunks, sig)
        chi2[name] = float(per[name].sum())
    best = min(chi2, key=chi2.get)
    # the same statistic where the medium is not in doubt: the median chunk of the trusted
    # intervals (a chi-square of 6 has its median at 5.35 of its mean 6)
    rest = np.flatnonzero(prep.valid)
    rest_chunks = [c for c in _chunks(rest, length) if len(c) == length]
    pred = prep.increments(prep.params, engine, rows=rest)
    reference = float(np.median(_chunk_chi2(prep, pred, rest, rest_chunks, sig))) * 6.0 / 5.35
    per_chunk = chi2["model"] / len(chunks)
    margin = TRUST_PER_ROOT * math.sqrt(len(chunks))
    trusted = chi2["model"] <= chi2[best] + margin and per_chunk <= BAND_FACTOR * reference
    check = SwitchingCheck(trusted, int(len(rows)), chi2, best, per_chunk, reference, margin, per,
                           np.array([int(c[0]) for c in chunks]), laws, chunks, sig)
    return (prep.trusting_band() if trusted else prep), check
