"""A plain numpy implementation of the same rhs, written apart from the CasADi model.

Two uses: the baseline of the benchmarks (``rhs_speedup_vs_numpy``, ``trim_speedup_vs_scipy``)
and an independent computation the tests compare the CasADi Functions with. It shares no code
with :mod:`model.dynamics`: the Newton-Euler terms are written out with numpy here.
"""

from __future__ import annotations

import math

import numpy as np

from .parameters import NAMES

__all__ = ["NumpyModel", "rot_zyx"]

_IDX = {n: i for i, n in enumerate(NAMES)}
_EX = np.array([1.0, -1.0, 1.0, -1.0])
_EY = np.array([-1.0, 1.0, 1.0, -1.0])
_EPSI = np.array([1.0, 1.0, -1.0, -1.0])
_SX = np.array([1.0, -1.0, 1.0, -1.0])  # forward signs of motors 1..4 (PX4 quad-X)
_SY = np.array([1.0, -1.0, -1.0, 1.0])  # right signs


def rot_zyx(phi, theta, psi):
    """Body-to-earth rotation of ZYX Euler angles, (1) as derived (numpy)."""
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    return np.array(
        [
            [cp * ct, cp * st * sf - sp * cf, sp * sf + cp * cf * st],
            [sp * ct, sp * st * sf + cp * cf, -cp * sf + sp * cf * st],
            [-st, ct * sf, ct * cf],
        ]
    )


def _cross(a, b):
    """Cross product of two 3-vectors (np.cross is slow on small arrays)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


class NumpyModel:
    """The model's rhs for one parameter vector, with numpy.

    Parameters
    ----------
    p : sequence of float
        Parameter vector in :data:`model.parameters.NAMES` order.
    """

    def __init__(self, p):
        self.p = np.asarray(p, dtype=float)
        g = self._get
        self._MA = -np.array(
            [
                [g("X_udot"), 0, 0, 0, g("X_qdot"), 0],
                [0, g("Y_vdot"), 0, g("Y_pdot"), 0, 0],
                [0, 0, g("Z_wdot"), 0, 0, 0],
                [0, g("Y_pdot"), 0, g("K_pdot"), 0, 0],
                [g("X_qdot"), 0, 0, 0, g("M_qdot"), 0],
                [0, 0, 0, 0, 0, g("N_rdot")],
            ]
        )
        self._D = np.array([g(n) for n in ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r")])

    def _get(self, name):
        return self.p[_IDX[name]]

    def morphing(self, beta):
        """``(dz, [Ixx, Iyy, Izz] about the CoG)`` from (16)-(28)."""
        g = self._get
        sb, cb = math.sin(beta), math.cos(beta)
        m, mp = g("m"), g("m_p")
        vp4 = 4 * g("V_p")
        zb = (vp4 * (g("z_bp") * sb + g("d_0")) + g("V_f") * g("z_bf")) / (vp4 + g("V_f"))
        zg = (4 * mp * (g("z_gp") * sb + g("d_0")) + (m - 4 * mp) * g("z_gf")) / m
        h = g("z_gp") * cb  # horizontal offset of a unit's CoG, perpendicular to its arm
        l = g("l")
        x_u = (l + h) / math.sqrt(2)  # |x| of each unit's CoG
        y_u = (l - h) / math.sqrt(2)  # |y|
        z_u = g("z_gp") * sb + g("d_0") - zg  # height above the CoG
        It, Ia = g("I_xxp"), g("I_zzp")  # transverse (= I_yyp in Table I) and axial
        # a unit's tensor about its CoG: It 1 + (Ia - It) t t^T, t = (cb h_i, -sb)
        unit_xx = It + (Ia - It) * cb * cb / 2
        unit_zz = It + (Ia - It) * sb * sb
        mf, dzf = m - 4 * mp, g("z_gf") - zg
        Ixx = g("I_xxf") + mf * dzf**2 + 4 * (unit_xx + mp * (y_u**2 + z_u**2))
        Iyy = g("I_yyf") + mf * dzf**2 + 4 * (unit_xx + mp * (x_u**2 + z_u**2))
        Izz = g("I_zzf") + 4 * (unit_zz + mp * (x_u**2 + y_u**2))
        return zb - zg, np.array([Ixx, Iyy, Izz])

    def wrench(self, beta, omega, wet_props):
        """Propulsion force and moment about the CoB."""
        g = self._get
        KT = g("K_1T") if wet_props else g("K_0T")
        KM = g("K_1M") if wet_props else g("K_0M")
        u = np.asarray(omega) * np.abs(omega)
        sb, cb = math.sin(beta), math.cos(beta)
        a = g("l") / math.sqrt(2)
        t = np.stack([cb * _EX / math.sqrt(2), cb * _EY / math.sqrt(2), -sb * np.ones(4)])  # 3x4
        r = np.stack([_SX * a, _SY * a, -g("z_t") * np.ones(4)])
        f = KT * t * u
        mom = np.stack([r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]])
        mom = mom + _EPSI * KM * u * t
        return np.concatenate([f.sum(axis=1), mom.sum(axis=1)])

    def nu_dot(self, nu, down_b, beta, omega, tau_ext, medium):
        """Body accelerations of (5) in the given medium (0 air, 1 transition, 2 water)."""
        g = self._get
        k = 1.0 if medium >= 1 else 0.0
        m = g("m")
        dz, Ig = self.morphing(beta)
        v, w = nu[:3], nu[3:]
        rg = np.array([0.0, 0.0, dz])
        Io = np.diag(Ig) + m * (dz * dz * np.diag([1.0, 1.0, 0.0]))
        M = k * self._MA
        M[0:3, 0:3] += m * np.eye(3)
        M[0, 4] += m * dz
        M[1, 3] -= m * dz
        M[3, 1] -= m * dz
        M[4, 0] += m * dz
        M[3:6, 3:6] += Io
        # rigid-body Coriolis as Newton-Euler about the CoB:
        #   m (w x v + w x (w x r_g)),  w x (Io w) + m r_g x (w x v)
        wxv = _cross(w, v)
        f_c = m * (wxv + _cross(w, _cross(w, rg)))
        m_c = _cross(w, Io @ w) + m * _cross(rg, wxv)
        # added-mass Coriolis (Fossen): [w x a; v x a + w x b], a,b = M_A nu
        ab = self._MA @ nu
        a_, b_ = ab[:3], ab[3:]
        f_a = _cross(w, a_)
        m_a = _cross(v, a_) + _cross(w, b_)
        G = m * g("g")
        f_g = (G - k * g("B")) * down_b
        m_g = _cross(rg, G * down_b)
        rhs = self.wrench(beta, omega, medium >= 2) + np.asarray(tau_ext)
        rhs[:3] += f_g - f_c - k * (f_a + self._D[:3] * v)
        rhs[3:] += m_g - m_c - k * (m_a + self._D[3:] * w)
        return np.linalg.solve(M, rhs)

    def rhs_euler(self, x, u, medium):
        """``x_dot`` of the 12-state Euler form."""
        phi, theta = x[3], x[4]
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
        R = rot_zyx(phi, theta, x[5])
        T = np.array([[1, sf * st / ct, cf * st / ct], [0, cf, -sf], [0, sf / ct, cf / ct]])
        nu = np.asarray(x[6:12], dtype=float)
        acc = self.nu_dot(nu, R[2], u[4], u[0:4], u[5:11], medium)
        return np.concatenate([R @ nu[:3], T @ nu[3:], acc])
