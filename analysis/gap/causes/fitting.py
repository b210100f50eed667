"""Fit the candidates on training segments and score them on held-out whole segments.

The data are the nominal model's weak-form residuals in units of their noise floor,
``rho0 = r / floor`` (:mod:`analysis.gap.evidence.residuals`). A candidate with parameters ``theta``
predicts a change ``d(theta)`` of the model's increments (the plant with the candidate's
values against the nominal plant, through the same weak form), and leaves the residual
``rho(theta) = rho0 - S d(theta) / floor``. Its chi-square ``sum rho^2`` is linearised in
the linear parameters at a profile point and kept as per-segment normal equations
``(A_s, b_s, c_s)``, so that the fit on any set of segments (a fold's training set) and the
chi-square on any other (its held-out set) cost a few small matrix sums:

    chi2_s(delta) = c_s - 2 b_s . delta + delta' A_s delta.

Fits are bounded least squares (physical domains; scaled; a tiny ridge keeps unidentified
parameters at their start; ``ties`` add weak priors); nonlinear linear-part parameters are
Gauss-Newton iterated on the whole training set, then each fold takes one step from there.
Profiled parameters are searched on the training chi-square; each fold then picks its best
profile point on its own training segments.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import correlate1d
from scipy.optimize import lsq_linear

from model.parameters import NAMES, Parameters

from ..evidence.evidence import Evidence
from .library import Candidate, Point, support_mask

__all__ = ["FitContext", "CandidateResult", "fit_candidate", "Table", "correlated_variance"]


@dataclass
class Table:
    """Per-segment normal equations of a candidate at a profile point.

    Attributes
    ----------
    point : Point
    theta : dict
        Linear parameter values at which the chi-square is linearised.
    A : ndarray (n_seg, p, p)
    b : ndarray (n_seg, p)
    c : ndarray (n_seg,)
        Chi-square of each segment at ``theta``.
    """

    point: Point
    theta: dict
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray


class FitContext:
    """The residual data of the used segments, compressed to the intervals evaluated.

    Parameters
    ----------
    evidence : Evidence
        The prepared evidence: its samples, the nominal model's residuals, the segments.
    significant : ndarray (N - 1, 6) of bool, optional
        The intervals and DOFs whose excess counts in the explained shares: the residual map's
        significant bins (``evidence.where.mask``, as the diagnosis passes it); default all.
    """

    def __init__(self, evidence: Evidence, significant: np.ndarray | None = None):
        prep, res, seg = evidence.prep, evidence.res, evidence.seg
        self.evidence = evidence
        self.prep, self.res, self.seg, self.engine = prep, res, seg, evidence.engine
        self.rows = seg.eval_rows()
        pos = -np.ones(prep.n - 1, dtype=int)
        pos[self.rows] = np.arange(len(self.rows))
        self.valid = prep.valid[self.rows]
        self.h = prep.h[self.rows]
        self.den = correlate1d(self.h * self.valid, prep.kernel, mode="constant")
        self.pred0 = res.pred[self.rows]
        self.idx, self.rho0, self.invf, self.sig = [], [], [], []
        #: dominant medium of each segment (it sets the noise's correlation)
        self.medium = np.zeros(len(seg), dtype=int)
        sig_all = np.ones((prep.n - 1, 6), dtype=bool) if significant is None else significant
        for s in range(len(seg)):
            if not seg.used[s]:
                self.idx.append(np.zeros(0, dtype=int))
                self.rho0.append(np.zeros((0, 6)))
                self.invf.append(np.zeros((0, 6)))
                self.sig.append(np.zeros((0, 6), dtype=bool))
                continue
            r = seg.rows(s)
            r = r[res.usable[r]]
            self.idx.append(pos[r])
            self.invf.append(1.0 / res.floor[r])
            self.rho0.append(res.r[r] / res.floor[r])
            self.sig.append(sig_all[r])
            if len(r):
                self.medium[s] = int(np.bincount(np.minimum(prep.medium[r], 2), minlength=3).argmax())
        self.chi0 = np.array([float((x**2).sum()) for x in self.rho0])
        self.noise = np.array([6.0 * len(x) for x in self.rho0])
        #: excess chi-square of each segment in the significant bins of the residual map: the
        #: denominator of every explained share (the noise elsewhere would swamp a local gap)
        self.excess = np.array([float((x[m] ** 2 - 1.0).sum()) for x, m in zip(self.rho0, self.sig)])
        self.n_sig = np.array([int(m.sum()) for m in self.sig])
        self.nominal = prep.params
        self._supports: dict = {}
        self._chi2: dict = {}  # (plant's parameter bytes, support) -> chi-square by segment (table)

    def smooth(self, e: np.ndarray) -> np.ndarray:
        """The weak-form average in the compressed index (segments are guarded, so the joins
        between segments never reach a scored interval)."""
        shape = e.shape
        flat = e.reshape(shape[0], -1) * self.valid[:, None]
        num = correlate1d(flat, self.prep.kernel, axis=0, mode="constant")
        return (num / np.maximum(self.den, 1e-12)[:, None]).reshape(shape)

    def params(self, cand: Candidate, point: Point, theta: dict) -> Parameters:
        """The plant's parameters of a candidate at a point."""
        return self.nominal.replace(**dict(cand.fixed), **dict(point), **theta)

    def support(self, keys) -> np.ndarray | None:
        """The evaluated intervals where a term of support ``keys`` can act
        (:func:`~.library.support_mask`), or None for all of them."""
        if "all" in keys:
            return None
        key = tuple(sorted(keys))
        if key not in self._supports:
            self._supports[key] = support_mask(keys, self.prep.medium[self.rows], self.prep.y_smooth[self.rows, 2])
        return self._supports[key]

    def change(self, P: Parameters, columns=None, support=("all",)):
        """Smoothed change of the increments (and Jacobian) of plant ``P`` against nominal, the
        plant evaluated only where a term of ``support`` acts (zero change elsewhere)."""
        mask = self.support(support)
        rows = self.rows if mask is None else self.rows[mask]
        if columns:
            inc, J = self.evidence.increments(P, rows=rows, columns=columns)
        else:
            inc, J = self.evidence.increments(P, rows=rows), None
        if mask is not None:
            full = self.pred0.copy()
            full[mask] = inc
            inc = full
            if J is not None:
                Jf = np.zeros((len(self.rows),) + J.shape[1:])
                Jf[mask] = J
                J = Jf
        return self.smooth(inc - self.pred0), (None if J is None else self.smooth(J))

    def table(self, cand: Candidate, point: Point, theta: dict) -> Table:
        """Per-segment normal equations of ``cand`` linearised at ``(point, theta)``.

        A profile-only candidate's table (no linear parameter: the segments' chi-squares alone)
        is kept by the plant's exact parameter values: searches revisit the same plant under
        other points (a joint search's points list the same values in another order, every
        search has the nominal plant at its zeros), and its chi-squares are the same.
        """
        cols = [NAMES.index(n) for n in cand.linear]
        P = self.params(cand, point, theta)
        if cols:
            return self._table(P, cols, cand.support, point, theta)
        key = (np.asarray(P.vector(), dtype=float).tobytes(), tuple(sorted(cand.support)))
        if key not in self._chi2:
            self._chi2[key] = self._table(P, cols, cand.support, point, theta).c
        return Table(point, dict(theta), np.zeros((len(self.seg), 0, 0)), np.zeros((len(self.seg), 0)),
                     self._chi2[key].copy())

    def _table(self, P: Parameters, cols: list, support, point: Point, theta: dict) -> Table:
        d, SJ = self.change(P, cols, support)
        n, p = len(self.seg), len(cols)
        A, b, c = np.zeros((n, p, p)), np.zeros((n, p)), np.zeros(n)
        for s in range(n):
            idx = self.idx[s]
            if len(idx) == 0:
                continue
            rho = self.rho0[s] - d[idx] * self.invf[s]
            c[s] = float((rho**2).sum())
            if p:
                D = SJ[idx] * self.invf[s][:, :, None]
                A[s] = np.einsum("kdi,kdj->ij", D, D)
                b[s] = np.einsum("kdi,kd->i", D, rho)
        return Table(point, dict(theta), A, b, c)

    def null_variance(self, seg: int, d: np.ndarray) -> float:
        """Variance under pure noise of ``sum rho0 . d`` for a fixed change ``d`` (rows x 6)
        of segment ``seg``'s normalised residual: ``d' C d`` with the noise's correlation
        (:attr:`analysis.gap.evidence.residuals.Residuals.corr`, the segment's medium)."""
        return correlated_variance(self.res.corr[self.medium[seg]], d)

    def rho(self, P: Parameters, segments, support=("all",)) -> list[np.ndarray]:
        """Normalised residuals of plant ``P`` on the given segments (``support``: where its
        terms act, :meth:`change`)."""
        d, _ = self.change(P, support=support)
        return [self.rho0[s] - d[self.idx[s]] * self.invf[s] for s in segments]


