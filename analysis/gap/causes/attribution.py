"""Which effects: causes selected forward, each judged by what it adds, and the verdict.

Every candidate of the library is fitted alone (:func:`~.fitting.fit_candidate`). Then, round
after round (at most :data:`MAX_CAUSES` causes):

* the candidates not yet named (the first round: every single fit; later rounds: each refitted
  JOINTLY with the causes accepted so far, the :data:`MAX_TRIALS` of the single fits that alone
  remove at least :data:`SCREEN_SHARE` whose latest measured share is largest: the increment of
  the last round that tried them, else the single share) are judged by their **increment** over
  the causes before them, on held-out whole segments (:func:`test`):

  1. the share of the nominal model's held-out excess chi-square it removes beyond them: at
     least :data:`FIRST_SHARE` (the first cause) or :data:`NEXT_SHARE` (a further one,
     :data:`NEXT_SHARE_PER_PARAM` more for each parameter beyond three: a flexible term finds
     something in any remainder). This is the stated margin where the selection stops;
  2. its change of prediction matches the held-out residual beyond noise: the matched-filter
     statistic ``sum rho . d / sqrt(d' C d) >= Z_GAIN`` (``C`` the noise's correlation through
     the test function);
  3. no fold whose excess is significant gets significantly worse (``Z_FOLD_WORSE``) by more
     than :data:`FOLD_WORSE_SHARE` of the term's gain over all folds;
  4. on the extrapolation hold-out, where it carries excess, it does not do worse than the
     causes before it by more than :data:`EXTRAPOLATION_WORSE`;
  5. every fitted value lies within its plausible range, the causes' refitted beside it too (the
     first cause's as well): a term pushed out of physics, or one that pushes a named cause out
     of it, is absorbing a misfit (a flexible thrust and inertia error taking a hull's damping and
     a motor's lag, a delay driving the damping beyond any hull's);

* the passing ones are taken best increment first (at most :data:`SHRINK_TRIALS` of them) and
  the first that passes two more gates is named:

  6. no dependence outside the library explains clearly more of the same remainder
     (:data:`DICTIONARY_MARGIN` more held-out share: :func:`~.dictionary.dictionary_beats`): a
     cause that is a look-alike of such a dependence (a constant thrust error for a thrust that
     grows near the water) is not named;
  7. re-simulated on the held-out windows where it acts, it shrinks the simulation gap the
     causes before it leave by at least :data:`CAUSE_SHRINK`
     (:meth:`~.naming.Resimulator.increment`): a term that fits the residual accelerations but
     does not bring the simulation closer is listed, never named;

  one that fails 6 or 7 is listed with the reason; the next passing one is judged on its own
  increment. Once a cause is named, the others are all judged again on top of it, those that
  failed 6 or 7 too: a cause rejected for a mismatch the new one removes (a surface effect
  re-simulated with the model's switching law where the flight follows another) is not lost.
  Where no single candidate passes the first round, the pairs of the :data:`PAIR_POOL` best are
  fitted together (two effects can each hide the other). A candidate with its own held-out test
  (``given``: the switching law, judged on the crossings, which the residuals leave out) takes
  it in place of tests 1-4 and is tried in every round until named, below the screen too.

``importance`` of a cause is the held-out share lost when it is dropped and the others are
refitted without it; ``causes`` are ordered by it.

Verdict (every threshold in :data:`THRESHOLDS`, with its reason in :data:`REASONS`):

* ``no_gap``: no joint bin of the residual map is significantly above the noise floor;
* ``unexplained``: there is a gap and no cause is named (the best-scoring candidate is not);
* ``explained``: the causes remove at least ``EXPLAINED_SHARE`` of the held-out excess, the
  black box finds less than ``REMAINDER_CEILING`` of it explainable in what they leave, and
  (:func:`~.judgement.judge`, after the re-simulation) the simulation gap on held-out windows
  shrinks by at least ``EXPLAINED_SHRINK``, no fitted value is implausible, no periodic remainder;
* ``partly_explained``: otherwise (causes named, a remainder left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from model.effects import EFFECT_PARAMS

from .ceiling import Ceiling, ceiling
from .dictionary import dictionary_beats, fit_remainder, frame_of
from .fitting import CandidateResult, FitContext, fit_candidate
from .library import LIBRARY, combine, implausible, plausible_ranges

__all__ = ["THRESHOLDS", "REASONS", "CAUSE_SHRINK", "EXPLAINED_SHRINK", "Attribution", "Test", "attribute", "test"]

FIRST_SHARE = 0.25
NEXT_SHARE = 0.05
NEXT_SHARE_PER_PARAM = 0.01
Z_GAIN = 5.0
Z_FOLD_WORSE = 4.0
FOLD_WORSE_SHARE = 0.1
EXTRAPOLATION_WORSE = 0.02
EXPLAINED_SHARE = 0.8
REMAINDER_CEILING = 0.1
EXPLAINED_SHRINK = 0.5
CAUSE_SHRINK = 0.2
DICTIONARY_MARGIN = 0.15
MAX_CAUSES = 3
MAX_TRIALS = 3
SCREEN_SHARE = 0.025
SHRINK_TRIALS = 2
PAIR_POOL = 4
#: Every threshold of the verdict, by name (also written to the JSON).
THRESHOLDS = {
    "first_share": FIRST_SHARE, "next_share": NEXT_SHARE, "next_share_per_param": NEXT_SHARE_PER_PARAM,
    "z_gain": Z_GAIN, "z_fold_worse": Z_FOLD_WORSE, "fold_worse_share": FOLD_WORSE_SHARE,
    "extrapolation_worse": EXTRAPOLATION_WORSE,
    "explained_share": EXPLAINED_SHARE, "remainder_ceiling": REMAINDER_CEILING,
    "explained_shrink": EXPLAINED_SHRINK, "cause_shrink": CAUSE_SHRINK, "dictionary_margin": DICTIONARY_MARGIN,
    "max_causes": MAX_CAUSES, "max_trials": MAX_TRIALS, "screen_share": SCREEN_SHARE, "shrink_trials": SHRINK_TRIALS, "pair_pool": PAIR_POOL,
}
#: Why each threshold has its value.
REASONS = {
    "first_share": "a first cause explains a quarter of the held-out excess: less is a look-alike's share "
                   "(85 % and 73 % of a quadratic damping's log go to the wrong effects, ~100 % to the right one)",
    "next_share": "a further cause must add 5 %: the margin where the selection stops",
    "next_share_per_param": "1 % more per parameter beyond three: a flexible term (13 tilt coefficients) finds "
                            "something in any remainder",
    "z_gain": "5 sigma of the matched filter: a change that matches the held-out residual beyond noise, with room "
              "for the noise model's own errors",
    "z_fold_worse": "a significant fold made worse at 4 sigma: the same level as a bin of the map",
    "fold_worse_share": "and by more than a tenth of what the term gains over all folds: a look-alike loses in some "
                        "folds much of what it gains in others, a right term in a foreign form a little",
    "extrapolation_worse": "2 % of the extrapolation hold-out's excess: its noise on the standard mission",
    "explained_share": "80 % of the held-out excess removed: what the library's own effects reach (>= 0.93)",
    "remainder_ceiling": "the black box finds under 10 % of the excess in what the causes leave",
    "explained_shrink": "the held-out simulation gap halved",
    "cause_shrink": "a named cause shrinks the simulation gap where it acts by a fifth: a term that fits the "
                    "accelerations only does not",
    "dictionary_margin": "a dependence outside the library 15 % ahead on the same remainder: clearly more than "
                         "the folds' scatter of a share (a few %)",
    "max_causes": "three causes: more cannot be told apart on a 100-s flight",
    "max_trials": "the three best single fits are tried as additions (each a joint fit, the causes' profiled "
                  "values freed beside it)",
    "screen_share": "an addition is tried only if alone it removes 2.5 % of the held-out excess, half a further "
                    "cause's need: a term that explains nothing alone rarely adds 5 % beside others",
    "shrink_trials": "the two best passing additions are re-simulated per round",
    "pair_pool": "pairs of the four best single fits where none passes alone",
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
    """Candidates, the causes named, the joint model and the verdict: the stage object of the
    causes, what the output reads. :func:`attribute` fits, selects and re-simulates; the later
    steps of the stage (:func:`~.judgement.judge`, :func:`~.measured.fit_measured`) fill in the
    rest.

    Attributes
    ----------
    singles : list of CandidateResult
        Every candidate fitted alone, best held-out share first.
    causes : list of str
        Named effects, most important first.
    joint : CandidateResult or None
        The model with every cause, fitted jointly.
    verdict : str
    ceiling : Ceiling
        The black box on the nominal residual.
    remainder : Ceiling or None
        The black box on what the causes leave.
    tests : list of Test
        Every candidate and addition judged, in order.
    importance : dict
        Effect -> held-out share lost when it is dropped and the others are refitted.
    notes : list of str
    stages : list of CandidateResult
        The joint model after each named cause, in the order they were named.
    shrinks : dict
        Effect -> the share of the held-out simulation gap it removed where it acts, of what the
        causes before it left (every effect re-simulated, named or not).
    increments : dict
        Effect -> its held-out share beyond the causes before it when it was named.
    shrink : ShrinkResult or None
        The held-out windows re-simulated with the causes named, where the gap lies: CONTRACTS'
        ``gap`` is ``shrink.gap()``.
    remainder_fits : list of RemainderFit
        What the gap the causes leave depends on (:mod:`.dictionary`): CONTRACTS' ``remainder``.
    implausible, lookalikes, measured
        Filled by :func:`~.judgement.judge` and :func:`~.measured.fit_measured`.
    evidence : Evidence
        The evidence the causes were found in.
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
    increments: dict = field(default_factory=dict)
    shrink: object = None
    remainder_fits: list = field(default_factory=list)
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


