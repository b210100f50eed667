"""The trim family ``level``: steady translations with zero roll and pitch, tilt free or fixed.

A level trim is a steady translation along one body axis at speed ``V``,
``nu = [V d; 0, 0, 0]`` with ``d = (1, 0, 0)`` (``surge``), ``(0, 1, 0)`` (``sway``) or
``(0, 0, 1)`` (``heave``, down positive), at ``phi = theta = psi = 0`` and zero rates, in one
medium (``water`` by default; ``air`` and ``transition`` too). With the attitude fixed, (5)
leaves the propulsion wrench to balance everything else::

    B_k(beta) u = tau_req(beta, V) = -M(beta) nu_dot(u = 0),    u_i = omega_i |omega_i|    (5), (9)

six equations for four thrust inputs ``u`` (tilt ``fixed``) or for ``u`` and ``beta`` (tilt
``free``). The equations are solved numerically, without the closed forms of :mod:`.stta`:

1. at a tilt, the force rows (X Y Z) are balanced by least squares and the moment rows with
   what the force rows leave free (the yaw pattern): the *unbalanced* wrench ``B_k u -
   tau_req`` is zero iff a level trim exists there (``M^-1`` of it below ``RESIDUAL_TOL``);
2. tilt free: the unbalanced wrench is scanned on ``N_SCAN`` tilts; an interval of zero
   residual is a continuum of level trims (heave; station keeping; air without drag), where
   the tilt with the largest motor margin is taken; a sign change of one of its components is an
   isolated level trim, located by Brent's method (1e-15 rad) and accepted if the whole
   residual vanishes there (surge: the pitch STTA; sway: the roll STTA);
3. the motor speeds are checked against the model's own rhs (``RESIDUAL_TOL``) and against
   the motor limits, ``forward`` (``0 <= omega <= omega_max``, the project's definition of
   feasible) or ``reversible`` (``|omega| <= omega_max``, ESCs that reverse).

Since a pure translation along a body axis has no Munk moment (``M11`` is diagonal) and the
damping is diagonal, level surge needs a surge force without pitch moment: the ``e_x`` pattern
at the pitch STTA. Under water the vehicle is positively buoyant and the thrust of a unit tilted
up (``beta > 0``) points up, so the collective must push down with reversed motors: level surge
exists at the pitch STTA at every speed the motors allow turning both ways, and nowhere with
forward-only motors. Level sway sits at the roll STTA (``beta < 0``, thrust down: forward motors
suffice up to a few cm/s). Level heave is the ``dive`` point of :mod:`.trim` at ``theta = 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from model import functions
from model.dynamics import AIR, MEDIA, TRANSITION, WATER
from model.parameters import NAMES, Parameters

from .stta import ROWS, moment_stta
from .trim import (RESIDUAL_TOL, PointSpec, TrimError, TrimResult, _check_beta, _check_speed,
                   _thrust_coefficient, motor_margin, omega_max)

__all__ = ["MOTIONS", "MOTOR_MODES", "LevelTrim", "LevelSolver", "level_trim", "analyse_level",
           "motor_margin", "SPEED_CAP", "DEFAULT_SPEED"]

#: motion -> body direction of the velocity (phi = theta = psi = 0: also the earth direction)
MOTIONS = {"surge": (1.0, 0.0, 0.0), "sway": (0.0, 1.0, 0.0), "heave": (0.0, 0.0, 1.0)}
#: The STTA channel each motion needs (the moment its force pattern carries).
NEEDS = {"surge": ("pitch", "M"), "sway": ("roll", "K"), "heave": (None, None)}
MOTOR_MODES = ("forward", "reversible")
MEDIUM_CODES = {"air": AIR, "transition": TRANSITION, "water": WATER}
DEFAULT_SPEED = 0.3
#: Speeds searched for a tilt's feasible speed range (m/s); a range reaching it is open.
SPEED_CAP = 10.0
N_SCAN = 361
N_SPEEDS = 201
_NAMES = {"X": "surge force X", "Y": "sway force Y", "Z": "heave force Z", "K": "roll moment K",
          "M": "pitch moment M", "N": "yaw moment N"}


@lru_cache(maxsize=None)
def _parts() -> ca.Function:
    """``prm = [beta, nu_lin (3), depth, medium, p] -> (tau_req (6), B_k (6x4), M (6x6))``."""
    rhs, mass, ceff = (functions.get(n) for n in ("rhs_euler", "mass_matrix", "control_eff"))
    prm = ca.SX.sym("prm", 6 + len(NAMES))
    beta, nu_lin, depth, medium, p = prm[0], prm[1:4], prm[4], prm[5], prm[6:]
    x = ca.vertcat(0, 0, depth, 0, 0, 0, nu_lin, 0, 0, 0)
    u_off = ca.vertcat(ca.DM.zeros(4), beta, ca.DM.zeros(6))
    M = mass(beta, p, medium)
    tau_req = -M @ rhs(x, u_off, p, medium)[6:12]
    B_air, B_water = ceff(beta, p)
    B = ca.if_else(medium > 1.5, B_water, B_air)
    return ca.Function("level_parts", [prm], [tau_req, B, M], ["prm"], ["tau_req", "B", "M"])


@lru_cache(maxsize=None)
def _parts_mapped(n: int) -> ca.Function:
    return _parts().map(n)


def _balance(B: np.ndarray, tau: np.ndarray):
    """``(u, r)``: forces balanced by least squares, moments with the freedom left; ``r = B u - tau``."""
    BF, BM = B[:3], B[3:]
    U, s, Vt = np.linalg.svd(BF)
    tol = 1e-10 * max(s[0], 1e-300)
    rank = int(np.sum(s > tol))
    u = Vt[:rank].T @ ((U[:, :rank].T @ tau[:3]) / s[:rank])
    N = Vt[rank:].T
    if N.shape[1]:
        u = u + N @ (np.linalg.pinv(BM @ N, rcond=1e-10) @ (tau[3:] - BM @ u))
    return u, B @ u - tau


@dataclass
class LevelTrim(TrimResult):
    """A level trim (:class:`TrimResult` with ``point = "level"``) and what it answers.

    Attributes
    ----------
    motion : str
        ``surge``, ``sway`` or ``heave``.
    tilt : str
        ``free`` (solved) or ``fixed`` (given).
    motors : str
        ``forward`` or ``reversible``: the motor limits feasibility is judged by.
    tilts : list of [float, float]
        Tilt free: the tilt intervals (rad) with a feasible level trim at this speed (an isolated
        tilt as ``[b, b]``).
    speed_range : list of [float, float]
        The speeds (m/s) with a feasible level trim at this tilt; an end at ``+-SPEED_CAP`` is open.
    wrench : ndarray (6) or None
        The propulsion wrench ``B_k u`` at the trim, X Y Z K M N (N, N m).
    unbalanced : ndarray (6) or None
        Where no level trim exists: ``tau_req - B_k u`` with the forces balanced as far as they
        can be: the wrench still needed, that no thrust pattern gives at this tilt.
    """

    motion: str = "surge"
    tilt: str = "free"
    motors: str = "forward"
    tilts: list = field(default_factory=list)
    speed_range: list = field(default_factory=list)
    wrench: np.ndarray | None = None
    unbalanced: np.ndarray | None = None

    def to_json(self) -> dict:
        """The trim keys of CONTRACTS and ``motion, tilt, motors, tilts, speed_range, speed_cap,
        wrench`` (and ``unbalanced`` where no level trim exists)."""
        out = super().to_json()
        out.update({"motion": self.motion, "tilt": self.tilt, "motors": self.motors,
                    "tilts": [[float(a), float(b)] for a, b in self.tilts],
                    "speed_range": [[float(a), float(b)] for a, b in self.speed_range],
                    "speed_cap": SPEED_CAP,
                    "wrench": None if self.wrench is None else dict(zip(ROWS, map(float, self.wrench)))})
        if self.unbalanced is not None:
            out["unbalanced"] = dict(zip(ROWS, map(float, self.unbalanced)))
        return out


class LevelSolver:
    """Level trims of one parameter set (the CasADi Functions are built once per process).

    Parameters
    ----------
    params : Parameters, optional
        Default: nominal.
    """

    def __init__(self, params: Parameters | None = None):
        self.params = params or Parameters()
        self.p = np.asarray(self.params.vector(), dtype=float)

    # ---------------------------------------------------------------- requests
    @staticmethod
    def request(motion, speed, beta, medium, motors):
        """Validate; returns ``(motion, speed, beta or None, medium code, motors)``.

        Raises
        ------
        TrimError
            Unknown motion, medium or motor mode; a speed or tilt that is not a finite number.
        """
        if motion not in MOTIONS:
            raise TrimError(f"unknown level motion {motion!r}; known: {', '.join(MOTIONS)}")
        if medium not in MEDIUM_CODES:
            raise TrimError(f"unknown medium {medium!r}; known: {', '.join(MEDIUM_CODES)}")
        if motors not in MOTOR_MODES:
            raise TrimError(f"unknown motor mode {motors!r}; known: {', '.join(MOTOR_MODES)}")
        speed = _check_speed(DEFAULT_SPEED if speed is None else speed)
        beta = None if beta is None else _check_beta(beta)
        return motion, speed, beta, MEDIUM_CODES[medium], motors

    def _prm(self, motion, speed, beta, medium):
        depth = PointSpec("level", medium, None, 0.0, 0.0, "").depth(self.params)
        v = speed * np.asarray(MOTIONS[motion])
        return np.concatenate([[beta], v, [depth, medium], self.p])

    def evaluate(self, motion, speeds, betas, medium):
        """Balance at every ``(speed, beta)`` column; returns ``(u, r, r_acc, B)`` as arrays
        ``(n, 4), (n, 6), (n, 6), (n, 6, 4)``."""
        speeds, betas = np.broadcast_arrays(np.atleast_1d(speeds).astype(float), np.atleast_1d(betas).astype(float))
        n = len(betas)
        P = np.column_stack([self._prm(motion, v, b, medium) for v, b in zip(speeds, betas)])
        tau, B, M = (np.array(a) for a in _parts_mapped(n)(P))
        tau, B, M = tau.T, B.reshape(6, n, 4).transpose(1, 0, 2), M.reshape(6, n, 6).transpose(1, 0, 2)
        u, r, racc = np.zeros((n, 4)), np.zeros((n, 6)), np.zeros((n, 6))
        for k in range(n):
            u[k], r[k] = _balance(B[k], tau[k])
            racc[k] = np.linalg.solve(M[k], r[k])
        return u, r, racc, B

    def margins(self, motion, speeds, betas, medium, modes=MOTOR_MODES):
        """:meth:`evaluate`, whether a level trim exists at each column (``max |M^-1 r| <
        RESIDUAL_TOL``) and its motor margin for each motor mode of ``modes`` (-inf where none
        exists); returns ``(u, r, r_acc, exists, {mode: margin})``."""
        u, r, racc, _ = self.evaluate(motion, speeds, betas, medium)
        exists = np.max(np.abs(racc), axis=1) < RESIDUAL_TOL
        umax = omega_max(medium) ** 2
        margin = {m: np.array([motor_margin(x, umax, m) if e else -np.inf for x, e in zip(u, exists)])
                  for m in modes}
        return u, r, racc, exists, margin

    # ---------------------------------------------------------------- solving
    def solve(self, motion: str = "surge", speed: float | None = None, beta: float | None = None,
              medium: str = "water", motors: str = "forward", ranges: bool = True) -> LevelTrim:
        """The level trim of ``motion`` at ``speed``, tilt ``beta`` (None: free).

        Parameters
        ----------
        motion : {"surge", "sway", "heave"}
        speed : float, optional
            m/s along the body axis (heave: down positive); default :data:`DEFAULT_SPEED`.
        beta : float, optional
            A fixed tilt (rad); None lets the tilt be solved.
        medium : {"water", "air", "transition"}
        motors : {"forward", "reversible"}
        ranges : bool
            Also the feasible tilts (free tilt) and the feasible speed range at the tilt.

        Returns
        -------
        LevelTrim
            ``exists`` false (with the ``reason`` and the ``unbalanced`` wrench) where no level
            trim exists; ``feasible`` false (with the motors named) where it needs more than the
            motors give.

        Raises
        ------
        TrimError
            For a malformed request (see :meth:`request`).
        """
        motion, speed, beta, med, motors = self.request(motion, speed, beta, medium, motors)
        tilt = "free" if beta is None else "fixed"
        if med == TRANSITION and motion == "heave" and speed != 0.0:
            return self._none(motion, speed, 0.0 if beta is None else beta, med, motors, tilt,
                              "a steady heave leaves the surface band 0 <= z < z_delta: there is no level heave "
                              "at the surface (use medium water or air)")
        tilts: list = []
        if beta is None:
            beta, tilts = self._free_tilt(motion, speed, med, motors)
            if beta is None:
                return self._none(motion, speed, 0.0, med, motors, tilt, self._nowhere(motion, speed, med))
        res = self._at(motion, speed, beta, med, motors, tilt)
        res.tilts = tilts
        if ranges and res.exists:
            res.speed_range = self.speed_range(motion, beta, medium, motors)
        return res

    def _none(self, motion, speed, beta, med, motors, tilt, reason) -> LevelTrim:
        return LevelTrim("level", med, float(beta), speed, exists=False, feasible=False, reason=reason,
                         motion=motion, tilt=tilt, motors=motors)

    def _at(self, motion, speed, beta, med, motors, tilt) -> LevelTrim:
        u, r, racc, B = (a[0] for a in self.evaluate(motion, speed, beta, med))
        if np.max(np.abs(racc)) >= RESIDUAL_TOL:
            return LevelTrim("level", med, float(beta), speed, exists=False, feasible=False,
                             reason=self._unbalanced_reason(motion, speed, beta, med, -r), motion=motion,
                             tilt=tilt, motors=motors, unbalanced=-r)
        omega = np.sign(u) * np.sqrt(np.abs(u))
        x = np.concatenate([[0.0, 0.0, self._prm(motion, speed, beta, med)[4], 0.0, 0.0, 0.0],
                            speed * np.asarray(MOTIONS[motion]), [0.0, 0.0, 0.0]])
        inputs = np.concatenate([omega, [beta], np.zeros(6)])
        nu_dot = np.array(functions.get("rhs_euler")(x, inputs, self.p, med)).ravel()[6:12]
        wmax = omega_max(med)
        umax = wmax * wmax
        margin = motor_margin(u, umax, motors)
        reason = "" if margin >= 0 else self._limit_reason(omega, u, umax, wmax, med, motors)
        K_T = _thrust_coefficient(med, self.params)
        residual = float(np.max(np.abs(nu_dot)))
        exists = residual < RESIDUAL_TOL
        if not exists:
            reason = f"the model's rhs is not at rest at the balanced thrusts (max |nu_dot| = {residual:.3g})"
        return LevelTrim("level", med, float(beta), speed, exists=exists, feasible=exists and margin >= 0,
                         reason=reason, omega=omega, state=x, inputs=inputs, thrust=K_T * u, margin=margin,
                         residual=residual, n_roots=1, unknowns=np.concatenate([K_T * u, [0.0, 0.0]]),
                         motion=motion, tilt=tilt, motors=motors, wrench=B @ u)

    def _limit_reason(self, omega, u, umax, wmax, med, motors) -> str:
        name = "omega_max_water" if med == WATER else "omega_max_air"
        rev = [i + 1 for i in range(4) if u[i] < 0]
        over = [i + 1 for i in range(4) if abs(u[i]) > umax]
        parts = []
        if motors == "forward" and rev:
            parts.append(f"motor(s) {', '.join(map(str, rev))} would have to turn in reverse (omega = "
                         + ", ".join(f"{omega[i - 1]:.1f}" for i in rev) + " rad/s)")
        if over:
            parts.append(f"motor(s) {', '.join(map(str, over))} would exceed {name} = {wmax:g} rad/s (omega = "
                         + ", ".join(f"{omega[i - 1]:.1f}" for i in over) + " rad/s)")
        text = "; ".join(parts)
        if motors == "forward" and rev and not over:
            text += "; within the limits with reversible motors (--motors reversible)"
        return text

    def _unbalanced_reason(self, motion, speed, beta, med, need) -> str:
        r = need
        big = [i for i in range(6) if abs(r[i]) > 1e-12 * (1 + np.max(np.abs(r)))]
        what = ", ".join(f"{_NAMES[ROWS[i]]} {r[i]:+.4g} {'N' if i < 3 else 'N m'}" for i in big)
        forces = [i for i in big if i < 3]
        text = f"no level {motion} at beta = {beta:.6g} rad and {speed:g} m/s: "
        if forces:
            text += f"the thrust cannot balance the forces here (still needed: {what})"
            if abs(beta) < 1e-9:
                text += "; at beta = 0 it has no vertical component"
            elif abs(abs(beta) - math.pi / 2) < 1e-9:
                text += "; at beta = +-pi/2 it has no horizontal component"
        else:
            text += f"with the forces balanced, a {what} is still needed that no motor pattern gives at this tilt"
        ch, row = NEEDS[motion]
        if ch is not None and not forces:
            beta_ch, closed = moment_stta("water" if med == WATER else "air", ch, self.params)
            text += (f"; level {motion} needs the {ch} STTA beta = {beta_ch:.10g} rad ({closed}); "
                     "leave --beta out to let the tilt be solved, or see --point cruise for a pitched trim")
        return text

    def _nowhere(self, motion, speed, med) -> str:
        return (f"no level {motion} at {speed:g} m/s in {MEDIA[med]} at any tilt in [-pi/2, pi/2]: "
                "the thrust cannot balance the forces and moments with zero roll and pitch")

    def _free_tilt(self, motion, speed, med, motors):
        """``(beta, feasible tilt intervals)``; beta None where no level trim exists at any tilt."""
        grid = np.linspace(-math.pi / 2, math.pi / 2, N_SCAN)
        _, r, racc, exact, margin = self.margins(motion, speed, grid, med, (motors,))
        margin = margin[motors]
        umax = omega_max(med) ** 2

        def m_at(b):
            uu, _, ra, _ = self.evaluate(motion, speed, b, med)
            return motor_margin(uu[0], umax, motors) if np.max(np.abs(ra[0])) < RESIDUAL_TOL else -np.inf

        cands, tilts = [], []
        # isolated roots: a component of the unbalanced wrench changes sign (above round-off)
        big = np.abs(racc) > 1e-3 * RESIDUAL_TOL
        for j in range(6):
            for k in np.nonzero((r[:-1, j] * r[1:, j] < 0) & big[:-1, j] & big[1:, j])[0]:
                def rj(b, j=j):
                    return float(self.evaluate(motion, speed, b, med)[1][0, j])
                b = brentq(rj, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15)
                mb = m_at(b)
                if mb > -np.inf:
                    cands.append((mb, b))
                    if mb >= 0:
                        tilts.append([b, b])
        # continua: runs of exact grid points
        k = 0
        while k < N_SCAN:
            if not exact[k]:
                k += 1
                continue
            j = k
            while j + 1 < N_SCAN and exact[j + 1]:
                j += 1
            i = k + int(np.argmax(margin[k:j + 1]))
            lo, hi = grid[max(i - 1, k)], grid[min(i + 1, j)]
            best = grid[i]
            if hi > lo:
                opt = minimize_scalar(lambda b: -m_at(b), bounds=(lo, hi), method="bounded",
                                      options={"xatol": 1e-10})
                if opt.success and -opt.fun > margin[i]:
                    best = float(opt.x)
            cands.append((m_at(best), best))
            tilts.extend(_feasible_runs(grid[k:j + 1], margin[k:j + 1], m_at))
            k = j + 1
        if not cands:
            return None, []
        return max(cands)[1], sorted(tilts)

    def speed_range(self, motion: str, beta: float, medium: str = "water", motors: str = "forward",
                    cap: float = SPEED_CAP) -> list:
        """Speed intervals (m/s) in ``[-cap, cap]`` with a feasible level trim at tilt ``beta``.

        Ends are located by Brent's method on the motor margin (1e-10 m/s), or are the ends of
        existence on the speed grid (``N_SPEEDS`` points); an end at ``+-cap`` is open.
        """
        med = MEDIUM_CODES[medium]
        if med == TRANSITION and motion == "heave":
            speeds = np.array([0.0])
        else:
            speeds = np.linspace(-cap, cap, N_SPEEDS)
        umax = omega_max(med) ** 2

        def m_at(v):
            uu, _, ra, _ = self.evaluate(motion, v, beta, med)
            return motor_margin(uu[0], umax, motors) if np.max(np.abs(ra[0])) < RESIDUAL_TOL else -np.inf

        margin = self.margins(motion, speeds, np.full(len(speeds), beta), med, (motors,))[4][motors]
        return _feasible_runs(speeds, margin, m_at)


def _feasible_runs(xs, margin, m_at) -> list:
    """Intervals of ``xs`` with ``margin >= 0``, ends refined by Brent on ``m_at`` where the margin
    crosses zero between finite neighbours."""
    out, start = [], None
    for k in range(len(xs)):
        ok = margin[k] >= 0
        if ok and start is None:
            start = xs[k] if k == 0 or not np.isfinite(margin[k - 1]) else \
                brentq(m_at, xs[k - 1], xs[k], xtol=1e-12, rtol=1e-15)
        if not ok and start is not None:
            end = xs[k - 1] if not np.isfinite(margin[k]) else brentq(m_at, xs[k - 1], xs[k], xtol=1e-12, rtol=1e-15)
            out.append([float(start), float(end)])
            start = None
    if start is not None:
        out.append([float(start), float(xs[-1])])
    return out


def level_trim(motion: str = "surge", speed: float | None = None, beta: float | None = None,
               medium: str = "water", motors: str = "forward", params: Parameters | None = None) -> LevelTrim:
    """One level trim (see :meth:`LevelSolver.solve`)."""
    return LevelSolver(params).solve(motion, speed, beta, medium, motors)


def analyse_level(motion: str = "surge", speed: float | None = None, beta: float | None = None,
                  medium: str = "water", motors: str = "forward", params: Parameters | None = None,
                  details: bool = True):
    """A level trim, linearised and classified: an :class:`~analysis.linear.stability.OperatingPoint`."""
    from .stability import build_points

    params = params or Parameters()
    return build_points([level_trim(motion, speed, beta, medium, motors, params)], params, details)[0]

