"""The JSON of a diagnosis: CONTRACTS' keys (``verdict``, ``where``, ``cause``, ``causes``,
``candidates``, ``gap``) and the extra ones (``explained``, ``ceiling``, ``model``,
``shrink_table``, the noise, the log, the checks, the surface, the notes, ...), read off the
stage objects: the log and its surface, the checks, the evidence and the attribution.
"""

from __future__ import annotations

import math

import numpy as np

from ..causes.attribution import REASONS, THRESHOLDS
from ..evidence.evidence import Evidence
from ..evidence.switching import THRESHOLDS as SWITCHING_THRESHOLDS
from ..evidence.where import Z_CELL, ZONES
from ..log.flightlog import STATE_COLUMNS
from ..log.surface import Surface

__all__ = ["diagnosis_json", "clean"]


def diagnosis_json(d) -> dict:
    """The JSON object of CONTRACTS of a :class:`~analysis.gap.diagnose.Diagnosis`, with extra keys
    (numpy scalars and non-finite numbers as they are: :func:`clean` makes it JSON-safe)."""
    a, ev = d.attribution, d.evidence
    prep, res, wm, seg = ev.prep, ev.res, ev.where, ev.seg
    cands = [{"name": r.name, "held_out_explained": _f(r.held_out_explained),
              "extrapolation_explained": _f(r.extrapolation_explained),
              "params": {k: float(v) for k, v in r.params.items()},
              "params_se": r.standard_errors()} for r in a.singles]
    spectra = [{"dof": k[0], "medium": k[1], "peak_hz": v["peak_hz"], "peak_ratio": v["peak_ratio"]}
               for k, v in wm.spectra.items()]
    top_cells = sorted((c for c in wm.cells if c["z"] > 4.0), key=lambda c: -c["excess"])[:12]
    media = np.bincount(prep.medium, minlength=3) * float(np.median(prep.h))
    return {
        "verdict": a.verdict,
        "where": [{"dof": w["dof"], "medium": w["medium"], "share": w["share"]} for w in wm.where],
        "cause": a.cause,
        "causes": list(a.causes),
        "candidates": cands,
        "gap": a.shrink.gap(),
        "explained": _f(a.explained),
        "importance": {k: _f(v) for k, v in a.importance.items()},
        "cause_shrink": {k: _f(v) for k, v in a.shrinks.items()},
        "implausible": a.implausible,
        "lookalikes": a.lookalikes,
        "switching": None if ev.switching is None else ev.switching.to_json(),
        "increments": {k: _f(v) for k, v in a.increments.items()},
        "remainder": [r.to_json() for r in a.remainder_fits],
        "ceiling": None if a.ceiling is None else _f(a.ceiling.explained),
        "remainder_ceiling": None if a.remainder is None else _f(a.remainder.explained),
        "model": {"effects": list(a.causes), "params": a.fitted_parameters(),
                  "params_se": {} if a.joint is None else a.joint.standard_errors()},
        "tests": [{"name": t.name, "share": _f(t.share), "z_gain": _f(t.z_gain),
                   "worst_fold_z": _f(t.worst_fold_z), "extrapolation": _f(t.extrapolation),
                   "accepted": t.accepted, "reason": t.reason} for t in a.tests],
        "shrink_table": a.shrink.table(),
        "where_cells": top_cells,
        "spectra": spectra,
        "noise": {c: float(s) for c, s in zip(STATE_COLUMNS, res.noise.sigma)},
        "noise_model": res.noise.to_json(),
        "noise_compare": _noise_compare(ev),
        "log": {"source": d.log.source, "samples": len(d.log), "duration_s": d.log.duration,
                "media_s": {ZONES[i]: float(media[i]) for i in range(3)},
                "segments": len(seg), "folds": seg.n_folds,
                "extrapolation_segments": [[float(prep.t[seg.start[s]]),
                                            float(prep.t[min(seg.stop[s], prep.n - 1)])]
                                           for s in seg.extrapolation]},
        "measured": a.measured,
        "checks": [c.to_json() for c in d.checks],
        "thresholds": dict(THRESHOLDS, z_cell=Z_CELL, **SWITCHING_THRESHOLDS),
        "threshold_reasons": dict(REASONS),
        "surface": _surface_json(d.surface),
        "mapping": d.log.meta.get("mapping"),
        "notes": list(a.notes) + ([] if d.surface is None else list(d.surface.notes)),
        "timings_s": {k: round(v, 3) for k, v in d.timings.items()},
    }


def _surface_json(s: Surface | None) -> dict:
    """The surface used (a log given without one: its own ``z = 0``, CONTRACTS)."""
    if s is None:
        return {"z": 0.0, "se": None, "source": "log", "shift": 0.0, "method": "the log's z = 0 (CONTRACTS)",
                "estimate": None, "notes": []}
    return s.to_json()


def _noise_compare(ev: Evidence) -> dict:
    """Per state column: the noise estimated from the data and the estimator's own (the
    median of the log's ``sigma_*`` column), where the log has it."""
    own = ev.log_sigmas
    return {c: {"data": float(ev.res.data_noise.sigma[j]), "log": own[c]}
            for j, c in enumerate(STATE_COLUMNS) if c in own}


def clean(obj):
    """JSON-safe copy: numpy scalars to Python, NaN and infinities to None."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


def _f(v):
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None