def test(ctx: FitContext, res: CandidateResult, base: CandidateResult | None, need: float) -> Test:
    """The acceptance tests 1-4 of ``res`` as an increment over ``base`` (module docstring)."""
    seg = ctx.seg
    gain_b = base.chi_ho if base is not None else res.chi0_ho
    gains = gain_b - res.chi_ho  # per fold, chi-square removed beyond the base
    excess = float(res.excess_ho)
    share = float(gains.sum() / excess) if excess > 0 else 0.0
    if share < need:  # the rest is not needed
        return Test(res.name, share, math.nan, math.nan, None, False,
                    f"explains {share:.1%} of the held-out excess (needs {need:.0%})")
    # the matched-filter significance of the change of prediction d on the held-out segments:
    # under noise alone, gain + sum d^2 = 2 sum rho0 . d has variance 4 d' C d
    fold_num = np.zeros(seg.n_folds)
    fold_var = np.zeros(seg.n_folds)
    for f in range(seg.n_folds):
        held = seg.of_fold(f)
        if len(held) == 0:
            continue
        rho = ctx.rho(ctx.nominal.replace(**res.fold_params[f]), held, res.candidate.support)
        rho_b = (ctx.rho(ctx.nominal.replace(**base.fold_params[f]), held, base.candidate.support) if base is not None
                 else [ctx.rho0[s] for s in held])
        for s, a, b in zip(held, rho, rho_b):
            d = b - a
            fold_num[f] += float((b**2).sum() - (a**2).sum() + (d**2).sum())
            fold_var[f] += 4.0 * ctx.null_variance(s, d)
    z_gain = float(fold_num.sum() / math.sqrt(fold_var.sum())) if fold_var.sum() > 0 else 0.0
    kappa = float(ctx.res.kappa.max())  # a chi-square of n terms has variance 2 kappa n (at most)
    se = float(ctx.res.floor_se.max())  # plus (se n)^2 from the floor's own uncertainty
    worst = 0.0
    total = float(max(gains.sum(), 0.0))
    for f in range(seg.n_folds):
        if fold_var[f] <= 0:
            continue
        # a fold made worse: its gain against the noise of the gain (not of the correlation),
        # and a loss that matters against what the term gains over all folds (where the
        # residual is mostly model error, a right term in a foreign form loses a little somewhere)
        zf = gains[f] / math.sqrt(fold_var[f] + 1e-300)
        n_sig = float(ctx.n_sig[seg.of_fold(f)].sum())
        material = -gains[f] > FOLD_WORSE_SHARE * total
        if material and res.excess_f[f] > Z_FOLD_WORSE * math.sqrt(2 * kappa * max(n_sig, 1.0) + (se * n_sig) ** 2):
            worst = min(worst, zf)
    ex = res.extrapolation_explained
    if base is not None and ex is not None and base.extrapolation_explained is not None:
        ex = ex - base.extrapolation_explained
    reason = ""
    if z_gain < Z_GAIN:
        reason = f"its gain is not significant (z = {z_gain:.1f} < {Z_GAIN})"
    elif worst < -Z_FOLD_WORSE:
        reason = f"a held-out fold gets significantly worse (z = {worst:.1f})"
    elif ex is not None and ex < -EXTRAPOLATION_WORSE:
        reason = f"it fails on the extrapolation hold-out ({ex:+.1%})"
    return Test(res.name, share, z_gain, worst, ex, reason == "", reason or "accepted")