def correlated_variance(corr: np.ndarray, d: np.ndarray) -> float:
    """``d' C d`` for a change ``d`` (rows x 6) and a noise whose correlation by DOF is ``corr``
    (6 x (2 L + 1), lags -L..L, :attr:`analysis.gap.evidence.residuals.Residuals.corr`): the
    variance under pure noise of ``sum rho0 . d``."""
    L = corr.shape[1] // 2  # the centre of the correlation (lags -L..L)
    total = 0.0
    for j in range(6):
        dj = d[:, j]
        if not np.any(dj):
            continue
        ac = np.correlate(dj, dj, "full")
        mid = len(dj) - 1
        m = min(L, mid)
        total += float(np.dot(corr[j, L - m:L + m + 1], ac[mid - m:mid + m + 1]))
    return max(total, 0.0)


def _solve(table: Table, segs: np.ndarray, cand: Candidate) -> np.ndarray:
    """Bounded least-squares step ``delta`` on the segments ``segs`` (see the module docstring)."""
    p = len(cand.linear)
    if p == 0:
        return np.zeros(0)
    A = table.A[segs].sum(axis=0)
    b = table.b[segs].sum(axis=0)
    theta0 = np.array([table.theta[n] for n in cand.linear])
    for a_name, b_name, w in cand.ties:
        if a_name in cand.linear and b_name in cand.linear:
            r = np.zeros(p)
            r[cand.linear.index(a_name)], r[cand.linear.index(b_name)] = 1.0, -1.0
            A = A + w * np.outer(r, r)
            b = b - w * r * float(r @ theta0)
    diag = np.diag(A).copy()
    scale = 1.0 / np.sqrt(np.maximum(diag, 1e-300))
    typical = np.array([cand.scale(n) for n in cand.linear])
    scale[diag * typical**2 < 1.0] = 0.0  # no information (< 1 chi-square over its range): stay
    As = A * scale[:, None] * scale[None, :] + 1e-9 * np.eye(p)
    bs = b * scale
    lo = np.array([cand.bounds.get(n, (-np.inf, np.inf))[0] for n in cand.linear]) - theta0
    hi = np.array([cand.bounds.get(n, (-np.inf, np.inf))[1] for n in cand.linear]) - theta0
    with np.errstate(divide="ignore", invalid="ignore"):
        los = np.where(scale > 0, lo / np.where(scale > 0, scale, 1), -1.0)
        his = np.where(scale > 0, hi / np.where(scale > 0, scale, 1), 1.0)
    lo_s, hi_s = np.minimum(los, 0.0), np.maximum(his, 0.0)
    L = np.linalg.cholesky(As)
    y = lsq_linear(L.T, np.linalg.solve(L, bs), bounds=(lo_s - 1e-15, hi_s + 1e-15), method="bvls").x
    return y * scale


