"""The foreign plant: Newton-Euler about the CoB with Kirchhoff's fluid terms, in plain floats.

Written from the paper and its errata, not from ``model/``. State (22, scalar-last quaternion)::

    0-2   x y z          NED position of the CoB (m)
    3-6   qx qy qz qw    unit quaternion, body (FRD) to earth (NED), Hamilton, scalar LAST
    7-9   u v w          body velocity (m/s)
    10-12 p q r          body rates (rad/s)
    13-16 Omega1..4      actual motor speeds (rad/s; follow the command when motor dynamics off)
    17-20 Omega1'..4'    their rates (second-order motors)
    21    beta           actual tilt (rad; follows the command when the servo effect is off)

Equations (moments about the CoB, the body origin; the CoG ``r_g = (0, 0, dz(beta))`` below):

    m (v' + w' x r_g)          = F - m (w x v + w x (w x r_g))
    I_o w' + m r_g x v'        = M - w x I_o w - m r_g x (w x v)
    I_o = I_g + m (dz^2, dz^2, 0),   I_g of the five bodies (``geometry.py``)

plus, where the hull is wet (fraction ``f_b``), the fluid's kinetic energy
``1/2 nu_r^T f_b M_A nu_r`` (M_A from the paper's (33), symmetric as errata E6): an inertia
``f_b M_A nu'`` on the left and, by Kirchhoff, ``-w x P_v`` and ``-(w x P_w + v x P_v)`` with
``P = f_b M_A nu_r``; gravity ``G R^T e3`` at the CoG; buoyancy ``-f_b B R^T e3`` at the CoB;
linear damping ``-f_b D nu_r`` (Table I, positive magnitudes); each propeller
``f_i = K_T omega|omega| t_i`` at ``r_i = (+-l/sqrt2, +-l/sqrt2, -z_t)`` with a reaction torque
``K_M e_psi,i omega|omega| t_i``, the coefficients blended between air and water by the
propeller's wetness ``s_i`` (``surface.py``). ``nu_r`` is the velocity relative to the water
(waves). The mass matrix has a surge-pitch and a sway-roll 2x2 block, solved by hand.

The morphing quantities ``dz, I_g`` are the rigid sum written out for the diagonal
(:meth:`Plant.morph`, checked against the explicit tensor sum of ``geometry.py``).
"""

from __future__ import annotations

import math

import numpy as np

from . import geometry
from .config import PlantConfig
from .effects import deadband, loading_share, sphere_fraction
from .params import water_density
from .surface import WATER, TRANSITION, MediumMemory

__all__ = ["Plant", "NX", "state_from_euler", "euler_from_quaternion"]

NX = 22
_HALF_PI = math.pi / 2


def state_from_euler(y12, omega=(0.0, 0.0, 0.0, 0.0), beta=_HALF_PI) -> np.ndarray:
    """Plant state from ``x y z phi theta psi u v w p q r``, motor speeds and tilt."""
    x, y, z, phi, theta, psi = y12[:6]
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    quat = (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)
    return np.array([x, y, z, *quat, *y12[6:12], *omega, 0.0, 0.0, 0.0, 0.0, beta], dtype=float)


def euler_from_quaternion(qx, qy, qz, qw):
    """ZYX Euler angles ``(phi, theta, psi)`` of a scalar-last quaternion."""
    r31 = 2 * (qx * qz - qy * qw)
    phi = math.atan2(2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy))
    theta = -math.asin(max(-1.0, min(1.0, r31)))
    psi = math.atan2(2 * (qx * qy + qz * qw), 1 - 2 * (qy * qy + qz * qz))
    return phi, theta, psi