def _effects(r: CandidateResult | None) -> tuple:
    return () if r is None else tuple(r.candidate.effects)


def _trials(ctx: FitContext, singles: list, joint: CandidateResult | None, always: tuple = (),
            latest: dict | None = None) -> list:
    """``(name, fit)`` of the candidates to judge this round: the singles first; then, of the
    single fits not yet named that alone remove :data:`SCREEN_SHARE`, the :data:`MAX_TRIALS`
    that promise most, refitted with the causes (and those of ``always``, whose own held-out
    test is not on the residuals: the switching law). What a candidate promises is the latest
    share measured of it (``latest``): its increment in the last round that tried it, else its
    single share (a look-alike of a named cause, whose single share was that cause's, does not
    keep a candidate that was never tried out of the round)."""
    if joint is None:
        return [(r.name, r) for r in singles]
    named = set(_effects(joint))
    latest = latest or {}
    screened = [r for r in singles if r.name not in named
                and (r.held_out_explained >= SCREEN_SHARE or r.name in always)]
    names = [r.name for r in sorted(screened, key=lambda r: -latest.get(r.name, r.held_out_explained))]
    names = names[:MAX_TRIALS] + [n for n in names[MAX_TRIALS:] if n in always]
    own = {r.name: r.candidate for r in singles if r.name in always}  # the law the crossings chose
    cands = [combine(joint.candidate, joint.point, joint.theta, own.get(n, LIBRARY[n])) for n in names]
    # independent fits: a context with workers beside it (a fleet's) fits them at once, each the
    # same fit as alone, in this order
    fits = list(getattr(ctx, "map", map)(lambda c: fit_candidate(ctx, c), cands))
    return list(zip(names, fits))


