"""The fleet's own diagnosis: the causes of one vehicle, fitted on every flight together.

On the pooled context (:class:`~.pooled.PooledContext`: the flights' segments as one set, the
folds the flights) the causes stage runs as for one log
(:func:`~analysis.gap.causes.attribution.attribute`): every candidate of the library but those
that stay per flight (:data:`PER_FLIGHT`: a command delay is the flight's, held in its nominal
model) fitted on all flights, scored leaving one flight out, the causes selected by the same
tests. Then, as :func:`~analysis.gap.causes.naming.name_causes` does for one log, a cause is
named only if re-simulating held-out windows with it shrinks the simulation gap where it acts by
:data:`~analysis.gap.causes.attribution.CAUSE_SHRINK`: here each flight's windows are simulated
with the causes fitted on the other flights (held out by flight), each flight where it is kept
(:func:`.flight.resimulate`), and the windows of every flight pooled. The judgement keeps the
verdict from ``explained`` for fitted values outside their plausible ranges, a periodic
remainder in any flight, or a gap that shrinks by less than
:data:`~analysis.gap.causes.attribution.EXPLAINED_SHRINK`.

The single candidates, and each round's joint trials, are independent fits: on workers beside
this process, :data:`~.pooled.THREADS` of them ask the flights at once (each fit the same as alone, in
the order of one after another).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..causes.attribution import EXPLAINED_SHRINK, Attribution, attribute
from ..causes.fitting import fit_candidate
from ..causes.judgement import flag_implausible
from ..causes.library import LIBRARY
from ..causes.shrink import FOCUS_SHARE, ShrinkResult, focus_of
from .pooled import PooledContext

__all__ = ["PER_FLIGHT", "POOL_LIBRARY", "PooledResimulator", "Vehicle", "diagnose_vehicle", "pooled_shrink"]

#: Effects that stay per flight: never fitted across flights.
PER_FLIGHT = ("command_delay",)
#: The candidates of the fleet's own diagnosis.
POOL_LIBRARY = {k: v for k, v in LIBRARY.items() if k not in PER_FLIGHT}


@dataclass
class Vehicle:
    """The fleet's diagnosis: the attribution on the pooled context and its judgement.

    Attributes
    ----------
    attribution : Attribution
        Its ``shrink`` the pooled re-simulation, held out by flight.
    ctx : PooledContext
    implausible : list of dict
    periodic : list of dict
        Periodic remainders, each with its ``flight``.
    flight_shrink : list of dict
        Per flight: the gap before and after (held out by flight).
    """

    attribution: Attribution
    ctx: PooledContext
    implausible: list = field(default_factory=list)
    periodic: list = field(default_factory=list)
    flight_shrink: list = field(default_factory=list)


def _concat(results: list) -> ShrinkResult:
    """The flights' re-simulated windows as one set, the gap measured on the windows that hold
    :data:`~analysis.gap.causes.shrink.FOCUS_SHARE` of the fleet's significant excess, largest
    first (as :func:`~analysis.gap.causes.shrink.shrink` does on one log)."""
    kept = [w for r in results for w in r.windows]
    arrays = [np.concatenate([getattr(r, a) for r in results]).reshape(-1, 6) for a in ("before", "after", "floor")]
    ew = np.concatenate([r.window_excess for r in results]) if kept else np.zeros(0)
    focus = focus_of(ew, FOCUS_SHARE)
    return ShrinkResult(kept, *arrays, results[0].lever, {}, sum(r.dropped for r in results), focus,
                        results[0].window_s)


def pooled_shrink(ctx: PooledContext, joint, base=None, where_it_acts: bool = False, window_s: float = 1.0,
                  max_windows: int = 240) -> tuple[ShrinkResult, list]:
    """Each flight's held-out windows re-simulated with ``joint`` (fitted without that flight)
    against ``base`` (default nominal), pooled; and the per-flight results. ``max_windows``
    over all flights (each gets its share, at least 24)."""
    n = len(ctx.flights)
    per = max(24, max_windows // max(n, 1))
    acts = None
    if where_it_acts and joint is not None:
        acts = (dict(joint.params), None if base is None else dict(base.params))
    args = []
    for i in range(n):
        after = {} if joint is None else dict(joint.fold_params[i])
        before = None if base is None else dict(base.fold_params[i])
        args.append((after, before, acts, window_s, per))
    results = ctx.service.each("resimulate", args)
    return _concat(results), results


class PooledResimulator:
    """The held-out re-simulation of the fleet (module docstring), with the interface of
    :class:`~analysis.gap.causes.naming.Resimulator` that the selection calls: each flight's
    windows simulated with the causes fitted on the other flights, pooled."""

    def __init__(self, ctx: PooledContext, window_s: float = 1.0, max_windows: int = 240):
        self.ctx, self.window_s, self.max_windows = ctx, window_s, max_windows
        self.per_flight: list = []

    def increment(self, joint, base=None) -> float:
        """The share of the pooled held-out simulation gap ``base`` leaves that ``joint``
        removes, where ``joint`` acts beyond ``base``."""
        g = pooled_shrink(self.ctx, joint, base, True, self.window_s, self.max_windows)[0].gap()
        return 1.0 - g["after"] / g["before"] if g["before"] > 0 else 0.0

    def gap(self, joint) -> ShrinkResult:
        """Every flight's held-out windows with ``joint`` (None: nominal) against nominal, pooled;
        each flight's own gap kept in :attr:`per_flight`."""
        pooled, per = pooled_shrink(self.ctx, joint, None, False, self.window_s, self.max_windows)
        self.per_flight = [{"flight": f.name, **r.gap()} for f, r in zip(self.ctx.flights, per)]
        return pooled


