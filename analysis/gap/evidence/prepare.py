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
:mod:`analysis.gap.noise`, then propagated exactly through the weighted sum, for the velocity
noise and, through the model's sensitivity to the noisy logged state, for the prediction
noise. ``residual / floor`` is then of unit variance where the model is right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.ndimage import correlate1d
from scipy.signal import savgol_filter

from model.effects import delayed_commands
from model.parameters import Parameters

from .engine import Engine, plant_states
from .errors import MediumError
from .inputs import motor_speeds, servo_tilt
from .logs import FlightLog
from .noise import NoiseModel, floor_uncertainty, kinematic_sigma, residual_correlation, with_log_sigmas
from .noise import estimate as estimate_noise

__all__ = [
    "DOFS",
    "Prepared",
    "Residuals",
    "noise_sigma",
    "derive_medium",
    "medium_for",
    "switching_ambiguous",
    "trusting_band",
    "model_change",
    "prepare",
    "predicted_increments",
    "commands_of",
    "smooth",
    "residuals",
]

DOFS = ("u", "v", "w", "p", "q", "r")
#: Smoothing of the depth (s, polynomial order) for the medium and the crossing times.
Z_WINDOW, Z_ORDER = 0.31, 3
#: Half width of the surface zone (m) around the transition band [0, z_delta]: the where map
#: counts the samples within it as ``transition``.
SURFACE_ZONE = 0.1


def noise_sigma(y: np.ndarray) -> np.ndarray:
    """White-noise standard deviation of each column of ``y`` from its third differences.

    For white noise of variance s^2 the third difference has variance 20 s^2; a smooth signal
    sampled fast contributes nearly nothing, and the median absolute deviation ignores the
    few steps (medium switches).
    """
    d3 = np.diff(y, 3, axis=0)
    return 1.4826 * np.median(np.abs(d3 - np.median(d3, axis=0)), axis=0) / math.sqrt(20.0)


def _sg_window(dt: float, seconds: float) -> int:
    n = max(5, int(round(seconds / dt)))
    return n if n % 2 else n + 1


def derive_medium(z_smooth: np.ndarray, P, start: int | None = None) -> np.ndarray:
    """The medium sequence of (15) with hysteresis, as :func:`model.media.next_medium` applied
    sample after sample from ``start`` (default: the memoryless medium of the first depth).

    The recursion ``m_i = min(max(m_i-1, deeper_i), shallower_i)`` is evaluated without a loop:
    ``m_i >= k`` (k = 1, 2) is a latch set where ``deeper_i >= k`` and reset where
    ``shallower_i < k`` (never both, as ``deeper <= shallower``), and ``m_i`` is the number of
    latches set.
    """
    zd, zh = P["z_delta"], P["z_hyst"]
    z = np.asarray(z_smooth, dtype=float)
    deeper = (z >= 0).astype(int) + (z >= zd).astype(int)
    shallower = (z >= -zh).astype(int) + (z >= zd - zh).astype(int)
    first = int(deeper[0]) if start is None else min(max(int(start), int(deeper[0])), int(shallower[0]))
    idx = np.arange(len(z))
    out = np.zeros(len(z), dtype=int)
    for k in (1, 2):
        latch = np.where(deeper >= k, 1, np.where(shallower < k, 0, -1))  # -1: held
        latch[0] = int(first >= k)
        last = np.maximum.accumulate(np.where(latch >= 0, idx, 0))  # the latest sample that decided
        out += latch[last]
    return out


