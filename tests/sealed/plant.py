"""The sealed plant: Newton-Euler about the CoB with the fluid's terms, in plain floats.

Written from the paper, its errata and Fossen (2011, *Handbook of Marine Craft Hydrodynamics
and Motion Control*), not from ``model/``. Moments are about the CoB (the body origin); the
CoG lies ``r_g = (0, 0, dz(beta))`` below it (:mod:`tests.sealed.rigid`)::

    m (v' + w' x r_g) + f M_A,v nu_r'   = F - m (w x v + w x (w x r_g)) - [w x a]
    I_o w' + m r_g x v' + f M_A,w nu_r' = M - w x I_o w - m r_g x (w x v) - [v_r x a + w x b]

with ``I_o = I_g + m dz^2 (x, y)``, ``[a; b] = f M_A nu_r`` (Kirchhoff's terms, the paper's
(34)-(35); M_A of (33), symmetric: errata E6), the weight ``m g n`` at the CoG (``n = R^T e_3``),
the buoyancy ``-f B n`` at the CoB, the linear damping ``-f D nu_r`` of (36), and each propeller
``f_i = K_T u_i t_i`` at its hub with the reaction torque ``K_M e_psi,i u_i t_i``,
``u_i = Omega_i |Omega_i|``. ``f`` is the hull's wet share (1 or 0 by the project's law unless
the hull wets gradually), ``nu_r = nu - nu_c`` the velocity relative to the water (``nu_c = 0``
without a current). Each propeller has its own share of the water coefficients ``K_1T, K_1M``
(the switching law of :mod:`tests.sealed.surface`). The effects add their terms; the mass
matrix's surge-pitch and sway-roll 2x2 blocks are solved by hand unless an effect fills it.

Integration: classical RK4 with the commands held; a change of the discrete state (the
project's medium, a switching law's flags, the first entry) is located inside the step by
bisection, as the project's simulator does, and the step goes on from there.
"""

from __future__ import annotations

import math

import numpy as np

from . import rigid
from .config import PlantConfig
from .state import BETA, BETA_DOT, HELD_WATER, NX, rotation
from .surface import AIR, WATER, ClingBand, ShallowSwitch, next_medium
from .vehicle import TABLE_I, water_density

__all__ = ["Plant", "Context"]


class Context:
    """What the effects read at one evaluation of the right-hand side (set by :class:`Plant`)."""

    __slots__ = ("p", "rho", "memo", "t", "s", "R", "n", "v", "om", "vr", "beta", "axes", "hubs",
                 "hub_depths", "hull_centroid", "unit_centroids", "fh", "wet", "Omega", "air", "medium")

    def cache(self, owner, fn, *args):
        """``fn(*args)`` computed once per plant for ``owner`` (constant coefficients)."""
        key = ("cache", owner)
        if key not in self.memo:
            self.memo[key] = fn(*args)
        return self.memo[key]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


