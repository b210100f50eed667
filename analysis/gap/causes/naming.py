"""Naming the causes: a cause is named only if re-simulating the held-out windows with it
brings the simulation closer to the flight, where it acts.

:func:`name_causes` re-simulates (:func:`~.shrink.shrink`) the held-out windows with the causes
added one by one, in the order they were accepted, each against the causes before it, on the
windows where it removes most of the residual those leave (:func:`_gain`). A cause that shrinks
that simulation gap by less than :data:`~.attribution.CAUSE_SHRINK` is listed, never named
(:meth:`~.attribution.Attribution.keep_first`). The re-simulation of the causes kept against
the nominal model, where the gap lies, is CONTRACTS' ``gap``.
"""

from __future__ import annotations

import numpy as np

from ..evidence.evidence import Evidence
from .attribution import CAUSE_SHRINK, Attribution
from .shrink import ShrinkResult, shrink

__all__ = ["name_causes"]


def _gain(ev: Evidence, joint, base) -> np.ndarray:
    """Per interval and DOF, how much of the residual's energy ``z^2`` the model ``joint``
    removes against ``base`` (positive part; the nominal model if None)."""
    z0 = ev.res.z_used
    zb = z0 if base is None else z0 - ev.change(base.params)
    zj = z0 - ev.change(joint.params)
    return np.maximum(zb**2 - zj**2, 0.0)


def name_causes(att: Attribution, ev: Evidence, window_s: float = 1.0, max_windows: int = 240) -> ShrinkResult:
    """Re-simulate the held-out windows with the causes added one by one (acceptance order)
    and keep a cause only if, where it acts (the windows where it removes most of the residual
    the causes before it leave), it shrinks the simulation gap they leave by at least
    :data:`CAUSE_SHRINK`: a term that fits the residual accelerations but does not bring the
    simulation closer to the flight is listed, never named. Returns the re-simulation of the
    kept causes against the nominal model, where the gap lies (CONTRACTS' ``gap``).

    Parameters
    ----------
    att : Attribution
        The causes accepted (``att.stages``); those not named are dropped from it, and each
        one's share of the shrink is kept in ``att.shrinks``.
    ev : Evidence
    window_s : float
        Simulation window (s).
    max_windows : int
        Most simulation windows.
    """
    P, res, seg = ev.params, ev.res, ev.seg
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
        weights = _gain(ev, joint, base) if where_it_acts else z2
        base_fold, base_all = models(base) if base is not None else (None, None)
        return shrink(ev.prep, seg, by_fold, fitted, window=window_s, max_windows=max_windows,
                      significant=ev.where.mask, excess=weights, noise=res.noise, base_by_fold=base_fold,
                      base_all=base_all)

    previous = None
    for k, stage in enumerate(att.stages):
        g = resimulate(stage, previous, where_it_acts=True).gap()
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