def _given(t: Test, r: CandidateResult, base: CandidateResult | None) -> Test:
    """A candidate's own held-out test ``t`` (made elsewhere), its share the increment of ``r``
    over ``base`` on the held-out segments (the order of the passing ones)."""
    gain_b = base.chi_ho if base is not None else r.chi0_ho
    share = float((gain_b - r.chi_ho).sum() / r.excess_ho) if r.excess_ho > 0 else 0.0
    return Test(t.name, share, t.z_gain, t.worst_fold_z, t.extrapolation, t.accepted, t.reason)


def _need(name: str, first: bool) -> float:
    if first:
        return FIRST_SHARE
    return NEXT_SHARE + NEXT_SHARE_PER_PARAM * max(0, LIBRARY[name].n_params - 3)


def _plausible(t: Test, r: CandidateResult, ranges: dict) -> None:
    """Test 5: every value of the fit within its plausible range, the causes' refitted beside
    it too (``t`` rejected with the values otherwise): a term pushed out of physics, or one
    that pushes a named cause out of it, is absorbing a misfit."""
    own = {p for e in r.candidate.effects for p in EFFECT_PARAMS[e]}
    flags = implausible({n: v for n, v in r.params.items() if n in own}, ranges)
    if flags:
        t.accepted = False
        t.reason = "fitted outside its plausible range: " + ", ".join(f"{f['name']} = {f['value']:.3g}" for f in flags)


def _pair(ctx: FitContext, singles: list, tests: list, ranges: dict) -> CandidateResult | None:
    """Where no candidate passes alone, two that only explain the gap together (each hiding
    the other: a damping fitted beside an unmodelled lag makes some segments worse): the pairs
    of the :data:`PAIR_POOL` best singles that remove anything, fitted jointly, the best if it
    passes the first cause's tests."""
    pool = [r for r in singles if r.gain_ho > 0][:PAIR_POOL]
    trials = [fit_candidate(ctx, combine(a.candidate, a.point, a.theta, LIBRARY[b.name]))
              for i, a in enumerate(pool) for b in pool[i + 1:]]
    if not trials:
        return None
    best = max(trials, key=lambda x: x.held_out_explained)
    t = test(ctx, best, None, FIRST_SHARE)
    if t.accepted:
        _plausible(t, best, ranges)
    tests.append(t)
    return best if t.accepted else None


