"""Measured actuator signals, used when the log has them: a direct check of the lags.

If the log holds the measured motor speeds ``omega_meas1..4`` (rad/s, e.g. the ESC's rpm) and
the measured tilt ``beta_meas`` (rad), the first-order lags of :mod:`model.effects` are fitted
to them directly, command to measurement, by least squares on the signals themselves:
``tau_m_air`` on the samples with the propellers in air, ``tau_m_water`` and the water torque
limit ``Q_max_water`` (as a speed limit) on those in water, ``tau_servo`` on the tilt. This is
independent of the dynamics, so it cross-checks the diagnosis's ``motor_lag`` and ``servo_lag``
(reported under ``measured`` in the JSON and in the report).
"""

from __future__ import annotations

import math

import numpy as np

from model.dynamics import WATER

from ..evidence.prepare import Prepared
from ..plant.inputs import motor_speeds, sensed_speeds, servo_tilt
from .library import LIMIT_GRID, TAU_GRID, _polish

__all__ = ["MOTOR_COLUMNS", "fit_measured"]

MOTOR_COLUMNS = ("omega_meas1", "omega_meas2", "omega_meas3", "omega_meas4")


def _motors(prep: Prepared, meas: np.ndarray) -> dict:
    P0 = prep.params
    k1m = P0["K_1M"]
    wet = prep.medium == WATER
    best = {"ta": 0.0, "tw": 0.0, "lim": 0.0}

    def sse(ta, tw, lim, mask):
        P = P0.replace(tau_m_air=ta, tau_m_water=tw, Q_max_water=k1m * lim**2)
        om = sensed_speeds(motor_speeds(prep.cmd[:, :4], prep.h, prep.medium, P, prep.y_smooth[:, 2]), prep.medium, lim)
        return float(((om - meas)[mask] ** 2).sum())

    def scan(key, values, mask):
        scores = [sse(**{"ta": best["ta"], "tw": best["tw"], "lim": best["lim"], key: v}, mask=mask) for v in values]
        best[key] = values[int(np.argmin(scores))]

    # samples whose medium is uncertain (near a switch or a boundary) are left out
    trusted = np.concatenate([prep.valid, [prep.valid[-1]]]) & np.concatenate([[prep.valid[0]], prep.valid])
    wet = wet & trusted
    dry = ~(prep.medium == WATER) & trusted
    scan("ta", [0.0, *TAU_GRID], dry)
    if wet.any():  # the water time constant and the limit trade off: a joint grid
        grid = [(tw, lim) for tw in (0.0, *TAU_GRID) for lim in LIMIT_GRID]
        scores = [sse(best["ta"], tw, lim, wet) for tw, lim in grid]
        best["tw"], best["lim"] = grid[int(np.argmin(scores))]
    for key, mask in (("ta", dry), ("tw", wet), ("lim", wet)):
        if best[key] > 0 and mask.any():
            best[key] = _polish(lambda pt: sse(**dict(pt), mask=mask),
                                lambda v, k=key: tuple({**best, k: float(v)}.items()), best[key], factor=1.5)
    before = float(np.sqrt(((prep.cmd[:, :4] - meas) ** 2).mean()))
    after = math.sqrt(sse(best["ta"], best["tw"], best["lim"], np.ones(len(meas), dtype=bool)) / meas.size)
    return {"tau_m_air": best["ta"], "tau_m_water": best["tw"], "Q_max_water": k1m * best["lim"] ** 2,
            "rms_command_error": before, "rms_fit_error": after}


def _servo(prep: Prepared, meas: np.ndarray) -> dict:
    P0 = prep.params

    def sse(tau):
        return float(((servo_tilt(prep.cmd[:, 4], prep.h, P0.replace(tau_servo=tau)) - meas) ** 2).sum())

    grid = [0.0, *TAU_GRID]
    b = grid[int(np.argmin([sse(v) for v in grid]))]
    b = _polish(lambda pt: sse(dict(pt)["tau_servo"]), lambda v: (("tau_servo", float(v)),), b, factor=1.5)
    return {"tau_servo": b, "rms_command_error": float(np.sqrt(((prep.cmd[:, 4] - meas) ** 2).mean())),
            "rms_fit_error": math.sqrt(sse(b) / len(meas))}


def fit_measured(prep: Prepared) -> dict:
    """Lags fitted command to measurement, for the measured signals the log has (else ``{}``)."""
    extra = prep.log.extra
    out = {}
    if all(c in extra for c in MOTOR_COLUMNS):
        meas = np.column_stack([np.asarray(extra[c], dtype=float) for c in MOTOR_COLUMNS])
        if np.isfinite(meas).all():
            out["motor_lag"] = _motors(prep, meas)
    if "beta_meas" in extra:
        meas = np.asarray(extra["beta_meas"], dtype=float)
        if np.isfinite(meas).all():
            out["servo_lag"] = _servo(prep, meas)
    return out
