"""``alioth diagnose``: where the model and a flight log differ, which effect causes it, and
how far the gap shrinks once it is added.

The pipeline, one stage after the other, each handing one object forward (a stage reads only
the objects of the stages before it):

1. **the log** (:mod:`analysis.gap.log`): read and validated, PX4 ULogs mapped, ``z`` shifted so
   that ``z = 0`` is the water surface (:class:`~analysis.gap.log.surface.Surface`: given,
   estimated, or the CSV's own). Object: the :class:`~analysis.gap.log.flightlog.FlightLog`,
   immutable.
2. **the checks** (:mod:`analysis.gap.checks`): a log that cannot be right (a wrong frame,
   inconsistent kinematics, motion against gravity) is refused before any fit
   (:func:`~analysis.gap.checks.refusals.refuse`). Object: the list of
   :class:`~analysis.gap.checks.refusals.CheckResult`.
3. **the evidence** (:mod:`analysis.gap.evidence`): the log prepared (smoothed, the media, the
   trusted intervals: :func:`~analysis.gap.evidence.prepare.prepare`); the band at the surface
   where plausible switching laws disagree, trusted only if the flight says the model's law
   holds there (:func:`~analysis.gap.evidence.switching.check_switching`); the nominal model's
   weak-form residuals and their noise floor, from the data
   (:func:`~analysis.gap.evidence.residuals.residuals`, :mod:`~analysis.gap.evidence.noise`);
   the residual map (DOF x medium x beta x speed) and spectra
   (:func:`~analysis.gap.evidence.where.where_map`); whole segments, cross-validation folds, the
   extrapolation hold-out (:func:`~analysis.gap.evidence.segments.make_segments`). Object: the
   :class:`~analysis.gap.evidence.evidence.Evidence`.
4. **the causes** (:mod:`analysis.gap.causes`): every candidate of the library fitted and scored
   on held-out segments, the causes selected forward, each judged by what it adds over the
   causes before it, held out, and named only if re-simulating the held-out windows where it
   acts brings the simulation closer (:func:`~analysis.gap.causes.attribution.attribute`,
   :class:`~analysis.gap.causes.naming.Resimulator`); where the flight fits another switching
   law than the model's at the surface, the causes are selected on the evidence with the surface
   band in and re-simulated across the surface, that law one candidate among them,
   ``surface_switching`` (:func:`_with_its_law`); what the gap the causes leave depends on
   (:mod:`~analysis.gap.causes.dictionary`); what keeps the verdict from ``explained``
   (values outside their plausible ranges, a periodic remainder) and the look-alikes
   (:func:`~analysis.gap.causes.judgement.judge`); the lags fitted to measured actuator signals
   (:func:`~analysis.gap.causes.measured.fit_measured`). Object: the
   :class:`~analysis.gap.causes.attribution.Attribution`.
5. **the output** (:mod:`analysis.gap.output`): the JSON
   (:func:`~analysis.gap.output.record.diagnosis_json`), the HTML report, the calibrated FMU.

:func:`diagnose` runs steps 2 to 4 on a log read by step 1 and returns a :class:`Diagnosis` (the
stage objects); :meth:`Diagnosis.to_json` is the JSON of CONTRACTS (with extra keys:
``explained``, ``ceiling``, ``model``, ``shrink_table``, ...).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from model.parameters import Parameters

from .causes.attribution import Attribution, Test, attribute
from .causes.fitting import FitContext, fit_candidate
from .causes.judgement import judge
from .causes.library import LIBRARY, Candidate
from .causes.measured import fit_measured
from .causes.naming import Resimulator
from .checks.refusals import Refusals, refuse
from .evidence.evidence import Evidence
from .evidence.prepare import prepare
from .evidence.residuals import residuals
from .evidence.segments import make_segments
from .evidence.switching import TRUST_PER_ROOT, check_switching
from .evidence.where import where_map
from .log.flightlog import FlightLog
from .log.surface import Surface
from .output.record import clean, diagnosis_json
from .plant.engine import Engine

__all__ = ["Settings", "Diagnosis", "diagnose"]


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
    """The result of :func:`diagnose`: the stage objects, for the JSON and the report.

    Attributes
    ----------
    log : FlightLog
        The log diagnosed (its ``z`` shifted to the surface).
    surface : Surface or None
        The water surface used (None: the log's own ``z = 0``).
    checks : list of CheckResult
        The refusal checks (all passed or not applicable).
    evidence : Evidence
    attribution : Attribution
    params : Parameters
        The nominal model.
    timings : dict
        Wall-clock time of each step (s).
    """

    log: FlightLog
    surface: Surface | None
    checks: list
    evidence: Evidence
    attribution: Attribution
    params: Parameters
    timings: dict = field(default_factory=dict)

    @property
    def verdict(self) -> str:
        return self.attribution.verdict

    @property
    def causes(self) -> list:
        return list(self.attribution.causes)

    @property
    def cause(self):
        return self.attribution.cause

    def fitted_parameters(self) -> dict:
        """Parameter values of the causes (all-training joint fit): switch them on by name."""
        return self.attribution.fitted_parameters()

    def gap(self) -> dict:
        """CONTRACTS' ``gap``: simulation error above the noise floor, before and after."""
        return self.attribution.shrink.gap()

    def to_json(self) -> dict:
        """The JSON object of CONTRACTS, with extra keys (non-finite numbers become null)."""
        return clean(diagnosis_json(self))


def diagnose(log: FlightLog, params: Parameters | None = None, settings: Settings | None = None,
             surface: Surface | None = None) -> Diagnosis:
    """Diagnose the sim-to-real gap of a validated flight log (see the module docstring).

    Parameters
    ----------
    log : FlightLog
        A validated log (:func:`analysis.gap.log.read.read_log`).
    params : Parameters, optional
        The nominal model (default Table I).
    settings : Settings, optional
    surface : Surface, optional
        Where the water surface is in the log's frame
        (:func:`analysis.gap.log.surface.resolve_surface`): the log's ``z`` is shifted by it
        first. Default: the log's ``z = 0``.

    Returns
    -------
    Diagnosis

    Raises
    ------
    RefusedLogError
        A ``FrameError``, ``KinematicsError`` or ``GravityError`` of
        :func:`analysis.gap.checks.refusals.refuse` (before any fit) for a log that cannot be right.
    """
    # 1. the log, z = 0 at the surface
    if surface is not None:
        log = surface.apply(log)
    st = settings or Settings()
    P = params or Parameters()
    timings = {}
    t0 = time.perf_counter()
    # 2. the checks: before any fit, a log that cannot be right is refused
    checks = refuse(log, P, st.refusals)
    timings["checks"] = time.perf_counter() - t0
    # 3. the evidence
    engine = Engine()
    prep = prepare(log, P, st.kernel_s)
    prep, switching = check_switching(prep, engine)
    evidence = _evidence(prep, switching, engine, st)
    timings["evidence"] = time.perf_counter() - t0
    # 4. the causes
    t1 = time.perf_counter()
    att, band = (None, None) if switching.trusted else _with_its_law(prep, switching, engine, st)
    if att is None:
        ctx = FitContext(evidence, evidence.where.mask)
        att = attribute(ctx, Resimulator(evidence, st.window_s, st.max_windows), with_ceiling=st.ceiling)
        if band is not None:
            _unexplained_at_the_surface(att, band, switching, st)
    timings["attribution"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    att.implausible, att.lookalikes = judge(att, att.evidence)
    if log.meta.get("pieces"):
        spans = ", ".join(f"{a:.2f}-{b:.2f}" for a, b in log.meta["pieces"])
        att.notes.append(f"the log has gaps longer than {log.meta['max_gap']:g} s: its {len(log.meta['pieces'])} "
                         f"pieces ({spans} s) are diagnosed together, each gap a break")
    att.measured = fit_measured(att.evidence.prep)
    timings["judgement"] = time.perf_counter() - t1
    timings["total"] = time.perf_counter() - t0
    return Diagnosis(log, surface, checks, att.evidence, att, P, timings)


def _evidence(prep, switching, engine: Engine, st: Settings) -> Evidence:
    """The evidence of a prepared log: residuals, their floor, the map, the segments."""
    res = residuals(prep, engine, st.noise)
    wm = where_map(prep, res)
    seg = make_segments(prep, st.segment_s, st.n_folds, max_samples=st.max_fit_samples)
    return Evidence(prep, res, switching, wm, seg, engine)


def _with_its_law(prep, switching, engine: Engine, st: Settings) -> Attribution | None:
    """Where the flight fits another switching law than the model's at the surface
    (``switching.trusted`` false): the causes selected on the evidence with the surface band in,
    every re-simulation across the surface, that law one candidate among the others
    (``surface_switching``).

    The law is chosen among the switching check's plausible laws on the chunks of the surface
    band (:func:`~analysis.gap.evidence.switching.check_switching`), fold by fold on the training
    folds' chunks, or by the library's search on the band's evidence, whichever shrinks the
    held-out simulation across the surface more. Its own held-out test (tests 1-4 of the others)
    is on the crossings: it must beat the model's own law on the held-out chunks by
    ``TRUST_PER_ROOT sqrt(n)`` in chi-square, and, once other causes are named, beat it with
    them in the model (each fold's chunks with the causes fitted without that fold): a law that
    only made up for a lagging tilt or a drag at the crossings is not added beside them. It is
    then ranked by its held-out share with the
    other single fits and named, like them, only if no dependence outside the library explains
    more and its re-simulation shrinks the gap where it acts by ``CAUSE_SHRINK``
    (:func:`~analysis.gap.causes.attribution.attribute`): a surface effect of another kind that
    the law only mimics wins where it explains more. ``(None, evidence)`` if the law does not
    beat the model's on the chunks or nothing is named: the band then stays out (its evidence
    returned beside, where it holds a gap); ``(None, None)`` where it holds none."""
    evidence = _evidence(prep.trusting_band(), switching, engine, st)
    if not evidence.where.significant or switching.chunk_rows is None:
        return None, None
    seg = evidence.seg
    fold = np.full(prep.n - 1, -2)
    for s in range(len(seg)):
        fold[seg.start[s]:seg.stop[s]] = seg.fold[s]
    chunk_fold = fold[switching.chunk_rows]
    names = list(switching.laws)  # "model" first
    chi = np.array([switching.chunk_chi2[n] for n in names])
    gain, n_held, fold_laws = _held_out_gain(lambda f: chi, chunk_fold, seg.n_folds)
    fold_laws = [names[b] for b in fold_laws]
    margin = TRUST_PER_ROOT * math.sqrt(max(n_held, 1))
    cv = chunk_fold >= 0
    best = names[int(np.argmin(chi[:, cv].sum(axis=1)))] if cv.any() else "model"
    if best == "model" or gain <= margin:
        return None, evidence
    ctx = FitContext(evidence, evidence.where.mask)
    resim = Resimulator(evidence, st.window_s, st.max_windows, through_surface=True)
    # the check's law (fold by fold on the chunks, which hold the crossings' own increments), and
    # the library's search for the law on the band's evidence (its values fitted on the weak-form
    # residuals, which leave the crossings' intervals out): the one that shrinks the simulation
    # across the surface most where it acts
    grid = fit_candidate(ctx, Candidate("surface_switching", fixed=_law_point(switching.laws[best], prep.params),
                                        effects=("surface_switching",), support=("surface",)))
    grid.fold_params = [dict(_law_point(switching.laws[n], prep.params)) for n in fold_laws]
    fitted = fit_candidate(ctx, LIBRARY["surface_switching"])
    shrunk, law = max(((resim.increment(c, None), c) for c in (grid, fitted)), key=lambda p: p[0])
    evidence.meta["switching_law"] = {"law": best, "shrink": shrunk}
    if law is fitted:
        best = ", ".join(f"{k} = {v * 1e3:.1f} mm" for k, v in fitted.params.items()
                         if k in fitted.candidate.refined(fitted.params))
    # the law is one candidate among the others: its own held-out test is on the crossings, and
    # it is ranked by its held-out share and named through the same gates; a surface effect of
    # another kind (a ventilating propeller, a lagging tilt) that the law only mimics wins where
    # it explains more, every cause re-simulated across the surface
    law_test = Test("surface_switching", law.held_out_explained, gain / math.sqrt(12.0 * max(n_held, 1)),
                    0.0, None, True, f"the law '{best}' beats the model's on the held-out chunks of the "
                    f"surface band by {gain:.0f} in chi-square (margin {margin:.0f}, {n_held} chunks)")

    def law_test_on(base):
        """The law's own test on top of the causes named so far (``base``): each fold's chunks
        judged with the causes fitted without that fold, the law chosen on the other folds'."""
        if base is None:
            return law_test
        by_fold: dict = {}

        def chi_of(f):
            if f not in by_fold:
                per = switching.chunk_chi2_with(prep, engine, prep.params.replace(**base.fold_params[f]))
                by_fold[f] = np.array([per[n] for n in names])
            return by_fold[f]

        g, n, _ = _held_out_gain(chi_of, chunk_fold, seg.n_folds)
        m = TRUST_PER_ROOT * math.sqrt(max(n, 1))
        ok = g > m
        return Test("surface_switching", law.held_out_explained, g / math.sqrt(12.0 * max(n, 1)), 0.0, None, ok,
                    f"beside {'+'.join(base.candidate.effects)}, another law beats the model's on the held-out "
                    f"chunks of the surface band by {g:.0f} in chi-square (margin {m:.0f}, {n} chunks)")

    singles = [law] + [fit_candidate(ctx, c) for n, c in LIBRARY.items() if n != "surface_switching"]
    att = attribute(ctx, resim, with_ceiling=st.ceiling, singles=singles, given={"surface_switching": law_test_on})
    if not att.causes:
        return None, evidence
    if "surface_switching" in att.causes:
        how = ("the library's search on the band's training segments" if law is fitted
               else "the plausible law that fits the other folds' crossings best")
        att.notes.append(f"at the surface the flight follows another switching law than the model's: {best} "
                         f"(surface_switching: {how}, checked on each fold's crossings and re-simulated across "
                         f"the surface)")
    else:
        att.notes.append(f"at the surface the flight fits another switching law better than the model's ({best}), "
                         f"but the causes named explain it better: every cause was judged on the surface band, "
                         f"re-simulated across the surface")
    return att, evidence


def _held_out_gain(chi_of, chunk_fold: np.ndarray, n_folds: int) -> tuple[float, int, list]:
    """The chi-square another law removes from the held-out chunks of the surface band:
    ``chi_of(f)`` (laws x chunks, the model's law first) with what is fitted without fold ``f``;
    each fold's law the best on the other folds' chunks. Returns ``(gain, chunks held out, each
    fold's law index)``."""
    cv = chunk_fold >= 0
    gain, n_held, fold_laws = 0.0, 0, []
    for f in range(n_folds):
        chi = chi_of(f)
        train = cv & (chunk_fold != f)
        b = int(np.argmin(chi[:, train].sum(axis=1))) if train.any() else 0
        held = cv & (chunk_fold == f)
        fold_laws.append(b)
        gain += float(chi[0, held].sum() - chi[b, held].sum())
        n_held += int(held.sum())
    return gain, n_held, fold_laws


def _unexplained_at_the_surface(att: Attribution, band: Evidence, switching, st: Settings) -> None:
    """The surface band holds a gap that no switching law of the library reproduces (none was
    named) and the flight has no other gap: it is ``unexplained``, its map the band's, and said
    (where the flight has other gaps, the judgement says the band was left out)."""
    if att.verdict != "no_gap":  # the judgement says the band was left out
        return
    tried = band.meta.get("switching_law")
    how = (f"re-simulated across the surface, the best of them ({tried['law']}) shrinks the gap by "
           f"{tried['shrink']:.0%}" if tried else "none beats the model's on the held-out crossings")
    att.notes.append(f"a gap at the surface: the flight fits another switching law better than the model's "
                     f"(best: {switching.best}), but no law of the library reproduces its crossings ({how}); "
                     f"it is unexplained")
    att.verdict, att.evidence = "unexplained", band
    att.shrink = Resimulator(band, st.window_s, st.max_windows).gap(None)


def _law_point(overrides: dict, P) -> tuple:
    """The switching law's four parameters (``z_delta z_hyst w_switch d_switch``) of a plausible
    law's overrides."""
    return tuple((n, float(overrides.get(n, P[n]))) for n in ("z_delta", "z_hyst", "w_switch", "d_switch"))
