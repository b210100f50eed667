"""Refusals: logs that cannot be right, found before any fit.

:func:`analysis.gap.log.validate.validate` checks the format; the checks here test the physics that a log in the
frames of CONTRACTS obeys, with the nominal model's parameters, and :func:`refuse` raises a
:class:`~analysis.gap.errors.RefusedLogError` (a ``ValueError``) whose one line names the likely mistake,
the evidence in numbers and the fix. The statistics are computed in :mod:`.consistency`.

``position_kinematics``, ``attitude_kinematics``
    ``d/dt [x y z]`` against ``R(phi, theta, psi) [u v w]`` of (1), and ``d/dt [phi theta psi]``
    against ``T(phi, theta) [p q r]`` of (2). Refused if a correction of
    :data:`~.consistency.HYPOTHESES` (a flipped sign, swapped axes, ENU, FLU, earth-frame
    velocities) leaves less than ``max_residual_ratio`` of the group's residual energy (noise
    alone leaves every correction's energy unchanged), or if a relation with a clear signal
    (correlation ``>= scale_correlation``) has a slope that even its errors-in-variables bounds
    ``[s, s / c^2]`` put outside ``slope`` (a unit scale).
``air_idle``
    Well above the surface, with the motors idle, the vehicle falls: mean ``z_ddot >= min_fall g``.
``air_thrust``
    In air the thrust of the commanded speeds balances the weight: ``sum F_up / sum m (g - z_ddot)``
    within ``thrust_ratio``.
``water_thrust``
    Under water the commanded speeds do not give a median thrust above ``max_water_thrust m g``
    (air speeds logged as water: air and water swapped).

Where any check fails, the corrections are tried on the whole log: the simplest one under which
every check passes (and the kinematics fit no worse) is named as the likely mistake.
docs/diagnosis.md ("Refusals") gives the thresholds and the margins measured on good and wrong logs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from model.parameters import Parameters

from .consistency import HYPOTHESES, Mistake, grid, physics, relations
from ..errors import FrameError, GravityError, KinematicsError, LogError
from ..log.flightlog import FlightLog

__all__ = ["CHECKS", "Refusals", "CheckResult", "check_log", "refuse", "parse_skip"]

CHECKS = ("position_kinematics", "attitude_kinematics", "air_idle", "air_thrust", "water_thrust")
_GROUPS = {"position_kinematics": slice(0, 3), "attitude_kinematics": slice(3, 6)}


@dataclass(frozen=True)
class Refusals:
    """Thresholds of the refusal checks (docs/diagnosis.md gives the margins measured).

    Attributes
    ----------
    skip : tuple of str
        Checks not run (names of :data:`CHECKS`), for experts.
    window_s : float
        Savitzky-Golay window of the derivatives (s).
    max_lag_s : float
        Largest delay between channels searched (s).
    max_residual_ratio : float
        A correction that leaves less than this share of a group's residual energy refuses the log.
    strong_velocity, strong_rate : float
        A sample is strong where either side of a relation exceeds this (m/s; rad/s).
    min_strong_s : float
        A relation's correlation and slope need at least this much strong time (s).
    min_moving_s : float
        The residual energies are averaged over the samples where the group's measured or
        kinematic rate vector is strong, if they last this long (s); else over the whole log.
    scale_correlation : float
        Least correlation at which a slope is judged (unit scales).
    min_scale_windows : float
        Least strong time, in windows, at which a slope is judged.
    slope : (float, float)
        The slopes a right log's relations may have.
    air_margin : float
        Air is ``z < surface - air_margin``, water ``z > surface + z_delta + air_margin`` (m).
    settle_s : float
        Guard of air and water samples from any sample nearer the surface (s).
    idle : float
        Motors idle: upward thrust below ``idle m g`` for at least ``idle_hold_s`` s.
    idle_hold_s : float
    rest_s : float
        Idle motors and a mean speed over this long (s) below ``strong_velocity``: standing on a
        deck or the ground, left out of the gravity checks.
    min_fall : float
        Least mean downward acceleration (g) of a vehicle in air with idle motors.
    thrust_ratio : (float, float)
        Range of ``sum F_up / sum m (g - z_ddot)`` in air (40 % errors of ``K_0T`` and ``m`` both
        ways give 0.43..2.3).
    max_water_thrust : float
        Largest median thrust under water (m g).
    min_check_s : float
        Least time (s) a physical check needs; else it does not apply.
    """

    skip: tuple = ()
    window_s: float = 1.0
    max_lag_s: float = 0.15
    max_residual_ratio: float = 0.25
    strong_velocity: float = 0.1
    strong_rate: float = 0.05
    min_strong_s: float = 2.0
    min_moving_s: float = 20.0
    scale_correlation: float = 0.8
    min_scale_windows: float = 20.0
    slope: tuple = (0.5, 2.0)
    air_margin: float = 0.3
    settle_s: float = 0.5
    idle: float = 0.2
    idle_hold_s: float = 0.3
    rest_s: float = 2.0
    min_fall: float = 0.3
    thrust_ratio: tuple = (1 / 3, 3.0)
    max_water_thrust: float = 50.0
    min_check_s: float = 1.0


@dataclass
class CheckResult:
    """The outcome of one check: ``passed`` is None where it does not apply or is skipped."""

    name: str
    passed: bool | None
    statistics: dict = field(default_factory=dict)
    error: LogError | None = None

    def to_json(self) -> dict:
        return {"name": self.name, "passed": self.passed, "statistics": self.statistics,
                "message": None if self.error is None else str(self.error)}


# --- the outcomes ---------------------------------------------------------------------------------

def _scale_failures(rels: list, st: Refusals) -> list:
    """Relations with a clear signal whose slope's errors-in-variables bounds miss ``slope``."""
    out = []
    for r in rels:
        if not r.tested or not r.correlation >= st.scale_correlation:
            continue
        if r.strong_s < st.min_scale_windows * st.window_s:
            continue
        if r.slope > st.slope[1] or r.slope / r.correlation**2 < st.slope[0]:
            out.append(r)
    return out


