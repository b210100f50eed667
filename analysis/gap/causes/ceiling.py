"""The black-box ceiling: how much of the gap is explainable from the logged signals at all.

A gradient-boosted tree ensemble (scikit-learn's ``HistGradientBoostingRegressor``) learns the
residual (in units of its noise floor) of each DOF that carries the gap from what the log
holds at the same instant and before it: depth and zone, attitude, velocities, the commands,
their first-order filtered histories (time constants 0.03, 0.1, 0.3 s), their rates. It is
trained and scored exactly as the candidates are (the same folds of whole segments, the same
chi-square above the noise floor), so its held-out explained share is the ceiling a
structured term could reach: a residual of a periodic wave force or of an unlogged wrench
stays below it; one a library term leaves but the logged signals predict is a remainder
with structure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..evidence.prepare import Prepared
from ..evidence.residuals import DOFS
from ..plant.inputs import first_order_hold
from .fitting import FitContext

__all__ = ["features", "Ceiling", "ceiling"]

HISTORY_TAUS = (0.03, 0.1, 0.3)


def features(prep: Prepared) -> np.ndarray:
    """Features (N - 1, F) at the start of every interval (see the module docstring)."""
    y, cmd, h = prep.y_smooth, prep.cmd, prep.h
    n = prep.n - 1
    cols = [y[:n, 2], y[:n, 2] - prep.params["z_delta"], (prep.zone[:n] == 0), (prep.zone[:n] == 1),
            (prep.zone[:n] == 2), np.sin(y[:n, 3]), np.sin(y[:n, 4]), np.cos(y[:n, 3]) * np.cos(y[:n, 4])]
    cols += [y[:n, j] for j in range(6, 12)]
    cols += [y[:n, j] * np.abs(y[:n, j]) for j in range(6, 12)]  # sign-keeping squares
    cols.append(np.linalg.norm(y[:n, 6:9], axis=1))
    cols.append(np.gradient(y[:, 2], prep.t)[:n])  # climb rate (earth vertical velocity)
    thrust = cmd[:, :4] * np.abs(cmd[:, :4])
    cols += [cmd[:n, j] for j in range(5)]
    cols += [thrust[:n, j] for j in range(4)]
    cols += [thrust[:n].sum(axis=1), np.sin(cmd[:n, 4]), np.cos(cmd[:n, 4])]
    for tau in HISTORY_TAUS:
        f = first_order_hold(cmd, h, tau, cmd[0])
        cols += [f[:n, j] for j in range(5)]
        cols += [cmd[:n, j] - f[:n, j] for j in range(5)]
    return np.column_stack([np.asarray(c, dtype=float) for c in cols])


@dataclass
class Ceiling:
    """Held-out explained share of a black box, in the candidates' units.

    Attributes
    ----------
    explained : float
        Share of the held-out excess chi-square the black box removes.
    by_dof : dict
        DOF -> removed chi-square.
    dofs : tuple of str
        The DOFs modelled (those carrying the gap).
    """

    explained: float
    by_dof: dict
    dofs: tuple


def ceiling(ctx: FitContext, rho: list | None = None, dofs=None, stride: int = 4, seed: int = 0,
            max_train: int = 8_000) -> Ceiling:
    """Fit and score the black box on the folds of ``ctx``.

    Parameters
    ----------
    ctx : FitContext
    rho : list of ndarray, optional
        Per-segment normalised residuals to explain (default the nominal model's).
    dofs : sequence of str, optional
        DOFs to model (default: those with at least 5 % of the held-out excess, at most 3).
    stride : int
        Training subsample (the residual is correlated over the test function anyway).
    seed : int
    max_train : int
        Most training samples per fold (the stride grows for long logs).

    Notes
    -----
    The regressor is an extremely randomised tree ensemble (``ExtraTreesRegressor``, 30
    trees, leaves of 10 samples or more, half the features per split), one multi-output
    model for the DOFs: on the library's synthetic logs it reached a higher held-out share than
    histogram gradient boosting at a fraction of the time (docs/diagnosis.md). A context with
    idle cores beside it (a fleet's, whose workers wait while the forests grow) says how many in
    ``ctx.ceiling_jobs``: the trees grow on them, each from its own seed drawn from ``seed`` as
    with one job, so the forest is the same; it predicts on one (the trees' sum in one order).
    """
    from sklearn.ensemble import ExtraTreesRegressor

    seg = ctx.seg
    rho = ctx.rho0 if rho is None else rho
    X_all = features(ctx.prep)
    rows = [seg.rows(s)[ctx.res.usable[seg.rows(s)]] for s in range(len(seg))]
    cv = np.flatnonzero(seg.fold >= 0)
    excess_by_dof = np.zeros(6)
    for s in cv:
        excess_by_dof += (ctx.rho0[s] ** 2 - 1.0).sum(axis=0, where=ctx.sig[s])
    total_excess = float(ctx.excess[cv].sum())
    if dofs is None:
        order = np.argsort(-excess_by_dof)
        dofs = tuple(DOFS[d] for d in order[:3] if excess_by_dof[d] > 0.05 * max(excess_by_dof.sum(), 1e-12))
    cols = [DOFS.index(d) for d in dofs]
    gains = dict.fromkeys(dofs, 0.0)
    jobs = int(getattr(ctx, "ceiling_jobs", 1))
    if not cols:
        return Ceiling(0.0, gains, tuple(dofs))
    for f in range(seg.n_folds):
        held, train = seg.of_fold(f), seg.training(f)
        if len(held) == 0 or len(train) == 0:
            continue
        n_train = sum(len(rows[s]) for s in train)
        step = max(stride, int(np.ceil(n_train / max_train)))
        Xt = np.concatenate([X_all[rows[s]] for s in train])[::step]
        yt = np.concatenate([rho[s][:, cols] for s in train])[::step]
        model = ExtraTreesRegressor(n_estimators=30, min_samples_leaf=10, max_features=0.5, n_jobs=jobs,
                                    random_state=seed)
        model.fit(Xt, yt[:, 0] if len(cols) == 1 else yt)
        model.set_params(n_jobs=1)
        held = [s for s in held if len(rows[s])]
        if not held:
            continue
        # one prediction for the fold's held-out segments (a tree predicts each sample on its own:
        # the same values as segment by segment, without a dispatch of the trees per segment)
        pred_all = model.predict(X_all[np.concatenate([rows[s] for s in held])]).reshape(-1, len(cols))
        ends = np.cumsum([len(rows[s]) for s in held])
        for s, pred in zip(held, np.split(pred_all, ends[:-1])):
            y = rho[s][:, cols]
            for i, dof in enumerate(dofs):
                gains[dof] += float((y[:, i] ** 2).sum() - ((y[:, i] - pred[:, i]) ** 2).sum())
    explained = float(sum(gains.values()) / total_excess) if total_excess > 0 else 0.0
    return Ceiling(explained, gains, tuple(dofs))