@dataclass
class Prepared:
    """A log made ready for the residuals (arrays by sample or by interval).

    Attributes
    ----------
    log : FlightLog
    t : ndarray (N,)
    h : ndarray (N - 1,)
        Interval lengths (s).
    y, y_smooth : ndarray (N, 12)
        Logged and smoothed (Savitzky-Golay, 0.21 s, quadratic) states.
    cmd : ndarray (N, 5)
    medium : ndarray (N,) of int
        Model medium (0 air, 1 transition, 2 water): the log's column or derived from depth.
    zone : ndarray (N,) of int
        The where map's medium: transition within :data:`SURFACE_ZONE` of the surface band.
    valid : ndarray (N - 1,) of bool
        Intervals used in the residuals.
    sigma : ndarray (12,)
        Sensor noise of the state columns.
    kernel : ndarray
        The test function ``w``.
    dnu : ndarray (N - 1, 6)
        Logged velocity increments.
    params : Parameters
        The nominal parameters.
    untrusted : ndarray (N,) of bool
        Samples whose medium the data cannot tell (noise, plausible switching laws) or just
        after a plunge: no model can be checked there (the intervals around them are not
        ``valid``; a re-simulation stops at them).
    band : ndarray (N,) of bool
        Samples untrusted only because plausible switching laws disagree there
        (:func:`switching_ambiguous`).
    band_trusted : tuple
        ``(valid, untrusted)`` as they would be with the band trusted (:func:`trusting_band`).
    media : dict
        Medium sequences of other switching depths, ``(z_delta, z_hyst) -> (N,)``
        (:func:`medium_for`), filled on demand.
    """

    log: FlightLog
    t: np.ndarray
    h: np.ndarray
    y: np.ndarray
    y_smooth: np.ndarray
    cmd: np.ndarray
    medium: np.ndarray
    zone: np.ndarray
    valid: np.ndarray
    sigma: np.ndarray
    kernel: np.ndarray
    dnu: np.ndarray
    params: Parameters
    untrusted: np.ndarray | None = None
    band: np.ndarray | None = None
    band_trusted: tuple | None = field(default=None, repr=False)
    media: dict = field(default_factory=dict, repr=False)

    @property
    def n(self) -> int:
        return len(self.t)

    @property
    def t_mid(self) -> np.ndarray:
        """Centre of each interval (s)."""
        return 0.5 * (self.t[:-1] + self.t[1:])