class _Remainders:
    """The dictionary's fits to the remainder each base leaves (one per round, on demand)."""

    def __init__(self, ctx: FitContext):
        self.ctx, self.frame, self.cache = ctx, None, {}

    def residual(self, base: CandidateResult | None):
        """``fold -> per-segment residuals`` the base fitted without the fold leaves."""
        ctx = self.ctx
        if base is None:
            return lambda f: ctx.rho0
        segs = range(len(ctx.seg))
        by_fold = {}

        def at(f):
            if f not in by_fold:
                params = base.params if f is None else base.fold_params[f]
                by_fold[f] = ctx.rho(ctx.nominal.replace(**params), segs, base.candidate.support)
            return by_fold[f]

        return at

    def fits(self, base: CandidateResult | None, outside_only: bool = True, top: int = 3) -> list:
        key = (_effects(base), outside_only, top)
        if key not in self.cache:
            if self.frame is None:
                self.frame = frame_of(self.ctx)
            self.cache[key] = fit_remainder(self.ctx, self.residual(base), top=top, outside_only=outside_only,
                                            frame=self.frame, mass=_masses(self.ctx))
        return self.cache[key]


def _masses(ctx: FitContext) -> dict:
    """Zone -> the heave mass that turns a fitted acceleration into a force (with the added mass
    in water)."""
    P = ctx.nominal
    return {0: P["m"], 1: P["m"] - P["Z_wdot"], 2: P["m"] - P["Z_wdot"]}


def _select(ctx: FitContext, singles: list, resim, tests: list, notes: list, shrinks: dict,
            increments: dict, dictionary: bool = True, given: dict | None = None) -> list:
    """The forward selection (module docstring); returns the stages (joint fits) named.
    ``given``: effect -> its own held-out test where that is not on the residuals (the switching
    law, on the crossings), used in every round in place of tests 1-4; such an effect is tried
    in every round until named."""
    stages: list = []
    ranges = plausible_ranges(ctx.prep)
    remainders = _Remainders(ctx)
    latest: dict = {}  # name -> its increment in the last round that tried it
    while len(_effects(stages[-1] if stages else None)) < MAX_CAUSES:
        joint = stages[-1] if stages else None
        passing = []
        for name, r in _trials(ctx, singles, joint, tuple(given or ()), latest):
            if name in (given or {}):
                own = given[name]
                t = _given(own(joint) if callable(own) else own, r, joint)
            else:
                t = test(ctx, r, joint, _need(name, joint is None))
                t.name = name
            if joint is not None:
                latest[name] = t.share
            if t.accepted:
                _plausible(t, r, ranges)
            tests.append(t)
            if t.accepted:
                passing.append((t.share, name, r))
        if not passing and joint is None:
            pair = _pair(ctx, singles, tests, ranges)
            if pair is not None:
                passing = [(pair.held_out_explained, "+".join(pair.candidate.effects), pair)]
        passing.sort(key=lambda p: -p[0])
        named = False
        for share, name, r in passing[:SHRINK_TRIALS]:
            beaten = dictionary_beats(share, remainders.fits(joint), DICTIONARY_MARGIN) if dictionary else None
            if beaten is not None:
                notes.append(f"{name} is not named: a dependence outside the library explains more of the same "
                             f"remainder ({beaten.entry.dependence}, {beaten.describe()}: {beaten.share:.0%} of the "
                             f"held-out excess, against {share:.0%})")
                continue
            gain = resim.increment(r, joint)
            shrinks.update({n: gain for n in name.split("+")})
            if gain < CAUSE_SHRINK:
                notes.append(f"{name} fits the residual accelerations (held-out share {share:.0%}) but shrinks the "
                             f"held-out simulation gap where it acts by {gain:.0%} only (a cause needs "
                             f"{CAUSE_SHRINK:.0%}): listed, not named")
                continue
            increments.update({n: share for n in name.split("+")})
            stages.append(r)
            named = True
            break
        if not named:
            break
    return stages


def _rho_after(ctx: FitContext, joint: CandidateResult) -> list:
    """Per-segment residuals left by the joint model, each fold's own fit on its segments (the
    black box trains on held-out residuals of the other folds, each left by a model that never
    saw them; training residuals are not needed)."""
    seg = ctx.seg
    out = [r.copy() for r in ctx.rho0]
    for f in range(seg.n_folds):
        held = seg.of_fold(f)
        if len(held):
            P = ctx.nominal.replace(**joint.fold_params[f])
            for s, r in zip(held, ctx.rho(P, held, joint.candidate.support)):
                out[s] = r
    return out