def _judge(att: Attribution, ctx: PooledContext) -> tuple[list, list]:
    """Implausible values, periodic remainders in any flight, a shrink below
    :data:`EXPLAINED_SHRINK`: each said in the notes and keeping the verdict from ``explained``."""
    flags = flag_implausible(att, ctx.prep)
    periodic = []
    if att.joint is not None:
        found = ctx.service.each("remainder", [(dict(att.joint.params),)] * len(ctx.flights))
        for f, peaks in zip(ctx.flights, found):
            for pk in peaks:
                periodic.append({"flight": f.name, **pk})
                att.notes.append(f"a periodic remainder at {pk['peak_hz']:.2f} Hz in {pk['dof']} ({pk['medium']}) of "
                                 f"flight {f.name}, {pk['level']:.0f} times the noise's spectrum: a forcing outside "
                                 f"the library (waves, a vibration)")
    shrunk = att.shrink.gap()["shrink"]
    if att.verdict == "explained" and att.joint is not None and shrunk < EXPLAINED_SHRINK:
        att.notes.append(f"adding the causes shrinks the simulation gap held out by flight by {shrunk:.0%} only "
                         f"(explained needs {EXPLAINED_SHRINK:.0%})")
    if att.verdict == "explained" and (flags or periodic or shrunk < EXPLAINED_SHRINK):
        att.verdict = "partly_explained"
    return flags, periodic


def diagnose_vehicle(ctx: PooledContext, with_ceiling: bool = True, window_s: float = 1.0,
                     max_windows: int = 240) -> Vehicle:
    """The fleet's causes, their naming and the judgement (module docstring)."""
    resim = PooledResimulator(ctx, window_s, max_windows)
    # the singles, and each round's joint trials (``ctx.map``), are independent fits: several at
    # once on workers (each the same fit, in the library's order)
    singles = ctx.map(lambda c: fit_candidate(ctx, c), POOL_LIBRARY.values())
    att = attribute(ctx, resim, with_ceiling=with_ceiling, singles=singles, library=POOL_LIBRARY, dictionary=False)
    per_flight = resim.per_flight
    flags, periodic = _judge(att, ctx)
    att.implausible = flags
    return Vehicle(att, ctx, flags, periodic, per_flight)
