"""The controller that flies the standard mission (:mod:`analysis.mission.standard`).

The controller is a geometric position-attitude controller (Lee et al. 2010 on SO(3)) with a
medium-aware allocation: in air the units point up (beta = pi/2, as the paper fixes it); in the
transition band and in water the mission's tilt is used, and the collective thrust of the four
units acts along the body z axis with the sign of sin(beta). Motor speeds are kept in
``[0, omega_max]`` of the medium the propellers are in (no reversal).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from model import functions
from model.dynamics import AIR, TRANSITION, WATER
from model.numpy_rhs import rot_zyx
from model.parameters import LIMITS, Parameters

from .standard import HALF_PI, Mission, standard_mission

__all__ = ["Gains", "Controller"]


def _vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


#: The motor patterns of the rows Z, K, M, N of B_k(beta) (Section II: e_z, e_phi, e_theta, e_psi).
PATTERNS = np.array([[1, 1, 1, 1], [-1, 1, 1, -1], [-1, 1, -1, 1], [1, 1, -1, -1]], dtype=float)
# Share of a row's reference coefficient below which the row is dropped, and from which it is
# used in full (linear in between), rows Z, K, M, N. The roll and pitch patterns are also the
# sway and surge patterns: used weakly they would mostly push sideways. The yaw pattern has no
# side force, so it is used down to a small authority (at beta = -pi/2 in water it has 10%).
AUTHORITY_FLOOR = np.array([0.15, 0.15, 0.15, 0.03])
AUTHORITY_FULL = np.array([0.3, 0.3, 0.3, 0.06])


def _row_coefficients(B):
    """Coefficients ``c_j`` with rows Z, K, M, N of ``B`` equal to ``c_j`` times their pattern."""
    return np.einsum("ij,ij->i", B[[2, 3, 4, 5], :], PATTERNS) / 4.0


def _allocate(coef, ref, wrench, u_max, yaw_first=False):
    """Motor inputs ``u_i = omega_i^2`` in ``[0, u_max]`` for ``wrench = [Z, K, M, N]``.

    The rows are multiples ``coef`` of orthogonal patterns, so each part is found alone. A row
    with little authority at this beta (the rows K, M, N vanish at some tilts, Z at beta = 0)
    is faded out below AUTHORITY_FULL of its reference and dropped below AUTHORITY_FLOOR:
    asking it for a moment would only give the side forces of its pattern.

    Where a motor would reverse, the collective rises just enough to keep the roll-pitch
    moment. Yaw then gets the largest share that keeps every motor in range (in air, where
    the collective holds the altitude and yaw authority is small), or the collective rises for
    it too (``yaw_first``, under water, where a short extra push is damped out). Everything is
    continuous in the inputs; at the upper limit all is scaled down together.
    """
    share = np.abs(coef) / ref
    weight = np.clip((share - AUTHORITY_FLOOR) / (AUTHORITY_FULL - AUTHORITY_FLOOR), 0.0, 1.0)
    gain = np.divide(weight, coef, out=np.zeros(4), where=weight > 0)
    parts = PATTERNS * (gain * np.asarray(wrench))[:, None] / 4.0
    c, rp, yaw = parts[0], parts[1] + parts[2], parts[3]
    if yaw_first:
        rp = rp + yaw
        yaw = np.zeros(4)
    base = c + max(0.0, -float((c + rp).min())) + rp
    neg = yaw < 0
    s = 1.0 if not neg.any() else min(1.0, float(np.min(base[neg] / -yaw[neg])))
    u = base + max(0.0, s) * yaw
    if u.max() > u_max:
        u = u * (u_max / u.max())
    return np.clip(u, 0.0, u_max)


@dataclass
class Gains:
    """Controller gains per medium: position natural frequency and damping, attitude bandwidth."""

    wn_pos: float
    zeta_pos: float
    wn_att: float
    zeta_att: float
    max_tilt: float
    ki_pos: float  # integral gain (1/s^3)
    i_max: float  # bound of the force the integral may add (N)
    f_vertical_min: float  # floor of the vertical force used to choose the tilt (N)
    horizontal: float  # share of the position gains applied horizontally


BETA_RATE = 3.0  # rad/s, the fastest tilt command (a servo's speed)
MIRROR_FORCE = 0.25  # N, the opposing vertical force that mirrors the wet tilt
MIRROR_DWELL = 2.0  # s, the shortest time between two mirrorings of the wet tilt
TRANSITION_CAP = 400.0  # rad/s, dry propellers pushing the wet body down (about 0.5 N)
ENTRY_IDLE = 30.0  # rad/s, the speed at which the propellers touch the water (2 N once wet)
PLUNGE_SPEED = 0.15  # m/s, sinking faster than this the vehicle coasts into the water
ENTRY_MARGIN = 0.0003  # m, the least distance before z_delta at which the propellers idle
AIR_GAINS = Gains(1.2, 0.9, 4.0, 0.8, math.radians(30), 0.3, 2.0, 3.0, 1.0)
# under water the collective can only push sideways by tilting against a small net buoyancy:
# horizontal position is held loosely, with small tilts
WET_GAINS = Gains(1.2, 1.0, 2.0, 0.9, math.radians(15), 0.4, 0.5, 0.3, 0.25)


class Controller:
    """Position and attitude controller for the standard mission.

    Parameters
    ----------
    params : Parameters
        The parameters the controller believes (its model of the vehicle).
    mission : Mission
        The mission to fly.
    limits : mapping, optional
        ``omega_max_air``, ``omega_max_water`` (rad/s).

    Notes
    -----
    ``__call__(t, y, medium)`` takes the outputs ``y = [x y z phi theta psi u v w p q r]`` and
    the medium code and returns ``[omega1..omega4, beta]``.
    """

    def __init__(self, params: Parameters | None = None, mission: Mission | None = None, limits=None):
        self.params = params or Parameters()
        self.mission = mission or standard_mission()
        self.limits = dict(LIMITS if limits is None else limits)
        p = self.params.vector()
        self._ce = functions.get("control_eff")
        self._mass = functions.get("mass_matrix")
        self._morph = functions.get("morphing")
        self._p = p
        self._cache = {}
        self.reset()

    def reset(self) -> None:
        """Start a new run: forget the tilt's sign and the position integral."""
        self._sign = None
        self._integral = np.zeros(3)
        self._t_last = None
        self._wet_last = None
        self._beta = None
        self._mirror_since = -math.inf

    def fork(self) -> "Controller":
        """An independent copy with this controller's memory (sharing its caches, which hold
        only functions of the parameters): call it to see the command at a point without
        changing this controller, as an FMU's outputs show it between two steps."""
        twin = copy.copy(self)
        twin._integral = self._integral.copy()
        return twin

    def _plant_at(self, beta: float, medium: int):
        """Row coefficients of B_k, mass matrix and dz at ``beta`` (cached on a 1e-6 rad grid)."""
        key = (round(beta, 6), medium)
        hit = self._cache.get(key)
        if hit is None:
            B_air, B_water = self._ce(beta, self._p)
            B = np.array(B_water if medium == WATER else B_air)
            M = np.array(self._mass(beta, self._p, medium))
            dz = float(self._morph(beta, self._p)[2])
            hit = (_row_coefficients(B), M, dz)
            if len(self._cache) > 20000:
                self._cache.clear()
            self._cache[key] = hit
        return hit

    def _reference_coefficients(self, medium: int) -> np.ndarray:
        """Scale of each row coefficient: at beta = pi/2 in air (the only tilt flown there), the
        largest over beta in [-pi/2, pi/2] when wet."""
        key = ("ref", medium)
        if key not in self._cache:
            grid = [HALF_PI] if medium == AIR else np.linspace(-HALF_PI, HALF_PI, 61)
            self._cache[key] = np.max([np.abs(self._plant_at(b, medium)[0]) for b in grid], axis=0)
        return self._cache[key]

    def _wet_tilt(self, t: float, preferred: float, f_down: float) -> float:
        """The wet tilt: the preferred magnitude, with the sign that pushes the way the vertical
        force is needed (down for beta < 0). The sign follows the preferred one unless the force
        needed opposes it by more than MIRROR_FORCE, and changes at most once per MIRROR_DWELL."""
        want = 1.0 if preferred >= 0 else -1.0
        needed = 0.0 if abs(f_down) < MIRROR_FORCE else (-1.0 if f_down > 0 else 1.0)  # -1: push down
        target = needed if needed != 0.0 else (want if self._sign is None else self._sign)
        if self._sign is None or (target != self._sign and t - self._mirror_since >= MIRROR_DWELL):
            self._sign = target
            self._mirror_since = t
        return self._sign * abs(preferred)

    def _slew(self, beta: float, dt: float) -> float:
        """Limit the tilt command's rate to BETA_RATE (a servo's speed)."""
        if self._beta is not None:
            step = BETA_RATE * dt
            beta = min(max(beta, self._beta - step), self._beta + step)
        self._beta = beta
        return beta

    def _omega_cap(self, medium: int, z: float, z_ref: float, w_down: float) -> float:
        """Motor speed limit. Crossing the transition band downwards, the dry propellers must not
        be spinning when they touch the water, where the same speed gives ~640 times the thrust:
        the vehicle plunges (coasts) through the band with the motors idling (ENTRY_IDLE); if it
        stops short, the dry propellers push gently (TRANSITION_CAP) until the vehicle would
        coast the rest of the way, ``m_eff w / Z_w`` under the heave damping (half of it is the
        margin kept)."""
        if medium == WATER:
            return self.limits["omega_max_water"]
        if medium == TRANSITION and z_ref > 0.0:
            P = self.params
            coast = (P["m"] - P["Z_wdot"]) * max(w_down, 0.0) / P["Z_w"]
            near = z > P["z_delta"] - max(ENTRY_MARGIN, 0.5 * coast)
            return ENTRY_IDLE if near or w_down > PLUNGE_SPEED else TRANSITION_CAP
        return self.limits["omega_max_air"]

    def __call__(self, t: float, y, medium: int) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        P = self.params
        pos, eul, v_b, w_b = y[0:3], y[3:6], y[6:9], y[9:12]
        R = rot_zyx(*eul)
        v_e = R @ v_b
        p_ref, v_ref, psi_ref, beta_pref = self.mission.reference(t)
        wet = medium != AIR
        gains = WET_GAINS if wet else AIR_GAINS
        e3 = np.array([0.0, 0.0, 1.0])

        # desired force (earth frame): PD on position, weight/buoyancy and damping compensated
        mass = P["m"] - (P["Z_wdot"] if wet else 0.0)
        kp = gains.wn_pos**2
        kd = 2 * gains.zeta_pos * gains.wn_pos
        dt = 0.0 if self._t_last is None else min(max(t - self._t_last, 0.0), 0.1)
        if self._wet_last is not None and self._wet_last != wet:
            self._integral[:] = 0.0
        self._t_last, self._wet_last = t, wet
        bound = gains.i_max / mass
        self._integral = np.clip(self._integral + gains.ki_pos * (p_ref - pos) * dt, -bound, bound)
        a_cmd = kp * (p_ref - pos) + kd * (v_ref - v_e) + self._integral
        a_cmd[0:2] *= gains.horizontal
        net_weight = P.G - (P["B"] if wet else 0.0)
        F = mass * a_cmd - net_weight * e3
        if wet:
            F += R @ (np.array([P["X_u"], P["Y_v"], P["Z_w"]]) * (R.T @ v_ref))
        beta = self._slew(self._wet_tilt(t, beta_pref, F[2]) if wet else HALF_PI, dt)
        coef, M, dz = self._plant_at(beta, medium)

        # the collective thrust acts along -sign(sin beta) b3: tilt b3 towards the horizontal
        # part of the force needed, by atan(horizontal / vertical), the vertical part floored at
        # gains.f_vertical_min so the tilt stays continuous when little vertical force is needed
        sgn = 1.0 if beta < 0 else -1.0
        collective_ok = abs(math.sin(beta)) > 0.2
        d = sgn * F
        h = math.hypot(d[0], d[1])
        if not collective_ok or h < 1e-12:
            b3_d = e3
        else:
            tilt = min(math.atan2(h, max(d[2], gains.f_vertical_min)), gains.max_tilt)
            b3_d = np.array([math.sin(tilt) * d[0] / h, math.sin(tilt) * d[1] / h, math.cos(tilt)])
        b1c = np.array([math.cos(psi_ref), math.sin(psi_ref), 0.0])
        b2_d = _cross(b3_d, b1c)
        b2_d /= max(math.sqrt(b2_d @ b2_d), 1e-12)
        R_d = np.column_stack([_cross(b2_d, b3_d), b2_d, b3_d])
        # collective along the current body z axis: its vertical part meets the vertical need
        z_force = F[2] / R[2, 2] if R[2, 2] > 0.2 else F @ R[:, 2]
        if not collective_ok or sgn * z_force < 0:
            z_force = 0.0

        # attitude: SO(3) PD plus the restoring moment (weight at the CoG below the CoB) when wet
        e_R = 0.5 * _vee(R_d.T @ R - R.T @ R_d)
        I_eff = np.array([M[3, 3], M[4, 4], M[5, 5]])
        moment = -I_eff * (gains.wn_att**2 * e_R + 2 * gains.zeta_att * gains.wn_att * w_b)
        if wet:
            down_b = R[2, :]
            moment -= P.G * dz * np.array([-down_b[1], down_b[0], 0.0])

        u = _allocate(coef, self._reference_coefficients(medium), [z_force, *moment],
                      self._omega_cap(medium, pos[2], p_ref[2], v_e[2]) ** 2, yaw_first=wet)
        return np.concatenate([np.sqrt(u), [beta]])
