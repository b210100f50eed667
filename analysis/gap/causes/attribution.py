"""Which effect: greedy selection of candidates on held-out segments, and the verdict.

Every candidate of the library is fitted alone (:func:`analysis.gap.causes.fitting.fit_candidate`).
The best one on held-out data is accepted as the first cause if it passes every test below;
then each remaining candidate is refitted jointly with the causes accepted so far and the one
adding most is accepted if it passes too; and so on (at most ``MAX_CAUSES``).

A candidate (or an addition) is accepted only if, on held-out whole segments,

1. it removes a share of the held-out excess chi-square of at least ``FIRST_SHARE`` (first
   cause) or ``NEXT_SHARE`` (each further one; ``NEXT_SHARE_PER_PARAM`` more for each fitted
   parameter beyond three: a flexible term finds something in any remainder);
2. its change ``d`` of the prediction matches the held-out residual beyond noise: the
   matched-filter statistic ``sum rho0 . d / sqrt(d' C d) >= Z_GAIN``, with ``C`` the noise's
   correlation through the test function (:attr:`analysis.gap.evidence.residuals.Residuals.corr`);
3. no fold whose excess is significant gets significantly worse (``Z_FOLD_WORSE``): a
   look-alike that fits some segments and fails others is refused;
4. on the extrapolation hold-out (the fastest segments, never trained on), where it carries
   excess, it does not do worse than the nominal model;
5. (a further cause) its fitted parameters lie within their plausible ranges
   (:data:`analysis.gap.causes.library.PLAUSIBLE`): a second term pushed out of physics is absorbing
   the first one's misfit.

Where no candidate passes alone, pairs of the best are tried together (:func:`_pair`).

Verdict (thresholds in :data:`THRESHOLDS`):

* ``no_gap``: no joint bin of the residual map is significantly above the noise floor;
* ``unexplained``: there is a gap and no candidate is accepted (the best-scoring candidate is
  not named);
* ``explained``: the causes remove at least ``EXPLAINED_SHARE`` of the held-out excess, the
  black box finds less than ``REMAINDER_CEILING`` of it explainable in what they leave, and
  (checked by :func:`analysis.gap.causes.judgement.judge` after the re-simulation) the simulation
  gap on held-out windows shrinks by at least ``EXPLAINED_SHRINK``;
* ``partly_explained``: otherwise (causes found, a remainder left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from model.effects import EFFECT_PARAMS

from .ceiling import Ceiling, ceiling
from .fitting import CandidateResult, FitContext, fit_candidate
from .library import LIBRARY, combine, implausible, plausible_ranges

__all__ = ["THRESHOLDS", "CAUSE_SHRINK", "Attribution", "attribute"]

FIRST_SHARE = 0.25
NEXT_SHARE = 0.05
NEXT_SHARE_PER_PARAM = 0.01
Z_GAIN = 5.0
Z_FOLD_WORSE = 4.0
EXPLAINED_SHARE = 0.8
REMAINDER_CEILING = 0.1
EXPLAINED_SHRINK = 0.5
#: Least share of the held-out simulation gap a cause must remove (of what the causes before it
#: leave) to be named (checked by :func:`analysis.gap.causes.naming.name_causes`).
CAUSE_SHRINK = 0.2
MAX_CAUSES = 3
#: Candidates tried as an addition to the causes, best single fits first.
MAX_TRIALS = 4
#: Where no candidate passes alone, pairs of the PAIR_POOL best are fitted together.
PAIR_POOL = 4
#: Every threshold of the verdict, by name (also written to the JSON).
THRESHOLDS = {
    "first_share": FIRST_SHARE, "next_share": NEXT_SHARE, "next_share_per_param": NEXT_SHARE_PER_PARAM, "z_gain": Z_GAIN, "z_fold_worse": Z_FOLD_WORSE,
    "explained_share": EXPLAINED_SHARE, "remainder_ceiling": REMAINDER_CEILING,
    "explained_shrink": EXPLAINED_SHRINK, "cause_shrink": CAUSE_SHRINK, "max_causes": MAX_CAUSES, "max_trials": MAX_TRIALS,
}


@dataclass
class Test:
    """Outcome of the acceptance tests of one candidate (or addition)."""

    name: str
    share: float
    z_gain: float
    worst_fold_z: float
    extrapolation: float | None
    accepted: bool
    reason: str


@dataclass
class Attribution:
    """Candidates, the causes accepted, the joint model and the verdict: the stage object of the
    causes, what the output reads. :func:`attribute` fits and selects; the later steps of the
    stage (:func:`~.timing.check_delay`, :func:`~.naming.name_causes`,
    :func:`~.judgement.judge`, :func:`~.measured.fit_measured`) fill in the rest.

    Attributes
    ----------
    singles : list of CandidateResult
        Every candidate fitted alone, best held-out share first.
    causes : list of str
        Accepted effects, most important first.
    joint : CandidateResult or None
        The model with every cause, fitted jointly.
    verdict : str
    ceiling : Ceiling
        The black box on the nominal residual.
    remainder : Ceiling or None
        The black box on what the causes leave.
    tests : list of Test
    importance : dict
        Effect -> held-out share lost when it is dropped from the joint model.
    notes : list of str
    stages : list of CandidateResult
        The joint model after each accepted cause, in the order they were accepted (the
        re-simulation checks each one's share of the shrink).
    shrinks : dict
        Cause -> share of the held-out simulation gap it removed (of what the causes before it
        left), filled by the re-simulation.
    delay : DelayFit or None
        The pure command delay fitted where a lag was accepted (:func:`~.timing.check_delay`).
    shrink : ShrinkResult or None
        The held-out windows re-simulated with the causes kept (:func:`~.naming.name_causes`):
        CONTRACTS' ``gap`` is ``shrink.gap()``.
    implausible : list of dict
        Fitted values at or beyond the edge of a plausible range (:func:`~.judgement.judge`).
    lookalikes : list of dict
        Candidates that explain as much as a cause (:func:`~.lookalikes.lookalikes`).
    measured : dict
        Lags fitted command to measurement, where the log has measured signals
        (:func:`~.measured.fit_measured`).
    evidence : Evidence
        The evidence the causes were found in (for :meth:`residual_after`).
    """

    singles: list
    causes: list
    joint: CandidateResult | None
    verdict: str
    ceiling: Ceiling | None
    remainder: Ceiling | None = None
    tests: list = field(default_factory=list)
    importance: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    stages: list = field(default_factory=list)
    shrinks: dict = field(default_factory=dict)
    delay: object = None
    shrink: object = None
    implausible: list = field(default_factory=list)
    lookalikes: list = field(default_factory=list)
    measured: dict = field(default_factory=dict)
    evidence: object = field(default=None, repr=False)

    @property
    def cause(self) -> str | None:
        """The effect that explains most of the gap (the first cause), or None."""
        return self.causes[0] if self.causes else None

    def fitted_parameters(self) -> dict:
        """Parameter values of the causes (all-training joint fit): switch them on by name."""
        j = self.joint
        return {} if j is None else {k: float(v) for k, v in j.params.items()}

    @property
    def explained(self) -> float:
        """Held-out share explained by the causes (0 without any)."""
        return self.joint.held_out_explained if self.joint is not None else 0.0

    def residual_after(self) -> np.ndarray | None:
        """The residual accelerations (N - 1, 6) the causes leave, their all-training joint fit
        against the log (None without a cause)."""
        if self.joint is None:
            return None
        ev = self.evidence
        inc = ev.increments(ev.params.replace(**self.joint.params))
        return ev.res.r - ev.smooth(inc - ev.res.pred)

    def added(self, k: int) -> tuple:
        """The effects stage ``k`` added to the causes (one, or two accepted together)."""
        before = set(self.stages[k - 1].candidate.effects) if k else set()
        return tuple(e for e in self.stages[k].candidate.effects if e not in before)

    def keep_first(self, k: int, note: str) -> None:
        """Keep only the first ``k`` accepted causes (acceptance order; ``k = 0``: none), the
        others demoted to candidates for ``note``. What is left cannot be ``explained``: a
        cause was dropped, so part of the gap is not."""
        if k >= len(self.stages):
            return
        self.stages = self.stages[:k]
        self.notes.append(note)
        self.remainder = None
        if k == 0:
            self.causes, self.joint, self.importance, self.verdict = [], None, {}, "unexplained"
            return
        self.joint = self.stages[-1]
        kept = list(self.joint.candidate.effects)
        self.importance = _importance(self.joint, self.singles, kept)
        self.causes = sorted(kept, key=lambda c: -self.importance.get(c, 0.0))
        self.verdict = "partly_explained"


def _test(ctx: FitContext, res: CandidateResult, base: CandidateResult | None, need: float) -> Test:
    """Run the acceptance tests of ``res`` (an addition to ``base`` if given)."""
    seg = ctx.seg
    gain_b = base.chi_ho if base is not None else res.chi0_ho
    gains = gain_b - res.chi_ho  # per fold, chi-square removed beyond the base
    excess = float(res.excess_ho)
    share = float(gains.sum() / excess) if excess > 0 else 0.0
    # the matched-filter significance of the change of prediction d on the held-out segments:
    # under noise alone, gain + sum d^2 = 2 sum rho0 . d has variance 4 d' C d
    fold_num = np.zeros(seg.n_folds)
    fold_var = np.zeros(seg.n_folds)
    for f in range(seg.n_folds):
        held = seg.of_fold(f)
        if len(held) == 0:
            continue
        rho = ctx.rho(ctx.nominal.replace(**res.fold_params[f]), held)
        rho_b = (ctx.rho(ctx.nominal.replace(**base.fold_params[f]), held) if base is not None
                 else [ctx.rho0[s] for s in held])
        for s, a, b in zip(held, rho, rho_b):
            d = b - a
            fold_num[f] += float((b**2).sum() - (a**2).sum() + (d**2).sum())
            fold_var[f] += 4.0 * ctx.null_variance(s, d)
    z_gain = float(fold_num.sum() / math.sqrt(fold_var.sum())) if fold_var.sum() > 0 else 0.0
    kappa = float(ctx.res.kappa.max())  # a chi-square of n terms has variance 2 kappa n (at most)
    se = float(ctx.res.floor_se.max())  # plus (se n)^2 from the floor's own uncertainty
    worst = 0.0
    for f in range(seg.n_folds):
        if fold_var[f] <= 0:
            continue
        # a fold made worse: its gain against the noise of the gain (not of the correlation)
        zf = gains[f] / math.sqrt(fold_var[f] + 1e-300)
        n_sig = float(ctx.n_sig[seg.of_fold(f)].sum())
        if res.excess_f[f] > 4 * math.sqrt(2 * kappa * max(n_sig, 1.0) + (se * n_sig) ** 2):
            worst = min(worst, zf)
    ex = res.extrapolation_explained
    if base is not None and ex is not None and base.extrapolation_explained is not None:
        ex = ex - base.extrapolation_explained
    reason = ""
    if share < need:
        reason = f"explains {share:.1%} of the held-out excess (needs {need:.0%})"
    elif z_gain < Z_GAIN:
        reason = f"its gain is not significant (z = {z_gain:.1f} < {Z_GAIN})"
    elif worst < -Z_FOLD_WORSE:
        reason = f"a held-out fold gets significantly worse (z = {worst:.1f})"
    elif ex is not None and ex < -0.02:
        reason = f"it fails on the extrapolation hold-out ({ex:+.1%})"
    return Test(res.name, share, z_gain, worst, ex, reason == "", reason or "accepted")


def attribute(ctx: FitContext, with_ceiling: bool = True, library: dict | None = None) -> Attribution:
    """Fit every candidate, select the causes, and give the verdict (module docstring); where
    the gap lies is the residual map of the evidence (``ctx.evidence.where``).

    Parameters
    ----------
    ctx : FitContext
        The residual data (or any object with its interface, e.g. a fleet's pooled context).
    with_ceiling : bool
        Compute the black-box ceiling.
    library : dict, optional
        Effect name -> :class:`~.library.Candidate`: the candidates to fit and combine
        (default :data:`~.library.LIBRARY`). A fleet leaves out what stays per flight
        (``command_delay``).
    """
    lib = LIBRARY if library is None else library
    where = ctx.evidence.where
    singles = [fit_candidate(ctx, cand) for cand in lib.values()]
    singles.sort(key=lambda r: -r.held_out_explained)
    ceil = ceiling(ctx) if with_ceiling and where.significant else None
    if not where.significant:
        return Attribution(singles, [], None, "no_gap", ceil, evidence=ctx.evidence)
    tests = []
    joint = None
    causes: list[str] = []
    for r in singles:
        t = _test(ctx, r, None, FIRST_SHARE)
        tests.append(t)
        if t.accepted:
            joint, causes = r, [r.name]
            stages = [r]
            break
        if r.held_out_explained < FIRST_SHARE:
            break
    ranges = plausible_ranges(ctx.prep)
    if joint is None:
        joint = _pair(ctx, singles, tests, lib)
        if joint is None:
            return Attribution(singles, [], None, "unexplained", ceil, None, tests, evidence=ctx.evidence)
        causes, stages = list(joint.candidate.effects), [joint]
    while len(causes) < MAX_CAUSES:
        trials = []
        tried = 0
        for r in singles:  # best single first; candidates that remove nothing alone are skipped
            if r.name in causes or r.gain_ho <= 0 or tried >= MAX_TRIALS:
                continue
            tried += 1
            combo = combine(joint.candidate, joint.point, joint.theta, lib[r.name])
            trials.append(fit_candidate(ctx, combo))
        if not trials:
            break
        best = max(trials, key=lambda x: x.held_out_explained)
        added = lib[best.candidate.effects[-1]]
        t = _test(ctx, best, joint, NEXT_SHARE + NEXT_SHARE_PER_PARAM * max(0, added.n_params - 3))
        t.name = best.candidate.effects[-1]
        flags = implausible({n: v for n, v in best.params.items() if n in EFFECT_PARAMS[t.name]}, ranges)
        if t.accepted and flags:  # a further term pushed out of physics is absorbing a misfit
            t.accepted = False
            t.reason = "fitted outside its plausible range: " + ", ".join(f"{f['name']} = {f['value']:.3g}" for f in flags)
        tests.append(t)
        if not t.accepted:
            break
        joint = best
        causes.append(best.candidate.effects[-1])
        stages.append(best)
    importance = _importance(joint, singles, causes)
    causes.sort(key=lambda c: -importance.get(c, 0.0))
    remainder = None
    if joint.held_out_explained >= EXPLAINED_SHARE:
        rho_after = _rho_after(ctx, joint)
        remainder = ceiling(ctx, rho_after, dofs=ceil.dofs if ceil else None)
        # as a share of the original held-out excess
        left = max(remainder.explained, 0.0) * max(1.0 - joint.held_out_explained, 0.0)
        verdict = "explained" if left < REMAINDER_CEILING else "partly_explained"
        notes = [] if verdict == "explained" else [
            f"the black box explains {left:.0%} of the held-out excess in what the causes leave"]
    else:
        verdict = "partly_explained"
        notes = [f"the causes explain {joint.held_out_explained:.0%} of the held-out excess "
                 f"(explained needs {EXPLAINED_SHARE:.0%})"]
    return Attribution(singles, causes, joint, verdict, ceil, remainder, tests, importance, notes, stages,
                       evidence=ctx.evidence)


def _pair(ctx: FitContext, singles: list, tests: list, lib: dict) -> CandidateResult | None:
    """Where no candidate passes alone, two that only explain the gap together (each hiding
    the other: a damping fitted beside an unmodelled lag makes some segments worse): the pairs
    of the :data:`PAIR_POOL` best singles that remove anything, fitted jointly, the best
    accepted if it passes the first cause's tests."""
    pool = [r for r in singles if r.gain_ho > 0][:PAIR_POOL]
    trials = []
    for i, a in enumerate(pool):
        for b in pool[i + 1:]:
            trials.append(fit_candidate(ctx, combine(a.candidate, a.point, a.theta, lib[b.name])))
    if not trials:
        return None
    best = max(trials, key=lambda x: x.held_out_explained)
    t = _test(ctx, best, None, FIRST_SHARE)
    t.name = best.name
    tests.append(t)
    return best if t.accepted else None


def _rho_after(ctx: FitContext, joint: CandidateResult) -> list:
    """Per-segment residuals left by the joint model, each fold's own fit on its segments."""
    seg = ctx.seg
    out = [r.copy() for r in ctx.rho0]
    for f in range(seg.n_folds):
        held = seg.of_fold(f)
        if len(held):
            P = ctx.nominal.replace(**joint.fold_params[f])
            for s, r in zip(held, ctx.rho(P, held)):
                out[s] = r
    # training residuals of a fold are not needed: the black box trains on held-out residuals
    # of the other folds, each left by a model that never saw them
    return out


def _importance(joint: CandidateResult, singles: list, causes: list) -> dict:
    """Held-out share each cause carries: the joint share minus that of the others alone."""
    if len(causes) == 1:
        return {causes[0]: joint.held_out_explained}
    by_name = {r.name: r for r in singles}
    out = {}
    for c in causes:
        others = [by_name[o].held_out_explained for o in causes if o != c]
        out[c] = joint.held_out_explained - max(others)
    return out
