"""Where the level motions exist, are feasible and are stable: maps over tilt and speed.

For each medium and motion (:mod:`.level`):

* :func:`level_grid`: the level trim at every ``(beta, V)`` of a grid, whether it exists, its
  motor margin with forward-only and with reversible motors, and its least-stable reduced
  eigenvalue (the trim is the same for both motor modes; only its feasibility differs);
* :func:`level_line`: the same along the speed at a tilt solved free (the STTA of surge and sway,
  which a grid never hits exactly), the feasible speed ranges located by Brent's method and the
  critical speeds where the least-stable eigenvalue crosses zero (Brent's method, 1e-10 m/s);
* :func:`near_stta`: the pitched surge trim (``cruise`` of :mod:`.trim`) continued in beta away
  from the level trim at the pitch STTA, whose pitch is zero only there: how far from level the
  vehicle surges at a tilt near the STTA.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from model.parameters import Parameters

from .level import MEDIUM_CODES, MOTIONS, LevelSolver, motor_margin
from .linearise import linearise_many
from .modes import _KEEP, TOL
from .trim import RESIDUAL_TOL, Trimmer, TrimResult, omega_max

__all__ = ["LevelGrid", "LevelLine", "level_grid", "level_line", "near_stta", "least_stable_of"]


def least_stable_of(trims, params) -> np.ndarray:
    """Largest real part of the reduced eigenvalues of each existing trim (one mapped Jacobian)."""
    lins = linearise_many(trims, params)
    if not lins:
        return np.array([])
    A = np.stack([lin.A[np.ix_(_KEEP, _KEEP)] for lin in lins])
    return np.max(np.linalg.eigvals(A).real, axis=1)


def _trim_of(solver: LevelSolver, motion, v, b, med, u) -> TrimResult:
    omega = np.sign(u) * np.sqrt(np.abs(u))
    depth = solver._prm(motion, v, b, med)[4]
    d = np.asarray(MOTIONS[motion], dtype=float)
    x = np.concatenate([[0, 0, depth, 0, 0, 0], v * d, [0, 0, 0]])
    return TrimResult("level", med, float(b), float(v), True, True, state=x,
                      inputs=np.concatenate([omega, [b], np.zeros(6)]))


def _map(solver: LevelSolver, motion, speeds, betas, med, params):
    """``(exists, margin_forward, margin_reversible, least_stable)`` at every ``(speed, beta)``
    column (margins -inf, least_stable NaN where no level trim exists)."""
    u, _, _, exists, margin = solver.margins(motion, speeds, betas, med)
    ls = np.full(len(u), np.nan)
    idx = np.nonzero(exists)[0]
    if len(idx):
        ls[idx] = least_stable_of([_trim_of(solver, motion, speeds[k], betas[k], med, u[k]) for k in idx], params)
    return exists, margin["forward"], margin["reversible"], ls


@dataclass
class LevelGrid:
    """Level trims of one motion and medium on a ``(speed, beta)`` grid (rows speeds).

    Attributes
    ----------
    medium, motion : str
    betas, speeds : ndarray
    exists : ndarray of bool
    margin_forward, margin_reversible : ndarray
        Motor margins (>= 0: feasible); -inf where no level trim exists.
    least_stable : ndarray
        1/s; NaN where no level trim exists.
    """

    medium: str
    motion: str
    betas: np.ndarray
    speeds: np.ndarray
    exists: np.ndarray
    margin_forward: np.ndarray
    margin_reversible: np.ndarray
    least_stable: np.ndarray

    def category(self) -> np.ndarray:
        """0 no level trim, 1 beyond the motors either way, 2 reversible motors only, 3 forward motors."""
        c = np.where(self.exists, 1, 0)
        c = np.where(self.exists & (self.margin_reversible >= 0), 2, c)
        return np.where(self.exists & (self.margin_forward >= 0), 3, c)


def level_grid(medium: str, motion: str, betas, speeds, params: Parameters | None = None) -> LevelGrid:
    """The level trims on the grid ``speeds x betas`` (see the module notes)."""
    params = params or Parameters()
    solver = LevelSolver(params)
    med = MEDIUM_CODES[medium]
    betas, speeds = np.asarray(betas, float), np.asarray(speeds, float)
    V, Bt = np.meshgrid(speeds, betas, indexing="ij")
    exists, mf, mr, ls = _map(solver, motion, V.ravel(), Bt.ravel(), med, params)
    shape = V.shape
    return LevelGrid(medium, motion, betas, speeds, exists.reshape(shape), mf.reshape(shape), mr.reshape(shape),
                     ls.reshape(shape))


@dataclass
class LevelLine:
    """Level trims of one motion along the speed at the tilt solved free.

    Attributes
    ----------
    medium, motion : str
    beta : float
        The tilt (rad): the STTA for surge and sway under water; for a continuum (heave, air) the
        tilt solved at ``reference_speed``.
    speeds : ndarray
    margin_forward, margin_reversible, least_stable : ndarray
    ranges : dict
        ``{"forward": [[lo, hi], ...], "reversible": [...]}`` feasible speeds (m/s).
    critical : list of (float, str)
        Speeds where the least-stable eigenvalue crosses zero among existing trims, and which
        side is unstable.
    """

    medium: str
    motion: str
    beta: float
    speeds: np.ndarray
    margin_forward: np.ndarray
    margin_reversible: np.ndarray
    least_stable: np.ndarray
    ranges: dict = field(default_factory=dict)
    critical: list = field(default_factory=list)

    def stable_ranges(self, motors: str) -> list:
        """Feasible speed intervals where the trim is also stable (ends at critical speeds)."""
        out = []
        for lo, hi in self.ranges[motors]:
            cuts = [lo] + [v for v, _ in self.critical if lo < v < hi] + [hi]
            for a, b in zip(cuts[:-1], cuts[1:]):
                m = 0.5 * (a + b)
                if np.interp(m, self.speeds, self.least_stable) < -TOL:
                    out.append([a, b])
        return out

    def to_json(self) -> dict:
        """JSON-ready summary (no grids)."""
        return {"medium": self.medium, "motion": self.motion, "beta": self.beta, "beta_deg": math.degrees(self.beta),
                "speed_range": self.ranges, "critical_speeds": [{"speed": v, "unstable": w} for v, w in self.critical],
                "stable_range": {m: self.stable_ranges(m) for m in self.ranges}}


def level_line(medium: str, motion: str, speeds, params: Parameters | None = None,
               reference_speed: float = 0.3, beta: float | None = None) -> LevelLine:
    """Level trims of ``motion`` along ``speeds`` at the tilt solved free at ``reference_speed``
    (or at ``beta``), with the feasible speed ranges and the critical speeds."""
    params = params or Parameters()
    solver = LevelSolver(params)
    med = MEDIUM_CODES[medium]
    if beta is None:
        beta = solver.solve(motion, reference_speed, None, medium, "reversible", ranges=False).beta
    speeds = np.asarray(speeds, float)
    _, mf, mr, ls = _map(solver, motion, speeds, np.full(len(speeds), beta), med, params)

    def least(v):
        uu, _, ra, _ = solver.evaluate(motion, v, beta, med)
        if np.max(np.abs(ra[0])) >= RESIDUAL_TOL:
            return math.nan
        return float(least_stable_of([_trim_of(solver, motion, v, beta, med, uu[0])], params)[0])

    crit = []
    for k in range(len(speeds) - 1):
        a, b = ls[k], ls[k + 1]
        if np.isfinite(a) and np.isfinite(b) and (a > TOL) != (b > TOL) and max(abs(a), abs(b)) > TOL:
            v = brentq(least, speeds[k], speeds[k + 1], xtol=1e-10)
            crit.append((float(v), "above" if b > a else "below"))
    ranges = {m: solver.speed_range(motion, beta, medium, m, cap=float(np.max(np.abs(speeds))))
              for m in ("forward", "reversible")}
    return LevelLine(medium, motion, float(beta), speeds, mf, mr, ls, ranges, crit)


def near_stta(speeds=(0.1, 0.3, 1.0), half_width: float = math.radians(8.0), step: float = math.radians(0.25),
              params: Parameters | None = None) -> dict:
    """The pitched surge trims (``cruise``) continued in beta from the level trim at the pitch STTA.

    Returns
    -------
    dict
        ``{speed: (betas, thetas, margin_reversible)}`` (rad, rad, motor margin with reversible
        motors); the pitch is zero at the STTA and grows away from it.
    """
    params = params or Parameters()
    solver, trimmer = LevelSolver(params), Trimmer(params)
    out = {}
    for v in speeds:
        lvl = solver.solve("surge", v, None, "water", "reversible", ranges=False)
        b0 = lvl.beta
        umax = omega_max(2) ** 2
        pts = {b0: (0.0, motor_margin(lvl.omega * np.abs(lvl.omega), umax, "reversible"))}
        for sgn in (-1, 1):
            z = lvl.unknowns
            for k in range(1, int(half_width / step) + 1):
                b = b0 + sgn * k * step
                if abs(b) > math.pi / 2:
                    break
                r = trimmer.continue_from("cruise", b, v, z)
                if r is None or abs(r.unknowns[5] - z[5]) > 0.2:
                    break
                z = r.unknowns
                pts[b] = (float(r.state[4]), motor_margin(r.omega * np.abs(r.omega), umax, "reversible"))
        bs = np.array(sorted(pts))
        out[v] = (bs, np.array([pts[b][0] for b in bs]), np.array([pts[b][1] for b in bs]))
    return out
