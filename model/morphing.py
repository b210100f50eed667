"""Morphing, (16)-(28): centres of buoyancy and gravity and the inertia as functions of beta.

Heights are measured upwards from the base plane O_base. A unit's tilt axis lies at height
``d_0``; its centroid and CoG sit ``z_bp`` and ``z_gp`` from that axis along its thrust axis,
so they rise by ``z_bp sin(beta)`` and ``z_gp sin(beta)`` and move horizontally by
``z_gp cos(beta)`` (perpendicular to the arm, towards the thrust's horizontal direction).

The inertia about the CoG is computed two independent ways:

* :func:`inertia_closed_form`, the paper's (19)-(27) with the unit tensor rotated by (28);
* :func:`inertia_rigid_sum`, an explicit sum of the fuselage and the four units as rigid
  bodies placed by the geometry of :mod:`model.actuation`, with the full 3x3 parallel-axis
  theorem. It also gives the products of inertia, zero by the vehicle's two mirror planes.

Every function takes a parameter mapping ``P`` (numbers or CasADi symbols) and ``beta``.
"""

from __future__ import annotations

import math

import casadi as ca

from .actuation import arm_signs, thrust_axis

__all__ = [
    "z_b",
    "z_g",
    "dz",
    "rot_p_to_b",
    "unit_inertia_body",
    "inertia_closed_form",
    "inertia_rigid_sum",
]


def z_b(beta, P):
    """Height of the CoB above O_base, (17) (m)."""
    vp4 = 4 * P["V_p"]
    return (vp4 * (P["z_bp"] * ca.sin(beta) + P["d_0"]) + P["V_f"] * P["z_bf"]) / (vp4 + P["V_f"])


def z_g(beta, P):
    """Height of the CoG above O_base, (18) (m)."""
    mp4 = 4 * P["m_p"]
    return (mp4 * (P["z_gp"] * ca.sin(beta) + P["d_0"]) + (P["m"] - mp4) * P["z_gf"]) / P["m"]


def dz(beta, P):
    """Distance of the CoG below the CoB, (16): ``dz = z_b - z_g`` (m), > 0 for Table I."""
    return z_b(beta, P) - z_g(beta, P)


def rot_p_to_b(beta, motor=1):
    """Rotation from a unit's p-frame to the body frame, (28)'s ``R_p^b``, derived.

    The p-frame has ``x_p`` along the arm (the tilt axis), ``z_p`` along the thrust axis and
    ``y_p = z_p x x_p``. For motor 1 this is
    ``sqrt(2)/2 [[1, s_b, c_b], [1, -s_b, -c_b], [0, sqrt(2) c_b, -sqrt(2) s_b]]``; the printed
    (3) has ``c_b - s_b`` in entry (1,2) and ``c_b`` in entry (2,3) and is not a rotation
    (docs/errata.md, E2).
    """
    sx, sy = arm_signs(motor)
    x_p = ca.vertcat(sx, sy, 0) / math.sqrt(2.0)
    z_p = thrust_axis(beta, motor)
    y_p = ca.cross(z_p, x_p)
    return ca.horzcat(x_p, y_p, z_p)


def unit_inertia_body(beta, P, motor=1):
    """A unit's inertia about its own CoG in body axes, (28): ``R_p^b pI_p R_p^b^T``."""
    R = rot_p_to_b(beta, motor)
    Ip = ca.diag(ca.vertcat(P["I_xxp"], P["I_yyp"], P["I_zzp"]))
    return R @ Ip @ R.T


def inertia_closed_form(beta, P):
    """Diagonal inertia about the CoG, the paper's (19)-(27) (kg m^2).

    Returns
    -------
    casadi expression
        ``[I_xx, I_yy, I_zz]``.
    """
    zg = z_g(beta, P)
    m, mp, l, zgp = P["m"], P["m_p"], P["l"], P["z_gp"]
    cb, sb = ca.cos(beta), ca.sin(beta)
    alpha = ca.atan2(zgp * cb, l)
    d_z = ca.sqrt((zgp * cb) ** 2 + l**2)  # (21)
    c_x = ca.sin(math.pi / 4 - alpha) * d_z  # (22)
    c_y = ca.cos(math.pi / 4 - alpha) * d_z  # (23)
    delta_d = zgp * sb + P["d_0"] - zg  # (24)
    d_x = ca.sqrt(c_x**2 + delta_d**2)  # (19)
    d_y = ca.sqrt(c_y**2 + delta_d**2)  # (20)
    bIp = unit_inertia_body(beta, P)  # (28)
    fus = (m - 4 * mp) * (P["z_gf"] - zg) ** 2
    Ixx = P["I_xxf"] + fus + 4 * (bIp[0, 0] + mp * d_x**2)  # (25)
    Iyy = P["I_yyf"] + fus + 4 * (bIp[1, 1] + mp * d_y**2)  # (26)
    Izz = P["I_zzf"] + 4 * (bIp[2, 2] + mp * d_z**2)  # (27)
    return ca.vertcat(Ixx, Iyy, Izz)


def _parallel_axis(mass, r):
    """Inertia of a point mass at ``r`` about the origin: ``m (r.r 1 - r r^T)``."""
    return mass * (ca.dot(r, r) * ca.DM.eye(3) - r @ r.T)


def inertia_rigid_sum(beta, P):
    """Full 3x3 inertia about the CoG as a sum of five rigid bodies (kg m^2).

    The fuselage (mass ``m - 4 m_p``, tensor ``diag(I_f)`` at height ``z_gf``) and four units
    (mass ``m_p``, tensor (28) at the arm end offset ``z_gp`` along the thrust axis), each moved
    to the vehicle's CoG by the parallel-axis theorem. Positions are in body axes
    (forward-right-down) relative to the CoG, built from the geometry only.
    """
    zg = z_g(beta, P)
    m_f = P["m"] - 4 * P["m_p"]
    r_f = ca.vertcat(0, 0, -(P["z_gf"] - zg))
    inertia = ca.diag(ca.vertcat(P["I_xxf"], P["I_yyf"], P["I_zzf"])) + _parallel_axis(m_f, r_f)
    a = P["l"] / math.sqrt(2.0)
    for motor in (1, 2, 3, 4):
        sx, sy = arm_signs(motor)
        axis_point = ca.vertcat(sx * a, sy * a, -(P["d_0"] - zg))
        r_u = axis_point + P["z_gp"] * thrust_axis(beta, motor)
        inertia = inertia + unit_inertia_body(beta, P, motor) + _parallel_axis(P["m_p"], r_u)
    return inertia
