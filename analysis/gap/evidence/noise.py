"""The noise of the logged states, from the data: white plus first-order coloured, per column.

Logged states are estimator outputs (PX4's EKF2), whose errors are not white: they are
correlated over tenths of seconds. The diagnosis needs their statistics twice: the floor of the
weak-form residuals (how large a residual noise alone makes, and how it is correlated) and the
noise of the smoothed state a simulation starts from. A floor that assumes white noise, from
third differences, sees only the noise's high frequencies and underestimates coloured noise
several times over: a flight with nothing wrong then looks wrong everywhere.

Model. The noise ``n_j`` of state column ``j`` is white noise of standard deviation
``sigma_w`` plus an AR(1) process of standard deviation ``sigma_c`` and coefficient
``a = exp(-dt / tau)``:

    Cov(n_k, n_k+l) = sigma_w^2 delta_l + sigma_c^2 a^|l|.

Estimation, per axis, so that a model error never passes for noise: a kinematic column
(``x y z phi theta psi``) and the velocity or rate column it integrates (``u v w p q r``) share
one time constant (one estimator), and are fitted jointly by non-negative least squares
(reweighted relative errors) with ``tau`` profiled:

1. **the kinematic residuals** (:func:`analysis.gap.evidence.kinematics.kinematic_increments`) need no
   dynamics: summed over ``K`` intervals they are ``n_k+K - n_k`` plus the velocity noise
   integrated over those ``K`` intervals, so their robust variance is the structure function

       D(K) = 2 sw_k^2 + 2 sc_k^2 (1 - a^K) + dt^2 (sw_v^2 K + sc_v^2 I(a, K)),

   for ``K = 1 .. K_MAX_S / dt``: the velocity noise's colour shows there, model-free;
2. **the increment errors** ``e`` of the nominal model (the residuals' raw material) hold the
   velocity noise differenced, ``n_k+1 - n_k``, plus a model error. Above :data:`F_HIGH` the
   noise dominates any model error the diagnosis looks for (those live where the vehicle
   responds, below a few hertz): their median-averaged Welch spectrum there is
   ``2 dt (sw_v^2 G_w + sc_v^2 G_c(a))``.

A coloured part is kept only if it beats white noise alone by :data:`COLOUR_TEST`: white is
the default, and a noise model that could take any shape would swallow the gap it should
measure. The fitted model is propagated exactly: through the differencing and the test
function into the floor and the correlation of every residual
(:meth:`NoiseModel.increment_acov`, :func:`residual_correlation`), and into the noise of
smoothed states (:meth:`NoiseModel.filtered_sigma`). The model's own uncertainty (refitted on
parts of the log, :func:`floor_uncertainty`) widens the significance of the residual map. With
white noise all of it reduces to the white floor of third differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import nnls
from scipy.signal import welch

from ..log.flightlog import STATE_COLUMNS
from .kinematics import kinematic_increments

__all__ = [
    "NoiseModel",
    "estimate",
    "kinematic_sigma",
    "median_psd",
    "residual_correlation",
    "full_floor_variance",
    "floor_uncertainty",
    "log_sigmas",
    "with_log_sigmas",
    "F_HIGH",
    "K_MAX_S",
]

#: Lowest frequency (Hz) of the velocity-noise fit: the model errors sit below it.
F_HIGH = 5.0
#: Longest sum (s) of the kinematic structure function.
K_MAX_S = 2.0
#: A coloured part is kept only if it lowers the misfit of the white model by this much
#: (``n (misfit_white^2 - misfit^2) / misfit^2``): measured 0-17 on white-noise logs with and
#: without model errors, above 7000 on logs with 0.15-s coloured noise.
COLOUR_TEST = 50.0
#: Time constants (s) tried by the profiles.
TAU_GRID = tuple(np.geomspace(0.01, 3.0, 40))
#: Welch segment length (s) of the spectra.
SEGMENT_S = 2.56


@dataclass
class NoiseModel:
    """White plus AR(1) noise of each of the 12 state columns.

    Attributes
    ----------
    dt : float
        Sampling interval (s) the AR(1) coefficients refer to.
    white, coloured : ndarray (12,)
        ``sigma_w`` and ``sigma_c`` (SI units of the columns).
    a : ndarray (12,)
        AR(1) coefficients (0 where the column has no coloured part).
    sens2 : ndarray (3, 6, 12), optional
        Squared sensitivities of the model's accelerations (u v w p q r dot) to each state
        column, by medium: the prediction noise of the residuals.
    """

    dt: float
    white: np.ndarray
    coloured: np.ndarray
    a: np.ndarray
    sens2: np.ndarray | None = None

    @property
    def sigma(self) -> np.ndarray:
        """Total standard deviation of each column."""
        return np.sqrt(self.white**2 + self.coloured**2)

    @property
    def tau(self) -> np.ndarray:
        """Correlation time (s) of each column's coloured part (0 where white)."""
        with np.errstate(divide="ignore"):
            return np.where((self.a > 0) & (self.coloured > 0), -self.dt / np.log(np.maximum(self.a, 1e-300)), 0.0)

    def acov(self, j: int, lags: np.ndarray) -> np.ndarray:
        """Autocovariance of column ``j``'s noise at integer ``lags``."""
        lags = np.abs(np.asarray(lags))
        return self.white[j] ** 2 * (lags == 0) + self.coloured[j] ** 2 * self.a[j] ** lags

    def filtered_sigma(self, j: int, coefficients: np.ndarray) -> float:
        """Standard deviation of ``sum_i c_i n_j,i`` (a smoothing filter's output)."""
        c = np.asarray(coefficients, dtype=float)
        ac = np.correlate(c, c, "full")
        lags = np.arange(-(len(c) - 1), len(c))
        return float(math.sqrt(max(float(ac @ self.acov(j, lags)), 0.0)))

    def increment_acov(self, dof: int, medium: int, max_lag: int) -> np.ndarray:
        """Autocovariance (lags 0..max_lag) of the noise of the increment errors ``e`` of
        DOF ``dof`` (0..5 for u..r) in ``medium``: the column's noise differenced, plus the
        prediction noise (the model evaluated on noisy states, trapezoid rule)."""
        lags = np.arange(max_lag + 1)
        j = 6 + dof
        c = self.acov(j, lags)
        cm, cp = self.acov(j, lags - 1), self.acov(j, lags + 1)
        out = 2 * c - cm - cp
        if self.sens2 is not None:
            pred = np.zeros(max_lag + 1)
            for k in range(12):
                s2 = self.sens2[medium, dof, k]
                if s2 > 0:
                    pred += s2 * (2 * self.acov(k, lags) + self.acov(k, lags - 1) + self.acov(k, lags + 1))
            out = out + 0.25 * self.dt**2 * pred
        return out

    def to_json(self) -> dict:
        """Per column: ``white``, ``coloured``, ``tau_s``."""
        tau = self.tau
        return {c: {"white": float(self.white[j]), "coloured": float(self.coloured[j]), "tau_s": float(tau[j])}
                for j, c in enumerate(STATE_COLUMNS)}


