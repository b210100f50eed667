"""Where the water surface is in a log's frame: estimated from the dynamics, or given.

A PX4 log's ``z = 0`` is the estimator's origin (where it booted), not the surface, and the
medium, and so everything, hangs on the surface. :func:`estimate_surface` finds the surface
level ``s`` (NED z in the log's frame) at which the model's medium switches (15), with their
hysteresis, best explain the logged vertical dynamics: at a body entry the buoyancy, the
added mass and the damping set in, at a propeller entry the thrust grows 640-fold, and the
reverse at the exits; a vehicle floating at rest bobs across the same boundaries. For a
candidate ``s`` every sample interval gets the medium of the depth ``z - s`` and the nominal
model's velocity increment in it (the crossing located inside its interval, the increments of
the two media blended there); the cost is the chi-square of the logged increments against
them, each term clipped at :data:`CLIP` so that unmodelled effects elsewhere weigh little.
The depth of each sample is the log's ``z`` fused with its integrated vertical velocity over
:data:`FUSE_S` (a running mean of ``z - int w_ned dt`` added back to the integral): the
smoothed depth alone is biased by up to ~2 mm where the vertical acceleration jumps, at the
very crossings that matter.

The search is a grid over every level between the shallowest and the deepest sample (1 mm,
with memoryless media: sorted cumulative sums, fast for any range), refined with the full
cost (1 mm over +-3 cm, then 0.1 mm). The standard error combines the curvature of the cost (the set
within 1 of its minimum) and the noise of the fused depth over the crossings (or, with three
crossings or more, the scatter of the levels each crossing alone points to, if larger). If no level
explains the log better than one medium throughout by :data:`GAIN_MIN`, the flight never
meets (or never leaves) the water.

:func:`resolve_surface` turns the user's choice (``--surface-z Z``, ``auto``, or nothing) and
the estimate into the :class:`Surface` the diagnosis uses: the log's ``z`` (and only ``z``) is
shifted so that ``z = 0`` is the surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.ndimage import uniform_filter1d

from model.parameters import Parameters

from ..errors import SurfaceError
from ..plant.engine import Engine, euler_to_quat_np, plant_states
from ..plant.inputs import motor_speeds
from ..plant.media import derive_medium
from .flightlog import FlightLog
from .quat import rot_of_quat

__all__ = ["CLIP", "FUSE_S", "GAIN_MIN", "SurfaceEstimate", "Surface", "fused_depth",
           "estimate_surface", "resolve_surface"]

#: Largest contribution of one DOF of one interval to the cost (in units of its noise, squared).
CLIP = 25.0
#: Window (s) of the depth's fusion with the integrated vertical velocity.
FUSE_S = 1.0
#: Least chi-square gain over one medium throughout for a level to count as the surface.
GAIN_MIN = 100.0
#: Clearance (m) of a log that never meets (leaves) the water above (below) the surface band.
CLEARANCE = 0.25
KINDS = {(0, 1): "body entry", (1, 2): "propeller entry", (2, 1): "propeller exit", (1, 0): "body exit",
         (0, 2): "body and propeller entry", (2, 0): "propeller and body exit"}


@dataclass(frozen=True)
class SurfaceEstimate:
    """The surface level a log's dynamics show.

    Attributes
    ----------
    z : float or None
        NED z of the water surface in the log's frame (m); None if the flight never crosses it.
    se : float or None
        Its standard error (m).
    method : str
        How it was found.
    medium : str
        ``"crossings"``, or ``"air"`` / ``"water"`` for a flight that stays in one medium.
    evidence : dict
        The crossings (time, kind, the level each alone points to), the chi-square gain, the
        contributions to the standard error.
    """

    z: float | None
    se: float | None
    method: str
    medium: str
    evidence: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"z": self.z, "se": self.se, "method": self.method, "medium": self.medium,
                "evidence": self.evidence}


@dataclass(frozen=True)
class Surface:
    """The surface the diagnosis uses.

    Attributes
    ----------
    z : float or None
        NED z of the surface in the log's frame (m); None for a flight in one medium only.
    shift : float
        Subtracted from the log's ``z`` (m).
    source : str
        ``given`` (``--surface-z Z``), ``estimated``, ``log`` (a CSV's ``z = 0``, CONTRACTS),
        ``air_only`` or ``water_only`` (the flight never meets, or never leaves, the water).
    estimate : SurfaceEstimate or None
    notes : tuple of str
    """

    z: float | None
    shift: float
    source: str
    estimate: SurfaceEstimate | None = None
    notes: tuple = ()

    def apply(self, log: FlightLog) -> FlightLog:
        """The log with ``z`` shifted so that ``z = 0`` is the surface (the same log if no shift)."""
        if self.shift == 0.0:
            return log
        y = log.y.copy()
        y[:, 2] -= self.shift
        return replace(log, y=y, meta={**log.meta, "surface": self.to_json()})

    def to_json(self) -> dict:
        e = self.estimate
        method = {"given": "--surface-z", "log": "the CSV's z = 0 (CONTRACTS)"}.get(self.source)
        if method is None:
            method = e.method if self.source == "estimated" else f"no surface crossing found by {e.method}"
        return {"z": self.z, "se": e.se if self.source == "estimated" else None, "source": self.source,
                "shift": self.shift, "method": method, "estimate": None if e is None else e.to_json(),
                "notes": list(self.notes)}


def fused_depth(log: FlightLog, window: float = FUSE_S) -> np.ndarray:
    """The log's depth fused with its integrated vertical velocity ``w_ned = (R v)_z`` (m)."""
    t, y = log.t, log.y
    R = rot_of_quat(euler_to_quat_np(y[:, 3:6]))
    vz = np.einsum("nj,nj->n", R[:, 2, :], y[:, 6:9])
    zint = np.concatenate([[0.0], np.cumsum(0.5 * (vz[1:] + vz[:-1]) * np.diff(t))])
    n = max(1, int(round(window / float(np.median(np.diff(t)))))) | 1
    return zint + uniform_filter1d(y[:, 2] - zint, n, mode="nearest")


class _Cost:
    """The chi-square of the logged velocity increments given a surface level (see the module
    docstring), from the nominal model's increments in each medium computed once."""

    def __init__(self, log: FlightLog, P, zf: np.ndarray, engine: Engine, s0: float = 0.0):
        self.P, self.zf = P, zf
        t, y, cmd = log.t, log.y.copy(), log.cmd
        y[:, 2] -= s0  # the depth enters the model only through the effects' terms
        self.h = np.diff(t)
        pv = np.asarray(P.vector(), dtype=float)
        A = []
        for m in range(3):
            med = np.full(len(t), float(m))
            x = plant_states(y, motor_speeds(cmd[:, :4], self.h, med.astype(int), P), cmd[:, 4])
            a = engine.acc(x[:-1], cmd[:-1], pv, med[:-1]) + engine.acc(x[1:], cmd[:-1], pv, med[:-1])
            A.append(0.5 * a * self.h[:, None])
        self.A = np.array(A)
        self.dnu = np.diff(y[:, 6:12], axis=0)
        self.sig = np.maximum(log.noise_sigma()[6:12] * math.sqrt(2.0), 1e-9)  # z, shifted, is not used
        self.pure = np.array([self._chi2(self.A[m]) for m in range(3)])  # (3, N-1)
        self.k = np.arange(len(self.h))

    def _chi2(self, inc: np.ndarray, rows=None) -> np.ndarray:
        dnu = self.dnu if rows is None else self.dnu[rows]
        return np.minimum(((dnu - inc) / self.sig) ** 2, CLIP).sum(axis=-1)

    def media(self, s: float) -> np.ndarray:
        return derive_medium(self.zf - s, self.P)

    def per_interval(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cost of every interval, the media, and the intervals with a switch inside."""
        d = self.zf - s
        m = derive_medium(d, self.P)
        c = self.pure[m[:-1], self.k]
        sw = np.flatnonzero(m[:-1] != m[1:])
        if len(sw):
            a0, a1 = m[sw], m[sw + 1]
            deep = np.maximum(a0, a1) == 2
            down = a1 > a0
            zd, zh = self.P["z_delta"], self.P["z_hyst"]
            b = np.where(deep, zd, 0.0) - np.where(down, 0.0, zh)
            dd = d[sw + 1] - d[sw]
            alpha = np.clip((b - d[sw]) / np.where(dd != 0, dd, 1.0), 0.0, 1.0)[:, None]
            inc = alpha * self.A[a0, sw] + (1 - alpha) * self.A[a1, sw]
            c = c.copy()
            c[sw] = self._chi2(inc, sw)
        return c, m, sw

    def __call__(self, s: float) -> float:
        return float(self.per_interval(s)[0].sum())

    def coarse(self, levels: np.ndarray) -> np.ndarray:
        """The cost at many levels at once with the memoryless media (no hysteresis, no blend):
        sums of each medium's interval costs over the depths sorted, O(N log N) for any range."""
        z = 0.5 * (self.zf[:-1] + self.zf[1:])
        order = np.argsort(z)
        zs = z[order]
        cum = np.concatenate([np.zeros((3, 1)), np.cumsum(self.pure[:, order], axis=1)], axis=1)
        i0 = np.searchsorted(zs, levels, side="left")  # below: air
        i1 = np.searchsorted(zs, levels + self.P["z_delta"], side="left")  # between: transition
        return cum[0, i0] + (cum[1, i1] - cum[1, i0]) + (cum[2, -1] - cum[2, i1])


def _grid_min(cost, lo: float, hi: float, step: float) -> tuple[float, np.ndarray, np.ndarray]:
    grid = np.arange(lo, hi + 0.5 * step, step)
    values = np.array([cost(s) for s in grid])
    return float(grid[int(np.argmin(values))]), grid, values


#: How far (m) a plausible switching law moves the level the model's law finds (each propeller
#: on its own depth, blended over a blade's radius: about a centimetre): no note within it.
LAW_BIAS = 0.015
#: A stated surface the dynamics put more than REFUSE_OFF (m) away, beyond REFUSE_SE standard
#: errors and the law's bias, is refused: the log's depth reference is wrong.
REFUSE_OFF, REFUSE_SE = 0.05, 5.0


def estimate_surface(log: FlightLog, params: Parameters | None = None, engine: Engine | None = None) -> SurfaceEstimate:
    """The NED z of the water surface in the log's frame, from the dynamics (module docstring).

    Parameters
    ----------
    log : FlightLog
        A validated log.
    params : Parameters, optional
        The nominal model (default Table I).
    engine : Engine, optional

    Returns
    -------
    SurfaceEstimate
    """
    P0 = params or Parameters()
    engine = engine or Engine()
    zf = fused_depth(log)
    # jointly with the switching law: the model's (15), and without its hysteresis band (a real
    # vehicle has none); the law that fits the crossings best gives the level
    fits = [_estimate(log, P, zf, engine) for P in (P0, P0.replace(z_hyst=0.0))]
    best = min(fits, key=lambda e: e.evidence.get("chi2_min", math.inf) if e.z is not None else math.inf)
    if best.z is None:
        return fits[0]
    best.evidence["law"] = "the model's (15)" if best is fits[0] else "(15) without its hysteresis band"
    return best


def _estimate(log: FlightLog, P, zf: np.ndarray, engine: Engine) -> SurfaceEstimate:
    """The level under one switching law (:func:`estimate_surface`)."""
    zd = P["z_delta"]
    cost = _Cost(log, P, zf, engine)
    lo, hi = float(zf.min()) - zd - 0.02, float(zf.max()) + 0.02
    air, water = cost(hi + P["z_hyst"] + 1.0), cost(lo - 1.0)
    levels = np.arange(lo, hi + 0.0005, 0.001)
    s1 = float(levels[int(np.argmin(cost.coarse(levels)))])
    cost = _Cost(log, P, zf, engine, s0=s1)
    s2, _, _ = _grid_min(cost, s1 - 0.03, s1 + 0.03, 0.001)
    s3, grid, values = _grid_min(cost, s2 - 0.002, s2 + 0.002, 0.0001)
    best = float(values.min())
    gain = min(air, water) - best
    method = "dynamics: medium switches (15) fitted to the logged velocity increments, depth fused with w"
    if gain < GAIN_MIN:
        medium = "air" if air <= water else "water"
        return SurfaceEstimate(None, None, method, medium,
                               {"chi2_gain": float(gain), "gain_min": GAIN_MIN, "chi2_air": float(air),
                                "chi2_water": float(water)})
    near = grid[values <= best + 1.0]
    se_fit = max(float(near.max() - near.min()) / 2.0, 0.0001 / 2.0)
    _, m, sw = cost.per_interval(s3)
    events = _events(log, cost, s3, m, sw, grid)
    sig = log.noise_sigma()
    n_w = max(1, int(round(FUSE_S / float(np.median(np.diff(log.t))))))
    h = float(np.median(np.diff(log.t)))
    sd_depth = math.sqrt(sig[2] ** 2 / n_w + float(np.mean(sig[6:9] ** 2)) * h**2 * n_w / 12.0)
    se_depth = sd_depth / math.sqrt(max(len(events), 1))
    alone = np.array([e["z_alone"] for e in events])
    se_scatter = float(alone.std(ddof=1) / math.sqrt(len(alone))) if len(alone) >= 3 else 0.0
    se = math.sqrt(se_fit**2 + max(se_depth, se_scatter) ** 2)
    evidence = {"events": events, "chi2_gain": float(gain), "chi2_min": best, "intervals": int(len(cost.h)),
                "se_fit": se_fit, "se_depth": se_depth, "se_scatter": se_scatter}
    return SurfaceEstimate(s3, se, method, "crossings", evidence)


def _events(log, cost, s, m, sw, grid) -> list[dict]:
    """The crossings at ``s``, grouped within :data:`FUSE_S`, each with the level it alone points to."""
    if not len(sw):
        return []
    groups, cur = [], [int(sw[0])]
    for k in sw[1:]:
        if log.t[k] - log.t[cur[-1]] < FUSE_S:
            cur.append(int(k))
        else:
            groups.append(cur)
            cur = [int(k)]
    groups.append(cur)
    rows = []
    for g in groups:
        mid, half = 0.5 * (log.t[g[0]] + log.t[g[-1]]), 0.5 * (FUSE_S + log.t[g[-1]] - log.t[g[0]])
        rows.append(np.flatnonzero(np.abs(log.t[:-1] - mid) <= half))
    local = np.empty((len(groups), len(grid)))
    for j, v in enumerate(grid):  # one pass over the levels for every crossing
        c = cost.per_interval(v)[0]
        local[:, j] = [c[r].sum() for r in rows]
    out = []
    for i, g in enumerate(groups):
        out.append({"t": float(log.t[g[0]]), "kinds": [KINDS.get((int(m[k]), int(m[k + 1])), "switch") for k in g],
                    "z_alone": float(grid[int(np.argmin(local[i]))])})
    return out


def resolve_surface(log: FlightLog, params: Parameters | None = None, given=None, kind: str = "csv",
                    engine: Engine | None = None) -> Surface:
    """The surface the diagnosis uses (docs/diagnosis.md, "The water surface").

    Parameters
    ----------
    log : FlightLog
        A validated log, in its own frame.
    params : Parameters, optional
    given : float, ``"auto"`` or None
        ``--surface-z``: the NED z of the surface in the log's frame, or ``auto`` to use the
        estimate; None: the estimate for a ULog, the log's own ``z = 0`` for a CSV.
    kind : str
        ``"ulog"`` or ``"csv"``.

    Returns
    -------
    Surface
        Whatever is chosen, the estimate is computed and kept (with a note where it disagrees
        with the surface used beyond 3 standard errors).
    """
    P = params or Parameters()
    est = estimate_surface(log, P, engine)
    notes = []
    if isinstance(given, str) and given != "auto":
        raise ValueError(f"--surface-z must be a number (m, NED z of the surface in the log's frame) or 'auto' "
                         f"but was {given!r}")
    if given is not None and not isinstance(given, str):
        z = float(given)
        if not math.isfinite(z):
            raise ValueError(f"--surface-z must be a finite number of metres but was {given!r}")
        surface = Surface(z, z, "given", est)
    elif given == "auto" or kind == "ulog":
        if est.z is not None:
            surface = Surface(est.z, est.z, "estimated", est)
        else:
            zf = fused_depth(log)
            if est.medium == "air":
                shift = float(zf.max()) + CLEARANCE
                notes.append(f"the flight never meets the water (no surface level explains the log better than air "
                             f"throughout, chi-square gain {est.evidence['chi2_gain']:.3g} < {GAIN_MIN:g}): "
                             f"diagnosed in air only")
            else:
                shift = float(zf.min()) - P["z_delta"] - CLEARANCE
                notes.append(f"the flight never leaves the water (chi-square gain {est.evidence['chi2_gain']:.3g} "
                             f"< {GAIN_MIN:g}): diagnosed in water only")
            surface = Surface(None, shift, f"{est.medium}_only", est)
    else:
        surface = Surface(0.0, 0.0, "log", est)
    if surface.source in ("given", "log"):
        notes += _disagreement(est, surface.z, surface.source, log.source or "log")
    return replace(surface, notes=tuple(notes))


def _disagreement(est: SurfaceEstimate, z: float, source: str = "log", name: str = "log") -> list[str]:
    """Notes where the stated surface ``z`` and the estimate disagree beyond the estimate's own
    uncertainty and the bias a plausible switching law leaves (:data:`LAW_BIAS`); a refusal where
    they disagree by more than :data:`REFUSE_OFF` at high confidence (:data:`REFUSE_SE`)."""
    if est.z is None:
        where = "never meets" if est.medium == "air" else "never leaves"
        return [f"the dynamics show no surface crossing (the flight {where} the water), yet the surface is taken "
                f"at z = {z:.4g} m"]
    off = abs(est.z - z)
    stated = "--surface-z" if source == "given" else "the CSV's z = 0, CONTRACTS' surface"
    if off > REFUSE_OFF and off > REFUSE_SE * est.se + LAW_BIAS:
        raise SurfaceError(f"{name}: refused (surface): the dynamics put the water surface at z = {est.z:.4f} "
                           f"+- {est.se:.4f} m in the log's frame, {off:.3g} m from {stated} at {z:.4g} m: shift z, "
                           f"or diagnose with --surface-z auto (or --surface-z {est.z:.4f})")
    if off > 3.0 * est.se + LAW_BIAS:
        return [f"the dynamics put the surface at z = {est.z:.4f} +- {est.se:.4f} m in the log's frame, not at "
                f"{z:.4f} m: check the depth reference (or use --surface-z auto)"]
    return []
