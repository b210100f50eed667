"""Sensor and log faults of real flight logs, applicable to any log of CONTRACTS' columns.

Every function returns a new DataFrame and leaves its input alone; those that draw take the
``rng``. The state channels are ``x y z phi theta psi u v w p q r``; the commands (``omega1..4``,
``beta``) are touched only by the faults that say so.

Sensor noise (every case carries :func:`white` unless it carries :func:`coloured`):

- :func:`white`: independent Gaussian samples of standard deviation :data:`SENSOR`;
- :func:`coloured`: the same RMS through a critically damped second-order low-pass (an
  estimator's output is a filtered signal), band ``bandwidth`` Hz;
- :func:`drift`: a bias that wanders as a random walk (the rate random walk of inertial
  sensors, IEEE Std 952), from a random initial offset, :data:`DRIFT` per square-root second.

Frames and references (:func:`altitude`, :func:`enu`, :func:`flu` must be refused; a
:func:`depth_offset` must not be): the depth logged up-positive; the earth frame
East-North-Up (body axes still FRD); the body frame forward-left-up (earth still NED); the
log's ``z = 0`` at the estimator's origin instead of the water surface.

Timing: :func:`states_late` (the states of ``t - d``: an estimator's latency),
:func:`commands_late` (each command logged ``rows`` samples after it was sent), :func:`decimate`
(a lower log rate), :func:`dropouts` (gaps of ``lengths`` seconds), :func:`jitter` (noisy
timestamps, still increasing).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from .state import euler_from_rotation, quaternion_from_euler, rotation

__all__ = ["STATES", "COMMANDS", "SENSOR", "DRIFT", "white", "coloured", "drift", "altitude", "enu", "flu",
           "depth_offset", "states_late", "commands_late", "decimate", "dropouts", "jitter", "wrap"]

STATES = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
COMMANDS = ["omega1", "omega2", "omega3", "omega4", "beta"]
#: standard deviation of each state channel's noise (m, rad, m/s, rad/s): an external position
#: fix, an attitude filter, velocities from a fusion filter, filtered gyros
SENSOR = {"x": 0.003, "y": 0.003, "z": 0.003, "phi": 1.0e-3, "theta": 1.0e-3, "psi": 2.5e-3,
          "u": 0.010, "v": 0.010, "w": 0.010, "p": 6e-3, "q": 6e-3, "r": 6e-3}
#: random-walk intensity of each channel's bias (unit per sqrt(s)): after 100 s about
#: 2 cm, 4 mrad (8 mrad in yaw), 1 cm/s and 2 mrad/s
DRIFT = {"x": 2e-3, "y": 2e-3, "z": 2e-3, "phi": 4e-4, "theta": 4e-4, "psi": 8e-4,
         "u": 1e-3, "v": 1e-3, "w": 1e-3, "p": 2e-4, "q": 2e-4, "r": 2e-4}


def wrap(a):
    """Angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)


def _period(log: pd.DataFrame) -> float:
    return float(np.median(np.diff(log["t"].to_numpy())))


def _add(log, c, noise):
    x = log[c].to_numpy() + noise
    return wrap(x) if c == "psi" else x


def white(log: pd.DataFrame, rng: np.random.Generator, sigma=SENSOR) -> pd.DataFrame:
    """Independent Gaussian noise of standard deviation ``sigma[c]`` on each channel ``c``."""
    out = log.copy()
    for c, s in sigma.items():
        out[c] = _add(log, c, s * rng.standard_normal(len(log)))
    return out


def coloured(log: pd.DataFrame, rng: np.random.Generator, sigma=SENSOR, bandwidth: float = 1.5) -> pd.DataFrame:
    """Noise of RMS ``sigma[c]`` (exactly, per channel) low-passed by two first-order stages of
    corner ``bandwidth`` Hz in cascade (a critically damped second-order filter)."""
    out = log.copy()
    a = math.exp(-2.0 * math.pi * bandwidth * _period(log))
    n = len(log)
    for c, s in sigma.items():
        e = rng.standard_normal(n + 400)  # a warm-up, so the filter starts in its stationary law
        y = lfilter([1.0 - a], [1.0, -a], lfilter([1.0 - a], [1.0, -a], e))[400:]
        y *= s / math.sqrt(float(np.mean(y * y)))
        out[c] = _add(log, c, y)
    return out


