"""The log's timing: do the logged commands act later than logged?

A log whose states lag its commands (the estimator's delay, topics logged at different times,
an ESC's dead time) looks to the model like slow actuators: the commands seem to act late.
A first-order motor or servo lag then fits, though nothing on the vehicle lags. The two are
told apart by their shape: a lag filters (it also damps the fast commands), a delay only
shifts.

:func:`fit_delay` fits a pure delay of every command, ``u(t - delta)``, with the nominal model,
scored like a candidate on the same held-out segments (:mod:`analysis.gap.causes.fitting`). The
diagnosis does not name ``motor_lag`` or ``servo_lag`` where a delay explains as much and the
other actuators' commands do not plainly act on time (a log that is late is late for every
command; a slow motor leaves the servo on time, :func:`on_time`): it cannot say which, and says
so (:func:`check_delay`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .attribution import Attribution
from .fitting import FitContext

__all__ = ["DELAY_GRID", "LAG_EFFECTS", "ON_TIME", "DELAY_MARGIN", "DelayFit", "fit_delay", "on_time",
           "delay_commands", "check_delay"]

#: Delays tried (s).
DELAY_GRID = tuple(np.arange(0.005, 0.1001, 0.005))
#: Effects a delay looks like, and the command columns of the other actuators (those that
#: must be seen late too if the log itself is late).
LAG_EFFECTS = {"motor_lag": slice(4, 5), "servo_lag": slice(0, 4)}
#: Chi-square by which delaying the other actuators' commands must worsen the fit for them to
#: act on time.
ON_TIME = 25.0
#: A lag cause is not named where a pure command delay explains at least its held-out share
#: less DELAY_MARGIN.
DELAY_MARGIN = 0.05


@dataclass
class DelayFit:
    """A pure command delay fitted and scored like a candidate.

    Attributes
    ----------
    delay : float
        All-training fit (s).
    fold_delay : list of float
    held_out_explained : float
        Share of the held-out excess chi-square removed (as
        :attr:`analysis.gap.causes.fitting.CandidateResult.held_out_explained`).
    others_on_time : float or None
        :func:`on_time` of the actuators other than the lag's, at ``delay``.
    """

    delay: float
    fold_delay: list
    held_out_explained: float
    others_on_time: float | None = None

    def to_json(self) -> dict:
        return {"delay_s": float(self.delay), "fold_delay_s": [float(d) for d in self.fold_delay],
                "held_out_explained": float(self.held_out_explained),
                "others_on_time_chi2": None if self.others_on_time is None else float(self.others_on_time)}


def delay_commands(t: np.ndarray, cmd: np.ndarray, delay: float, columns=slice(None)) -> np.ndarray:
    """Commands acting ``delay`` seconds later: ``cmd(t - delay)``, zero-order held (only the
    ``columns`` given; the others as logged)."""
    idx = np.searchsorted(t, t - delay, side="right") - 1
    out = cmd.copy()
    out[:, columns] = cmd[np.clip(idx, 0, len(t) - 1)][:, columns]
    return out


def _chi2_by_segment(ctx: FitContext, delay: float, columns) -> np.ndarray:
    prep = ctx.prep
    inc = ctx.evidence.increments(prep.params, rows=ctx.rows,
                                  commands=delay_commands(prep.t, prep.cmd, float(delay), columns))
    change = ctx.smooth(inc - ctx.pred0)
    return np.array([float(((ctx.rho0[s] - change[ctx.idx[s]] * ctx.invf[s]) ** 2).sum())
                     for s in range(len(ctx.seg))])


def fit_delay(ctx: FitContext) -> DelayFit:
    """Fit a delay of every command on the training segments, each fold on its own, and score
    it held out."""
    seg = ctx.seg
    chi = {float(d): _chi2_by_segment(ctx, d, slice(None)) for d in DELAY_GRID}
    chi[0.0] = ctx.chi0

    def best(train):
        return min(chi, key=lambda d: float(chi[d][train].sum()))

    gain, excess, folds = 0.0, 0.0, []
    for f in range(seg.n_folds):
        held = seg.of_fold(f)
        if len(held) == 0:
            folds.append(0.0)
            continue
        d = best(seg.training(f))
        folds.append(d)
        gain += float(ctx.chi0[held].sum() - chi[d][held].sum())
        excess += float(ctx.excess[held].sum())
    return DelayFit(best(seg.training()), folds, gain / excess if excess > 0 else 0.0)


def on_time(ctx: FitContext, delay: float, columns) -> float:
    """How much worse (chi-square, all used segments) the model fits when only ``columns`` of
    the commands are delayed by ``delay``: large where those commands plainly act on time, so
    that the log is not late as a whole (a lag of the other actuators, not of the log)."""
    return float(_chi2_by_segment(ctx, delay, columns).sum() - ctx.chi0.sum())


def check_delay(ctx: FitContext, att: Attribution) -> DelayFit | None:
    """A motor or servo lag among the causes is not named where a pure delay of the commands
    explains at least its held-out share less :data:`DELAY_MARGIN` and the other actuators'
    commands do not plainly act on time (:func:`on_time`): the log cannot tell a lag on the
    vehicle from states logged late. Returns the delay fit (None if no lag was accepted)."""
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
