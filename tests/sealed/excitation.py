"""Excitation added to the controller's commands: trains of 3-2-1-1 manoeuvres per axis.

The 3-2-1-1 input is the flight-test manoeuvre of aircraft system identification (Koehler and
Wilhelm, DLR; Jategaonkar 2015, *Flight Vehicle System Identification*, 2nd ed., sec. 2.5;
Klein and Morelli 2006, *Aircraft System Identification*, ch. 9): pulses of +1, -1, +1, -1
lasting 3, 2, 1 and 1 time units, whose spectrum is flat over a decade around ``1 / (2 unit)``.
Here each axis of the vehicle gets its own train: the collective (motor pattern ``e_z``), roll
(``e_phi``), pitch (``e_theta``) and yaw (``e_psi``) motor patterns of the paper's Section II,
and, while wet, the tilt. Each manoeuvre has a random unit (``unit`` range), sign and start
(after a random pause, ``pause`` range) drawn from the seed; the world scales them by the
amplitudes of the medium the controller believes (:class:`Excitation`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Excitation", "PATTERNS", "manoeuvre_train", "sequences"]

#: motor patterns of the collective, roll, pitch and yaw axes (the paper's e_z, e_phi, e_theta, e_psi)
PATTERNS = np.array([[1, 1, 1, 1], [-1, 1, 1, -1], [-1, 1, -1, 1], [1, 1, -1, -1]], dtype=float)
_SHAPE = ((3, 1.0), (2, -1.0), (1, 1.0), (1, -1.0))


@dataclass(frozen=True)
class Excitation:
    """Amplitudes (rad/s per motor for the axes, rad for the tilt) and time scales (s).

    ``dry``: collective, roll, pitch, yaw amplitudes while the propellers are believed dry;
    ``wet``: the same in water; ``tilt``: the tilt's amplitude while the body is wet.
    """

    dry: tuple[float, float, float, float] = (22.0, 18.0, 18.0, 30.0)
    wet: tuple[float, float, float, float] = (3.0, 2.5, 2.5, 3.0)
    tilt: float = 0.05
    unit: tuple[float, float] = (0.05, 0.2)
    pause: tuple[float, float] = (0.6, 2.0)
    enabled: bool = True


def manoeuvre_train(t: np.ndarray, rng: np.random.Generator, unit, pause) -> np.ndarray:
    """A train of 3-2-1-1 manoeuvres (values -1, 0, +1) sampled at times ``t``."""
    out = np.zeros(len(t))
    start = float(t[0]) + rng.uniform(*pause)
    end = float(t[-1])
    while start < end:
        dt = rng.uniform(*unit)
        sign = rng.choice([-1.0, 1.0])
        a = start
        for n, level in _SHAPE:
            b = a + n * dt
            out[(t >= a) & (t < b)] = sign * level
            a = b
        start = a + rng.uniform(*pause)
    return out


def sequences(exc: Excitation, t: np.ndarray, rng: np.random.Generator):
    """``(axes (n, 4) in -1..1: collective, roll, pitch, yaw; tilt (n,) in -1..1)`` at ``t``."""
    if not exc.enabled:
        return np.zeros((len(t), 4)), np.zeros(len(t))
    axes = np.column_stack([manoeuvre_train(t, rng, exc.unit, exc.pause) for _ in range(4)])
    tilt = manoeuvre_train(t, rng, exc.unit, (2 * exc.pause[0], 2 * exc.pause[1]))
    return axes, tilt