@dataclass
class _Outcome:
    """Every check's statistics on one version of the log (as logged, or corrected)."""

    rels: list
    phys: dict | None = None

    def energy(self, check: str) -> float:
        return sum(r.energy for r in self.rels[_GROUPS[check]])


def _kinematics(check: str, base: _Outcome, alternatives: dict, st: Refusals) -> tuple:
    """``(passed, statistics)`` of a kinematics check from the corrections' residual energies."""
    rels = base.rels[_GROUPS[check]]
    e0 = max(base.energy(check), 1e-300)
    # a correction that leaves this group alone gives the same energy, bit for bit: left out
    ratios = {name: o.energy(check) / e0 for name, o in alternatives.items() if o.energy(check) != e0}
    ratios = ratios or {"none": 1.0}
    best = min(ratios, key=ratios.get)
    stats = {r.name: r.stats() for r in rels}
    stats.update(residual_ratio=ratios[best], best_correction=best)
    failed = ratios[best] < st.max_residual_ratio or bool(_scale_failures(rels, st))
    return (False if failed else True), stats


def _physics_outcomes(phys: dict, st: Refusals) -> dict:
    a, t, w = phys["air_idle"], phys["air_thrust"], phys["water_thrust"]
    return {"air_idle": (None if a is None else a["fall_g"] >= st.min_fall, a or {}),
            "air_thrust": (None if t is None else st.thrust_ratio[0] <= t["ratio"] <= st.thrust_ratio[1], t or {}),
            "water_thrust": (None if w is None else w["median_mg"] <= st.max_water_thrust, w or {})}


def _likely(g, P, st, surface_z, base: _Outcome, alternatives: dict, outcomes: dict, run: list) -> Mistake | None:
    """The correction that explains the failures: under it every check passes, the kinematics
    fit no worse, and it mends something (a group's residual falls below ``max_residual_ratio``,
    or a physical check that failed passes). The simplest such one; a less simple one only if
    it leaves 20 % less residual energy."""
    best, score = None, math.inf
    phys_failed = [c for c in run if c in CHECKS[2:] and outcomes[c][0] is False]
    for m in HYPOTHESES:
        o = alternatives[m.name]
        ratios = [max(o.energy(c), 1e-300) / max(base.energy(c), 1e-300) for c in _GROUPS]
        if max(ratios) > 1.2 or _scale_failures(o.rels, st):
            continue
        mends = min(ratios) < st.max_residual_ratio
        if any(c in run for c in CHECKS[2:]):
            res = _physics_outcomes(physics(g, P, st, surface_z, m), st)
            if any(res[c][0] is False for c in run if c in res):
                continue
            mends = mends or bool(phys_failed)
        s = sum(math.log(r) for r in ratios)
        if mends and s < score - math.log(1.25):
            best, score = m, s
    return best