class Plant:
    """One foreign plant (see the module docstring).

    Parameters
    ----------
    config : PlantConfig
    """

    def __init__(self, config: PlantConfig | None = None):
        self.config = config or PlantConfig()
        p = self.config.params
        self.p = p
        self.G = p["m"] * p["g"]
        self.rho = water_density(p)
        l2 = p["l"] * geometry.SQRT_HALF
        self.r = [(ax * l2, ay * l2, -p["z_t"]) for ax, ay in geometry.ARM]
        self.h = [(hx * geometry.SQRT_HALF, hy * geometry.SQRT_HALF) for hx, hy in geometry.HORIZONTAL]
        self.spin = geometry.SPIN
        self.added = (-p["X_udot"], -p["Y_vdot"], -p["Z_wdot"], -p["K_pdot"], -p["M_qdot"], -p["N_rdot"])
        self.c_uq, self.c_vp = -p["X_qdot"], -p["Y_pdot"]
        self.D = (p["X_u"], p["Y_v"], p["Z_w"], p["K_p"], p["M_q"], p["N_r"])
        self.volume = 4 * p["V_p"] + p["V_f"]
        self._memo = (None, None)
        self.reset()

    # -- discrete state ---------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the discrete state: the project law's medium and the ventilation flags."""
        p = self.p
        self.memory = MediumMemory(p["z_delta"], p["z_hyst"])
        self.ventilated = [True, True, True, True]

    def update_discrete(self, t: float, s) -> None:
        """After an integration step: the project law's medium, the propellers' ventilation."""
        c = self.config
        if c.switching.law == "project":
            self.memory.update(float(s[2]))
        if c.ventilation is not None:
            v = c.ventilation
            depths = self.propeller_depths(t, s)
            for i, d in enumerate(depths):
                if d < v.on * v.radius:
                    self.ventilated[i] = True
                elif d > v.off * v.radius:
                    self.ventilated[i] = False

    # -- geometry of the moment -------------------------------------------------------------
    def morph(self, beta: float):
        """``(dz, I_xx, I_yy, I_zz)`` about the CoG at ``beta``: the rigid sum of ``geometry.py``
        written out for the diagonal (each unit's CoG ``((l + z_gp c)/sqrt2, (l - z_gp c)/sqrt2)``
        in magnitude, its own axes arm, ``t x arm``, ``t``); the last value is remembered."""
        if self._memo[0] == beta:
            return self._memo[1]
        P = self.p
        c, s = math.cos(beta), math.sin(beta)
        z_b, z_g, dz = geometry.heights(P, beta)
        m_f = P["m"] - 4 * P["m_p"]
        fus = m_f * (P["z_gf"] - z_g) ** 2
        x2 = (P["l"] + P["z_gp"] * c) ** 2 / 2
        y2 = (P["l"] - P["z_gp"] * c) ** 2 / 2
        v2 = (P["d_0"] + P["z_gp"] * s - z_g) ** 2
        Ia, Ib, It = P["I_xxp"], P["I_yyp"], P["I_zzp"]
        own_xy = Ia / 2 + Ib * s * s / 2 + It * c * c / 2
        own_z = Ib * c * c + It * s * s
        mp = P["m_p"]
        out = (dz, P["I_xxf"] + fus + 4 * (own_xy + mp * (y2 + v2)),
               P["I_yyf"] + fus + 4 * (own_xy + mp * (x2 + v2)),
               P["I_zzf"] + 4 * (own_z + mp * (x2 + y2)))
        self._memo = (beta, out)
        return out

    def surface_height(self, t: float, x: float, y: float) -> float:
        """Height ``eta`` (m, up) of the water surface at ``(x, y)``: 0 without waves."""
        w = self.config.waves
        if w is None:
            return 0.0
        om = 2 * math.pi / w.period
        k = om * om / self.p["g"]
        return w.amplitude * math.cos(k * (x * math.cos(w.heading) + y * math.sin(w.heading)) - om * t + w.phase)

    def propeller_depths(self, t: float, s, R=None) -> list[float]:
        """Depth of each propeller point below the local surface (m, positive wet); ``R`` is
        the rotation of ``s`` if already known."""
        x, y, z, qx, qy, qz, qw = (float(v) for v in s[:7])
        if R is None:
            R = _rotation(qx, qy, qz, qw)
        if self.config.waves is None:
            return [z + R[6] * rx + R[7] * ry + R[8] * rz for rx, ry, rz in self.r]
        out = []
        for rx, ry, rz in self.r:
            px = x + R[0] * rx + R[1] * ry + R[2] * rz
            py = y + R[3] * rx + R[4] * ry + R[5] * rz
            pz = z + R[6] * rx + R[7] * ry + R[8] * rz
            out.append(pz + self.surface_height(t, px, py))
        return out

    def wetness(self, t: float, s, R=None, beta: float | None = None):
        """``(f_b, [s_1..s_4])``: the hull's wet fraction and each propeller's wetness
        (``beta``: the actual tilt, default the state's)."""
        c = self.config
        law = c.switching.law
        depth = float(s[2]) + self.surface_height(t, float(s[0]), float(s[1]))
        if law == "project":
            m = self.memory.medium
            if m is None:
                m = self.memory.update(float(s[2]))
            fb = 1.0 if m >= TRANSITION else 0.0
            if c.sphere_hull is not None:
                fb = sphere_fraction(depth, c.sphere_hull.radius)
            return fb, [1.0 if m == WATER else 0.0] * 4
        if c.sphere_hull is not None:
            fb = sphere_fraction(depth, c.sphere_hull.radius)
        else:
            fb = 1.0 if depth >= 0.0 else 0.0
        if R is None:
            R = _rotation(*(float(v) for v in s[3:7]))
        depths = self.propeller_depths(t, s, R)
        b = float(s[21]) if beta is None else float(beta)
        cb, sb = math.cos(b), math.sin(b)
        out = []
        for (hx, hy), d in zip(self.h, depths):
            tz = R[6] * cb * hx + R[7] * cb * hy - R[8] * sb  # vertical part of the thrust axis
            half = c.switching.radius * math.sqrt(max(0.0, 1.0 - tz * tz))
            out.append(loading_share(d / half) if half > 1e-9 else (1.0 if d >= 0.0 else 0.0))
        return fb, out

    # -- the right-hand side ----------------------------------------------------------------
    def deriv(self, t: float, s, cmd) -> list[float]:
        """``ds/dt`` at time ``t``, state ``s`` (22), command ``cmd = [omega1..4, beta]``."""
        c = self.config
        P = self.p
        (x, y, z, qx, qy, qz, qw, u, v, w, p, q, r,
         O1, O2, O3, O4, dO1, dO2, dO3, dO4, beta) = s if isinstance(s, list) else s.tolist()
        R = _rotation(qx, qy, qz, qw)
        R11, R12, R13, R21, R22, R23, R31, R32, R33 = R
        sv = c.servo_rate
        if sv is None:
            beta = cmd[4]
            d_beta = 0.0
        else:
            d_beta = min(max(sv.gain * deadband(cmd[4] - beta, sv.deadband), -sv.rate), sv.rate)
        fb, wet = self.wetness(t, (x, y, z, qx, qy, qz, qw), R, beta)

        # actuators
        md = c.motor_dynamics
        if md is None:
            omegas = cmd[0:4]
            d_motor = [0.0] * 8
        else:
            omegas = (O1, O2, O3, O4)
            rates = (dO1, dO2, dO3, dO4)
            acc = []
            for i in range(4):
                si = wet[i]
                wn = md.wn_air + si * (md.wn_water - md.wn_air)
                ze = md.zeta_air + si * (md.zeta_water - md.zeta_air)
                a = wn * wn * (cmd[i] - omegas[i]) - 2.0 * ze * wn * rates[i]
                if md.acc_air is not None and md.acc_water is not None:
                    amax = md.acc_air + si * (md.acc_water - md.acc_air)
                    a = min(max(a, -amax), amax)
                acc.append(a)
            d_motor = [*rates, *acc]
        cb, sb = math.cos(beta), math.sin(beta)
        dz, Ixx, Iyy, Izz = self.morph(beta)
        m = P["m"]
        Ixo, Iyo = Ixx + m * dz * dz, Iyy + m * dz * dz

        # water velocity and acceleration (body axes) from the waves
        fu = fv = fw = au = av = aw = 0.0
        wv = c.waves
        cur = c.current
        if cur is not None and fb > 0.0:  # a steady current: the water moves at cur.velocity (NED)
            cx_, cy_, cz_ = cur.velocity
            fu = R11 * cx_ + R21 * cy_ + R31 * cz_
            fv = R12 * cx_ + R22 * cy_ + R32 * cz_
            fw = R13 * cx_ + R23 * cy_ + R33 * cz_
        if wv is not None and fb > 0.0:
            om = 2 * math.pi / wv.period
            k = om * om / P["g"]
            ch, shd = math.cos(wv.heading), math.sin(wv.heading)
            th = k * (x * ch + y * shd) - om * t + wv.phase
            amp = wv.amplitude * om * math.exp(-k * max(z, 0.0))
            ce, se = math.cos(th), math.sin(th)
            ve = (amp * ce * ch, amp * ce * shd, -amp * se)  # NED (down = -up)
            ae = (om * amp * se * ch, om * amp * se * shd, om * amp * ce)
            fu += R11 * ve[0] + R21 * ve[1] + R31 * ve[2]
            fv += R12 * ve[0] + R22 * ve[1] + R32 * ve[2]
            fw += R13 * ve[0] + R23 * ve[1] + R33 * ve[2]
            au = R11 * ae[0] + R21 * ae[1] + R31 * ae[2]
            av = R12 * ae[0] + R22 * ae[1] + R32 * ae[2]
            aw = R13 * ae[0] + R23 * ae[1] + R33 * ae[2]
        ur, vr, wr = u - fu, v - fv, w - fw

        # gravity at the CoG, buoyancy at the CoB
        gx, gy, gz = R31, R32, R33
        G, Bf = self.G, fb * P["B"]
        X = (G - Bf) * gx
        Y = (G - Bf) * gy
        Z = (G - Bf) * gz
        K = -G * dz * gy
        M = G * dz * gx
        N = 0.0

        # rigid-body velocity terms (Newton-Euler about the CoB)
        cx, cy, cz = q * w - r * v, r * u - p * w, p * v - q * u  # w x v
        X -= m * (cx + r * p * dz)
        Y -= m * (cy + r * q * dz)
        Z -= m * (cz - (p * p + q * q) * dz)
        K -= q * Izz * r - r * Iyo * q - m * dz * cy
        M -= r * Ixo * p - p * Izz * r + m * dz * cx
        N -= p * Iyo * q - q * Ixo * p

        # fluid: added-mass (Kirchhoff) terms, Froude-Krylov, damping
        if fb > 0.0:
            a_u, a_v, a_w, a_p, a_q, a_r = self.added
            Pu = fb * (a_u * ur + self.c_uq * q)
            Pv = fb * (a_v * vr + self.c_vp * p)
            Pw = fb * a_w * wr
            Pp = fb * (a_p * p + self.c_vp * vr)
            Pq = fb * (a_q * q + self.c_uq * ur)
            Pr = fb * a_r * r
            X -= q * Pw - r * Pv
            Y -= r * Pu - p * Pw
            Z -= p * Pv - q * Pu
            K -= q * Pr - r * Pq + vr * Pw - wr * Pv
            M -= r * Pp - p * Pr + wr * Pu - ur * Pw
            N -= p * Pq - q * Pp + ur * Pv - vr * Pu
            if wv is not None:
                rv = self.rho * self.volume * fb
                X += (rv + fb * a_u) * au
                Y += (rv + fb * a_v) * av
                Z += (rv + fb * a_w) * aw
            D = self.D
            X -= fb * D[0] * ur
            Y -= fb * D[1] * vr
            Z -= fb * D[2] * wr
            K -= fb * D[3] * p
            M -= fb * D[4] * q
            N -= fb * D[5] * r
            hd = c.hull_drag
            if hd is not None:
                sq = ur * ur + vr * vr + wr * wr
                if sq > 0.0:
                    f = -0.5 * self.rho * fb * (hd.cda[0] * ur * ur + hd.cda[1] * vr * vr + hd.cda[2] * wr * wr) / math.sqrt(sq)
                    X += f * ur
                    Y += f * vr
                    Z += f * wr

        # propellers
        K0T, K1T, K0M, K1M = P["K_0T"], P["K_1T"], P["K_0M"], P["K_1M"]
        vent, ge = c.ventilation, c.ground_effect
        if vent is not None or ge is not None:
            depths = self.propeller_depths(t, (x, y, z, qx, qy, qz, qw), R)
        hd, ad, ud = c.hull_drag, c.air_drag, c.unit_drag
        sag = 1.0 if c.battery_sag is None else 1.0 - c.battery_sag.rate * t  # open-loop ESCs
        for i in range(4):
            om_i = omegas[i] * sag
            ui = om_i * abs(om_i)
            si = wet[i]
            phi_i = 1.0
            if vent is not None:
                phi_i = vent.phi_ventilated if self.ventilated[i] else \
                    1.0 - vent.surface_loss * math.exp(-max(depths[i], 0.0) / vent.radius)
            gain = 1.0
            if ge is not None:  # the image rotor below the water: Cheeseman-Bennett
                height = max(-depths[i], 0.5 * ge.radius)
                gain = 1.0 / (1.0 - (ge.radius / (4.0 * height)) ** 2)
            KT = gain * K0T + si * (phi_i * K1T - gain * K0T)
            KM = K0M + si * (phi_i * K1M - K0M)
            hx, hy = self.h[i]
            tx, ty, tz = cb * hx, cb * hy, -sb
            rx, ry, rz = self.r[i]
            fx, fy, fz = KT * ui * tx, KT * ui * ty, KT * ui * tz
            if hd is not None or ad is not None or ud is not None:
                # velocity of the rotor point through the medium
                vx = ur + q * rz - r * ry
                vy = vr + r * rx - p * rz
                vz = wr + p * ry - q * rx
                if hd is not None and si > 0.0:
                    sp = math.sqrt(vx * vx + vy * vy + vz * vz)
                    kq = -0.5 * self.rho * si * hd.cda_unit * sp
                    fx, fy, fz = fx + kq * vx, fy + kq * vy, fz + kq * vz
                if ud is not None and si > 0.0:  # a flat plate normal to the thrust axis
                    vn = vx * tx + vy * ty + vz * tz
                    kn = -0.5 * self.rho * si * ud.cd * ud.area * vn * abs(vn)
                    fx, fy, fz = fx + kn * tx, fy + kn * ty, fz + kn * tz
                if ad is not None and si < 1.0:
                    vx0, vy0, vz0 = u + q * rz - r * ry, v + r * rx - p * rz, w + p * ry - q * rx
                    along = vx0 * tx + vy0 * ty + vz0 * tz
                    kd = -ad.c_rotor * (1.0 - si) * K0T * ui
                    fx += kd * (vx0 - along * tx)
                    fy += kd * (vy0 - along * ty)
                    fz += kd * (vz0 - along * tz)
            X += fx
            Y += fy
            Z += fz
            tq = KM * self.spin[i] * ui
            K += ry * fz - rz * fy + tq * tx
            M += rz * fx - rx * fz + tq * ty
            N += rx * fy - ry * fx + tq * tz
        if ad is not None and fb < 1.0:
            sp = math.sqrt(u * u + v * v + w * w)
            kq = -0.5 * ad.rho_air * ad.cda * (1.0 - fb) * sp
            X += kq * u
            Y += kq * v
            Z += kq * w

        # mass matrix: surge-pitch and sway-roll blocks, heave, yaw
        a_u, a_v, a_w, a_p, a_q, a_r = self.added
        m11 = m + fb * a_u
        m15 = m * dz + fb * self.c_uq
        m55 = Iyo + fb * a_q
        det = m11 * m55 - m15 * m15
        du = (m55 * X - m15 * M) / det
        dq = (m11 * M - m15 * X) / det
        m22 = m + fb * a_v
        m24 = -m * dz + fb * self.c_vp
        m44 = Ixo + fb * a_p
        det = m22 * m44 - m24 * m24
        dv = (m44 * Y - m24 * K) / det
        dp = (m22 * K - m24 * Y) / det
        dw = Z / (m + fb * a_w)
        dr = N / (Izz + fb * a_r)

        # kinematics
        dx = R11 * u + R12 * v + R13 * w
        dy = R21 * u + R22 * v + R23 * w
        dzp = R31 * u + R32 * v + R33 * w
        dqx = 0.5 * (qw * p + qy * r - qz * q)
        dqy = 0.5 * (qw * q + qz * p - qx * r)
        dqz = 0.5 * (qw * r + qx * q - qy * p)
        dqw = -0.5 * (qx * p + qy * q + qz * r)
        return [dx, dy, dzp, dqx, dqy, dqz, dqw, du, dv, dw, dp, dq, dr, *d_motor, d_beta]

    def mass_matrix(self, beta: float, fb: float) -> np.ndarray:
        """The 6x6 mass matrix ``M_RB + f_b M_A`` the right-hand side inverts (for checks)."""
        dz, Ixx, Iyy, Izz = self.morph(beta)
        m = self.p["m"]
        a = self.added
        M = np.diag([m + fb * a[0], m + fb * a[1], m + fb * a[2], Ixx + m * dz * dz + fb * a[3],
                     Iyy + m * dz * dz + fb * a[4], Izz + fb * a[5]])
        M[0, 4] = M[4, 0] = m * dz + fb * self.c_uq
        M[1, 3] = M[3, 1] = -m * dz + fb * self.c_vp
        return M

    def wrench(self, t: float, s, cmd) -> np.ndarray:
        """Generalised force ``M nu'`` (every force and velocity term) at a state (for checks)."""
        s = np.asarray(s, dtype=float)
        fb, _ = self.wetness(t, s)
        beta = float(cmd[4]) if self.config.servo_rate is None else float(s[21])
        return self.mass_matrix(beta, fb) @ np.array(self.deriv(t, s, [float(c) for c in cmd])[7:13])

    def step(self, t: float, s: np.ndarray, cmd, h: float) -> np.ndarray:
        """One classical RK4 step of length ``h`` (command held), quaternion renormalised."""
        cmd = [float(c) for c in cmd]
        k1 = np.array(self.deriv(t, s, cmd))
        k2 = np.array(self.deriv(t + 0.5 * h, s + (0.5 * h) * k1, cmd))
        k3 = np.array(self.deriv(t + 0.5 * h, s + (0.5 * h) * k2, cmd))
        k4 = np.array(self.deriv(t + h, s + h * k3, cmd))
        out = s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        out[3:7] /= math.sqrt(float(out[3:7] @ out[3:7]))
        if self.config.motor_dynamics is None:
            out[13:17] = cmd[0:4]
        if self.config.servo_rate is None:
            out[21] = cmd[4]
        self.update_discrete(t + h, out)
        return out

    def outputs(self, s) -> list[float]:
        """``x y z phi theta psi u v w p q r`` of a state."""
        phi, theta, psi = euler_from_quaternion(*(float(v) for v in s[3:7]))
        return [float(s[0]), float(s[1]), float(s[2]), phi, theta, psi, *(float(v) for v in s[7:13])]


def _rotation(qx, qy, qz, qw):
    """Row-major body-to-earth rotation of a scalar-last unit quaternion."""
    return (1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw),
            2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),
            2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy))