def drift(log: pd.DataFrame, rng: np.random.Generator, intensity=DRIFT) -> pd.DataFrame:
    """A random-walk bias per channel: ``b_0 ~ N(0, (5 q)^2)``, then ``q sqrt(dt)`` steps."""
    out = log.copy()
    dt = np.diff(log["t"].to_numpy(), prepend=log["t"].iloc[0])
    for c, q in intensity.items():
        b = 5.0 * q * rng.standard_normal() + np.cumsum(q * np.sqrt(dt) * rng.standard_normal(len(log)))
        out[c] = _add(log, c, b)
    return out


def _attitudes(log):
    return [rotation(*quaternion_from_euler(a, b, c)) for a, b, c in
            zip(log["phi"].to_numpy(), log["theta"].to_numpy(), log["psi"].to_numpy())]


def _set_attitudes(out, Rs):
    angles = np.array([euler_from_rotation(R) for R in Rs])
    out["phi"], out["theta"], out["psi"] = angles[:, 0], angles[:, 1], angles[:, 2]


def altitude(log: pd.DataFrame) -> pd.DataFrame:
    """An altitude logged for the depth: ``z -> -z``."""
    out = log.copy()
    out["z"] = -log["z"]
    return out


def enu(log: pd.DataFrame) -> pd.DataFrame:
    """Earth frame East-North-Up: position ``(y, x, -z)``, attitude of ``T R`` (``T`` swaps North
    and East and flips Down), body axes and velocities unchanged."""
    out = log.copy()
    out["x"], out["y"], out["z"] = log["y"], log["x"], -log["z"]
    T = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    _set_attitudes(out, [T @ np.reshape(R, (3, 3)) for R in _attitudes(log)])
    return out


def flu(log: pd.DataFrame) -> pd.DataFrame:
    """Body frame forward-left-up: ``v w q r`` negated, attitude of ``R F``, ``F = diag(1, -1, -1)``."""
    out = log.copy()
    for c in ("v", "w", "q", "r"):
        out[c] = -log[c]
    F = np.diag([1.0, -1.0, -1.0])
    _set_attitudes(out, [np.reshape(R, (3, 3)) @ F for R in _attitudes(log)])
    return out


def depth_offset(log: pd.DataFrame, offset: float) -> pd.DataFrame:
    """The log's origin ``offset`` metres below the surface (``z -> z - offset``): negative
    ``offset`` puts it above, as an estimator started on a platform above the water."""
    out = log.copy()
    out["z"] = log["z"] - offset
    return out


def states_late(log: pd.DataFrame, seconds: float) -> pd.DataFrame:
    """Each row's states as they were ``seconds`` earlier (linear interpolation, held at the start)."""
    out = log.copy()
    t = log["t"].to_numpy()
    for c in STATES:
        x = np.unwrap(log[c].to_numpy()) if c == "psi" else log[c].to_numpy()
        y = np.interp(t - seconds, t, x)
        out[c] = wrap(y) if c == "psi" else y
    return out


def commands_late(log: pd.DataFrame, rows: int) -> pd.DataFrame:
    """Each command logged ``rows`` samples after it was sent (the first held)."""
    out = log.copy()
    for c in COMMANDS:
        x = log[c].to_numpy()
        out[c] = np.concatenate([np.full(rows, x[0]), x[:-rows]]) if rows > 0 else x
    return out


def decimate(log: pd.DataFrame, every: int) -> pd.DataFrame:
    """Every ``every``-th row: a log written slower than the controller runs."""
    return log.iloc[::every].reset_index(drop=True)


def dropouts(log: pd.DataFrame, rng: np.random.Generator, count: int = 6,
             lengths: tuple[float, float] = (0.1, 0.5)) -> pd.DataFrame:
    """``count`` gaps, each of a length drawn in ``lengths`` (s), apart and away from the ends."""
    t = log["t"].to_numpy()
    span = t[-1] - t[0]
    keep = np.ones(len(t), dtype=bool)
    slots = np.sort(rng.choice(np.arange(1, count * 3 + 1), size=count, replace=False))
    for slot in slots:
        start = t[0] + span * slot / (count * 3 + 2)
        length = rng.uniform(*lengths)
        keep &= ~((t > start) & (t < start + length))
    return log.iloc[np.nonzero(keep)[0]].reset_index(drop=True)


def jitter(log: pd.DataFrame, rng: np.random.Generator, sigma: float = 1.5e-3) -> pd.DataFrame:
    """Timestamps with Gaussian jitter ``sigma`` (s), clipped to keep them strictly increasing."""
    out = log.copy()
    t = log["t"].to_numpy()
    dt = np.diff(t)
    lim = 0.45 * np.minimum(np.r_[dt[0], dt], np.r_[dt, dt[-1]])
    out["t"] = t + np.clip(sigma * rng.standard_normal(len(t)), -lim, lim)
    return out
