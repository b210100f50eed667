"""Sensor and log faults, applicable to any flight log (a DataFrame of CONTRACTS columns).

Every function returns a new DataFrame and leaves its input alone. Noise functions draw from
the ``rng`` given. State channels are ``x y z phi theta psi u v w p q r``; commands
(``omega1..4``, ``beta``) are never touched except by the row faults (drops, decimation).

Noise (the default sensor is :func:`white_noise` with :data:`STATE_NOISE`):

- :func:`white_noise`: independent Gaussian samples, standard deviations :data:`STATE_NOISE`
  (position 4 mm, roll/pitch 1.5e-3 rad, yaw 3e-3 rad, velocities 0.012 m/s, rates 8e-3
  rad/s; measured speeds 2 rad/s and tilt 4e-3 rad where logged).
- :func:`coloured_noise`: the same RMS, but first-order filtered (an estimator's output):
  an AR(1) sequence ``n_k = a n_{k-1} + sqrt(1 - a^2) e_k``, ``a = exp(-dt / tau)``,
  ``tau`` = 0.15 s, started in its stationary law and rescaled to the exact RMS per channel.
- :func:`bias_walk`: a slowly wandering bias (Gauss-Markov, correlation time 20 s, stationary
  standard deviations :data:`BIAS`).
- :func:`estimator_lag`: the states passed through a first-order low-pass (30 ms), an EKF-like
  lag.

Timing: :func:`delay` (the states are those of ``t - d``: logged late relative to the
commands), :func:`jitter` (noisy timestamps, still increasing), :func:`drop` (random rows
removed, single rows), :func:`drop_bursts` (runs of rows lost, 0.1-0.4 s each),
:func:`decimate` (every n-th row: the commands are then no longer held exactly between rows).
The depth reference: :func:`offset_z` (the log's ``z = 0`` away from the surface).

Wrong frames (for testing that the diagnosis refuses them): :func:`altitude` (``z -> -z``),
:func:`flip_z_w` (``z, w -> -z, -w``), :func:`enu` (``x <-> y, z -> -z,
psi -> pi/2 - psi``, body axes untouched), :func:`body_flu` (``v w q r -> -v -w -q -r``,
``theta psi -> -theta -psi``), :func:`degrees` (the Euler angles, and optionally the rates and
the tilt, in degrees).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["STATE_NOISE", "BIAS", "STATES", "white_noise", "coloured_noise", "bias_walk",
           "estimator_lag", "delay", "jitter", "drop", "decimate", "altitude", "flip_z_w", "enu",
           "body_flu", "degrees", "wrap", "drop_bursts", "offset_z"]

STATES = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
STATE_NOISE = {"x": 0.004, "y": 0.004, "z": 0.004, "phi": 1.5e-3, "theta": 1.5e-3, "psi": 3e-3,
               "u": 0.012, "v": 0.012, "w": 0.012, "p": 8e-3, "q": 8e-3, "r": 8e-3,
               "omega_meas1": 2.0, "omega_meas2": 2.0, "omega_meas3": 2.0, "omega_meas4": 2.0,
               "beta_meas": 4e-3}
BIAS = {"x": 0.02, "y": 0.02, "z": 0.01, "phi": 4e-3, "theta": 4e-3, "psi": 8e-3,
        "u": 0.01, "v": 0.01, "w": 0.01, "p": 2e-3, "q": 2e-3, "r": 2e-3}


def wrap(a):
    """Angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)


def _dt(log: pd.DataFrame) -> float:
    return float(np.median(np.diff(log["t"].to_numpy())))


def _columns(log, sigma):
    return [c for c in sigma if c in log.columns]


def white_noise(log: pd.DataFrame, rng: np.random.Generator, sigma=STATE_NOISE) -> pd.DataFrame:
    """Independent Gaussian noise of standard deviation ``sigma[c]`` on each channel ``c``."""
    out = log.copy()
    for c in _columns(log, sigma):
        out[c] = log[c].to_numpy() + sigma[c] * rng.standard_normal(len(log))
    return out


def ar1(n: int, a: float, rng: np.random.Generator) -> np.ndarray:
    """A unit-variance stationary AR(1) sequence with lag-1 coefficient ``a``."""
    e = rng.standard_normal(n)
    out = np.empty(n)
    out[0] = e[0]
    b = math.sqrt(1.0 - a * a)
    acc = e[0]
    for k in range(1, n):
        acc = a * acc + b * e[k]
        out[k] = acc
    return out


def coloured_noise(log: pd.DataFrame, rng: np.random.Generator, sigma=STATE_NOISE,
                   tau: float = 0.15) -> pd.DataFrame:
    """First-order filtered noise with correlation time ``tau`` and exactly the RMS ``sigma``."""
    out = log.copy()
    a = math.exp(-_dt(log) / tau)
    for c in _columns(log, sigma):
        n = ar1(len(log), a, rng)
        n *= sigma[c] / math.sqrt(float(np.mean(n * n)))
        out[c] = log[c].to_numpy() + n
    return out