def prepare(log: FlightLog, params: Parameters | None = None, kernel_s: float = 0.3,
            ambiguity: float = 3.0) -> Prepared:
    """Smooth, derive the media and mark the trusted intervals of a validated log.

    Parameters
    ----------
    log : FlightLog
    params : Parameters, optional
        The nominal model (default Table I).
    kernel_s : float
        Length of the test function (s).
    ambiguity : float
        The depth is uncertain by ``ambiguity`` standard deviations of the smoothed depth:
        intervals whose medium differs between depths within that band (given the hysteresis
        history) are not trusted.
    """
    P = params or Parameters()
    t, y, cmd = log.t, log.y, log.cmd
    dt = float(np.median(np.diff(t)))
    sg = _sg_window(dt, 0.21)
    y_s = savgol_filter(y, sg, 2, axis=0, mode="interp")
    for j in (3, 5):  # angles: smooth the unwrapped angle
        y_s[:, j] = savgol_filter(np.unwrap(y[:, j]), sg, 2, mode="interp")
        y_s[:, j] = (y_s[:, j] + math.pi) % (2 * math.pi) - math.pi
    sigma = noise_sigma(y)
    # the depth decides the medium: a shorter, linear smoothing follows the sharp deceleration
    # of a water entry without lag (the medium switch times matter for the lag states)
    zw = _sg_window(dt, Z_WINDOW)
    y_s[:, 2] = savgol_filter(y[:, 2], zw, Z_ORDER, mode="interp")
    c0 = savgol_filter(np.eye(zw)[:, zw // 2], zw, Z_ORDER)  # the centre coefficients
    sigma_zs = kinematic_sigma(t, y, 2).filtered_sigma(2, c0)  # coloured noise is not averaged away
    if "medium" in log.extra:
        medium = np.asarray(log.extra["medium"], dtype=int)
        ambiguous = np.zeros(len(t), dtype=bool)
    else:
        medium = derive_medium(y_s[:, 2], P)
        ambiguous = _ambiguous(y_s[:, 2], sigma_zs * ambiguity, P, medium[0])
    if not np.isin(medium, (0, 1, 2)).all():
        raise MediumError(f"{log.source}: the medium cannot be derived (codes other than 0, 1, 2)")
    zs = y_s[:, 2]
    zone = np.where(zs < -SURFACE_ZONE, 0, np.where(zs > P["z_delta"] + SURFACE_ZONE, 2, 1))
    h = np.diff(t)
    switch = medium[:-1] != medium[1:]
    fast = _fast_entries(t, cmd, medium)

    def masks(amb):
        bad = switch | amb[:-1] | amb[1:]
        bad = bad | np.concatenate([[False], bad[:-1]]) | np.concatenate([bad[1:], [False]])  # guard 1 interval
        # samples no model can be checked at (their medium unknown, or a plunge): the
        # re-simulation stops there too
        return ~(bad | fast), amb | np.concatenate([fast, [False]]) | np.concatenate([[False], fast])

    band = (switching_ambiguous(y_s, P, medium, sigma_zs * ambiguity) & ~ambiguous if "medium" not in log.extra
            else np.zeros(len(t), dtype=bool))
    valid, untrusted = masks(ambiguous | band)
    n_kernel = max(5, int(round(kernel_s / dt))) | 1
    kernel = np.hanning(n_kernel + 2)[1:-1]
    kernel /= kernel.sum()
    return Prepared(log, t, h, y, y_s, cmd, medium, zone, valid, sigma, kernel,
                    np.diff(y[:, 6:12], axis=0), P, untrusted, band, masks(ambiguous))


def trusting_band(prep: Prepared) -> Prepared:
    """``prep`` with the switching band trusted: its intervals used, as where the model's own
    switching law holds (:mod:`analysis.gap.switching` decides)."""
    valid, untrusted = prep.band_trusted
    return replace(prep, valid=valid, untrusted=untrusted, band=np.zeros_like(prep.band), media={})


#: A water entry of propellers commanded above FAST_ENTRY_SPEED (rad/s, twice the water limit of
#: the standard actuator limits) within FAST_ENTRY_BEFORE s is a fast entry: the FAST_ENTRY_AFTER s
#: after it are not trusted.
FAST_ENTRY_SPEED, FAST_ENTRY_BEFORE, FAST_ENTRY_AFTER = 300.0, 0.3, 0.3


def _fast_entries(t, cmd, medium) -> np.ndarray:
    """Intervals just after the propellers enter the water while they were spinning at air
    speeds (a plunge). There the thrust, 640 times the air thrust at the same speed, hinges on
    the motors' state at the instant of the entry, which a motor lag carries over and the
    noisy depth times only to a few ms: no model can be checked there."""
    out = np.zeros(len(t) - 1, dtype=bool)
    entries = np.flatnonzero((medium[1:] == 2) & (medium[:-1] < 2)) + 1
    for k in entries:
        before = (t >= t[k] - FAST_ENTRY_BEFORE) & (t <= t[k])
        if np.abs(cmd[before, :4]).max(initial=0.0) > FAST_ENTRY_SPEED:
            out[(t[:-1] >= t[k] - 1e-9) & (t[:-1] < t[k] + FAST_ENTRY_AFTER)] = True
    return out


#: How far (m) beyond the nominal switching depths plausible switching laws may put them: a
#: propeller's coefficients change within a few millimetres of where (15) says, on its own
#: hub's depth or on the CoB's, with or without the hysteresis band.
SWITCH_MARGIN = 0.005


def switching_ambiguous(y_s: np.ndarray, P, medium: np.ndarray, band: float = 0.0) -> np.ndarray:
    """Samples whose medium plausible switching laws disagree on.

    The model's switching law (15) with its hysteresis band is a simulator's device; a real
    vehicle's body and propellers meet the water where and how the physics says, which no log
    tells to the millimetre. Samples are ambiguous where any of these laws would give another
    medium than the model's (``medium``), each widened by :data:`SWITCH_MARGIN` and by the
    depth's noise ``band``:

    * the body wet from z = 0, with any hysteresis band up to ``z_hyst``;
    * the propellers wet from the CoB's depth z_delta, with any hysteresis up to ``z_hyst``;
    * each propeller wet from its own hub depth ``z + (R r_i)_z`` = 0 (a tilted vehicle's
      propellers change medium one by one), with or without hysteresis.

    There the residual measures the switching law, not the model's physics: it feeds neither
    the map nor any candidate but ``surface_switching`` fitted beyond the margin.
    """
    from model.actuation import MOTORS, arm_signs

    z, phi, theta = y_s[:, 2], y_s[:, 3], y_s[:, 4]
    zd, zh = P["z_delta"], P["z_hyst"]
    m = SWITCH_MARGIN + band
    near = ((z > -zh - m) & (z < m)) | ((z > zd - zh - m) & (z < zd + m))
    a = P["l"] / math.sqrt(2.0)
    row = np.column_stack([-np.sin(theta), np.cos(theta) * np.sin(phi), np.cos(theta) * np.cos(phi)])
    hubs = np.array([[sx * a, sy * a, -P["z_t"]] for sx, sy in (arm_signs(k) for k in MOTORS)])
    d = z[:, None] + row @ hubs.T  # hub depths (N, 4)
    near |= ((d > -zh - m) & (d < m)).any(axis=1)
    wet = (medium == 2)[:, None]  # the model's propellers
    near |= (((d >= m) & ~wet) | ((d <= -zh - m) & wet)).any(axis=1)  # own depths say otherwise
    return near


def _ambiguous(z_s: np.ndarray, band: float, P, start: int) -> np.ndarray:
    """Samples whose medium the noisy depth cannot decide: the set of media reachable by the
    hysteresis logic (15) from every depth within ``band`` of the smoothed one is propagated
    along the log; where it holds more than one medium, the medium is unknown (a vehicle
    bobbing just above the surface may or may not have left the transition band). The set
    collapses again once the depth is decisively inside one medium."""
    zd, zh = P["z_delta"], P["z_hyst"]

    def nxt(m, z):
        deeper = int(z >= 0) + int(z >= zd)
        shallower = int(z >= -zh) + int(z >= zd - zh)
        return min(max(m, deeper), shallower)

    out = np.zeros(len(z_s), dtype=bool)
    possible = {int(start)}
    for i, z in enumerate(z_s.tolist()):
        lo, hi = z - band, z + band
        new = set()
        for m in possible:
            a, b = nxt(m, lo), nxt(m, hi)
            new.update(range(min(a, b), max(a, b) + 1))
        possible = new
        out[i] = len(possible) > 1
    return out


def medium_for(prep: Prepared, P) -> np.ndarray:
    """The medium sequence of a model whose switching depths (``z_delta``, ``z_hyst``) may
    differ from the nominal ones (a ``surface_switching`` candidate): derived again from the
    smoothed depth with its own (15), unless the log gives the medium."""
    same = P["z_delta"] == prep.params["z_delta"] and P["z_hyst"] == prep.params["z_hyst"]
    if same or "medium" in prep.log.extra:
        return prep.medium
    key = (float(P["z_delta"]), float(P["z_hyst"]))
    if key not in prep.media:
        prep.media[key] = derive_medium(prep.y_smooth[:, 2], P, start=int(prep.medium[0]))
    return prep.media[key]


def commands_of(prep: Prepared, P) -> np.ndarray:
    """The commands (N, 5) as the actuators of plant ``P`` receive them: the logged ones,
    delayed by ``P["delay_s"]`` (``command_delay``, :func:`model.effects.delayed_commands`)."""
    delay = float(P["delay_s"])
    return prep.cmd if delay <= 0 else delayed_commands(prep.t, prep.cmd, delay)


def actual_inputs(prep: Prepared, P) -> tuple[np.ndarray, np.ndarray]:
    """Actual motor speeds (N, 4) and tilt (N,) of the plant ``P`` behind the commands."""
    cmd = commands_of(prep, P)
    return (motor_speeds(cmd[:, :4], prep.h, medium_for(prep, P), P, prep.y_smooth[:, 2]),
            servo_tilt(cmd[:, 4], prep.h, P))


def _states(prep: Prepared, P):
    omega, beta = actual_inputs(prep, P)
    return plant_states(prep.y, omega, beta)


def predicted_increments(prep: Prepared, P, engine: Engine, columns=None, rows=None):
    """Model velocity increments ``h/2 (a(x_k, u_k) + a(x_k+1, u_k))`` of every interval.

    Parameters
    ----------
    prep : Prepared
    P : Parameters or mapping
        The plant's parameters (a candidate's or the nominal ones).
    engine : Engine
    columns : sequence of int, optional
        Parameter indices: also return the increments' Jacobian with respect to them.
    rows : ndarray of int, optional
        Intervals to evaluate (default all).

    Returns
    -------
    inc : ndarray (n, 6)
    jac : ndarray (n, 6, len(columns)), only if ``columns`` is given
    """
    x = _states(prep, P)
    pv = np.asarray(P.vector(), dtype=float)
    k = np.arange(prep.n - 1) if rows is None else np.asarray(rows)
    u = commands_of(prep, P)[k]
    m = medium_for(prep, P)[k].astype(float)
    xk = np.concatenate([x[k], x[k + 1]])
    uk = np.concatenate([u, u])
    mk = np.concatenate([m, m])
    half = 0.5 * prep.h[k][:, None]
    if columns is None:
        a = engine.acc(xk, uk, pv, mk)
        return half * (a[: len(k)] + a[len(k):])
    a, J = engine.acc_jac(xk, uk, pv, mk, columns)
    inc = half * (a[: len(k)] + a[len(k):])
    jac = half[:, :, None] * (J[: len(k)] + J[len(k):])
    return inc, jac


def smooth(prep: Prepared, e: np.ndarray) -> np.ndarray:
    """Weak-form average ``sum w e / sum w h`` over the trusted intervals (e: (N-1, ...))."""
    v = prep.valid.astype(float)
    den = correlate1d(prep.h * v, prep.kernel, mode="constant")
    shape = e.shape
    flat = e.reshape(shape[0], -1) * v[:, None]
    num = correlate1d(flat, prep.kernel, axis=0, mode="constant")
    return (num / np.maximum(den, 1e-12)[:, None]).reshape(shape)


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
        The noise of the logged states (:mod:`analysis.gap.noise`), from the data.
    corr : ndarray (3, 6, 2 M + 1)
        Autocorrelation of the residual's noise in units of its floor (lags -M..M), by medium
        and DOF (:func:`analysis.gap.noise.residual_correlation`).
    kappa : ndarray (3, 6)
        ``sum_l corr(l)^2``: a sum of ``n`` values of ``z^2`` has variance ``2 kappa n``.
    data_noise : NoiseModel
        The noise estimated from the data (``noise`` unless the log's variances replaced it).
    floor_se : ndarray (3, 6)
        Relative standard error of the floor's variance (the noise model's own uncertainty,
        :func:`analysis.gap.noise.floor_uncertainty`): a sum of ``n`` values of ``z^2`` has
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
    omega, beta = actual_inputs(prep, P)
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
    pred = predicted_increments(prep, prep.params, engine)
    e = prep.dnu - pred
    r = smooth(prep, e)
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


def model_change(prep: Prepared, res: Residuals, engine: Engine, params: dict) -> np.ndarray:
    """A fitted term's change of the model's weak-form accelerations, in floor units (zero
    where the residual is not usable)."""
    inc = predicted_increments(prep, prep.params.replace(**params), engine)
    z = smooth(prep, inc - res.pred) / res.floor
    return np.where(res.usable[:, None], z, 0.0)  # as Residuals.z_used