def _mad_var(x: np.ndarray) -> float:
    """Robust variance (squared MAD of a Gaussian) of ``x``."""
    x = x[np.isfinite(x)]
    if len(x) < 10:
        return float("nan")
    return float((1.4826 * np.median(np.abs(x - np.median(x)))) ** 2)


def _structure(k: np.ndarray, ks: np.ndarray) -> np.ndarray:
    """Robust variances of the ``K``-interval sums of ``k``, for each ``K`` in ``ks``."""
    c = np.concatenate([[0.0], np.cumsum(k)])
    return np.array([_mad_var(c[K:] - c[:-K]) for K in ks])


def runs(mask: np.ndarray) -> list:
    """``(start, stop)`` of the runs of True in ``mask``."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def median_psd(x: np.ndarray, mask: np.ndarray, dt: float):
    """Median-averaged Welch spectrum (one-sided, ``2/fs`` scaling) of ``x`` over the runs of
    ``mask``; ``(f, psd, n_segments)`` (``psd`` is None with fewer than 4 segments)."""
    nper = int(2 ** math.ceil(math.log2(max(SEGMENT_S / dt, 16))))
    parts = []
    for a, b in runs(mask):
        for s in range(a, b - nper + 1, nper // 2):
            parts.append(x[s:s + nper])
    if len(parts) < 4:
        return None, None, len(parts)
    f, p = welch(np.array(parts), fs=1.0 / dt, nperseg=nper, noverlap=0, detrend="linear", axis=-1)
    # the median of chi-square(2) spectra is ln 2 times their mean
    return f, np.median(p, axis=0) / math.log(2.0), len(parts)


def _g_white(w):
    return 2.0 * (1.0 - np.cos(w))


def _g_coloured(w, a):
    return 2.0 * (1.0 - np.cos(w)) * (1.0 - a * a) / (1.0 + a * a - 2.0 * a * np.cos(w))


def _lags(dt: float) -> np.ndarray:
    kmax = max(4, int(round(K_MAX_S / dt)))
    return np.unique(np.round(np.geomspace(1, kmax, 18)).astype(int))


#: :func:`_integrated` by ``(a, ks)``: every column pair's fit tries the same grid of time
#: constants (:data:`TAU_GRID`) at the same lags.
_INTEGRATED: dict = {}


def _integrated(a: float, ks: np.ndarray) -> np.ndarray:
    """``sum_{|l|<K} (K - |l|) a^|l|`` for each ``K``: the variance of a sum of ``K`` unit
    AR(1) samples (read-only; kept for the next fit at the same ``a`` and lags)."""
    key = (float(a), ks.tobytes())
    if key not in _INTEGRATED:
        if len(_INTEGRATED) > 4096:  # searches between the grid's values add new ones: bounded
            _INTEGRATED.clear()
        out = np.empty(len(ks))
        for i, K in enumerate(ks):
            lags = np.arange(-(K - 1), K)
            out[i] = float(np.sum((K - np.abs(lags)) * a ** np.abs(lags)))
        out.setflags(write=False)
        _INTEGRATED[key] = out
    return _INTEGRATED[key]


def _fit_pair_at(D: np.ndarray | None, ks: np.ndarray, f: np.ndarray | None, psd: np.ndarray | None,
                 dt: float, a: float):
    """Joint fit of a kinematic column and the velocity (or rate) column it integrates.

    Unknowns ``(sw_k^2, sc_k^2, sw_v^2, sc_v^2)`` >= 0 and one AR(1) coefficient ``a``:

    * the kinematic structure function ``D(K) = 2 sw_k^2 + 2 sc_k^2 (1 - a^K) + dt^2 (sw_v^2 K
      + sc_v^2 I(a, K))`` (the velocity noise integrated over ``K`` intervals, ``I`` of
      :func:`_integrated`);
    * the spectrum of the velocity's increment errors above :data:`F_HIGH`, ``2 dt (sw_v^2 G_w
      + sc_v^2 G_c(a))``.

    Relative least squares at the given ``a``, both data sets weighted equally. Returns
    ``(misfit, variances (4,), a)``.
    """
    rows_d = D is not None and np.all(np.isfinite(D))
    band = None
    if f is not None and psd is not None:
        band = (f >= F_HIGH) & (f <= 0.95 / (2 * dt)) & (psd > 0)
        if band.sum() < 3:
            band = None
    if not rows_d and band is None:
        return math.inf, np.zeros(4), 0.0
    design, data = [], []
    if rows_d:
        design.append(np.column_stack([2.0 * np.ones(len(ks)), 2.0 * (1.0 - a ** ks),
                                       dt**2 * ks.astype(float), dt**2 * _integrated(a, ks)]))
        data.append(D)
    if band is not None:
        w = 2 * math.pi * f[band] * dt
        zero = np.zeros(len(w))
        design.append(np.column_stack([zero, zero, 2 * dt * _g_white(w), 2 * dt * _g_coloured(w, a)]))
        data.append(psd[band])
    keep = [0, 2] if a == 0 else [0, 1, 2, 3]
    x = np.zeros(4)
    # relative least squares, reweighted by the fitted model: weights of the noisy data
    # themselves would favour its low values (a biased fit)
    scales = [np.maximum(y, 1e-300) for y in data]
    for _ in range(3):
        A = np.vstack([X / (sc * math.sqrt(len(sc)))[:, None] for X, sc in zip(design, scales)])
        b = np.concatenate([y / (sc * math.sqrt(len(sc))) for y, sc in zip(data, scales)])
        x[keep], rn = nnls(A[:, keep], b)
        fitted = [X @ x for X in design]
        if any(np.any(fv <= 0) for fv in fitted):
            break
        scales = fitted
    return rn, x, a


def _fit_pair(D, ks, f, psd, dt):
    """Joint fit of a kinematic column and the velocity (or rate) column it integrates (see
    :func:`_fit_pair_at`): the grid's best time constant, refined by a bounded search, kept
    only if the coloured part passes :data:`COLOUR_TEST` against white noise alone."""
    from scipy.optimize import minimize_scalar

    if (D is None or not np.all(np.isfinite(D))) and (f is None or psd is None):
        return 0.0, 0.0, 0.0, 0.0, 0.0
    white = _fit_pair_at(D, ks, f, psd, dt, 0.0)
    grid = [(tau, _fit_pair_at(D, ks, f, psd, dt, math.exp(-dt / tau))) for tau in TAU_GRID]
    tau, (rn, x, a) = min(grid, key=lambda g: g[1][0])
    r = minimize_scalar(lambda s: _fit_pair_at(D, ks, f, psd, dt, math.exp(-dt / math.exp(s)))[0],
                        bounds=(math.log(tau / 1.2), math.log(tau * 1.2)), method="bounded",
                        options={"xatol": 0.005})
    cand = _fit_pair_at(D, ks, f, psd, dt, math.exp(-dt / math.exp(r.x)))
    if cand[0] < rn:
        rn, x, a = cand
    n_rows = (int(((f >= F_HIGH) & (f <= 0.95 / (2 * dt))).sum()) if f is not None and psd is not None else 0) + 3
    stat = n_rows * (white[0] ** 2 - rn**2) / max(rn**2, 1e-300)
    if stat < COLOUR_TEST or (x[1] == 0 and x[3] == 0):
        rn, x, a = white
        a = 0.0
    return (*np.sqrt(x), a)


def estimate(t: np.ndarray, y: np.ndarray, e: np.ndarray, mask: np.ndarray,
             sens2: np.ndarray | None = None) -> NoiseModel:
    """The noise model of all 12 columns (module docstring).

    Parameters
    ----------
    t, y : ndarray
        The log's times and states.
    e : ndarray (N - 1, 6)
        Increment errors of the nominal model (u v w p q r).
    mask : ndarray (N - 1,) of bool
        Intervals of ``e`` to use.
    sens2 : ndarray (3, 6, 12), optional
        Squared sensitivities of the accelerations to the columns, by medium.
    """
    dt = float(np.median(np.diff(t)))
    k = kinematic_increments(t, y)
    ks = _lags(dt)
    white, coloured, a = np.zeros(12), np.zeros(12), np.zeros(12)
    for j in range(6):
        D = _structure(k[:, j], ks)
        f, psd, _ = median_psd(e[:, j], mask, dt)
        white[j], coloured[j], white[6 + j], coloured[6 + j], a[j] = _fit_pair(D, ks, f, psd, dt)
        a[6 + j] = a[j]
    return NoiseModel(dt, white, coloured, a, sens2)


def kinematic_sigma(t: np.ndarray, y: np.ndarray, j: int) -> NoiseModel:
    """A first model of kinematic column ``j`` alone (its velocity's noise folded in), for
    uses before the residuals exist (the depth's noise for the medium)."""
    dt = float(np.median(np.diff(t)))
    ks = _lags(dt)
    D = _structure(kinematic_increments(t, y)[:, j], ks)
    sw, sc, _, _, aa = _fit_pair(D, ks, None, None, dt)
    white, coloured, a = np.zeros(12), np.zeros(12), np.zeros(12)
    white[j], coloured[j], a[j] = sw, sc, aa
    return NoiseModel(dt, white, coloured, a)


def full_floor_variance(model: NoiseModel, kernel: np.ndarray) -> np.ndarray:
    """Variance (3, 6) of ``sum_i w_i e_i`` over one whole test function, by medium and DOF."""
    L = len(kernel) - 1
    acw = np.correlate(kernel, kernel, "full")[L:]  # lags 0..L
    weights = np.where(np.arange(L + 1) == 0, 1.0, 2.0) * acw
    return np.array([[float(weights @ model.increment_acov(d, m, L)) for d in range(6)] for m in range(3)])


def floor_uncertainty(t: np.ndarray, y: np.ndarray, e: np.ndarray, mask: np.ndarray, kernel: np.ndarray,
                      sens2: np.ndarray | None = None, blocks: int = 4, min_block_s: float = 20.0) -> np.ndarray:
    """Relative standard error (3, 6) of the floor's variance, by medium and DOF: the noise
    model estimated again on ``blocks`` contiguous parts of the log (fewer if the log is
    short), the spread of their floors divided by ``sqrt(blocks)``. Zero if the log is too
    short to tell."""
    n_b = int(min(blocks, (t[-1] - t[0]) // min_block_s))
    if n_b < 2:
        return np.zeros((3, 6))
    edges = np.linspace(0, len(t) - 1, n_b + 1).round().astype(int)
    floors = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = estimate(t[a:b + 1], y[a:b + 1], e[a:b], mask[a:b], sens2)
        floors.append(full_floor_variance(m, kernel))
    floors = np.array(floors)
    mean = floors.mean(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(mean > 0, floors.std(axis=0, ddof=1) / mean, 0.0) / math.sqrt(n_b)
    return np.nan_to_num(rel)


def residual_correlation(acov_e: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """Autocorrelation (lags -M..M, ``M = len(kernel) + len(acov_e) - 2``) of the weak-form
    residual of full test functions, from the increment errors' autocovariance (lags 0..L):
    ``A(m) = sum_l C(l) acw(l + m)``, ``acw`` the test function's autocorrelation."""
    full = np.concatenate([acov_e[:0:-1], acov_e])
    acw = np.correlate(kernel, kernel, "full")
    A = np.convolve(full, acw)
    return A / A[len(A) // 2] if A[len(A) // 2] > 0 else A


def log_sigmas(extra: dict) -> dict:
    """State column -> the median over the log of the estimator's own standard deviation (its
    ``sigma_*`` column's finite, positive values), for the columns the log has."""
    out = {}
    for c in STATE_COLUMNS:
        values = extra.get(f"sigma_{c}")
        if values is None:
            continue
        values = np.asarray(values, dtype=float)
        values = values[np.isfinite(values) & (values > 0)]
        if len(values):
            out[c] = float(np.median(values))
    return out


def with_log_sigmas(model: NoiseModel, sigmas: dict) -> tuple[NoiseModel, list]:
    """The noise model with each column's total standard deviation taken from the
    estimator's own variances in the log (``sigma_x`` ... columns, their median over the log),
    the white and coloured shares and the time constants kept from the data: an estimator
    reports how uncertain it is, not how its errors are correlated. Returns the model and the
    columns replaced."""
    white, coloured = model.white.copy(), model.coloured.copy()
    used = []
    targets = log_sigmas(sigmas)
    for j, c in enumerate(STATE_COLUMNS):
        if c not in targets:
            continue
        target = targets[c]
        total = float(model.sigma[j])
        if total > 0:
            white[j], coloured[j] = white[j] * target / total, coloured[j] * target / total
        else:
            white[j] = target
        used.append(c)
    return NoiseModel(model.dt, white, coloured, model.a.copy(), model.sens2), used