def bias_walk(log: pd.DataFrame, rng: np.random.Generator, sigma=BIAS, tau: float = 20.0) -> pd.DataFrame:
    """A Gauss-Markov bias (correlation time ``tau``, stationary deviation ``sigma``) per state."""
    out = log.copy()
    a = math.exp(-_dt(log) / tau)
    for c in _columns(log, sigma):
        out[c] = log[c].to_numpy() + sigma[c] * ar1(len(log), a, rng)
    return out


def estimator_lag(log: pd.DataFrame, tau: float = 0.03) -> pd.DataFrame:
    """The states through a first-order low-pass of time constant ``tau`` (exact for ZOH input)."""
    out = log.copy()
    t = log["t"].to_numpy()
    for c in STATES:
        x = np.unwrap(log[c].to_numpy()) if c == "psi" else log[c].to_numpy()
        y = np.empty_like(x)
        y[0] = x[0]
        for k in range(1, len(x)):
            a = math.exp(-(t[k] - t[k - 1]) / tau)
            y[k] = a * y[k - 1] + (1 - a) * x[k]
        out[c] = wrap(y) if c == "psi" else y
    return out


def delay(log: pd.DataFrame, seconds: float) -> pd.DataFrame:
    """The states as they were ``seconds`` earlier (linear interpolation; held at the start)."""
    out = log.copy()
    t = log["t"].to_numpy()
    for c in STATES:
        x = np.unwrap(log[c].to_numpy()) if c == "psi" else log[c].to_numpy()
        y = np.interp(t - seconds, t, x)
        out[c] = wrap(y) if c == "psi" else y
    return out


def jitter(log: pd.DataFrame, rng: np.random.Generator, sigma: float = 1e-3) -> pd.DataFrame:
    """Timestamps with Gaussian jitter ``sigma`` (s), clipped to stay strictly increasing."""
    out = log.copy()
    t = log["t"].to_numpy()
    dt = np.diff(t)
    lim = 0.4 * np.minimum(np.r_[dt[0], dt], np.r_[dt, dt[-1]])
    out["t"] = t + np.clip(sigma * rng.standard_normal(len(t)), -lim, lim)
    return out


def drop(log: pd.DataFrame, rng: np.random.Generator, fraction: float = 0.005) -> pd.DataFrame:
    """Remove ``fraction`` of the rows at random, never two neighbours nor the first or last."""
    n = len(log)
    k = int(round(fraction * n))
    picks = set()
    candidates = rng.permutation(np.arange(1, n - 1))
    for i in candidates:
        if len(picks) >= k:
            break
        if i - 1 not in picks and i + 1 not in picks:
            picks.add(int(i))
    keep = np.setdiff1d(np.arange(n), np.array(sorted(picks), dtype=int))
    return log.iloc[keep].reset_index(drop=True)


def drop_bursts(log: pd.DataFrame, rng: np.random.Generator, n: int = 8,
                seconds: tuple[float, float] = (0.1, 0.4)) -> pd.DataFrame:
    """Remove ``n`` bursts of consecutive rows, each lasting a uniform draw from ``seconds``
    (a logger that loses its buffer now and then), away from the first and last 2 s."""
    t = log["t"].to_numpy()
    keep = np.ones(len(t), dtype=bool)
    for _ in range(n):
        length = rng.uniform(*seconds)
        start = rng.uniform(t[0] + 2.0, t[-1] - 2.0 - length)
        keep &= ~((t > start) & (t < start + length))
    return log.iloc[np.flatnonzero(keep)].reset_index(drop=True)


def offset_z(log: pd.DataFrame, dz: float) -> pd.DataFrame:
    """The log's depth reference ``dz`` metres above the water surface (NED: ``z + dz``): an
    estimator's origin that is not the surface."""
    out = log.copy()
    out["z"] = log["z"] + dz
    return out


def decimate(log: pd.DataFrame, every: int) -> pd.DataFrame:
    """Every ``every``-th row (a log written slower than the controller ran)."""
    return log.iloc[::every].reset_index(drop=True)


def altitude(log: pd.DataFrame) -> pd.DataFrame:
    """Depth logged up-positive: ``z -> -z``."""
    out = log.copy()
    out["z"] = -log["z"]
    return out


def flip_z_w(log: pd.DataFrame) -> pd.DataFrame:
    """Both the depth and the heave velocity flipped."""
    out = altitude(log)
    out["w"] = -log["w"]
    return out


def enu(log: pd.DataFrame) -> pd.DataFrame:
    """Position in East-North-Up instead of NED, with the heading from East, anticlockwise."""
    out = log.copy()
    out["x"], out["y"], out["z"] = log["y"], log["x"], -log["z"]
    out["psi"] = wrap(math.pi / 2 - log["psi"].to_numpy())
    return out


def body_flu(log: pd.DataFrame) -> pd.DataFrame:
    """Body forward-left-up instead of forward-right-down: ``v w q r theta psi`` negated."""
    out = log.copy()
    for c in ("v", "w", "q", "r", "theta", "psi"):
        out[c] = -log[c]
    return out


def degrees(log: pd.DataFrame, rates: bool = False, beta: bool = False) -> pd.DataFrame:
    """Euler angles (and optionally the rates and the tilt) in degrees."""
    out = log.copy()
    cols = ["phi", "theta", "psi"] + (["p", "q", "r"] if rates else []) + (["beta"] if beta else [])
    for c in cols:
        out[c] = np.degrees(log[c].to_numpy())
    return out
