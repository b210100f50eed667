"""Controllability of a linearisation and the LQR check of it.

* Rank: ``n - sum over distinct eigenvalues lambda of (n - rank [A - lambda I, B])``, the
  Popov-Belevitch-Hautus test, which also names the uncontrollable modes. (The rank of the
  Kalman matrix ``[B, AB, ..., A^11 B]`` is numerically meaningless for 12 states with rates
  spread over four decades.)
* Conditioning: the finite-horizon controllability Gramian
  ``W(T) = int_0^T e^{A t} B B^T e^{A^T t} dt`` (Van Loan's matrix exponential; the neutral
  modes rule out the infinite-horizon one), inputs scaled by the medium's motor limit so that an
  input of 1 is ``omega_max``, states in SI. Reported: ``log10(cond W)``.
* LQR: ``control.lqr`` with Bryson's rule weights; the closed-loop poles show that the motors
  alone (tilt fixed) can stabilise the point.
* Authority of each channel: the signed gain of each body channel (X Y Z K M N) from its own
  motor pattern (``e_x e_y e_z e_phi e_theta e_psi``), read off the linearisation's motor
  columns, as a generalised force (``M(beta) d nu_dot / d u``) and as an acceleration
  (``d nu_dot / d u``), ``u_i = omega_i |omega_i|``. :func:`singular_tilts` finds where each
  changes sign along a sweep of trims, by Brent's method: the numerical singular thrust tilt
  angles, against which the closed forms of :mod:`.stta` are tested.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from model import functions
from model.dynamics import AIR, WATER
from model.parameters import Parameters
from model.system import STATES_EULER

from .linearise import MOTOR_INPUTS, Linearisation, linearise, linearise_many
from .modes import REDUCED_STATES
from .trim import CHANNEL_PATTERNS, Trimmer, omega_max

__all__ = ["Controllability", "controllability", "LqrResult", "lqr_check", "HORIZON", "BRYSON",
           "CHANNEL_PATTERNS", "ChannelAuthority", "channel_authority", "singular_tilts", "gramian_conditioning"]

#: Horizon of the controllability Gramian (s).
HORIZON = 5.0
#: Bryson's rule: the largest acceptable deviation of each state (SI).
BRYSON = {"x": 0.5, "y": 0.5, "z": 0.5, "phi": 0.3, "theta": 0.3, "psi": 0.5,
          "u": 0.5, "v": 0.5, "w": 0.5, "p": 1.0, "q": 1.0, "r": 1.0}


@dataclass(frozen=True)
class Controllability:
    """Controllability of the 12-state model by the motors (tilt fixed) and with the tilt.

    Attributes
    ----------
    rank : int
        With the four motor speeds as inputs.
    rank_with_beta : int
        With the motors and the tilt ``beta``.
    uncontrollable : tuple of complex
        Eigenvalues the motors cannot move (PBH).
    gramian_log10_cond : float
        ``log10`` of the condition number of ``W(HORIZON)`` with the motors, 12 states (inf if
        singular).
    gramian_log10_cond_reduced : float
        The same for the reduced system (``phi theta u v w p q r``, no positions and yaw).
    """

    rank: int
    rank_with_beta: int
    uncontrollable: tuple
    gramian_log10_cond: float
    gramian_log10_cond_reduced: float

    def to_json(self) -> dict:
        """JSON-ready."""
        return {
            "rank": self.rank,
            "rank_with_beta": self.rank_with_beta,
            "n_states": len(STATES_EULER),
            "uncontrollable": [[float(z.real), float(z.imag)] for z in self.uncontrollable],
            "gramian_log10_cond": _finite(self.gramian_log10_cond),
            "gramian_log10_cond_reduced": _finite(self.gramian_log10_cond_reduced),
            "gramian_horizon_s": HORIZON,
        }


def _finite(v):
    return float(v) if math.isfinite(v) else None


def _distinct(lam, tol):
    out = []
    for z in lam:
        if not any(abs(z - w) <= tol * max(1.0, abs(w)) for w in out):
            out.append(z)
    return out


def pbh_rank(A, B, tol: float = 1e-9):
    """``(rank, uncontrollable eigenvalues)`` by the PBH test."""
    n = A.shape[0]
    lam = np.linalg.eigvals(A)
    scale = max(np.linalg.norm(A, 2), np.linalg.norm(B, 2), 1e-300)
    missing, bad = 0, []
    for z in _distinct(lam, 1e-6):
        M = np.hstack([A - z * np.eye(n), B])
        s = np.linalg.svd(M, compute_uv=False)
        r = int(np.sum(s > tol * scale))
        if r < n:
            missing += n - r
            bad.extend([z] * (n - r))
    return n - missing, tuple(bad)


def gramian(A, B, T: float = HORIZON) -> np.ndarray:
    """Finite-horizon controllability Gramian ``W(T)``.

    Van Loan's block exponential (1978) over a short interval ``T0`` with ``|A| T0 <= 1/2``
    (where it is accurate), then doubling, ``W(2t) = W(t) + e^{At} W(t) e^{A^T t}``: the
    one-shot formula loses all digits when ``e^{-AT}`` is large (fast stable modes).
    """
    n = A.shape[0]
    k = max(0, math.ceil(math.log2(max(np.linalg.norm(A, 1) * T / 0.5, 1.0))))
    T0 = T / 2**k
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = B @ B.T
    M[n:, n:] = A.T
    E = expm(M * T0)
    Phi = E[n:, n:].T  # e^{A T0}
    W = Phi @ E[:n, n:]
    with np.errstate(over="ignore", invalid="ignore"):  # fast unstable modes overflow: W = inf
        for _ in range(k):
            W = W + Phi @ W @ Phi.T
            Phi = Phi @ Phi
    return 0.5 * (W + W.T)


def _log10_cond(W) -> float:
    if not np.all(np.isfinite(W)):
        return math.inf
    s = np.linalg.svd(W, compute_uv=False)
    return math.log10(s[0] / s[-1]) if s[-1] > 0 else math.inf


def gramian_conditioning(lin: Linearisation, reduced: bool = True) -> float:
    """``log10 cond W(HORIZON)`` with the motors (scaled to ``omega_max``), of the reduced system
    (``phi theta u v w p q r``) or of all 12 states; inf if singular."""
    Bm = lin.B[:, list(MOTOR_INPUTS)] * omega_max(lin.medium)
    if not reduced:
        return _log10_cond(gramian(lin.A, Bm))
    keep = [STATES_EULER.index(s) for s in REDUCED_STATES]
    return _log10_cond(gramian(lin.A[np.ix_(keep, keep)], Bm[keep, :]))


def controllability(lin: Linearisation) -> Controllability:
    """Controllability of a linearisation (see the module notes)."""
    wmax = omega_max(lin.medium)
    Bm = lin.B[:, list(MOTOR_INPUTS)] * wmax
    Bb = np.hstack([Bm, lin.B[:, [4]] * (math.pi / 2)])
    rank, bad = pbh_rank(lin.A, Bm)
    rank_b, _ = pbh_rank(lin.A, Bb)
    return Controllability(rank, rank_b, bad, gramian_conditioning(lin, reduced=False), gramian_conditioning(lin))


@dataclass(frozen=True)
class LqrResult:
    """An LQR design at one point.

    Attributes
    ----------
    K : ndarray (4, 12)
        Gain on the state deviation, motor speeds (rad/s) per state unit.
    poles : ndarray of complex (12)
        Closed-loop eigenvalues of ``A - B K``.
    Q, R : ndarray
        Weights (Bryson's rule).
    stable : bool
        Every closed-loop pole has ``Re < 0``.
    """

    K: np.ndarray
    poles: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    stable: bool

    def to_json(self) -> dict:
        """JSON-ready."""
        return {"poles": [[float(z.real), float(z.imag)] for z in self.poles], "stable": self.stable,
                "slowest": float(np.max(self.poles.real))}


def lqr_check(lin: Linearisation, input_fraction: float = 0.25) -> LqrResult:
    """LQR on the four motors at a point, Bryson's rule weights.

    Parameters
    ----------
    lin : Linearisation
    input_fraction : float
        Acceptable motor-speed deviation as a fraction of the medium's ``omega_max``.

    Returns
    -------
    LqrResult

    Raises
    ------
    ValueError
        If the point is not stabilisable by the motors (the Riccati equation has no solution).
    """
    sys = lin.ss(inputs="motors")
    Q = np.diag([1.0 / BRYSON[s] ** 2 for s in STATES_EULER])
    du = input_fraction * omega_max(lin.medium)
    R = np.eye(len(MOTOR_INPUTS)) / du**2
    try:
        K, _, E = control.lqr(sys, Q, R)
    except Exception as exc:  # noqa: BLE001 - python-control raises several types here
        raise ValueError(f"LQR failed at this point (not stabilisable by the motors?): {exc}") from None
    E = np.asarray(E)
    E = E[np.lexsort((-E.imag, -E.real))]
    return LqrResult(np.asarray(K), E, Q, R, bool(np.all(E.real < 0)))


# ------------------------------------------------------------------------------------------
# authority of each channel
# ------------------------------------------------------------------------------------------

#: The trim a medium's authority is read at (one that exists at every tilt but beta = 0).
_POINT_OF = {AIR: "hover", WATER: "station"}


@dataclass(frozen=True)
class ChannelAuthority:
    """Signed authority of each channel's own motor pattern at one operating point.

    Attributes
    ----------
    beta : float
    wrench : dict
        ``{channel: d tau_c / d a}``, the generalised force (N or N m) per unit amplitude ``a`` of
        the pattern, ``u = a e_c`` (rad^2/s^2): ``(M(beta) d nu_dot / d u)[c, :] . e_c``.
    acceleration : dict
        The same for the body acceleration, ``(d nu_dot / d u)[c, :] . e_c``.
    """

    beta: float
    wrench: dict
    acceleration: dict

    def to_json(self) -> dict:
        """JSON-ready."""
        return {"beta": self.beta, "wrench": dict(self.wrench), "acceleration": dict(self.acceleration)}


def channel_authority(lin: Linearisation, params: Parameters | None = None) -> ChannelAuthority:
    """The authority of each channel at a linearisation, from its motor columns.

    ``d nu_dot / d omega_i = d nu_dot / d u_i * 2 |omega_i|``: the motor columns of ``lin.B``
    are divided by ``2 |omega_i|`` to give ``d nu_dot / d u``, multiplied by the mass matrix of
    the linearised medium for the generalised force, and each row is projected on its pattern.

    Raises
    ------
    ValueError
        If a motor is stopped at the point (``omega_i = 0``: the input has no first-order effect).
    """
    p = np.asarray((params or Parameters()).vector(), dtype=float)
    omega, beta = lin.u0[list(MOTOR_INPUTS)], float(lin.u0[4])
    if np.any(np.abs(omega) < 1e-9):
        raise ValueError(f"a motor is stopped at this point (omega = {omega.tolist()}): no first-order authority")
    dnu_du = lin.B[6:12, list(MOTOR_INPUTS)] / (2.0 * np.abs(omega))
    M = np.array(functions.get("mass_matrix")(beta, p, lin.medium))
    dtau_du = M @ dnu_du
    wrench, accel = {}, {}
    for i, (c, e) in enumerate(CHANNEL_PATTERNS.items()):
        e = np.asarray(e, dtype=float)
        wrench[c] = float(dtau_du[i] @ e)
        accel[c] = float(dnu_du[i] @ e)
    return ChannelAuthority(beta, wrench, accel)


def singular_tilts(medium: int, params: Parameters | None = None, n: int = 91) -> dict:
    """The tilts where a channel's authority changes sign, found numerically.

    Trims of ``hover`` (air) or ``station`` (water) on ``n`` tilts over ``[-pi/2, pi/2]`` (they
    exist at every tilt but 0, reversed motors or not), linearised; every sign change of a
    channel's authority between neighbours is located by Brent's method (1e-13 rad), each
    evaluation a fresh trim and linearisation. (Near ``beta = 0``, where no trim exists and the
    thrusts grow as ``1/beta``, the authority is read up to 1e-6 rad off it: the heave root is
    located to 1e-6 rad.)

    Parameters
    ----------
    medium : int
        0 air or 2 water.
    params : Parameters, optional
    n : int
        Grid points (an even number keeps ``beta = 0``, where no trim exists, off the grid).

    Returns
    -------
    dict
        ``{"wrench": {channel: [roots]}, "acceleration": {channel: [roots]}}`` (rad).
    """
    if medium not in _POINT_OF:
        raise ValueError(f"medium must be 0 (air) or 2 (water) but was {medium!r}")
    params = params or Parameters()
    trimmer = Trimmer(params)
    point = _POINT_OF[medium]
    grid = np.linspace(-math.pi / 2, math.pi / 2, n)
    trims = [t for t in trimmer.solve_many(point, grid) if t.exists]
    auth = [channel_authority(lin, params) for lin in linearise_many(trims, params)]

    def value(b, kind, c):
        t = trimmer.solve(point, b)
        for off in (1e-8, 1e-7, 1e-6):  # near beta = 0 the thrusts grow as 1/beta: read the authority off it
            if t.exists:
                break
            if abs(b) < off:
                t = trimmer.solve(point, math.copysign(off, b))
        return getattr(channel_authority(linearise(t, params), params), kind)[c]

    out = {"wrench": {}, "acceleration": {}}
    for kind in out:
        for c in CHANNEL_PATTERNS:
            vals = [getattr(a, kind)[c] for a in auth]
            roots = []
            for k in range(len(auth) - 1):
                if vals[k] * vals[k + 1] < 0:
                    a, b = auth[k].beta, auth[k + 1].beta
                    roots.append(brentq(value, a, b, args=(kind, c), xtol=1e-13, rtol=1e-15))
            out[kind][c] = roots
    return out
