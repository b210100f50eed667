"""Input schedules: the ``[[inputs.schedule]]`` points of a spec and the inputs they give a run.

A point sets some of the FMU's inputs from its time ``t`` on::

    [[inputs.schedule]]
    t = 1.0
    omega = 1200.0                         # all four motors (one value, one draw), rad/s
    beta = { dist = "uniform", low = 1.2, high = 1.5708 }
    tau_ext = [0.0, 0.5, 0.0, 0.0, 0.0, 0.0]   # N and N.m, body frame

``omega`` may also be a list of four values (motors 1..4); any value, and ``t``, may be a
distribution. An input is at the FMU's start value until the first point that sets it. With
``interp = "hold"`` (the default) it keeps each value until the next point that sets it, and the
value changes exactly at the point's time (a communication point is placed there); with
``interp = "linear"`` it moves linearly between the points that set it, applied as a staircase:
each communication step holds the value at its midpoint. Inputs are set only when they change,
so the FMU's own solver takes long steps in between.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from .distributions import Distribution, check_extremes, parse_distribution
from .errors import SpecError

__all__ = ["OMEGA", "TAU_EXT", "INPUTS", "SchedulePoint", "parse_schedule", "knots_of", "InputPlan", "build_input_plan"]

OMEGA = tuple(f"omega[{i}]" for i in range(1, 5))
TAU_EXT = tuple(f"tau_ext[{j}]" for j in range(1, 7))
INPUTS = OMEGA + ("beta",) + TAU_EXT
_BETA_MAX = math.pi / 2


@dataclass(frozen=True)
class SchedulePoint:
    """One schedule point.

    Attributes
    ----------
    t : tuple of (str, Distribution)
        The variable name of its time (``"schedule[1].t"``) and the time's distribution.
    entries : tuple of (str, tuple of str, Distribution)
        ``(variable name, FMU inputs it sets, distribution)``.
    """

    t: tuple[str, Distribution]
    entries: tuple[tuple[str, tuple[str, ...], Distribution], ...]


def _check_finite(v: float) -> str | None:
    return None if math.isfinite(v) else "expected a finite number"


def _check_beta(v: float) -> str | None:
    return None if -_BETA_MAX - 1e-12 <= v <= _BETA_MAX + 1e-12 else "expected a tilt in [-pi/2, pi/2] rad"


def _entries(point: Mapping[str, Any], where: str, prefix: str) -> list:
    out = []
    for key in ("omega", "beta", "tau_ext"):
        if key not in point:
            continue
        raw = point[key]
        targets = OMEGA if key == "omega" else TAU_EXT if key == "tau_ext" else ("beta",)
        check = _check_beta if key == "beta" else _check_finite
        if isinstance(raw, list):
            if key == "beta" or len(raw) != len(targets):
                raise SpecError(f"{where}.{key}: expected {'a number or distribution' if key == 'beta' else f'a list of {len(targets)} values'} "
                                f"but got a list of {len(raw)}")
            for i, (item, target) in enumerate(zip(raw, targets), start=1):
                d = parse_distribution(item, f"{where}.{key}[{i}]")
                check_extremes(d, f"{where}.{key}[{i}]", check, f"input {target!r}")
                out.append((f"{prefix}.{key}[{i}]", (target,), d))
        elif key == "tau_ext":
            raise SpecError(f"{where}.tau_ext: expected a list of 6 values (force X Y Z in N, moment K M N in N.m) "
                            f"but got {raw!r}")
        else:
            d = parse_distribution(raw, f"{where}.{key}")
            check_extremes(d, f"{where}.{key}", check, f"input {key!r}")
            out.append((f"{prefix}.{key}", targets, d))
    return out


def parse_schedule(raw: Any, duration: float, closed_loop: bool, where: str = "inputs.schedule") -> tuple[SchedulePoint, ...]:
    """Parse and check the ``[[inputs.schedule]]`` points.

    Parameters
    ----------
    raw : list of mapping
        The TOML array of tables.
    duration : float
        Simulated time (s): every point's time must lie in ``[0, duration]``.
    closed_loop : bool
        In closed loop the controller sets ``omega`` and ``beta``: points may only give ``tau_ext``.

    Raises
    ------
    SpecError
        Unknown keys, a point without inputs, times out of order or out of ``[0, duration]``,
        a tilt outside [-pi/2, pi/2], a list of the wrong length.
    """
    if raw is None:
        return ()
    if not isinstance(raw, list) or not all(isinstance(p, Mapping) for p in raw):
        raise SpecError(f"{where}: expected an array of tables ([[inputs.schedule]]) but got {raw!r}")
    points, last_hi = [], -math.inf
    for k, point in enumerate(raw, start=1):
        w, prefix = f"{where}[{k}]", f"schedule[{k}]"
        unknown = sorted(set(point) - {"t", "omega", "beta", "tau_ext"})
        if unknown:
            raise SpecError(f"{w}: unknown key(s) {', '.join(map(repr, unknown))} (expected: t, omega, beta, tau_ext)")
        if "t" not in point:
            raise SpecError(f"{w}: a schedule point needs its time 't' (s)")
        if closed_loop and ({"omega", "beta"} & set(point)):
            raise SpecError(f"{w}: in closed loop the controller sets omega and beta; a schedule point may only give tau_ext")
        t = parse_distribution(point["t"], f"{w}.t")
        lo, hi = min(t.extremes()), max(t.extremes())
        if lo < 0.0 or hi > duration:
            raise SpecError(f"{w}.t: the time must lie in [0, sweep.duration = {duration:g}] s but can be {lo if lo < 0 else hi:g}")
        if lo <= last_hi:
            raise SpecError(f"{w}.t: points must be in time order: this one can come at {lo:g} s, "
                            f"not after the previous one (up to {last_hi:g} s)")
        last_hi = hi
        entries = _entries(point, w, prefix)
        if not entries:
            raise SpecError(f"{w}: the point sets no input (give omega, beta or tau_ext)")
        points.append(SchedulePoint((f"{prefix}.t", t), tuple(entries)))
    return tuple(points)


def knots_of(points: Sequence[SchedulePoint], values: Mapping[str, float]) -> dict[str, tuple[tuple[float, float], ...]]:
    """The knots ``(t, value)`` of each FMU input a run's schedule sets, in time order.

    Parameters
    ----------
    points : sequence of SchedulePoint
    values : mapping
        The run's value of every schedule variable (``"schedule[1].t"``...).
    """
    knots: dict[str, list] = {}
    for p in points:
        t = values[p.t[0]]
        for var, targets, _ in p.entries:
            for target in targets:
                knots.setdefault(target, []).append((t, values[var]))
    return {k: tuple(v) for k, v in knots.items()}


@dataclass(frozen=True)
class InputPlan:
    """The communication points of a run and the inputs to set at each.

    Attributes
    ----------
    times : ndarray, shape (n + 1,)
        Communication points from 0 to the duration.
    names : tuple of str
        The scheduled FMU inputs (columns of ``values``).
    values : ndarray, shape (n, len(names))
        Input values over each communication step ``[times[k], times[k + 1])``.
    changed : dict
        ``{k: columns}``: the steps ``k > 0`` where some value differs from step ``k - 1``, and
        those columns (all are set at ``k = 0``).
    """

    times: np.ndarray
    names: tuple[str, ...]
    values: np.ndarray
    changed: dict


def _grid(duration: float, step: float, extra: Sequence[float]) -> np.ndarray:
    n = max(1, int(math.ceil(duration / step - 1e-9)))
    base = np.minimum(np.arange(n + 1) * step, duration)
    pts = np.unique(np.concatenate([base, [t for t in extra if 0.0 < t < duration]]))
    keep = np.concatenate([[True], np.diff(pts) > 1e-9 * max(1.0, duration)])
    pts = pts[keep]
    pts[-1] = duration
    return pts


def build_input_plan(knots: Mapping[str, Sequence[tuple[float, float]]], duration: float, step: float,
                     interp: str, defaults: Mapping[str, float]) -> InputPlan:
    """Communication points and per-step input values of one run.

    Parameters
    ----------
    knots : mapping
        ``{fmu_input: ((t, value), ...)}`` in time order (:func:`knots_of`).
    duration, step : float
        Simulated time and the communication step (s).
    interp : {"hold", "linear"}
    defaults : mapping
        The FMU's start value of each input (used before its first knot).
    """
    names = tuple(sorted(knots, key=INPUTS.index))
    extra = [t for ks in knots.values() for t, _ in ks]
    times = _grid(duration, step, extra)
    starts, mids = times[:-1], 0.5 * (times[:-1] + times[1:])
    values = np.empty((len(starts), len(names)))
    for j, name in enumerate(names):
        kt = np.array([t for t, _ in knots[name]])
        kv = np.array([v for _, v in knots[name]])
        if interp == "hold":
            idx = np.searchsorted(kt, starts + 1e-9 * max(1.0, duration), side="right") - 1
            col = np.where(idx >= 0, kv[np.maximum(idx, 0)], defaults[name])
        else:
            col = np.where(mids < kt[0], defaults[name], np.interp(mids, kt, kv))
        values[:, j] = col
    diff = values[1:] != values[:-1]
    changed = {int(k) + 1: np.flatnonzero(diff[k]).tolist() for k in np.flatnonzero(diff.any(axis=1))}
    return InputPlan(times, names, values, changed)
