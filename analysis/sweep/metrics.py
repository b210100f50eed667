"""Per-run metrics, computed from a run's samples at the communication points.

Media: 0 air, 1 transition (body wet, propellers dry), 2 water (CONTRACTS). The times of medium
changes come from the FMU's ``n_switch`` and ``t_switch``, which locate each change inside its
communication step: they are exact when a step holds at most one change; when it holds more,
all of them get the time of the last (an upper bound), and the media in between are inferred
(a change is always to a neighbouring medium, 0 <-> 1 <-> 2). Extremes (depth, attitude,
speed) are over the samples, so they are as fine as ``sweep.step``.

A metric that does not apply is NaN: ``t_surface`` of a run that never went under water,
the position errors of a run without a reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = ["METRICS", "Trajectory", "expand_switches", "compute", "empty"]

#: name -> (unit, definition). The order is the order of the summary's columns.
METRICS: dict[str, tuple[str, str]] = {
    "t_end": ("s", "time reached: the duration, unless the run diverged or failed earlier"),
    "max_depth": ("m", "largest depth z of the body origin (CoB); negative if it stayed in air"),
    "max_altitude": ("m", "largest height -z of the body origin above the surface"),
    "t_first_wet": ("s", "first time the body is wet (the medium leaves air); 0 if it starts wet"),
    "t_first_water": ("s", "first entry into water (medium 2: the propellers submerged); 0 if it starts there"),
    "t_surface": ("s", "time to surface: the first time the medium leaves water (the propellers reach the surface)"),
    "t_first_air": ("s", "first return to air after being wet (take-off)"),
    "n_switches": ("1", "number of medium changes (the FMU's n_switch; -1 if the run failed before its first step)"),
    "max_roll": ("rad", "largest |phi|"),
    "max_pitch": ("rad", "largest |theta|"),
    "max_tilt": ("rad", "largest angle between the body z axis and the vertical, acos(cos phi cos theta)"),
    "max_speed": ("m/s", "largest body-frame speed |(u, v, w)|"),
    "max_rate": ("rad/s", "largest body rate |(p, q, r)|"),
    "depth_overshoot": ("m", "largest z - z_ref over the samples whose reference is under water (z_ref > 0), "
                             "floored at 0; NaN without a reference under water"),
    "final_position_error": ("m", "|p - p_ref| at t_end; NaN without a reference"),
    "rms_position_error": ("m", "root mean square of |p - p_ref| over the samples; NaN without a reference"),
    "final_x": ("m", "north position at t_end"),
    "final_y": ("m", "east position at t_end"),
    "final_z": ("m", "depth at t_end"),
    "final_medium": ("1", "medium at t_end (-1 if the run failed before its first step)"),
}
_INT_METRICS = ("n_switches", "final_medium")


@dataclass(frozen=True)
class Trajectory:
    """Samples of one run.

    Attributes
    ----------
    t : ndarray, shape (n,)
    y : ndarray, shape (n, 12)
        ``x y z phi theta psi u v w p q r``.
    medium : ndarray of int, shape (n,)
    switches : list of (float, int, int)
        Medium changes ``(time, from, to)``, in order.
    n_switch : int
        The FMU's count of changes at the end.
    """

    t: np.ndarray
    y: np.ndarray
    medium: np.ndarray
    switches: Sequence[tuple[float, int, int]]
    n_switch: int


def expand_switches(t: float, before: int, after: int, count: int) -> list[tuple[float, int, int]]:
    """The changes ``(t, from, to)`` of a step that made ``count`` changes from ``before`` to ``after``.

    Changes go to a neighbouring medium; with more than one change in a step the path is
    inferred (``0 -> 1 -> 0`` for two changes from air back to air; from transition and back,
    the excursion's side is unknown and is taken as water when the count allows no better).
    """
    if count <= 0:
        return []
    path = [before]
    while len(path) <= count:
        cur, left = path[-1], count - (len(path) - 1)
        if left == abs(after - cur):  # go straight to the end
            path.append(cur + (1 if after > cur else -1))
        elif cur == 1:
            path.append(2 if after == 2 or after == 1 else 0)
        else:
            path.append(1)
    return [(t, a, b) for a, b in zip(path[:-1], path[1:])]


def empty() -> dict:
    """The metrics of a run that has no sample (NaN; -1 for the integer ones)."""
    return {k: (-1 if k in _INT_METRICS else math.nan) for k in METRICS}


def _first(switches, pred) -> float:
    for t, a, b in switches:
        if pred(a, b):
            return float(t)
    return math.nan


def compute(tr: Trajectory, reference: np.ndarray | None = None) -> dict:
    """The metrics of a run (:data:`METRICS`).

    Parameters
    ----------
    tr : Trajectory
    reference : ndarray, shape (n, 3), optional
        The reference position at each sample (NED, m).

    Returns
    -------
    dict
        ``{metric: value}``, floats (``n_switches`` and ``final_medium`` ints).
    """
    if len(tr.t) == 0:
        return empty()
    y, med, sw = tr.y, tr.medium, list(tr.switches)
    z = y[:, 2]
    phi, theta = y[:, 3], y[:, 4]
    out = {
        "t_end": float(tr.t[-1]),
        "max_depth": float(np.max(z)),
        "max_altitude": float(np.max(-z)),
        "t_first_wet": 0.0 if med[0] != 0 else _first(sw, lambda a, b: b != 0),
        "t_first_water": 0.0 if med[0] == 2 else _first(sw, lambda a, b: b == 2),
        "t_surface": _first(sw, lambda a, b: a == 2),
        "t_first_air": _first(sw, lambda a, b: b == 0),
        "n_switches": int(tr.n_switch),
        "max_roll": float(np.max(np.abs(phi))),
        "max_pitch": float(np.max(np.abs(theta))),
        "max_tilt": float(np.max(np.arccos(np.clip(np.cos(phi) * np.cos(theta), -1.0, 1.0)))),
        "max_speed": float(np.max(np.linalg.norm(y[:, 6:9], axis=1))),
        "max_rate": float(np.max(np.linalg.norm(y[:, 9:12], axis=1))),
        "depth_overshoot": math.nan,
        "final_position_error": math.nan,
        "rms_position_error": math.nan,
        "final_x": float(y[-1, 0]),
        "final_y": float(y[-1, 1]),
        "final_z": float(y[-1, 2]),
        "final_medium": int(med[-1]),
    }
    if reference is not None:
        ref = np.asarray(reference, dtype=float)[: len(tr.t)]
        err = np.linalg.norm(y[:, 0:3] - ref, axis=1)
        out["final_position_error"] = float(err[-1])
        out["rms_position_error"] = float(np.sqrt(np.mean(err**2)))
        wet_ref = ref[:, 2] > 0.0
        if wet_ref.any():
            out["depth_overshoot"] = float(max(0.0, np.max(z[wet_ref] - ref[wet_ref, 2])))
    return out