def _evidence(check: str, stats: dict, base: _Outcome, likely, st: Refusals, surface_z: float) -> str:
    """The numbers of a failed check, in words."""
    if check in _GROUPS:
        rels = base.rels[_GROUPS[check]]
        scale = _scale_failures(rels, st)
        tested = [r for r in rels if r.tested] or rels
        w = scale[0] if scale and likely is None else min(tested, key=lambda r: (r.correlation, -r.energy))
        side = f"(R nu)_{w.name}" if check.startswith("position") else f"(T [p q r])_{w.name}"
        text = (f"d{w.name}/dt against {side}: correlation {w.correlation:+.2f}, slope {w.slope:+.3g} over "
                f"{w.strong_s:.0f} s")
        if likely is not None or stats["residual_ratio"] < st.max_residual_ratio:
            name, ratio = ((likely.name, stats["likely_ratio"]) if likely is not None
                           else (stats["best_correction"], stats["residual_ratio"]))
            text += (f"; corrected ({name}), the residual of the kinematics is {ratio:.2g} of the log's "
                     f"(refused where a correction leaves less than {st.max_residual_ratio:g})")
        else:
            text += f" (a right log: slope {st.slope[0]:g}..{st.slope[1]:g})"
        return text
    air = f"in air (z < {surface_z - st.air_margin:+.2g} m)"
    if check == "air_idle":
        what = "falls upward" if stats["fall_g"] < -st.min_fall else "does not fall"
        return (f"{air} with the motors idle (thrust {stats['thrust_mg']:.2g} m g) for {stats['idle_s']:.0f} s the "
                f"vehicle {what}: mean vertical acceleration {stats['fall_g']:+.2f} g (a fall: >= "
                f"{st.min_fall:g} g, free fall +1 g)")
    if check == "air_thrust":
        return (f"{air} the thrust of the commanded speeds, K_0T sum omega|omega| on the vertical, is "
                f"{stats['ratio']:.3g} times m (g - z_ddot) (median speed {stats['median_omega']:.0f} rad/s; a "
                f"right log: {st.thrust_ratio[0]:.2g}..{st.thrust_ratio[1]:.2g})")
    return (f"under water (z > {surface_z + st.air_margin:+.2g} m) the commanded speeds (median "
            f"{stats['median_omega']:.0f} rad/s) give a median thrust of {stats['median_mg']:.3g} m g with K_1T "
            f"(at most {st.max_water_thrust:g})")


_UNITS = ((100.0, "cm"), (1000.0, "mm"), (3.281, "feet"), (0.3048, "velocities in ft/s"), (1 / 3.6, "km/h"),
          (0.01, "velocities in cm/s"), (0.001, "velocities in mm/s"))


def _error(check: str, stats: dict, base: _Outcome, likely: Mistake | None, st: Refusals,
           surface_z: float) -> LogError:
    evidence = _evidence(check, stats, base, likely, st, surface_z)
    if likely is not None:
        return FrameError(f"{likely.looks}: {evidence}; {likely.fix}")
    if check in _GROUPS:
        scale = _scale_failures(base.rels[_GROUPS[check]], st)
        if scale:
            r = scale[0]
            hint = next((f"x {f:.4g}: {unit}?" for f, unit in _UNITS
                         if check.startswith("position") and abs(math.log(r.slope / f)) < 0.1), f"x {r.slope:.3g}")
            return KinematicsError(f"{r.name} changes {r.slope:.3g} times as fast as its kinematics imply, a unit "
                                   f"scale ({hint}): {evidence}; the CSV needs SI units")
        fix = ("the CSV needs NED positions and body-frame (FRD) velocities u v w" if check.startswith("position")
               else "the CSV needs ZYX Euler angles and body-frame (FRD) rates p q r")
        return KinematicsError(f"the kinematics are inconsistent: {evidence}; {fix}")
    if check == "air_idle":
        return GravityError(f"the motion contradicts gravity: {evidence}; check the sign of z and the motor "
                            f"speed columns")
    if check == "air_thrust":
        r = stats["ratio"]
        if r > 0 and abs(math.log(r / (30 / math.pi) ** 2)) < 0.5:
            return GravityError(f"the motor speeds look like rpm: {evidence}; the CSV needs rad/s (x pi/30)")
        return GravityError(f"the thrust does not balance the weight: {evidence}; check the motor speeds' unit "
                            f"and scale (ULog: --omega-scale), their order, and K_0T and m")
    return GravityError(f"the motor speeds under water are implausible: {evidence}; check their unit and scale, "
                        f"and that z = 0 is the water surface")


