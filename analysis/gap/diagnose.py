"""``alioth diagnose``: where the model and a flight log differ, which effect causes it, and
how far the gap shrinks once it is added.

The pipeline, one module per step:

1. :mod:`~analysis.gap.logs` reads and validates the log (:mod:`~analysis.gap.ulog` maps a
   PX4 ULog); :mod:`~analysis.gap.surface` shifts its ``z`` so that ``z = 0`` is the water
   surface (given, estimated, or the CSV's own); :mod:`~analysis.gap.sanity` refuses one that
   cannot be right (a wrong frame, inconsistent kinematics, motion against gravity);
2. :mod:`~analysis.gap.residuals`: weak-form acceleration residuals of the nominal model and
   their noise floor, from the data (:mod:`~analysis.gap.noise`); the band at the surface where
   plausible switching laws disagree is left out unless the flight says the model's law holds
   there (:mod:`~analysis.gap.switching`);
3. :mod:`~analysis.gap.where`: the residual map (DOF x medium x beta x speed) and spectra;
4. :mod:`~analysis.gap.segments`: whole segments, cross-validation folds, the extrapolation
   hold-out;
5. :mod:`~analysis.gap.attribution` with :mod:`~analysis.gap.library` and
   :mod:`~analysis.gap.fitting`: the candidates fitted and scored, the causes and the verdict,
   with the black-box ceiling of :mod:`~analysis.gap.ceiling`;
6. :mod:`~analysis.gap.shrink`: held-out windows re-simulated before and after; a cause is
   named only if it shrinks that gap by :data:`~analysis.gap.attribution.CAUSE_SHRINK`, and
   fitted values outside their plausible ranges (:data:`~analysis.gap.library.PLAUSIBLE`)
   keep the verdict from ``explained``;
7. :mod:`~analysis.gap.lookalikes`: candidates that explain as much as a cause, and what data
   would tell them apart.

:func:`diagnose` returns a :class:`Diagnosis`; :meth:`Diagnosis.to_json` is the JSON of
CONTRACTS (with extra keys: ``explained``, ``ceiling``, ``model``, ``shrink_table``, ...).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from model.parameters import Parameters

from .attribution import CAUSE_SHRINK, EXPLAINED_SHRINK, THRESHOLDS, Attribution, attribute
from .engine import Engine
from .logs import STATE_COLUMNS, FlightLog
from .measured import fit_measured
from .noise import log_sigmas
from .residuals import Prepared, Residuals, model_change, prepare, residuals
from .sanity import Refusals, refuse
from .segments import Segments, make_segments
from .shrink import ShrinkResult, shrink
from .surface import Surface
from .fitting import FitContext
from .library import implausible, plausible_ranges
from .lookalikes import lookalikes
from .switching import SwitchingCheck, check_switching
from .timing import LAG_EFFECTS, ON_TIME, fit_delay, on_time
from .where import ZONES, WhereMap, periodic_remainder, where_map

__all__ = ["Settings", "Diagnosis", "diagnose", "DELAY_MARGIN"]

#: A lag cause is not named where a pure command delay explains at least its held-out share
#: less DELAY_MARGIN.
DELAY_MARGIN = 0.05


@dataclass(frozen=True)
class Settings:
    """Settings of the diagnosis (defaults documented in docs/diagnosis.md).

    Attributes
    ----------
    kernel_s : float
        Length of the residuals' test function (s).
    segment_s : float
        Nominal segment length (s).
    n_folds : int
        Cross-validation folds.
    window_s : float
        Simulation window of the shrink (s).
    max_fit_samples : int
        Most intervals used for the fits and scores (long logs: a spread subset of segments).
    max_windows : int
        Most simulation windows.
    ceiling : bool
        Compute the black-box ceiling.
    noise : str
        ``"data"`` (the noise model estimated from the log's data) or ``"log"`` (its standard
        deviations from the estimator's variances the log carries, ``sigma_*`` columns).
    refusals : Refusals
        Thresholds of the refusal checks, and the checks to skip.
    """

    kernel_s: float = 0.3
    segment_s: float = 5.0
    n_folds: int = 5
    window_s: float = 1.0
    max_fit_samples: int = 150_000
    max_windows: int = 240
    ceiling: bool = True
    noise: str = "data"
    refusals: Refusals = Refusals()


@dataclass
class Diagnosis:
    """The result of :func:`diagnose` (its parts are kept for the report)."""

    log: FlightLog
    prep: Prepared
    res: Residuals
    where: WhereMap
    seg: Segments
    attribution: Attribution
    shrink: ShrinkResult
    params: Parameters
    timings: dict = field(default_factory=dict)
    measured: dict = field(default_factory=dict)
    flags: list = field(default_factory=list)
    lookalikes: list = field(default_factory=list)
    delay: object = None
    surface: Surface | None = None
    switching: SwitchingCheck | None = None
    checks: list = field(default_factory=list)

    @property
    def verdict(self) -> str:
        return self.attribution.verdict

    @property
    def causes(self) -> list:
        return list(self.attribution.causes)

    @property
    def cause(self):
        return self.causes[0] if self.causes else None

    def fitted_parameters(self) -> dict:
        """Parameter values of the causes (all-training joint fit): switch them on by name."""
        j = self.attribution.joint
        return {} if j is None else {k: float(v) for k, v in j.params.items()}

    def gap(self) -> dict:
        """CONTRACTS' ``gap``: simulation error above the noise floor, before and after."""
        return _gap(self.shrink)

    def to_json(self) -> dict:
        """The JSON object of CONTRACTS, with extra keys (non-finite numbers become null)."""
        return _clean(self._json())

    def _json(self) -> dict:
        a = self.attribution
        cands = [{"name": r.name, "held_out_explained": _f(r.held_out_explained),
                  "extrapolation_explained": _f(r.extrapolation_explained),
                  "params": {k: float(v) for k, v in r.params.items()},
                  "params_se": r.standard_errors()} for r in a.singles]
        spectra = [{"dof": k[0], "medium": k[1], "peak_hz": v["peak_hz"], "peak_ratio": v["peak_ratio"]}
                   for k, v in self.where.spectra.items()]
        top_cells = sorted((c for c in self.where.cells if c["z"] > 4.0), key=lambda c: -c["excess"])[:12]
        media = np.bincount(self.prep.medium, minlength=3) * float(np.median(self.prep.h))
        return {
            "verdict": a.verdict,
            "where": [{"dof": w["dof"], "medium": w["medium"], "share": w["share"]} for w in self.where.where],
            "cause": self.cause,
            "causes": self.causes,
            "candidates": cands,
            "gap": self.gap(),
            "explained": _f(a.explained),
            "importance": {k: _f(v) for k, v in a.importance.items()},
            "cause_shrink": {k: _f(v) for k, v in a.shrinks.items()},
            "implausible": self.flags,
            "lookalikes": self.lookalikes,
            "switching": None if self.switching is None else self.switching.to_json(),
            "delay": None if self.delay is None else self.delay.to_json(),
            "ceiling": None if a.ceiling is None else _f(a.ceiling.explained),
            "remainder_ceiling": None if a.remainder is None else _f(a.remainder.explained),
            "model": {"effects": self.causes, "params": self.fitted_parameters(),
                      "params_se": {} if a.joint is None else a.joint.standard_errors()},
            "tests": [{"name": t.name, "share": _f(t.share), "z_gain": _f(t.z_gain),
                       "worst_fold_z": _f(t.worst_fold_z), "extrapolation": _f(t.extrapolation),
                       "accepted": t.accepted, "reason": t.reason} for t in a.tests],
            "shrink_table": self.shrink.table(),
            "where_cells": top_cells,
            "spectra": spectra,
            "noise": {c: float(s) for c, s in zip(STATE_COLUMNS, self.res.noise.sigma)},
            "noise_model": self.res.noise.to_json(),
            "noise_compare": _noise_compare(self.res, self.log),
            "log": {"source": self.log.source, "samples": len(self.log), "duration_s": self.log.duration,
                    "media_s": {ZONES[i]: float(media[i]) for i in range(3)},
                    "segments": len(self.seg), "folds": self.seg.n_folds,
                    "extrapolation_segments": [[float(self.prep.t[self.seg.start[s]]),
                                                float(self.prep.t[min(self.seg.stop[s], self.prep.n - 1)])]
                                               for s in self.seg.extrapolation]},
            "measured": self.measured,
            "checks": [c.to_json() for c in self.checks],
            "thresholds": dict(THRESHOLDS, z_cell=4.0),
            "surface": _surface_json(self.surface),
            "mapping": self.log.meta.get("mapping"),
            "notes": list(a.notes) + ([] if self.surface is None else list(self.surface.notes)),
            "timings_s": {k: round(v, 3) for k, v in self.timings.items()},
        }


def _surface_json(s: Surface | None) -> dict:
    """The surface used (a log given without one: its own ``z = 0``, CONTRACTS)."""
    if s is None:
        return {"z": 0.0, "se": None, "source": "log", "shift": 0.0, "method": "the log's z = 0 (CONTRACTS)",
                "estimate": None, "notes": []}
    return s.to_json()


def _noise_compare(res: Residuals, log: FlightLog) -> dict:
    """Per state column: the noise estimated from the data and the estimator's own (the
    median of the log's ``sigma_*`` column), where the log has it."""
    own = log_sigmas(log.extra)
    return {c: {"data": float(res.data_noise.sigma[j]), "log": own[c]}
            for j, c in enumerate(STATE_COLUMNS) if c in own}


def _gap(s: ShrinkResult) -> dict:
    fl = s.gap_floor
    before = math.sqrt(max(s.gap_before**2 - fl**2, 0.0))
    after = math.sqrt(max(s.gap_after**2 - fl**2, 0.0))
    shr = 1.0 - after / before if before > 0 else 0.0
    return {"before": before, "after": after, "shrink": shr, "raw_before": s.gap_before,
            "raw_after": s.gap_after, "floor": fl, "unit": "m/s (rotor hub velocity, RMS)",
            "window_s": s.window_s, "windows": int(s.focus.sum()) if s.focus is not None else len(s.windows),
            "windows_ill_conditioned": s.dropped, "all_windows": s.overall()}


def _clean(obj):
    """JSON-safe copy: numpy scalars to Python, NaN and infinities to None."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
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


def diagnose(log: FlightLog, params: Parameters | None = None, settings: Settings | None = None,
             surface: Surface | None = None) -> Diagnosis:
    """Diagnose the sim-to-real gap of a validated flight log (see the module docstring).

    Parameters
    ----------
    log : FlightLog
        A validated log (:func:`analysis.gap.logs.read_log`).
    params : Parameters, optional
        The nominal model (default Table I).
    settings : Settings, optional
    surface : Surface, optional
        Where the water surface is in the log's frame (:func:`analysis.gap.surface.resolve_surface`):
        the log's ``z`` is shifted by it first. Default: the log's ``z = 0``.

    Returns
    -------
    Diagnosis

    Raises
    ------
    RefusedLogError
        A ``FrameError``, ``KinematicsError`` or ``GravityError`` of :func:`analysis.gap.sanity.refuse`
        (before any fit) for a log that cannot be right.
    """
    if surface is not None:
        log = surface.apply(log)
    st = settings or Settings()
    P = params or Parameters()
    timings = {}
    t0 = time.perf_counter()
    checks = refuse(log, P, st.refusals)  # before any fit: a log that cannot be right
    timings["checks"] = time.perf_counter() - t0
    engine = Engine()
    prep = prepare(log, P, st.kernel_s)
    prep, switching = check_switching(prep, engine)
    res = residuals(prep, engine, st.noise)
    timings["residuals"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    wm = where_map(prep, res)
    seg = make_segments(prep, st.segment_s, st.n_folds, max_samples=st.max_fit_samples)
    ctx = FitContext(prep, res, seg, engine, wm.mask)
    timings["where"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    att = attribute(ctx, wm, with_ceiling=st.ceiling)
    delay = _delay_check(ctx, att)
    timings["attribution"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    z2 = np.where(res.usable[:, None], res.z_used**2 - 1.0, 0.0)

    def models(joint):
        if joint is None:
            return {}, P
        return ({f: P.replace(**joint.fold_params[f]) for f in range(seg.n_folds)}, P.replace(**joint.params))

    def resimulate(joint, base=None, where_it_acts=False):
        """Held-out windows with ``joint`` against ``base`` (default nominal), where the gap
        lies or (``where_it_acts``) where ``joint`` removes most of the significant excess
        that ``base`` leaves."""
        by_fold, fitted = models(joint)
        weights = _gain(prep, res, engine, joint, base) if where_it_acts else z2
        base_fold, base_all = models(base) if base is not None else (None, None)
        return shrink(prep, seg, by_fold, fitted, window=st.window_s, max_windows=st.max_windows,
                      significant=wm.mask, excess=weights, noise=res.noise, base_by_fold=base_fold,
                      base_all=base_all)

    sr = _named_causes(att, resimulate)
    timings["shrink"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    flags, alike = _judge(att, prep, res, engine, wm, sr, switching)
    measured = fit_measured(prep)
    timings["judgement"] = time.perf_counter() - t1
    timings["total"] = time.perf_counter() - t0
    return Diagnosis(log, prep, res, wm, seg, att, sr, P, timings, measured, flags, alike, delay, surface, switching,
                     checks)


def _judge(att: Attribution, prep: Prepared, res: Residuals, engine: Engine, wm: WhereMap, sr: ShrinkResult,
           switching: SwitchingCheck) -> tuple[list, list]:
    """What keeps a verdict from ``explained`` once the causes are named, each said in
    ``notes``: fitted values beyond their plausible ranges, a periodic remainder, a held-out
    simulation gap that shrinks too little; and the look-alikes of the causes and the
    switching band, reported. Returns the implausible values and the look-alikes."""
    flags = implausible(att.joint.params, plausible_ranges(prep)) if att.joint is not None else []
    if flags:
        att.notes.append("fitted at or beyond the edge of a plausible range: " + "; ".join(
            f"{f['name']} = {f['value']:.4g} (plausible {f['range'][0]:.4g}..{f['range'][1]:.4g}: {f['why']})"
            for f in flags))
    periodic = []
    if att.joint is not None:
        z_after = res.z_used - model_change(prep, res, engine, att.joint.params)
        periodic = periodic_remainder(prep, res, z_after, [(w["dof"], w["medium"]) for w in wm.where[:4]])
        for pk in periodic:
            att.notes.append(f"a periodic remainder at {pk['peak_hz']:.2f} Hz in {pk['dof']} ({pk['medium']}), "
                             f"{pk['level']:.0f} times the noise's spectrum: a forcing outside the library "
                             f"(waves, a vibration)")
    shrunk = _gap(sr)["shrink"]
    if att.verdict == "explained" and att.joint is not None and shrunk < EXPLAINED_SHRINK:
        att.notes.append(f"adding the causes shrinks the held-out simulation gap by {shrunk:.0%} only "
                         f"(explained needs {EXPLAINED_SHRINK:.0%}): a structured remainder the residual "
                         f"accelerations hide")
    if att.verdict == "explained" and (flags or periodic or shrunk < EXPLAINED_SHRINK):
        att.verdict = "partly_explained"
    alike = lookalikes(prep, res, att, engine)
    for a in alike:
        att.notes.append(f"{a['name']} explains nearly as much as {a['of']} ({a['held_out_explained']:.0%} against "
                         f"{a['cause_held_out_explained']:.0%} of the held-out excess): {a['advice']}")
    if not switching.trusted:
        att.notes.append(f"at the surface the flight fits another switching law better than the model's "
                         f"(best: {switching.best}): the {switching.intervals} intervals within a few millimetres "
                         f"of where the laws disagree are left out")
    return flags, alike


def _delay_check(ctx: FitContext, att: Attribution):
    """A motor or servo lag among the causes is not named where a pure delay of the commands
    explains as much and the other actuators' commands do not plainly act on time
    (:mod:`analysis.gap.timing`): the log cannot tell a lag on the vehicle from states logged
    late. Returns the delay fit (None if no lag was accepted)."""
    lags = [(k, name) for k in range(len(att.stages)) for name in att.added(k) if name in LAG_EFFECTS]
    if not lags:
        return None
    fit = fit_delay(ctx)
    k, name = lags[0]
    stage = att.stages[k]
    share = (next(r.held_out_explained for r in att.singles if r.name == name) if len(att.added(k)) == 1
             else stage.held_out_explained)
    worse = on_time(ctx, fit.delay, LAG_EFFECTS[name])
    fit.others_on_time = worse
    if fit.held_out_explained >= share - DELAY_MARGIN and worse < ON_TIME:
        att.keep_first(k, f"a pure delay of the commands by {fit.delay * 1e3:.0f} ms explains "
                          f"{fit.held_out_explained:.0%} of the held-out excess, as much as {name} "
                          f"({share:.0%}): the log cannot tell a lag on the vehicle from states logged late "
                          f"(an estimator's or a logger's delay, an ESC's dead time); {name} is not named. "
                          f"Check the log's timestamps, or step the commands and compare the response's shape")
    return fit


def _gain(prep: Prepared, res: Residuals, engine: Engine, joint, base) -> np.ndarray:
    """Per interval and DOF, how much of the residual's energy ``z^2`` the model ``joint``
    removes against ``base`` (positive part; the nominal model if None)."""
    z0 = res.z_used
    zb = z0 if base is None else z0 - model_change(prep, res, engine, base.params)
    zj = z0 - model_change(prep, res, engine, joint.params)
    return np.maximum(zb**2 - zj**2, 0.0)


def _named_causes(att: Attribution, resimulate) -> ShrinkResult:
    """Re-simulate the held-out windows with the causes added one by one (acceptance order)
    and keep a cause only if, where it acts (the windows where it removes most of the residual
    the causes before it leave), it shrinks the simulation gap they leave by at least
    :data:`CAUSE_SHRINK`: a term that fits the residual accelerations but does not bring the
    simulation closer to the flight is listed, never named. Returns the re-simulation of the
    kept causes against the nominal model, where the gap lies (CONTRACTS' ``gap``)."""
    previous = None
    for k, stage in enumerate(att.stages):
        g = _gap(resimulate(stage, previous, where_it_acts=True))
        gain = 1.0 - g["after"] / g["before"] if g["before"] > 0 else 0.0
        name = " and ".join(att.added(k))
        att.shrinks.update({n: gain for n in att.added(k)})
        if gain < CAUSE_SHRINK:
            att.keep_first(k, f"{name} fits the residual accelerations (held-out share "
                              f"{stage.held_out_explained:.0%}) but shrinks the held-out simulation gap where it "
                              f"acts by {gain:.0%} only (a cause needs {CAUSE_SHRINK:.0%}): listed, not named")
            break
        previous = stage
    return resimulate(att.joint)
