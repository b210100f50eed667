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
   on held-out segments, the causes selected and the verdict, with the black-box ceiling
   (:func:`~analysis.gap.causes.attribution.attribute`); a lag not named where a pure command
   delay explains as much (:func:`~analysis.gap.causes.timing.check_delay`); held-out windows
   re-simulated, a cause named only if it shrinks that gap by
   :data:`~analysis.gap.causes.attribution.CAUSE_SHRINK` (:func:`~analysis.gap.causes.naming.name_causes`);
   what keeps the verdict from ``explained`` (values outside their plausible ranges, a periodic
   remainder) and the look-alikes (:func:`~analysis.gap.causes.judgement.judge`); the lags fitted
   to measured actuator signals (:func:`~analysis.gap.causes.measured.fit_measured`). Object:
   the :class:`~analysis.gap.causes.attribution.Attribution`.
5. **the output** (:mod:`analysis.gap.output`): the JSON
   (:func:`~analysis.gap.output.record.diagnosis_json`), the HTML report, the calibrated FMU.

:func:`diagnose` runs steps 2 to 4 on a log read by step 1 and returns a :class:`Diagnosis` (the
stage objects); :meth:`Diagnosis.to_json` is the JSON of CONTRACTS (with extra keys:
``explained``, ``ceiling``, ``model``, ``shrink_table``, ...).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from model.parameters import Parameters

from .causes.attribution import Attribution, attribute
from .causes.fitting import FitContext
from .causes.judgement import judge
from .causes.measured import fit_measured
from .causes.naming import name_causes
from .causes.timing import check_delay
from .checks.refusals import Refusals, refuse
from .evidence.evidence import Evidence
from .evidence.prepare import prepare
from .evidence.residuals import residuals
from .evidence.segments import make_segments
from .evidence.switching import check_switching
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
    res = residuals(prep, engine, st.noise)
    timings["residuals"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    wm = where_map(prep, res)
    seg = make_segments(prep, st.segment_s, st.n_folds, max_samples=st.max_fit_samples)
    evidence = Evidence(prep, res, switching, wm, seg, engine)
    timings["where"] = time.perf_counter() - t1
    # 4. the causes
    t1 = time.perf_counter()
    ctx = FitContext(evidence, evidence.where.mask)
    att = attribute(ctx, with_ceiling=st.ceiling)
    att.delay = check_delay(ctx, att)
    timings["attribution"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    att.shrink = name_causes(att, evidence, st.window_s, st.max_windows)
    timings["shrink"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    att.implausible, att.lookalikes = judge(att, evidence)
    att.measured = fit_measured(evidence.prep)
    timings["judgement"] = time.perf_counter() - t1
    timings["total"] = time.perf_counter() - t0
    return Diagnosis(log, surface, checks, evidence, att, P, timings)