def _importance(ctx: FitContext, joint: CandidateResult, singles: list, stages: list) -> dict:
    """Held-out share each cause carries: the joint share less that of the others refitted
    without it (a single fit, a stage, or a joint fit made here)."""
    causes = list(joint.candidate.effects)
    if len(causes) == 1:
        return {causes[0]: joint.held_out_explained}
    known = {frozenset(_effects(s)): s for s in stages} | {frozenset((r.name,)): r for r in singles}
    out = {}
    for c in causes:
        rest = [o for o in causes if o != c]
        fit = known.get(frozenset(rest))
        if fit is None:
            first = next(r for r in singles if r.name == rest[0])
            cand = first.candidate
            for name in rest[1:]:
                cand = combine(cand, first.point, first.theta, LIBRARY[name])
            fit = fit_candidate(ctx, cand)
        out[c] = joint.held_out_explained - fit.held_out_explained
    return out


def attribute(ctx: FitContext, resim, with_ceiling: bool = True, singles: list | None = None,
              library: dict | None = None, dictionary: bool = True,
              given: dict | None = None) -> Attribution:
    """Fit every candidate, select and name the causes, and give the verdict (module
    docstring); where the gap lies is the residual map of the evidence (``ctx.evidence.where``).

    Parameters
    ----------
    ctx : FitContext
    resim : Resimulator
        The held-out re-simulation of :mod:`.naming` (gate 7 and CONTRACTS' ``gap``).
    with_ceiling : bool
        Compute the black-box ceiling.
    singles : list of CandidateResult, optional
        The candidates already fitted alone on ``ctx`` (default: fitted here).
    library : dict, optional
        Effect name -> :class:`~.library.Candidate`: the candidates to fit alone (default
        :data:`~.library.LIBRARY`). A fleet leaves out what stays per flight (``command_delay``).
    dictionary : bool
        Judge each cause against the dictionary of dependences (gate 6) and fit the remainder
        to it; a context without the smoothed states (a fleet's pooled one) cannot.
    given : dict, optional
        Effect -> its own held-out test where that is not on the residuals: the switching law at
        the surface, judged on the crossings' held-out chunks (whose intervals the residuals
        leave out). A :class:`Test`, or a function of the causes named so far (None in the
        first round) that gives the test on top of them (the crossings judged with those causes
        in the model). It then competes like every other candidate, in every round until named:
        ordered by its held-out share, named only through gates 6 and 7.
    """
    where = ctx.evidence.where
    if singles is None:
        singles = [fit_candidate(ctx, cand) for cand in (LIBRARY if library is None else library).values()]
    singles = sorted(singles, key=lambda r: -r.held_out_explained)
    ceil = ceiling(ctx) if with_ceiling and where.significant else None
    if not where.significant:
        return Attribution(singles, [], None, "no_gap", ceil, evidence=ctx.evidence, shrink=resim.gap(None))
    tests, notes, shrinks, increments = [], [], {}, {}
    stages = _select(ctx, singles, resim, tests, notes, shrinks, increments, dictionary, given)
    remainders = _Remainders(ctx)
    if not stages:
        att = Attribution(singles, [], None, "unexplained", ceil, None, tests, notes=notes, shrinks=shrinks,
                          evidence=ctx.evidence, shrink=resim.gap(None))
        if dictionary:
            att.remainder_fits = remainders.fits(None, outside_only=False)
        return att
    joint = stages[-1]
    importance = _importance(ctx, joint, singles, stages)
    causes = sorted(joint.candidate.effects, key=lambda c: -importance.get(c, 0.0))
    remainder = None
    if joint.held_out_explained >= EXPLAINED_SHARE:
        remainder = ceiling(ctx, _rho_after(ctx, joint), dofs=ceil.dofs if ceil else None) if with_ceiling else None
        # as a share of the original held-out excess
        left = 0.0 if remainder is None else max(remainder.explained, 0.0) * max(1.0 - joint.held_out_explained, 0.0)
        verdict = "explained" if left < REMAINDER_CEILING else "partly_explained"
        if verdict != "explained":
            notes.append(f"the black box explains {left:.0%} of the held-out excess in what the causes leave")
    else:
        verdict = "partly_explained"
        notes.append(f"the causes explain {joint.held_out_explained:.0%} of the held-out excess "
                     f"(explained needs {EXPLAINED_SHARE:.0%})")
    att = Attribution(singles, causes, joint, verdict, ceil, remainder, tests, importance, notes, stages, shrinks,
                      increments, evidence=ctx.evidence, shrink=resim.gap(joint))
    if dictionary and joint.held_out_explained < 1.0 - NEXT_SHARE:
        att.remainder_fits = remainders.fits(joint, outside_only=False)
    return att