class Plant:
    """One sealed plant (see the module docstring).

    Parameters
    ----------
    config : PlantConfig
    event_tol : float
        Time resolution (s) of a located change of the discrete state.
    """

    def __init__(self, config: PlantConfig | None = None, event_tol: float = 1e-6):
        self.config = c = config or PlantConfig()
        self.p = p = c.params
        self.event_tol = event_tol
        self.rho = water_density(p)
        self.hubs = rigid.hub_positions(p)
        self.MA = (-p["X_udot"], -p["Y_vdot"], -p["Z_wdot"], -p["K_pdot"], -p["M_qdot"], -p["N_rdot"])
        self.MA_uq, self.MA_vp = -p["X_qdot"], -p["Y_pdot"]
        self.D = (p["X_u"], p["Y_v"], p["Z_w"], p["K_p"], p["M_q"], p["N_r"])
        self.memo: dict = {}
        self._geom = (None, None)
        if c.battery is not None:
            self.v_ref = c.battery.reference(p["m"] * p["g"] / 4.0, self.rho)

    # -- discrete state: (project medium, four switching flags, propellers have entered) --------
    def initial_discrete(self, s) -> tuple:
        """The discrete state of a fresh plant at state ``s``."""
        medium = next_medium(None, float(s[2]), self.p["z_delta"], self.p["z_hyst"])
        flags = self._flags((0, 0, 0, 0) if medium < WATER else (1, 1, 1, 1), s, initial=True)
        return (medium, flags, medium == WATER)

    def _flags(self, flags, s, initial=False):
        law = self.config.switching
        if not law.discrete:
            return (0, 0, 0, 0)
        R = rotation(*(float(v) for v in s[3:7]))
        z = float(s[2])
        depths = [z + R[6] * r[0] + R[7] * r[1] + R[8] * r[2] for r in self.hubs]
        if isinstance(law, ShallowSwitch):
            return law.update(flags, depths, z)
        assert isinstance(law, ClingBand)
        if initial:
            return tuple(1 if h >= 0.0 else 0 for h in depths)
        return law.update(flags, depths)

    def discrete(self, d: tuple, s) -> tuple:
        """The discrete state after the continuous state reaches ``s`` from ``d``."""
        medium = next_medium(d[0], float(s[2]), self.p["z_delta"], self.p["z_hyst"])
        return (medium, self._flags(d[1], s), d[2] or medium == WATER)

    def jump(self, before: tuple, after: tuple, s: np.ndarray) -> np.ndarray:
        """The continuous state just after a discrete change (water held once out of it)."""
        hw = self.config.held_water
        if hw is not None and before[0] != AIR and after[0] == AIR:
            s = s.copy()
            s[HELD_WATER] = hw.mass
        return s

    # -- geometry at a tilt (remembered for the last tilt) ----------------------------------
    def geometry(self, beta: float):
        """``(dz, I_xx, I_yy, I_zz, thrust axes, hull centroid, unit centroids)`` at ``beta``."""
        if self._geom[0] == beta:
            return self._geom[1]
        p = self.p
        out = (*rigid.mass_properties(p, beta), rigid.thrust_axes(beta), rigid.hull_centroid(p, beta),
               rigid.unit_centroids(p, beta))
        self._geom = (beta, out)
        return out

    # -- the right-hand side ----------------------------------------------------------------
    def context(self, t: float, s, cmd, d: tuple) -> Context:
        """The context of an evaluation, without the forces (for the effects and the checks)."""
        c, p = self.config, self.p
        s = s if isinstance(s, list) else [float(v) for v in s]
        ctx = Context()
        ctx.p, ctx.rho, ctx.memo, ctx.t, ctx.s = p, self.rho, self.memo, t, s
        R = rotation(s[3], s[4], s[5], s[6])
        ctx.R, ctx.n = R, (R[6], R[7], R[8])
        ctx.v, ctx.om = (s[7], s[8], s[9]), (s[10], s[11], s[12])
        ctx.beta = s[BETA] if c.servo is not None else cmd[4]
        _, _, _, _, axes, rh, ru = self.geometry(ctx.beta)
        ctx.axes, ctx.hubs, ctx.hull_centroid, ctx.unit_centroids = axes, self.hubs, rh, ru
        z, n = s[2], ctx.n
        ctx.hub_depths = [z + n[0] * r[0] + n[1] * r[1] + n[2] * r[2] for r in self.hubs]
        ctx.medium = d[0]
        ctx.fh = 1.0 if d[0] != AIR else 0.0
        ctx.wet = c.switching.wetness(d[0], d[1], ctx.hub_depths, axes, n)
        ctx.air = s[19:23]
        ctx.vr = ctx.v
        ctx.Omega = s[13:17]
        return ctx

    def voltage_gain(self, ctx: Context, cmd) -> tuple[float, float]:
        """``(V / V_ref, I)``: the battery's voltage over the ESCs' calibration voltage, and its
        current (A); ``(1, 0)`` without the battery effect. The current is taken from the
        commanded speeds' thrusts (the ESCs' demand)."""
        bat = self.config.battery
        if bat is None:
            return 1.0, 0.0
        p = self.p
        KT0, KT1 = p["K_0T"], p["K_1T"]
        thrusts = [(KT0 + wi * (KT1 - KT0)) * wc * abs(wc) for wi, wc in zip(ctx.wet, cmd[0:4])]
        current = bat.current(thrusts, ctx.wet, ctx.s[23], self.rho)
        return bat.voltage(current, ctx.s[23]) / self.v_ref, current

    def deriv(self, t: float, s, cmd, d: tuple) -> list[float]:
        """``ds/dt`` at time ``t``, state ``s``, commands ``[omega1..4, beta]``, discrete state ``d``."""
        c, p = self.config, self.p
        s = s if isinstance(s, list) else s.tolist()
        ctx = self.context(t, s, cmd, d)
        u, v, w = ctx.v
        P, Q, Rr = ctx.om
        n, R = ctx.n, ctx.R
        dz, Ixx, Iyy, Izz, axes, rh, _ = self.geometry(ctx.beta)

        # hull wetness and buoyancy
        if c.wetting is not None:
            f, fdot, Fb, Mb = c.wetting.state(ctx)
            ctx.fh = f
        else:
            f, fdot = ctx.fh, 0.0
            Bf = f * p["B"]
            Fb, Mb = (-Bf * n[0], -Bf * n[1], -Bf * n[2]), (0.0, 0.0, 0.0)
        wet_any = f > 0.0 or max(ctx.wet) > 0.0

        # water velocity
        dvc = (0.0, 0.0, 0.0)
        if c.current is not None and wet_any:
            vc, dvc = c.current.velocity(ctx)
            ctx.vr = (u - vc[0], v - vc[1], w - vc[2])
        ur, vr_, wr = ctx.vr

        # motor speeds
        gain, current = self.voltage_gain(ctx, cmd)
        KT0, KT1, KM0, KM1 = p["K_0T"], p["K_1T"], p["K_0M"], p["K_1M"]
        if c.motors is None:
            ctx.Omega = [gain * wc for wc in cmd[0:4]]

        # propeller coefficients and inputs
        loss = c.thrust_loss.factors(ctx) if c.thrust_loss is not None else (1.0, 1.0, 1.0, 1.0)
        uT = [O * abs(O) for O in ctx.Omega]
        uQ = list(uT)
        if c.inflow is not None:
            duT, duQ = c.inflow.corrections(ctx)
            uT = [a + b for a, b in zip(uT, duT)]
            uQ = [a + b for a, b in zip(uQ, duQ)]
        KT, KM = [], []
        for i in range(4):
            wi = ctx.wet[i]
            dmg = c.damage.factor(i, d[2]) if c.damage is not None else 1.0
            KT.append(dmg * (KT0 * (1.0 - wi) + KT1 * wi * loss[i]))
            KM.append(dmg * (KM0 * (1.0 - wi) + KM1 * wi * loss[i]))

        # rigid body (with any water held in the frame, a point mass on the axis at the hull centroid)
        m = p["m"]
        mz = m * dz
        Ixo, Iyo = Ixx + m * dz * dz, Iyy + m * dz * dz
        if c.held_water is not None and d[0] == AIR:
            mw = s[HELD_WATER]
            m, mz = m + mw, mz + mw * rh[2]
            Ixo, Iyo = Ixo + mw * rh[2] ** 2, Iyo + mw * rh[2] ** 2
        g = p["g"]
        X, Y, Z = m * g * n[0] + Fb[0], m * g * n[1] + Fb[1], m * g * n[2] + Fb[2]
        K, M, N = -mz * g * n[1] + Mb[0], mz * g * n[0] + Mb[1], Mb[2]
        cx, cy, cz = Q * w - Rr * v, Rr * u - P * w, P * v - Q * u  # w x v
        X -= m * cx + Rr * P * mz
        Y -= m * cy + Rr * Q * mz
        Z -= m * cz - (P * P + Q * Q) * mz
        K -= Q * Izz * Rr - Rr * Iyo * Q - mz * cy
        M -= Rr * Ixo * P - P * Izz * Rr + mz * cx
        N -= P * Iyo * Q - Q * Ixo * P

        # fluid: Kirchhoff's added-mass terms, linear damping, the current's rate, water entry
        if f > 0.0:
            A = self.MA
            a1 = A[0] * ur + self.MA_uq * Q
            a2 = A[1] * vr_ + self.MA_vp * P
            a3 = A[2] * wr
            b1 = A[3] * P + self.MA_vp * vr_
            b2 = A[4] * Q + self.MA_uq * ur
            b3 = A[5] * Rr
            X -= f * (Q * a3 - Rr * a2)
            Y -= f * (Rr * a1 - P * a3)
            Z -= f * (P * a2 - Q * a1)
            K -= f * (Q * b3 - Rr * b2 + vr_ * a3 - wr * a2)
            M -= f * (Rr * b1 - P * b3 + wr * a1 - ur * a3)
            N -= f * (P * b2 - Q * b1 + ur * a2 - vr_ * a1)
            D = self.D
            X -= f * D[0] * ur
            Y -= f * D[1] * vr_
            Z -= f * D[2] * wr
            K -= f * D[3] * P
            M -= f * D[4] * Q
            N -= f * D[5] * Rr
            if dvc != (0.0, 0.0, 0.0):
                X += f * A[0] * dvc[0]
                Y += f * A[1] * dvc[1]
                Z += f * A[2] * dvc[2]
                K += f * self.MA_vp * dvc[1]
                M += f * self.MA_uq * dvc[0]
            if fdot > 0.0:
                X -= fdot * a1
                Y -= fdot * a2
                Z -= fdot * a3
                K -= fdot * b1
                M -= fdot * b2
                N -= fdot * b3

        # propellers
        for i in range(4):
            tx, ty, tz = axes[i]
            rx, ry, rz = self.hubs[i]
            k = KT[i] * uT[i]
            fx, fy, fz = k * tx, k * ty, k * tz
            tq = rigid.SPIN[i] * KM[i] * uQ[i]
            X += fx
            Y += fy
            Z += fz
            K += ry * fz - rz * fy + tq * tx
            M += rz * fx - rx * fz + tq * ty
            N += rx * fy - ry * fx + tq * tz

        # effects' wrenches
        tau = [X, Y, Z, K, M, N]
        for eff in (c.hull_drag, c.air_drag, c.unit_hydro):
            if eff is not None:
                for j, val in enumerate(eff.wrench(ctx)):
                    tau[j] += val

        # mass matrix and solve
        A = self.MA
        m11, m22, m33 = m + f * A[0], m + f * A[1], m + f * A[2]
        m44, m55, m66 = Ixo + f * A[3], Iyo + f * A[4], Izz + f * A[5]
        m15, m24 = mz + f * self.MA_uq, -mz + f * self.MA_vp
        dM = c.unit_hydro.mass(ctx) if c.unit_hydro is not None else None
        if dM is None:
            det = m11 * m55 - m15 * m15
            du = (m55 * tau[0] - m15 * tau[4]) / det
            dq = (m11 * tau[4] - m15 * tau[0]) / det
            det = m22 * m44 - m24 * m24
            dv = (m44 * tau[1] - m24 * tau[3]) / det
            dp = (m22 * tau[3] - m24 * tau[1]) / det
            dw = tau[2] / m33
            dr = tau[5] / m66
        else:
            Mm = np.diag([m11, m22, m33, m44, m55, m66])
            Mm[0, 4] = Mm[4, 0] = m15
            Mm[1, 3] = Mm[3, 1] = m24
            du, dv, dw, dp, dq, dr = np.linalg.solve(Mm + dM, np.array(tau)).tolist()

        # kinematics
        qw, qx, qy, qz = s[3], s[4], s[5], s[6]
        out = [R[0] * u + R[1] * v + R[2] * w, R[3] * u + R[4] * v + R[5] * w, R[6] * u + R[7] * v + R[8] * w,
               -0.5 * (qx * P + qy * Q + qz * Rr), 0.5 * (qw * P + qy * Rr - qz * Q),
               0.5 * (qw * Q + qz * P - qx * Rr), 0.5 * (qw * Rr + qx * Q - qy * P),
               du, dv, dw, dp, dq, dr]

        # actuator and effect states
        if c.motors is not None:
            loads = [KM[i] * uQ[i] for i in range(4)]
            cal = TABLE_I["K_1M"] if d[0] == WATER else TABLE_I["K_0M"]
            out += c.motors.accelerations(ctx, cmd[0:4], loads, cal, gain)
        else:
            out += [0.0, 0.0, 0.0, 0.0]
        if c.servo is not None:
            out += [s[BETA_DOT], c.servo.acceleration(s[BETA], s[BETA_DOT], cmd[4], f)]
        else:
            out += [0.0, 0.0]
        out += c.thrust_loss.air_rates(ctx) if c.thrust_loss is not None else [0.0, 0.0, 0.0, 0.0]
        out.append(current)
        out.append(-s[HELD_WATER] / c.held_water.tau if c.held_water is not None else 0.0)
        return out

    # -- integration ------------------------------------------------------------------------
    def _rk4(self, t: float, s: np.ndarray, d: tuple, cmd, h: float) -> np.ndarray:
        k1 = np.array(self.deriv(t, s, cmd, d))
        k2 = np.array(self.deriv(t + 0.5 * h, s + (0.5 * h) * k1, cmd, d))
        k3 = np.array(self.deriv(t + 0.5 * h, s + (0.5 * h) * k2, cmd, d))
        k4 = np.array(self.deriv(t + h, s + h * k3, cmd, d))
        out = s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        out[3:7] /= math.sqrt(float(out[3:7] @ out[3:7]))
        return out

    def settle(self, s: np.ndarray, cmd) -> np.ndarray:
        """``s`` with the ideal actuators set to the command (the effect's state otherwise)."""
        s = s.copy()
        if self.config.motors is None:
            s[13:17] = cmd[0:4]
        if self.config.servo is None:
            s[BETA] = cmd[4]
        return s

    def step(self, t: float, s: np.ndarray, d: tuple, cmd, h: float, _depth: int = 0):
        """One RK4 step of ``h`` seconds with ``cmd`` held; returns ``(state, discrete state)``."""
        cmd = [float(x) for x in cmd]
        s1 = self.settle(self._rk4(t, s, d, cmd, h), cmd)
        d1 = self.discrete(d, s1)
        if d1 == d or _depth > 4:
            return s1, d1
        lo, hi = 0.0, h
        while hi - lo > self.event_tol:
            mid = 0.5 * (lo + hi)
            if self.discrete(d, self._rk4(t, s, d, cmd, mid)) != d:
                hi = mid
            else:
                lo = mid
        s_hi = self.settle(self._rk4(t, s, d, cmd, hi), cmd)
        d_hi = self.discrete(d, s_hi)
        s_hi = self.jump(d, d_hi, s_hi)
        if h - hi <= 1e-12:
            return s_hi, d_hi
        return self.step(t + hi, s_hi, d_hi, cmd, h - hi, _depth + 1)

    def advance(self, t: float, s: np.ndarray, d: tuple, cmd, duration: float, h_max: float):
        """Integrate ``duration`` seconds with ``cmd`` held, in equal steps of at most ``h_max``."""
        steps = max(1, math.ceil(duration / h_max - 1e-9))
        h = duration / steps
        for j in range(steps):
            s, d = self.step(t + j * h, s, d, cmd, h)
        return s, d

    def mass_matrix(self, beta: float, f: float) -> np.ndarray:
        """The 6x6 mass matrix ``M_RB + f M_A`` the right-hand side solves (without effects)."""
        dz, Ixx, Iyy, Izz = self.geometry(beta)[:4]
        m, A = self.p["m"], self.MA
        M = np.diag([m + f * A[0], m + f * A[1], m + f * A[2], Ixx + m * dz * dz + f * A[3],
                     Iyy + m * dz * dz + f * A[4], Izz + f * A[5]])
        M[0, 4] = M[4, 0] = m * dz + f * self.MA_uq
        M[1, 3] = M[3, 1] = -m * dz + f * self.MA_vp
        return M

    @staticmethod
    def size() -> int:
        """Length of the state vector."""
        return NX
