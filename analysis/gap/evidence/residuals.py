"""Acceleration residuals in the weak (integral) form, with their noise floor.

For every sample interval ``[t_k, t_k+1]`` the logged velocity increment
``d_nu_k = nu_k+1 - nu_k`` (u v w p q r) is compared with the increment the model predicts
with the logged input held over the interval, by the trapezoid rule,

    d_nu_pred_k = h_k / 2 (a(x_k, u_k) + a(x_k+1, u_k)),

and the difference is averaged with a smooth test function ``w`` (a Hann window of
``kernel_s`` seconds) into an acceleration residual,

    r_k = sum_i w_i-k e_i / sum_i w_i-k h_i,        e_i = d_nu_i - d_nu_pred_i,

which is the weak form of ``nu_dot_logged - nu_dot_model``: no raw difference of noisy
samples, no differentiation of the model's side. Intervals that cannot be trusted (a medium
switch inside, or a depth too close to a medium boundary to tell the medium from the noisy
depth) are left out of both sums (normalised convolution).

The noise floor is estimated from the data: the noise of every logged column, white and
coloured (estimator outputs are correlated over tenths of seconds), by
:mod:`analysis.gap.evidence.noise`, then propagated exactly through the weighted sum, for the velocity
noise and, through the model's sensitivity to the noisy logged state, for the prediction
noise. ``residual / floor`` is then of unit variance where the model is right.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import correlate1d

from ..plant.engine import Engine, plant_states
from .noise import NoiseModel, floor_uncertainty, residual_correlation, with_log_sigmas
from .noise import estimate as estimate_noise
from .prepare import Prepared

__all__ = ["DOFS", "Residuals", "residuals"]

DOFS = ("u", "v", "w", "p", "q", "r")


@dataclass
class Residuals:
    """Weak-form acceleration residuals of the nominal model and their noise floor.

    Attributes
    ----------
    r : ndarray (N - 1, 6)
        Residual accelerations ``u v w p q r`` (m/s^2, rad/s^2), logged minus model.
    floor : ndarray (N - 1, 6)
        Standard deviation of ``r`` due to the sensor noise alone.
    usable : ndarray (N - 1,) of bool
        Intervals whose test function covers at least half its weight in trusted intervals.
    e : ndarray (N - 1, 6)
        Raw per-interval increment errors (m/s, rad/s).
    pred : ndarray (N - 1, 6)
        The model's increments.
    noise : NoiseModel
        The noise of the logged states (:mod:`analysis.gap.evidence.noise`), from the data.
    corr : ndarray (3, 6, 2 M + 1)
        Autocorrelation of the residual's noise in units of its floor (lags -M..M), by medium
        and DOF (:func:`analysis.gap.evidence.noise.residual_correlation`).
    kappa : ndarray (3, 6)
        ``sum_l corr(l)^2``: a sum of ``n`` values of ``z^2`` has variance ``2 kappa n``.
    data_noise : NoiseModel
        The noise estimated from the data (``noise`` unless the log's variances replaced it).
    floor_se : ndarray (3, 6)
        Relative standard error of the floor's variance (the noise model's own uncertainty,
        :func:`analysis.gap.evidence.noise.floor_uncertainty`): a sum of ``n`` values of ``z^2`` has
        a further ``floor_se n`` of systematic uncertainty.
    """

    r: np.ndarray
    floor: np.ndarray
    usable: np.ndarray
    e: np.ndarray
    pred: np.ndarray
    noise: NoiseModel
    corr: np.ndarray
    kappa: np.ndarray
    floor_se: np.ndarray
    data_noise: NoiseModel | None = None

    def kappa_eff(self, zone: int, dof: int, n) -> np.ndarray:
        """``kappa`` of a sum of ``n`` values of ``z^2`` with the floor's own uncertainty:
        its variance is ``2 kappa n + (floor_se n)^2``."""
        return self.kappa[zone, dof] + 0.5 * self.floor_se[zone, dof] ** 2 * np.asarray(n, dtype=float)

    @property
    def z(self) -> np.ndarray:
        """Residual in units of the noise floor."""
        return self.r / self.floor

    @property
    def z_used(self) -> np.ndarray:
        """:attr:`z` where the residual is usable, 0 elsewhere."""
        return np.where(self.usable[:, None], self.r / self.floor, 0.0)


def _sensitivities(prep: Prepared, engine: Engine, n_max: int = 300) -> np.ndarray:
    """Squared sensitivities (3, 6, 12) of the model's accelerations to each logged state column,
    by medium: finite differences of the model at up to ``n_max`` trusted samples per medium
    (the prediction noise of the residuals, :meth:`NoiseModel.increment_acov`)."""
    P = prep.params
    pv = np.asarray(P.vector())
    out = np.zeros((3, 6, 12))
    omega, beta = prep.actual_inputs(P)
    rng = np.random.default_rng(0)
    step = np.maximum(prep.sigma, 1e-6)
    for m in range(3):
        idx = np.flatnonzero(prep.valid & (prep.medium[:-1] == m))
        if len(idx) == 0:
            continue
        if len(idx) > n_max:
            idx = np.sort(rng.choice(idx, n_max, replace=False))
        y0 = prep.y_smooth[idx]
        med = prep.medium[idx].astype(float)
        base = engine.acc(plant_states(y0, omega[idx], beta[idx]), prep.cmd[idx], pv, med)
        for j in range(12):
            yj = y0.copy()
            yj[:, j] += step[j]
            aj = engine.acc(plant_states(yj, omega[idx], beta[idx]), prep.cmd[idx], pv, med)
            out[m, :, j] = np.mean(((aj - base) / step[j]) ** 2, axis=0)
    return out


def _floor_variance(prep: Prepared, noise: NoiseModel) -> np.ndarray:
    """Variance (N - 1, 6) of ``sum_i w_i-k e_i`` over the trusted intervals under the noise
    model: ``sum_l C(l) B_l(k)``, with ``C`` the increment errors' autocovariance of the
    interval's medium and ``B_l(k) = sum_i v_i v_i+l w_i-k w_i+l-k`` (twice for l > 0)."""
    w = prep.kernel
    nk = len(w)
    v = prep.valid.astype(float)
    C = np.array([[noise.increment_acov(d, m, nk - 1) for d in range(6)] for m in range(3)])
    med = np.minimum(prep.medium[:-1], 2)
    var = np.zeros((len(v), 6))
    for lag in range(nk):
        a = v if lag == 0 else np.concatenate([v[:-lag] * v[lag:], np.zeros(lag)])
        q = np.zeros(nk)
        q[: nk - lag] = w[: nk - lag] * w[lag:]
        B = correlate1d(a, q, mode="constant")
        var += (1.0 if lag == 0 else 2.0) * B[:, None] * C[med, :, lag]
    return np.maximum(var, 0.0)