def _chi2(table: Table, segs, delta: np.ndarray) -> np.ndarray:
    """Chi-square of each segment in ``segs`` after the step ``delta``."""
    segs = np.asarray(segs, dtype=int)
    if len(delta) == 0:
        return table.c[segs]
    return table.c[segs] - 2 * table.b[segs] @ delta + np.einsum("i,sij,j->s", delta, table.A[segs], delta)


@dataclass
class CandidateResult:
    """A candidate fitted and scored.

    Attributes
    ----------
    candidate : Candidate
    params : dict
        Fitted values on all training segments (linear and profiled).
    fold_params : list of dict
        Fitted values of each fold (trained without it).
    chi0_ho, chi_ho, noise_ho : ndarray (n_folds,)
        Held-out chi-square of the nominal model, of the candidate, and its noise part.
    chi0_ex, chi_ex, noise_ex : float
        The same on the extrapolation hold-out.
    excess_f : ndarray (n_folds,)
        Held-out excess chi-square of the nominal model in the significant bins, per fold
        (the denominator of the explained shares).
    excess_ex : float
        The same on the extrapolation hold-out.
    train_gain : float
        Training chi-square removed by the all-training fit.
    point : Point
        The all-training fit's profile point.
    theta : dict
        The all-training fit's linear parameters.
    tables : dict
        Profile point -> Table.
    """

    candidate: Candidate
    params: dict
    fold_params: list
    chi0_ho: np.ndarray
    chi_ho: np.ndarray
    noise_ho: np.ndarray
    chi0_ex: float
    chi_ex: float
    noise_ex: float
    excess_f: np.ndarray
    excess_ex: float
    train_gain: float
    point: Point = ()
    theta: dict = field(default_factory=dict)
    tables: dict = field(default_factory=dict, repr=False)

    @property
    def name(self) -> str:
        return self.candidate.name

    @property
    def excess_ho(self) -> float:
        """Held-out chi-square above the noise floor in the significant bins, nominal model."""
        return float(self.excess_f.sum())

    @property
    def gain_ho(self) -> float:
        """Held-out chi-square removed by the candidate."""
        return float(self.chi0_ho.sum() - self.chi_ho.sum())

    @property
    def held_out_explained(self) -> float:
        """Share of the held-out excess chi-square removed (can be negative: worse than none)."""
        ex = self.excess_ho
        return self.gain_ho / ex if ex > 0 else 0.0

    @property
    def extrapolation_explained(self) -> float | None:
        """Share of the extrapolation hold-out's excess removed (None without excess there)."""
        ex = self.excess_ex
        if not np.isfinite(ex) or ex <= 0.05 * max(self.excess_ho, 1.0):
            return None
        return float((self.chi0_ex - self.chi_ex) / ex)

    def standard_errors(self) -> dict:
        """Jackknife standard error of each fitted parameter over the folds' fits,
        ``sqrt((K - 1) / K sum (theta_f - mean)^2)``: it carries the data's own scatter and the
        fit's sensitivity to which segments it sees."""
        k = len(self.fold_params)
        out = {}
        for name in self.params:
            vals = np.array([fp.get(name, self.params[name]) for fp in self.fold_params], dtype=float)
            out[name] = float(np.sqrt((k - 1) / k * np.sum((vals - vals.mean()) ** 2))) if k > 1 else float("nan")
        return out

    def fits_on(self, train) -> list:
        """Every profile point searched, fitted on the segments ``train`` alone as a fold's fit is
        (its linear parameters solved on them from the table's linearisation, within their
        bounds): ``[(chi-square on train, point, values)]``, best first. No new table is computed: a
        fleet refits its causes on each flight, or on its first flights, from the tables of the
        pooled fit."""
        cand = self.candidate
        train = np.asarray(train, dtype=int)
        out = []
        for point, t in self.tables.items():
            delta = _solve(t, train, cand)
            values = dict(cand.fixed)
            values.update(point)
            for n, d in zip(cand.linear, delta):
                lo, hi = cand.bounds.get(n, (-np.inf, np.inf))
                values[n] = float(min(max(t.theta[n] + float(d), lo), hi))
            out.append((float(_chi2(t, train, delta).sum()), point, values))
        out.sort(key=lambda x: x[0])
        return out

    def fold_explained(self) -> np.ndarray:
        """Explained share per fold (NaN where a fold has no excess)."""
        ex = self.excess_f
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(ex > 0, (self.chi0_ho - self.chi_ho) / ex, np.nan)


