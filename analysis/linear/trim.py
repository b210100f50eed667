"""Trim points of the Euler-form model: hover, surface, station, dive and cruise.

Every trim of this module is a steady motion with zero body rates, zero yaw (``psi = 0``) and a
velocity fixed in the earth frame, ``v_e = speed * direction``:

==========  ============  ==================  ==========================================
point       medium        ``v_e``             what
==========  ============  ==================  ==========================================
``hover``   air           0                   hover at 1 m height (``z = -1``)
``surface`` transition    0                   station keeping with the body wet and the
                                              propellers in air (``z = z_delta / 2``)
``station`` water         0                   station keeping at 1 m depth
``dive``    water         ``(0, 0, V)``       steady vertical descent (V < 0: ascent)
``cruise``  water         ``(V, 0, 0)``       steady level forward motion heading north
==========  ============  ==================  ==========================================

Unknowns, all points: the four signed thrusts ``f_i = K_T omega_i |omega_i|`` (N; ``K_T`` of the
medium the propellers are in) and the attitude ``(phi, theta)``; the body velocity follows from
the attitude, ``nu = [R(phi, theta, 0)^T v_e; 0, 0, 0]``. Equations: the six body accelerations
of the rhs vanish, ``nu_dot = 0``. The system is square (6 x 6) and linear in ``f``.

Solving: the equations are linear in ``f`` for a given attitude, and at ``phi = 0`` the lateral
ones hold for any ``f`` in the span of the longitudinal motor patterns. The longitudinal rows
(X, Z, M) then reduce to one compatibility condition ``h(theta) = n^T nu_dot(f = 0, theta) = 0``,
``n`` the left null vector of the longitudinal thrust matrix. ``h`` is scanned over
``theta in [-pi/2, pi/2]``, every sign change gives a root, and each root is polished by the
CasADi ``rootfinder`` (Newton, exact Jacobian) on the full 6 x 6 system with ``phi`` free. All
CasADi Functions are built once per process and reused; see :class:`Trimmer`.

A trim is *feasible* if it exists (a root with ``|theta| < pi/2``) and every motor speed lies in
``[0, omega_max]`` of the propellers' medium (``LIMITS``): reversed motors are infeasible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from model import functions
from model.dynamics import AIR, MEDIA, TRANSITION, WATER
from model.frames import rot_zyx
from model.actuation import E_PHI, E_PSI, E_THETA, E_X, E_Y, E_Z
from model.parameters import LIMITS, NAMES, Parameters
from model.system import STATES_EULER

__all__ = [
    "POINTS",
    "PointSpec",
    "TrimError",
    "TrimResult",
    "Trimmer",
    "trim",
    "omega_max",
    "motor_margin",
    "CHANNEL_PATTERNS",
]

#: Resolution of the pitch scan (points over [-pi/2, pi/2]).
N_SCAN = 181
#: A root is accepted if max |nu_dot| is below this (m/s^2, rad/s^2).
RESIDUAL_TOL = 1e-9
_NP = len(NAMES)
_IDX = {n: i for i, n in enumerate(NAMES)}
_LONG_ROWS = [0, 2, 4]  # u_dot, w_dot, q_dot in nu_dot
#: Each body channel (row of the generalised force and of B_k) and the motor pattern that drives
#: it; :data:`.stta.PATTERNS` and :data:`.controllability.CHANNEL_PATTERNS` (here, below both).
CHANNEL_PATTERNS = {"X": E_X, "Y": E_Y, "Z": E_Z, "K": E_PHI, "M": E_THETA, "N": E_PSI}


class TrimError(ValueError):
    """A trim request is malformed (unknown point, beta out of range, bad speed)."""


@dataclass(frozen=True)
class PointSpec:
    """What a trim point fixes.

    Attributes
    ----------
    name : str
    medium : int
        0 air, 1 transition, 2 water.
    direction : tuple of 3 float or None
        Earth-frame (NED) direction of the velocity; None for station keeping.
    default_beta : float
        Tilt used when none is given (rad).
    default_speed : float
        Speed used when none is given (m/s); 0 for station keeping.
    description : str
    """

    name: str
    medium: int
    direction: tuple[float, float, float] | None
    default_beta: float
    default_speed: float
    description: str

    def depth(self, params: Parameters) -> float:
        """Depth ``z`` of the body origin at the trim (m, down positive)."""
        if self.medium == AIR:
            return -1.0
        if self.medium == TRANSITION:
            return 0.5 * params["z_delta"]
        return 1.0

    @property
    def moving(self) -> bool:
        """Whether the point has a speed."""
        return self.direction is not None


POINTS: dict[str, PointSpec] = {
    "hover": PointSpec("hover", AIR, None, math.pi / 2, 0.0, "hover in air, 1 m above the surface"),
    "surface": PointSpec("surface", TRANSITION, None, -math.pi / 4, 0.0,
                         "station keeping at the surface: body wet, propellers in air"),
    "station": PointSpec("station", WATER, None, -math.pi / 4, 0.0, "underwater station keeping"),
    "dive": PointSpec("dive", WATER, (0.0, 0.0, 1.0), -math.pi / 4, 0.5,
                      "steady vertical descent in water (negative speed: ascent)"),
    "cruise": PointSpec("cruise", WATER, (1.0, 0.0, 0.0), 0.2, 0.3,
                        "steady level forward motion in water, heading north"),
}


def omega_max(medium: int) -> float:
    """Motor speed limit (rad/s) of the medium the propellers are in (air in transition)."""
    return LIMITS["omega_max_water"] if medium == WATER else LIMITS["omega_max_air"]


def _thrust_coefficient(medium: int, params) -> float:
    return params["K_1T"] if medium == WATER else params["K_0T"]


def motor_margin(u: np.ndarray, umax: float, motors: str) -> float:
    """``min_i min(u_i, umax - u_i) / umax`` (forward) or ``min_i (umax - |u_i|) / umax`` (reversible),
    ``u_i = omega_i |omega_i|``: >= 0 iff the motor speeds are within the limits."""
    if motors == "forward":
        return float(np.min(np.minimum(u, umax - u)) / umax)
    return float(np.min(umax - np.abs(u)) / umax)


@dataclass
class TrimResult:
    """One trim point.

    Attributes
    ----------
    point : str
    medium : int
    beta, speed : float
    exists : bool
        A root of the trim equations was found (|theta| < pi/2).
    feasible : bool
        It exists and every motor speed is in ``[0, omega_max]``.
    reason : str
        Why it is infeasible ('' if feasible).
    omega : ndarray (4) or None
        Signed motor speeds (rad/s).
    state : ndarray (12) or None
        ``x y z phi theta psi u v w p q r``.
    inputs : ndarray (11) or None
        ``omega1..4, beta, tau_ext1..6`` (the input vector of the rhs).
    thrust : ndarray (4) or None
        Signed thrusts ``K_T omega |omega|`` (N).
    margin : float
        ``min_i min(u_i, omega_max^2 - u_i) / omega_max^2`` with ``u_i = omega_i |omega_i|``
        (proportional to the thrust, so smooth where a motor stops): >= 0 iff the speeds are
        within limits; -inf where no trim exists.
    residual : float
        ``max |nu_dot|`` of the model's rhs at the solution (the motor speeds as reported).
    n_roots : int
        Number of distinct trims found at this beta (one is reported).
    """

    point: str
    medium: int
    beta: float
    speed: float
    exists: bool
    feasible: bool
    reason: str = ""
    omega: np.ndarray | None = None
    state: np.ndarray | None = None
    inputs: np.ndarray | None = None
    thrust: np.ndarray | None = None
    margin: float = -math.inf
    residual: float = math.inf
    n_roots: int = 0
    unknowns: np.ndarray | None = field(default=None, repr=False)

    @property
    def medium_name(self) -> str:
        """``air``, ``transition`` or ``water``."""
        return MEDIA[self.medium]

    def to_json(self) -> dict:
        """The trim keys of CONTRACTS (without the linearisation's ``eigenvalues``, ``stable``)."""
        out = {
            "point": self.point,
            "medium": self.medium_name,
            "beta": self.beta,
            "speed": self.speed,
            "omega": None if self.omega is None else [float(w) for w in self.omega],
            "state": None if self.state is None else {n: float(v) for n, v in zip(STATES_EULER, self.state)},
            "feasible": bool(self.feasible),
        }
        if not self.feasible:
            out["reason"] = self.reason
        out["margin"] = float(self.margin) if math.isfinite(self.margin) else None
        return out


_THETAS = np.linspace(-math.pi / 2, math.pi / 2, N_SCAN)

# --------------------------------------------------------------------------------------------
# CasADi Functions, built once per process
# --------------------------------------------------------------------------------------------

@lru_cache(maxsize=None)
def _functions():
    """The trim Functions, all symbolic in the parameters, built once.

    ``prm = [beta, v_e (3), depth, medium, p]``; ``z = [f1..f4, phi, theta]``.

    * ``G(z, prm) -> nu_dot``: the trim residual;
    * ``rf(z0, prm) -> z``: its Newton rootfinder (exact Jacobian);
    * ``assemble(z, prm) -> (x, u, nu_dot)``: state, input and the model's own ``nu_dot``;
    * ``H(prm) -> (h, r0)``: the longitudinal compatibility at ``phi = 0`` and ``nu_dot`` with the
      motors off, on the pitch grid ``_THETAS`` (1 x N_SCAN and 6 x N_SCAN);
    * ``H1(theta, prm)``: the same at one pitch;
    * ``JF(prm) -> (Jf, rank_measure)``: the thrust Jacobian ``d nu_dot / d f`` (6 x 4, constant
      in ``f``) and the sine of the angle between the two longitudinal motor patterns' effects.
    """
    rhs = functions.get("rhs_euler")
    mass = functions.get("mass_matrix")
    ceff = functions.get("control_eff")
    z = ca.SX.sym("z", 6)
    prm = ca.SX.sym("prm", 6 + _NP)
    beta, v_e, depth, medium, p = prm[0], prm[1:4], prm[4], prm[5], prm[6:]
    wet_props = medium > 1.5
    K_T = ca.if_else(wet_props, p[_IDX["K_1T"]], p[_IDX["K_0T"]])
    f, phi, theta = z[0:4], z[4], z[5]
    u_sq = f / K_T  # omega |omega|
    omega = ca.sign(u_sq) * ca.sqrt(ca.fabs(u_sq))

    def state(phi_, theta_):
        nu_lin = rot_zyx(phi_, theta_, 0).T @ v_e
        return ca.vertcat(0, 0, depth, phi_, theta_, 0, nu_lin, 0, 0, 0)

    # The rhs is affine in omega|omega| (tau_k = B_k(beta) omega|omega|, (9)): evaluate it with
    # the motors off and add M^-1 B_k u_sq, so that no sqrt enters the exact Jacobian.
    B_air, B_water = ceff(beta, p)
    B_k = ca.if_else(wet_props, B_water, B_air)
    Jf = ca.solve(mass(beta, p, medium), B_k) / K_T  # d nu_dot / d f, 6 x 4
    u_off = ca.vertcat(ca.DM.zeros(4), beta, ca.DM.zeros(6))
    x = state(phi, theta)
    nu_dot = rhs(x, u_off, p, medium)[6:12] + Jf @ f
    u = ca.vertcat(omega, beta, ca.DM.zeros(6))
    nu_dot_true = rhs(x, u, p, medium)[6:12]

    G = ca.Function("trim_residual", [z, prm], [nu_dot], ["z", "prm"], ["nu_dot"])
    rf = ca.rootfinder("trim_newton", "newton", G,
                       {"abstol": 1e-13, "abstolStep": 1e-15, "max_iter": 30, "error_on_fail": False})
    assemble = ca.Function("trim_assemble", [z, prm], [x, u, nu_dot_true], ["z", "prm"],
                           ["x", "u", "nu_dot"])
    # longitudinal compatibility: the two motor patterns that act in the x-z plane
    J_long = Jf[_LONG_ROWS, :]
    c_heave = J_long @ ca.DM(E_Z)
    c_surge = J_long @ ca.DM(E_X)
    normal = ca.cross(c_heave, c_surge)
    th = ca.SX.sym("theta")
    r0 = rhs(state(0, th), u_off, p, medium)[6:12]
    h = ca.dot(normal, r0[_LONG_ROWS]) / (ca.norm_2(normal) + 1e-300)
    H1 = ca.Function("trim_compat1", [th, prm], [h, r0], ["theta", "prm"], ["h", "r0"])
    h_all, r0_all = H1.map(N_SCAN)(ca.DM(_THETAS).T, prm)
    H = ca.Function("trim_compat", [prm], [h_all, r0_all], ["prm"], ["h", "r0"])
    rank_measure = ca.norm_2(normal) / (ca.norm_2(c_heave) * ca.norm_2(c_surge) + 1e-300)
    JF = ca.Function("trim_jf", [prm], [Jf, rank_measure], ["prm"], ["Jf", "rank_measure"])
    return G, rf, assemble, H, JF, H1


@lru_cache(maxsize=None)
def _mapped(name: str, n: int) -> ca.Function:
    """``name`` of :func:`_functions` mapped over ``n`` columns (cached: built once per size)."""
    G, rf, assemble, H, JF, _ = _functions()
    return {"G": G, "rf": rf, "assemble": assemble, "H": H, "JF": JF}[name].map(n)


class Trimmer:
    """Solves trims for one parameter set, reusing the CasADi Functions across calls.

    A sweep is solved as one batch: the pitch scans of every beta in one mapped call, every
    Newton polish in one call, the assembly in one call.

    Parameters
    ----------
    params : Parameters, optional
        Default: nominal.

    Examples
    --------
    >>> t = Trimmer()
    >>> r = t.solve("hover")
    >>> round(float(r.omega[0]), 3)
    1249.684
    """

    def __init__(self, params: Parameters | None = None):
        self.params = params or Parameters()
        self.p = np.asarray(self.params.vector(), dtype=float)

    # ------------------------------------------------------------------ requests
    def request(self, point: str, beta: float | None = None, speed: float | None = None):
        """Validate a request; returns ``(spec, beta, speed)``.

        Raises
        ------
        TrimError
            Unknown point, beta not a finite angle in [-pi/2, pi/2], speed not finite, or a
            speed given to a station-keeping point.
        """
        if point == "level":
            raise TrimError("level trims have their own solver: analysis.linear.level (alioth trim --point level)")
        if point not in POINTS:
            raise TrimError(f"unknown trim point {point!r}; known: {', '.join(POINTS)}, level")
        spec = POINTS[point]
        beta = spec.default_beta if beta is None else _check_beta(beta)
        if speed is None:
            speed = spec.default_speed
        else:
            speed = _check_speed(speed)
            if not spec.moving and speed != 0.0:
                raise TrimError(f"point {point!r} is station keeping and takes no speed (got {speed} m/s); "
                                "use 'dive' or 'cruise'")
        return spec, beta, speed

    def prm(self, spec: PointSpec, beta: float, speed: float) -> np.ndarray:
        """The parameter vector of the trim Functions."""
        d = np.zeros(3) if spec.direction is None else speed * np.asarray(spec.direction)
        return np.concatenate([[beta], d, [spec.depth(self.params), spec.medium], self.p])

    # ------------------------------------------------------------------ solving
    def solve(self, point: str, beta: float | None = None, speed: float | None = None) -> TrimResult:
        """The trim of ``point`` at ``beta`` and ``speed`` (defaults: the point's).

        Parameters
        ----------
        point : str
            One of :data:`POINTS`.
        beta : float, optional
            Tilt (rad), in [-pi/2, pi/2].
        speed : float, optional
            Speed (m/s) for ``dive`` and ``cruise``.

        Returns
        -------
        TrimResult
            Among several roots: a feasible one with the smallest ``|theta|``, else the one with
            the largest margin.

        Raises
        ------
        TrimError
            For a malformed request (see :meth:`request`).
        """
        spec, beta, speed = self.request(point, beta, speed)
        return self.solve_many(spec.name, [beta], speed)[0]

    def solve_many(self, point: str, betas, speed: float | None = None) -> list[TrimResult]:
        """Trims of ``point`` at each of ``betas`` (a sweep), solved as one batch.

        Where several roots are feasible, the one nearest the previous beta's is kept, so a
        sweep follows one branch.
        """
        checked = [self.request(point, b, speed) for b in np.atleast_1d(betas)]
        spec, speed = checked[0][0], checked[0][2]
        betas = np.array([c[1] for c in checked], dtype=float)
        n = len(betas)
        prms = np.column_stack([self.prm(spec, b, speed) for b in betas])  # (6+NP) x n
        # 1. pitch scans, one call
        h, r0 = _mapped("H", n)(prms)
        h = np.array(h).reshape(n, N_SCAN)
        r0 = np.array(r0).reshape(6, n, N_SCAN)
        Jf, rank_measure = _mapped("JF", n)(prms)
        Jf = np.array(Jf).reshape(6, n, 4)
        rank_measure = np.array(rank_measure).ravel()
        # 2. brackets and initial guesses
        starts, owner = [], []
        for k in range(n):
            if rank_measure[k] < 1e-9:
                continue  # the longitudinal patterns are parallel: no authority (see reason)
            pinv = np.linalg.pinv(Jf[:, k, :], rcond=1e-10)
            hk = h[k]
            sg = np.sign(hk)
            for i in np.nonzero(sg[:-1] * sg[1:] <= 0)[0]:
                a, b = hk[i], hk[i + 1]
                t = 0.5 if a == b else min(max(a / (a - b), 0.0), 1.0)
                theta0 = _THETAS[i] + t * (_THETAS[i + 1] - _THETAS[i])
                if abs(theta0) >= math.pi / 2 - 1e-9:
                    continue
                r_free = (1 - t) * r0[:, k, i] + t * r0[:, k, i + 1]
                z0 = np.zeros(6)
                z0[:4] = -pinv @ r_free
                z0[5] = theta0
                starts.append(z0)
                owner.append(k)
        # 3. Newton polish of every root, one call; then the model's own residual, one call
        sols: list[list[np.ndarray]] = [[] for _ in range(n)]
        if starts:
            Z0 = np.column_stack(starts)
            P0 = prms[:, owner]
            Z = np.array(_mapped("rf", len(starts))(Z0, P0))
            R = np.array(_mapped("G", len(starts))(Z, P0))
            for j, k in enumerate(owner):
                z = Z[:, j]
                ok = np.all(np.isfinite(z)) and np.all(np.isfinite(R[:, j])) and np.max(np.abs(R[:, j])) < RESIDUAL_TOL
                if not ok:
                    z = self._fallback(Z0[:, j], prms[:, k], Jf[:, k, :])
                z = None if z is None else _normalise(z)
                if z is not None and not any(np.max(np.abs(z - s_)) < 1e-7 * (1 + np.max(np.abs(s_))) for s_ in sols[k]):
                    sols[k].append(z)
        # 4. assemble every root, one call; select per beta
        flat = [(k, z) for k in range(n) for z in sols[k]]
        built: list[list[TrimResult]] = [[] for _ in range(n)]
        if flat:
            ks = [k for k, _ in flat]
            X, U, ND = _mapped("assemble", len(flat))(np.column_stack([z for _, z in flat]), prms[:, ks])
            X, U, ND = np.array(X), np.array(U), np.array(ND)
            for j, (k, z) in enumerate(flat):
                built[k].append(self._result(spec, betas[k], speed, z, X[:, j], U[:, j], ND[:, j], len(sols[k])))
        out: list[TrimResult] = []
        prev = None
        for k in range(n):
            cands = built[k]
            if not cands:
                out.append(TrimResult(spec.name, spec.medium, float(betas[k]), speed, exists=False, feasible=False,
                                      reason=self._no_trim_reason(spec, betas[k], speed, rank_measure[k])))
                continue
            feas = [r for r in cands if r.feasible]
            pool = feas or cands
            if prev is not None and len(pool) > 1:
                best = min(pool, key=lambda r: float(np.linalg.norm(_scaled(r.unknowns - prev))))
            elif feas:
                best = min(feas, key=lambda r: abs(r.unknowns[5]))
            else:
                best = max(cands, key=lambda r: r.margin)
            out.append(best)
            prev = best.unknowns
        return out

    def continue_from(self, point: str, beta: float, speed: float | None, z0) -> TrimResult | None:
        """The trim at ``beta`` by Newton from a neighbouring trim's unknowns ``z0`` (branch
        continuation, as the crossings' root-finding needs); None if Newton does not converge."""
        spec, beta, speed = self.request(point, beta, speed)
        G, rf, assemble, _, JF, H1 = _functions()
        prm = self.prm(spec, beta, speed)
        z = np.array(rf(np.asarray(z0, dtype=float), prm)).ravel()
        r = np.array(G(z, prm)).ravel()
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(r)) and np.max(np.abs(r)) < RESIDUAL_TOL):
            Jf = np.array(JF(prm)[0])
            z = self._fallback(np.asarray(z0, dtype=float), prm, Jf)
        z = None if z is None else _normalise(z)
        if z is None:
            return None
        x, u, nd = assemble(z, prm)
        return self._result(spec, beta, speed, z, np.array(x).ravel(), np.array(u).ravel(), np.array(nd).ravel(), 1)

    def _fallback(self, z0, prm, Jf):
        """Where Newton fails (a singular Jacobian: a motor pattern without authority, e.g. yaw
        at one beta): the pitch by Brent's method on ``h`` near the guess, ``phi = 0`` and the
        thrusts by least squares. None if no root is found there."""
        from scipy.optimize import brentq

        G, rf, assemble, _, JF, H1 = _functions()
        hf = lambda th: float(H1(th, prm)[0])  # noqa: E731
        th0 = float(z0[5])
        for w in (0.02, 0.05, 0.15):
            lo, hi = max(th0 - w, -math.pi / 2 + 1e-9), min(th0 + w, math.pi / 2 - 1e-9)
            if hf(lo) * hf(hi) <= 0:
                th = brentq(hf, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
                z = np.zeros(6)
                z[5] = th
                z[:4] = -np.linalg.pinv(Jf, rcond=1e-10) @ np.array(H1(th, prm)[1]).ravel()
                r = np.array(G(z, prm)).ravel()
                return z if np.max(np.abs(r)) < RESIDUAL_TOL else None
        return None

    def _result(self, spec, beta, speed, z, x, u, nu_dot, n_roots) -> TrimResult:
        omega = u[0:4].copy()
        wmax = omega_max(spec.medium)
        u_sq, u_max = omega * np.abs(omega), wmax * wmax  # smooth in beta (omega ~ sqrt near 0)
        margin = motor_margin(u_sq, u_max, "forward")
        reason = ""
        reversed_ = [i + 1 for i in range(4) if omega[i] < 0]
        over = [i + 1 for i in range(4) if omega[i] > wmax]
        if reversed_:
            reason = (f"motor(s) {', '.join(map(str, reversed_))} would have to turn in reverse "
                      f"(omega = {', '.join(f'{omega[i - 1]:.1f}' for i in reversed_)} rad/s)")
        elif over:
            name = "omega_max_water" if spec.medium == WATER else "omega_max_air"
            reason = (f"motor(s) {', '.join(map(str, over))} would exceed {name} = {wmax:g} rad/s "
                      f"(omega = {', '.join(f'{omega[i - 1]:.1f}' for i in over)} rad/s)")
        return TrimResult(spec.name, spec.medium, float(beta), speed, exists=True, feasible=not reason,
                          reason=reason, omega=omega, state=x.copy(), inputs=u.copy(),
                          thrust=np.asarray(z[:4]).copy(), margin=margin,
                          residual=float(np.max(np.abs(nu_dot))), n_roots=n_roots,
                          unknowns=np.asarray(z, dtype=float).copy())

    def _no_trim_reason(self, spec, beta, speed, rank_measure) -> str:
        text = ("no equilibrium: no pitch attitude in (-90, 90) deg balances the forces and moments "
                f"at beta = {beta:.4g} rad" + (f" and speed {speed:g} m/s" if spec.moving else ""))
        if rank_measure < 1e-9:
            text += ("; here the thrust acts in one longitudinal pattern only (surge with pitch, no "
                     "heave), so the net buoyancy cannot be balanced")
        return text


def _normalise(z):
    """Wrap the angles to (-pi, pi]; None outside the principal ZYX range |phi|, |theta| < pi/2."""
    z = np.asarray(z, dtype=float).copy()
    z[4:6] = (z[4:6] + math.pi) % (2 * math.pi) - math.pi
    if abs(z[5]) >= math.pi / 2 or abs(z[4]) >= math.pi / 2:
        return None
    return z


def _scaled(dz):
    return np.asarray(dz) * np.array([1, 1, 1, 1, 10, 10])


def _check_beta(beta) -> float:
    """:func:`model.parameters.check_beta`, raising :class:`TrimError`."""
    from model.parameters import check_beta

    try:
        b = float(beta)
    except (TypeError, ValueError):
        raise TrimError(f"beta must be a number (rad) but was {beta!r}") from None
    try:
        return check_beta(b)
    except ValueError as exc:
        raise TrimError(str(exc)) from None


def _check_speed(speed) -> float:
    """``speed`` as a float, raising :class:`TrimError` if it is not a finite number."""
    try:
        v = float(speed)
    except (TypeError, ValueError):
        raise TrimError(f"speed must be a number (m/s) but was {speed!r}") from None
    if not math.isfinite(v):
        raise TrimError(f"speed must be finite (m/s) but was {v}")
    return v


def trim(point: str, beta: float | None = None, speed: float | None = None,
         params: Parameters | None = None) -> TrimResult:
    """Solve one trim (see :meth:`Trimmer.solve`); builds nothing new after the first call."""
    return Trimmer(params).solve(point, beta, speed)