def residuals(prep: Prepared, engine: Engine, noise_source: str = "data") -> Residuals:
    """The nominal model's weak-form residuals and noise floor (see the module docstring).

    ``noise_source`` ``"log"``: the noise's standard deviations from the estimator's
    variances in the log where it has them (``sigma_*`` columns, :func:`with_log_sigmas`),
    instead of from the data."""
    pred = prep.increments(prep.params, engine)
    e = prep.dnu - pred
    r = prep.smooth(e)
    v = prep.valid.astype(float)
    w = prep.kernel
    den = correlate1d(prep.h * v, w, mode="constant")
    sens2 = _sensitivities(prep, engine)
    noise = estimate_noise(prep.t, prep.y, e, prep.valid, sens2)
    data_noise = noise
    if noise_source == "log":
        noise, _ = with_log_sigmas(noise, prep.log.extra)
    elif noise_source != "data":
        raise ValueError(f"noise_source must be 'data' or 'log' but was {noise_source!r}")
    floor = np.sqrt(_floor_variance(prep, noise)) / np.maximum(den, 1e-12)[:, None]
    full = float(np.median(prep.h)) * w.sum()
    usable = den >= 0.5 * full
    floor = np.where(usable[:, None] & (floor > 0), floor, np.inf)
    corr = np.array([[residual_correlation(noise.increment_acov(d, m, len(w) - 1), w) for d in range(6)]
                     for m in range(3)])
    kappa = np.sum(corr**2, axis=2)
    se = floor_uncertainty(prep.t, prep.y, e, prep.valid, w, sens2)
    return Residuals(r, floor, usable, e, pred, noise, corr, kappa, se, data_noise)