def _fit_point(ctx: FitContext, cand: Candidate, point: Point, train: np.ndarray,
               start: dict | None = None) -> Table:
    """Tables at ``point`` linearised at the all-training fit (Gauss-Newton iterated from
    ``start``, the fit at a neighbouring point where the search has one, else the candidate's
    start values; it stops once a step moves no parameter by 1e-3 of its typical range, the
    table then linearised where that last step begins)."""
    theta = dict(start) if start else cand.start()
    table = ctx.table(cand, point, theta)
    if not cand.linear:
        return table
    if cand.iterations == 1:
        return table  # exactly linear: the expansion at the start is exact
    typical = np.array([cand.scale(n) for n in cand.linear])
    for _ in range(cand.iterations):
        delta = _solve(table, train, cand)
        if np.max(np.abs(delta) / typical) < 1e-3:
            break
        theta = {n: float(np.clip(theta[n] + float(dv), *cand.bounds.get(n, (-np.inf, np.inf))))
                 for n, dv in zip(cand.linear, delta)}
        table = ctx.table(cand, point, theta)
    return table


def fit_candidate(ctx: FitContext, cand: Candidate) -> CandidateResult:
    """Fit ``cand`` on the training segments and score it on the folds and the extrapolation."""
    seg = ctx.seg
    train_all = seg.training()
    tables: dict = {}

    warm: dict = {}  # the last point's fit: the next point of a search is near it

    def evaluate(point: Point) -> float:
        if point not in tables:
            tables[point] = _fit_point(ctx, cand, point, train_all, warm.get("theta"))
        t = tables[point]
        delta = _solve(t, train_all, cand)
        if cand.iterations > 1:
            warm["theta"] = {n: float(np.clip(t.theta[n] + float(d), *cand.bounds.get(n, (-np.inf, np.inf))))
                             for n, d in zip(cand.linear, delta)}
        return float(_chi2(t, train_all, delta).sum())

    if cand.search is not None:
        cand.search(evaluate)
    else:
        evaluate(())

    def best_on(train):
        best = None
        for point, t in tables.items():
            delta = _solve(t, train, cand)
            score = float(_chi2(t, train, delta).sum())
            if best is None or score < best[0]:
                best = (score, point, t, delta)
        return best

    def values(point, t, delta):
        out = dict(cand.fixed)
        out.update(point)
        for n, d in zip(cand.linear, delta):
            lo, hi = cand.bounds.get(n, (-np.inf, np.inf))
            out[n] = float(min(max(t.theta[n] + float(d), lo), hi))
        return out

    _, point, t_all, d_all = best_on(train_all)
    params = values(point, t_all, d_all)
    n_f = seg.n_folds
    chi0_ho, chi_ho, noise_ho, excess_f = np.zeros(n_f), np.zeros(n_f), np.zeros(n_f), np.zeros(n_f)
    fold_params = []
    for f in range(n_f):
        held = seg.of_fold(f)
        if len(held) == 0:
            fold_params.append(params)
            continue
        _, pt, t, d = best_on(seg.training(f))
        fold_params.append(values(pt, t, d))
        chi_ho[f] = float(_chi2(t, held, d).sum())
        chi0_ho[f] = float(ctx.chi0[held].sum())
        noise_ho[f] = float(ctx.noise[held].sum())
        excess_f[f] = float(ctx.excess[held].sum())
    ex = seg.extrapolation
    chi0_ex = float(ctx.chi0[ex].sum()) if len(ex) else 0.0
    noise_ex = float(ctx.noise[ex].sum()) if len(ex) else 0.0
    chi_ex = float(_chi2(t_all, ex, d_all).sum()) if len(ex) else 0.0
    gain = float(ctx.chi0[train_all].sum() - _chi2(t_all, train_all, d_all).sum())
    theta = {n: params[n] for n in cand.linear}
    excess_ex = float(ctx.excess[ex].sum()) if len(ex) else 0.0
    return CandidateResult(cand, params, fold_params, chi0_ho, chi_ho, noise_ho, chi0_ex, chi_ex, noise_ex,
                           excess_f, excess_ex, gain, point, theta, tables)
