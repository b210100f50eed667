"""Mass properties and geometry of the vehicle at a tilt, from Section II and III-B of the paper.

Heights are measured up from the base plane ``O_base``; body axes are forward-right-down with
the origin at the centre of buoyancy (CoB), the volume-weighted centroid (CONTRACTS). The five
bodies:

- the fuselage: mass ``m - 4 m_p`` with its CoG on the vertical axis at ``z_gf``, volume ``V_f``
  with its centroid at ``z_bf``, inertia ``I_f`` about its CoG;
- four propulsion units (PX4 quad-X: 1 front-right, 2 rear-left, 3 front-left, 4 rear-right),
  each tilting about its arm (horizontal, ``l`` from the axis, at height ``d_0``); its thrust
  axis is ``t = cos(beta) h + sin(beta) up`` with ``h`` the horizontal direction of the paper's
  X and Y rows (``e_x, e_y``); its CoG and centroid lie ``z_gp`` and ``z_bp`` along ``t`` from the
  arm; its own inertia is axisymmetric about ``t`` (``I_xxp = I_yyp``, ``I_zzp`` axial).

The propeller hubs sit at ``(+-l/sqrt2, +-l/sqrt2, -z_t)`` from the CoB for every tilt, as the
paper's (11)-(12) place the force plane.

:func:`mass_properties` is the closed form of the diagonal; :func:`inertia_tensor` is the
explicit parallel-axis sum of the five bodies (a test holds the two together).
"""

from __future__ import annotations

import math

import numpy as np

from .vehicle import SQRT_HALF

__all__ = ["ARM", "HORIZONTAL", "SPIN", "heights", "mass_properties", "inertia_tensor", "thrust_axes",
           "hub_positions", "unit_centroids", "hull_centroid"]

#: signs (x, y) of each arm
ARM = ((1.0, 1.0), (-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0))
#: signs (x, y) of each unit's horizontal thrust at beta = 0 (the paper's e_x, e_y)
HORIZONTAL = ((1.0, -1.0), (-1.0, 1.0), (1.0, 1.0), (-1.0, -1.0))
#: sign of each propeller's reaction torque about its thrust axis (the paper's e_psi)
SPIN = (1.0, 1.0, -1.0, -1.0)


def heights(p, beta: float) -> tuple[float, float, float]:
    """``(z_b, z_g, dz)``: CoB (17) and CoG (18) heights above ``O_base``, and ``dz`` (16)."""
    s = math.sin(beta)
    vu, mu = 4.0 * p["V_p"], 4.0 * p["m_p"]
    z_b = (vu * (p["d_0"] + p["z_bp"] * s) + p["V_f"] * p["z_bf"]) / (vu + p["V_f"])
    z_g = (mu * (p["d_0"] + p["z_gp"] * s) + (p["m"] - mu) * p["z_gf"]) / p["m"]
    return z_b, z_g, z_b - z_g


def mass_properties(p, beta: float) -> tuple[float, float, float, float]:
    """``(dz, I_xx, I_yy, I_zz)``: the CoG below the CoB and the inertia about the CoG at ``beta``.

    Each unit's CoG is ``z_gp`` along its thrust axis from its arm: ``(l + z_gp c)/sqrt2`` from the
    body's y-z plane, ``(l - z_gp c)/sqrt2`` from its x-z plane and ``d_0 + z_gp s - z_g`` above the
    CoG; its own tensor is ``I_t 1 + (I_a - I_t) t t^T``, whose diagonal in body axes is
    ``I_t + (I_a - I_t) c^2/2`` (x, y) and ``I_t + (I_a - I_t) s^2`` (z). The mirror planes of the
    layout cancel every product of inertia.
    """
    c, s = math.cos(beta), math.sin(beta)
    _, z_g, dz = heights(p, beta)
    m_f = p["m"] - 4.0 * p["m_p"]
    fus = m_f * (p["z_gf"] - z_g) ** 2
    ax = (p["l"] + p["z_gp"] * c) * SQRT_HALF
    ay = (p["l"] - p["z_gp"] * c) * SQRT_HALF
    up = p["d_0"] + p["z_gp"] * s - z_g
    It, Ia = p["I_xxp"], p["I_zzp"]
    own_xy = It + (Ia - It) * c * c / 2.0
    own_z = It + (Ia - It) * s * s
    mp = p["m_p"]
    Ixx = p["I_xxf"] + fus + 4.0 * (own_xy + mp * (ay * ay + up * up))
    Iyy = p["I_yyf"] + fus + 4.0 * (own_xy + mp * (ax * ax + up * up))
    Izz = p["I_zzf"] + 4.0 * (own_z + mp * (ax * ax + ay * ay))
    return dz, Ixx, Iyy, Izz


def thrust_axes(beta: float) -> list[tuple[float, float, float]]:
    """Each unit's thrust axis in body axes (FRD) at tilt ``beta``."""
    c, s = math.cos(beta), math.sin(beta)
    return [(c * hx * SQRT_HALF, c * hy * SQRT_HALF, -s) for hx, hy in HORIZONTAL]


def hub_positions(p) -> list[tuple[float, float, float]]:
    """Propeller hubs relative to the CoB: ``(+-l/sqrt2, +-l/sqrt2, -z_t)``."""
    a = p["l"] * SQRT_HALF
    return [(sx * a, sy * a, -p["z_t"]) for sx, sy in ARM]


def unit_centroids(p, beta: float) -> list[tuple[float, float, float]]:
    """Each unit's volume centroid relative to the CoB (its buoyancy acts there)."""
    z_b, _, _ = heights(p, beta)
    c, s = math.cos(beta), math.sin(beta)
    a = p["l"] * SQRT_HALF
    out = []
    for (sx, sy), (hx, hy) in zip(ARM, HORIZONTAL):
        out.append((sx * a + p["z_bp"] * c * hx * SQRT_HALF, sy * a + p["z_bp"] * c * hy * SQRT_HALF,
                    -(p["d_0"] + p["z_bp"] * s - z_b)))
    return out


def hull_centroid(p, beta: float) -> tuple[float, float, float]:
    """The fuselage's volume centroid relative to the CoB (``z_b - z_bf`` below it)."""
    z_b, _, _ = heights(p, beta)
    return (0.0, 0.0, z_b - p["z_bf"])


def inertia_tensor(p, beta: float) -> np.ndarray:
    """The 3x3 inertia about the CoG, body axes, as the parallel-axis sum of the five bodies."""
    _, z_g, _ = heights(p, beta)
    s = math.sin(beta)

    def shifted(mass, d):
        d = np.asarray(d, dtype=float)
        return mass * (float(d @ d) * np.eye(3) - np.outer(d, d))

    I = np.diag([p["I_xxf"], p["I_yyf"], p["I_zzf"]]) + shifted(p["m"] - 4 * p["m_p"], (0, 0, -(p["z_gf"] - z_g)))
    a = p["l"] * SQRT_HALF
    for (sx, sy), t in zip(ARM, thrust_axes(beta)):
        t = np.array(t)
        arm = np.array([sx * SQRT_HALF, sy * SQRT_HALF, 0.0])
        side = np.cross(t, arm)
        own = p["I_xxp"] * np.outer(arm, arm) + p["I_yyp"] * np.outer(side, side) + p["I_zzp"] * np.outer(t, t)
        cog = np.array([sx * a, sy * a, 0.0]) + p["z_gp"] * np.array([t[0], t[1], 0.0])
        cog[2] = -(p["d_0"] + p["z_gp"] * s - z_g)
        I = I + own + shifted(p["m_p"], cog)
    return I
