"""The kinematic residuals of a log: what its positions and angles do against what its
velocities and rates say.

``kinematic_increments`` compares, over every sample interval, the logged change of position
and attitude with what the logged body velocities imply (trapezoid rule),

    k_x = x_k+1 - x_k - h/2 (R_k v_k + R_k+1 v_k+1),
    k_e = eta_k+1 - eta_k - h/2 (T_k omega_k + T_k+1 omega_k+1),   eta = (phi, theta, psi),

with ``R`` of (1) and ``T`` of (2) from :mod:`model.frames` (through
:func:`analysis.gap.plant.frames.kinematic_rates`). It holds whatever the vehicle and its model:
the residual is the noise of the logged positions and angles (differenced), plus the logged
velocity noise integrated over one interval, plus a discretisation error of order ``h^3``. It
needs no dynamics, so it says what the estimator's noise looks like without the risk of
mistaking a model error for noise (:mod:`analysis.gap.evidence.noise`).
"""

from __future__ import annotations

import numpy as np

from ..plant.frames import kinematic_rates

__all__ = ["kinematic_increments"]


def kinematic_increments(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Kinematic residuals (N - 1, 6) of ``x y z phi theta psi`` (m, rad) over each interval.

    Parameters
    ----------
    t : ndarray (N,)
    y : ndarray (N, 12)
        Logged ``x y z phi theta psi u v w p q r``; the angles are unwrapped here.
    """
    yu = y.copy()
    yu[:, 3] = np.unwrap(yu[:, 3])
    yu[:, 5] = np.unwrap(yu[:, 5])
    v_e, rates = kinematic_rates(yu)
    h = np.diff(t)[:, None]
    kx = np.diff(yu[:, 0:3], axis=0) - 0.5 * h * (v_e[:-1] + v_e[1:])
    ke = np.diff(yu[:, 3:6], axis=0) - 0.5 * h * (rates[:-1] + rates[1:])
    out = np.hstack([kx, ke])
    # a gap (more than 5 times the median spacing) is a break, not noise: its trapezoid error
    # over the gap is left out of the sums (0), as a missing interval
    out[h[:, 0] > 5.0 * float(np.median(h))] = 0.0
    return out