# --- the checks ----------------------------------------------------------------------------------

def parse_skip(names) -> tuple:
    """Check names of ``--skip-check`` (repeated or comma-separated); raises for unknown names."""
    out = []
    for item in names or ():
        for n in str(item).split(","):
            n = n.strip()
            if n and n not in CHECKS:
                raise ValueError(f"--skip-check: unknown check {n!r}; known: {', '.join(CHECKS)}")
            if n:
                out.append(n)
    return tuple(dict.fromkeys(out))


def check_log(log: FlightLog, params: Parameters | None = None, settings: Refusals | None = None,
              surface_z: float = 0.0) -> list:
    """Run every refusal check on a validated log.

    Parameters
    ----------
    log : FlightLog
        A log that passed :func:`analysis.gap.log.validate.validate`.
    params : Parameters, optional
        The nominal model (default Table I): ``m``, ``g``, ``K_0T``, ``K_1T``, ``z_delta``.
    settings : Refusals, optional
    surface_z : float
        NED ``z`` of the water surface in the log's frame (m).

    Returns
    -------
    list of CheckResult
        In the order of :data:`CHECKS`; ``passed`` None where a check does not apply or is
        skipped. A failed one holds its error; its statistics name the ``likely`` mistake (a
        correction of :data:`~.consistency.HYPOTHESES` under which every check passes) or None.
    """
    st = settings or Refusals()
    P = params or Parameters()
    skip = set(parse_skip(st.skip))
    run = [c for c in CHECKS if c not in skip]
    g = grid(log.t, log.y, log.cmd, st.window_s)
    base = _Outcome(relations(g, st))
    alternatives = {m.name: _Outcome(relations(g, st, m)) for m in HYPOTHESES}
    outcomes = {c: _kinematics(c, base, alternatives, st) for c in _GROUPS}
    outcomes.update(_physics_outcomes(physics(g, P, st, surface_z), st))
    likely = None
    if any(outcomes[c][0] is False for c in run):
        likely = _likely(g, P, st, surface_z, base, alternatives, outcomes, run)
    results = []
    for c in CHECKS:
        passed, stats = outcomes[c]
        stats = dict(stats)
        if c in skip:
            results.append(CheckResult(c, None, {"skipped": True}))
        elif passed is False:
            stats["likely"] = None if likely is None else likely.name
            if likely is not None and c in _GROUPS:
                stats["likely_ratio"] = alternatives[likely.name].energy(c) / max(base.energy(c), 1e-300)
            results.append(CheckResult(c, False, stats, _error(c, stats, base, likely, st, surface_z)))
        else:
            results.append(CheckResult(c, passed, stats))
    return results


def refuse(log: FlightLog, params: Parameters | None = None, settings: Refusals | None = None,
           surface_z: float = 0.0) -> list:
    """Raise the first failed check of :func:`check_log` as one line; else return the results.

    Raises
    ------
    FrameError, KinematicsError, GravityError
        Subclasses of :class:`~analysis.gap.errors.RefusedLogError` (a ``ValueError``): the problem, the
        evidence in numbers, the likely fix, and how to skip the check; ``check`` and
        ``statistics`` are set on the exception.
    """
    results = check_log(log, params, settings, surface_z)
    for r in results:
        if r.passed is False:
            exc = type(r.error)(f"{log.source or 'log'}: refused ({r.name}): {r.error} (an expert may skip this "
                                f"check: --skip-check {r.name})")
            exc.check, exc.statistics = r.name, r.statistics
            raise exc
    return results
