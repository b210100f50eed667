"""Hydrodynamics the paper leaves out: hull drag, the tilting units' hydrodynamics, a hull that
wets gradually.

Each class holds its settings (magnitudes of a 0.7-kg vehicle of :data:`vehicle.SHAPE`) and the
terms it adds to the plant's equations; the plant (:mod:`tests.sealed.plant`) calls them with
its context (``ctx``: the state, the rotation, the velocity relative to the water ``ctx.vr``, the
hull's wet share ``ctx.fh``, each unit's wet share ``ctx.wet``...). Wrenches are
``[X, Y, Z, K, M, N]`` in body axes about the CoB, on the right-hand side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import rigid
from .vehicle import SHAPE

__all__ = ["HullDrag", "UnitHydro", "WettingHull", "cap_fraction"]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@dataclass(frozen=True)
class HullDrag:
    """``quadratic_damping``: the hull's viscous (form) drag and the arms' drag in rotation.

    Translation: the vector form of Morison's drag term (Chakrabarti 1987, *Hydrodynamics of
    Offshore Structures*, ch. 6; Faltinsen 1990, *Sea Loads on Ships and Offshore Structures*,
    ch. 7), each body axis with its projected area and drag coefficient and the magnitude of
    the whole relative velocity at the hull's centroid ``r_h``,
    ``F_j = -1/2 rho C_j A_j |V_r| V_r,j``, ``M = r_h x F``; the ellipsoidal hull of
    :data:`vehicle.SHAPE` shows ``A_x = A_y = pi b c`` and ``A_z = pi a b``; ``C_x = C_y = 0.8``
    (a bluff ellipsoid with motors and arms protruding) and ``C_z = 1.1`` (broadside, Hoerner
    1965, *Fluid-Dynamic Drag*, ch. 3).

    Rotation: strip theory along the four arms (from the hull's rim ``r_0 = a`` to ``l``), each
    strip with the cross-flow drag ``1/2 rho C_D b dr (omega r_perp)^2``: yaw
    ``N = -1/2 rho C_D h_arm (l^4 - r_0^4) r|r|`` (the arm's height faces the flow), roll and pitch
    ``-1/2 rho C_D w_arm (l^4 - r_0^4) / (2 sqrt 2) p|p|`` (the arms lie at 45 degrees to both
    axes; their width faces the flow), ``C_D = 1.2`` (a rectangular section, Hoerner).

    Acts on the wet share ``ctx.fh`` of the hull.
    """

    c_axes: tuple[float, float, float] = (0.8, 0.8, 1.1)
    c_arm: float = 1.2

    def coefficients(self, p, rho: float):
        """``(k_x, k_y, k_z, k_roll, k_pitch, k_yaw)``: ``1/2 rho C A`` (kg/m) and the arms' (kg m^2)."""
        a, b, c = SHAPE.hull_axes
        areas = (math.pi * b * c, math.pi * a * c, math.pi * a * b)
        kx, ky, kz = (0.5 * rho * cj * aj for cj, aj in zip(self.c_axes, areas))
        span = p["l"] ** 4 - a ** 4
        k_rp = 0.5 * rho * self.c_arm * SHAPE.arm_width * span / (2.0 * math.sqrt(2.0))
        k_yaw = 0.5 * rho * self.c_arm * SHAPE.arm_height * span
        return kx, ky, kz, k_rp, k_rp, k_yaw

    def wrench(self, ctx) -> list[float]:
        f = ctx.fh
        if f <= 0.0:
            return [0.0] * 6
        kx, ky, kz, kr, kp, kn = ctx.cache(self, self.coefficients, ctx.p, ctx.rho)
        rh = ctx.hull_centroid
        om = ctx.om
        wr = _cross(om, rh)
        vx, vy, vz = ctx.vr[0] + wr[0], ctx.vr[1] + wr[1], ctx.vr[2] + wr[2]
        sp = math.sqrt(vx * vx + vy * vy + vz * vz)
        F = (-f * kx * sp * vx, -f * ky * sp * vy, -f * kz * sp * vz)
        Mh = _cross(rh, F)
        p_, q_, r_ = om
        return [F[0], F[1], F[2], Mh[0] - f * kr * p_ * abs(p_), Mh[1] - f * kp * q_ * abs(q_),
                Mh[2] - f * kn * r_ * abs(r_)]


@dataclass(frozen=True)
class UnitHydro:
    """``beta_hydrodynamics``: each tilting unit as a disc normal to its thrust axis.

    A disc moving along its normal meets form drag ``1/2 rho C_n A |v_n| v_n`` (``C_n = 1.12``,
    Hoerner 1965, ch. 3) and carries the added mass of a disc, ``C_a 8/3 rho R^3`` (Newman 1977,
    *Marine Hydrodynamics*, ch. 4; ``C_a = 0.5`` for the open guard and hub: a perforated disc's
    added mass falls with its open area, Sarpkaya and Isaacson 1981, *Mechanics of Wave Forces
    on Offshore Structures*), both along ``t_i``, at the hub ``r_i``, with ``v_n = t_i . (v_r +
    omega x r_i)``. In the generalised coordinates the disc's added mass is ``mu g_i g_i^T`` with
    ``g_i = [t_i; r_i x t_i]``; its Kirchhoff (Coriolis) terms follow from it (Fossen 2011,
    *Handbook of Marine Craft Hydrodynamics and Motion Control*, (6.43)).

    Table I's CFD was run at one tilt; the units' part of it is taken at ``beta_ref`` (units
    horizontal). The plant adds the difference between the units at ``beta`` and at ``beta_ref``,
    so the model is right at ``beta_ref`` and wrong elsewhere. Acts on each unit's wet share
    ``ctx.wet[i]``. ``beta_dot`` terms (the units' own motion) are left out, as in the model.
    """

    c_normal: float = 1.12
    c_added: float = 0.5
    beta_ref: float = 0.0

    def _mu(self, rho):
        R = SHAPE.unit_radius
        return self.c_added * 8.0 / 3.0 * rho * R ** 3, 0.5 * rho * self.c_normal * math.pi * R * R

    def _g(self, beta, hubs):
        return [(*t, *_cross(r, t)) for t, r in zip(rigid.thrust_axes(beta), hubs)]

    def mass(self, ctx) -> np.ndarray | None:
        """The added-mass change ``sum_i w_i mu (g_i g_i^T - g0_i g0_i^T)`` (6x6)."""
        if max(ctx.wet) <= 0.0:
            return None
        mu, _ = self._mu(ctx.rho)
        key = (ctx.beta, tuple(ctx.wet))
        hit = ctx.memo.get(("unit_mass", self))
        if hit is not None and hit[0] == key:
            return hit[1]
        g = np.array(self._g(ctx.beta, ctx.hubs))
        g0 = np.array(self._g(self.beta_ref, ctx.hubs))
        w = np.array(ctx.wet) * mu
        dM = (g.T * w) @ g - (g0.T * w) @ g0
        ctx.memo[("unit_mass", self)] = (key, dM)
        return dM

    def wrench(self, ctx) -> list[float]:
        out = [0.0] * 6
        if max(ctx.wet) <= 0.0:
            return out
        _, kd = self._mu(ctx.rho)
        om, vr = ctx.om, ctx.vr
        axes0 = rigid.thrust_axes(self.beta_ref)
        for i in range(4):
            w = ctx.wet[i]
            if w <= 0.0:
                continue
            r = ctx.hubs[i]
            wr = _cross(om, r)
            vi = (vr[0] + wr[0], vr[1] + wr[1], vr[2] + wr[2])
            F = [0.0, 0.0, 0.0]
            for t, sign in ((ctx.axes[i], 1.0), (axes0[i], -1.0)):
                vn = t[0] * vi[0] + t[1] * vi[1] + t[2] * vi[2]
                k = -sign * w * kd * abs(vn) * vn
                F[0] += k * t[0]
                F[1] += k * t[1]
                F[2] += k * t[2]
            Mi = _cross(r, F)
            for j in range(3):
                out[j] += F[j]
                out[3 + j] += Mi[j]
        dM = self.mass(ctx)
        if dM is not None:  # Kirchhoff terms of the added-mass change, -[w x a; v_r x a + w x b]
            nu = np.array([*vr, *om])
            ab = dM @ nu
            a, b = tuple(ab[:3]), tuple(ab[3:])
            fa = _cross(om, a)
            ma = _cross(vr, a)
            mb = _cross(om, b)
            for j in range(3):
                out[j] -= fa[j]
                out[3 + j] -= ma[j] + mb[j]
        return out


def cap_fraction(x: float) -> tuple[float, float, float]:
    """For a unit ball cut by a plane ``x`` radii beyond its centre on the wet side:
    ``(volume share, d share / dx, centroid distance from the centre)``.

    The wet cap has height ``h = 1 + x``; its volume share is ``h^2 (3 - h) / 4`` and its
    centroid lies ``3 (2 - h)^2 / (4 (3 - h))`` from the centre (a spherical cap).
    """
    if x <= -1.0:
        return 0.0, 0.0, 1.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0
    h = 1.0 + x
    return h * h * (3.0 - h) / 4.0, 3.0 * h * (2.0 - h) / 4.0, 3.0 * (2.0 - h) ** 2 / (4.0 * (3.0 - h))


@dataclass(frozen=True)
class WettingHull:
    """``partial_submersion``: the hull and the units wet gradually as they cross the surface.

    The fuselage is the ellipsoid of :data:`vehicle.SHAPE` (semi-axes ``S = diag(a, b, c)``,
    centred on its centroid ``r_h``). A plane cuts an ellipsoid as the affine image of a plane
    cutting the unit ball, so with ``n = R^T e_3`` and the centroid's depth ``d_h = z + n . r_h``
    the wet share is the ball's cap share at ``x = d_h / |S n|`` and the wet part's centroid is
    ``r_h + S m c(x)``, ``m = S n / |S n|`` (:func:`cap_fraction`): the hull's buoyancy
    ``rho g V_f f`` acts there (Archimedes; the metacentric moment of a floating hull, Fossen
    2011, ch. 4). Each unit's volume ``V_p`` wets linearly across its height at its own centroid.
    The hull's added mass and linear damping scale with its wet share ``f`` (Faltinsen 1990,
    ch. 3, strip-wise added mass), and while ``f`` grows the water taking up the added mass
    gets its momentum from the body: ``-f_dot M_A nu_r`` for ``f_dot > 0`` (von Karman 1929,
    water entry; Faltinsen 2005, *Hydrodynamics of High-Speed Marine Vehicles*, ch. 8). Leaving
    the water, that momentum is shed in the wake, not returned (no term).
    """

    def state(self, ctx):
        """``(f, f_dot, buoyancy force (3), buoyancy moment (3))`` in body axes."""
        p = ctx.p
        a, b, c = SHAPE.hull_axes
        n, om = ctx.n, ctx.om
        rh = ctx.hull_centroid
        Sn = (a * n[0], b * n[1], c * n[2])
        sig = math.sqrt(Sn[0] ** 2 + Sn[1] ** 2 + Sn[2] ** 2)
        dh = ctx.s[2] + n[0] * rh[0] + n[1] * rh[1] + n[2] * rh[2]
        x = dh / sig
        f, dfdx, dist = cap_fraction(x)
        # rate of x: d_h' = z' + n' . r_h, n' = n x omega, sigma' = (S n) . (S n') / sigma
        ndot = _cross(n, om)
        v = ctx.v
        zdot = n[0] * v[0] + n[1] * v[1] + n[2] * v[2]
        dhdot = zdot + ndot[0] * rh[0] + ndot[1] * rh[1] + ndot[2] * rh[2]
        sigdot = (Sn[0] * a * ndot[0] + Sn[1] * b * ndot[1] + Sn[2] * c * ndot[2]) / sig
        fdot = dfdx * (dhdot - x * sigdot) / sig
        rho_g = ctx.rho * p["g"]
        up = (-n[0], -n[1], -n[2])
        Bh = rho_g * p["V_f"] * f
        rc = (rh[0] + a * Sn[0] / sig * dist, rh[1] + b * Sn[1] / sig * dist, rh[2] + c * Sn[2] / sig * dist)
        F = [Bh * up[0], Bh * up[1], Bh * up[2]]
        M = list(_cross(rc, F))
        hu = SHAPE.unit_height
        for rj in ctx.unit_centroids:
            dj = ctx.s[2] + n[0] * rj[0] + n[1] * rj[1] + n[2] * rj[2]
            fj = min(1.0, max(0.0, dj / hu + 0.5))
            if fj <= 0.0:
                continue
            Bj = rho_g * p["V_p"] * fj
            Fj = (Bj * up[0], Bj * up[1], Bj * up[2])
            Mj = _cross(rj, Fj)
            for k in range(3):
                F[k] += Fj[k]
                M[k] += Mj[k]
        return f, fdot, F, M
