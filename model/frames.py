"""Frames and rotations: skew matrices, the ZYX rotation (1), the Euler-rate map (2), quaternions.

Conventions (docs/model.md): earth frame North-East-Down, body frame forward-right-down.
``R`` maps body vectors into the earth frame, ``v_e = R v_b``. Euler angles are ZYX (yaw psi,
then pitch theta, then roll phi). Quaternions are Hamilton, scalar first, ``q = [w, x, y, z]``,
with ``R(q)`` the same body-to-earth rotation.

All functions take and return CasADi expressions (SX, MX or DM); numbers are accepted too.
"""

from __future__ import annotations

import casadi as ca

__all__ = [
    "skew",
    "rot_zyx",
    "euler_rate_matrix",
    "quat_to_rot",
    "quat_rate",
    "quat_to_euler",
    "euler_to_quat",
    "QUAT_STABILISATION",
]

#: Gain (1/s) of the term that pulls the quaternion back to unit norm,
#: ``qdot = 1/2 q (x) [0, omega] + k (1 - q.q) q``. It leaves unit quaternions untouched.
QUAT_STABILISATION = 1.0


def skew(a):
    """Skew-symmetric matrix ``S(a)`` with ``S(a) b = a x b`` (Fossen's S)."""
    return ca.vertcat(
        ca.horzcat(0, -a[2], a[1]),
        ca.horzcat(a[2], 0, -a[0]),
        ca.horzcat(-a[1], a[0], 0),
    )


def rot_zyx(phi, theta, psi):
    """Body-to-earth rotation for ZYX Euler angles, the paper's (1) as derived.

    The printed (1) has ``c_theta`` in entries (1,2) and (2,2) where ``s_theta`` belongs
    (docs/errata.md, E1).
    """
    cf, sf = ca.cos(phi), ca.sin(phi)
    ct, st = ca.cos(theta), ca.sin(theta)
    cp, sp = ca.cos(psi), ca.sin(psi)
    return ca.vertcat(
        ca.horzcat(cp * ct, cp * st * sf - sp * cf, sp * sf + cp * cf * st),
        ca.horzcat(sp * ct, sp * st * sf + cp * cf, -cp * sf + sp * cf * st),
        ca.horzcat(-st, ct * sf, ct * cf),
    )


def euler_rate_matrix(phi, theta):
    """The map ``T`` of (2), ``d/dt [phi theta psi] = T [p q r]`` (singular at theta = +-pi/2)."""
    cf, sf = ca.cos(phi), ca.sin(phi)
    ct, tt = ca.cos(theta), ca.tan(theta)
    return ca.vertcat(
        ca.horzcat(1, sf * tt, cf * tt),
        ca.horzcat(0, cf, -sf),
        ca.horzcat(0, sf / ct, cf / ct),
    )


def quat_to_rot(q):
    """Body-to-earth rotation of a quaternion; exact for any non-zero ``q`` (divides by |q|^2)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    n = w * w + x * x + y * y + z * z
    return (
        ca.vertcat(
            ca.horzcat(w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)),
            ca.horzcat(2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)),
            ca.horzcat(2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z),
        )
        / n
    )


def quat_rate(q, omega, gain=QUAT_STABILISATION):
    """Quaternion derivative for body rates ``omega``: ``1/2 q (x) [0, omega]`` plus norm stabilisation."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    p, qq, r = omega[0], omega[1], omega[2]
    kinematic = 0.5 * ca.vertcat(
        -x * p - y * qq - z * r,
        w * p + y * r - z * qq,
        w * qq + z * p - x * r,
        w * r + x * qq - y * p,
    )
    return kinematic + gain * (1 - ca.dot(q, q)) * q


def quat_to_euler(q):
    """ZYX Euler angles ``[phi, theta, psi]`` of a quaternion (theta clamped to +-pi/2)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    n = w * w + x * x + y * y + z * z
    phi = ca.atan2(2 * (w * x + y * z), w * w - x * x - y * y + z * z)
    s = ca.fmin(1, ca.fmax(-1, 2 * (w * y - x * z) / n))
    theta = ca.asin(s)
    psi = ca.atan2(2 * (w * z + x * y), w * w + x * x - y * y - z * z)
    return ca.vertcat(phi, theta, psi)


def euler_to_quat(phi, theta, psi):
    """Unit quaternion of ZYX Euler angles."""
    cf, sf = ca.cos(phi / 2), ca.sin(phi / 2)
    ct, st = ca.cos(theta / 2), ca.sin(theta / 2)
    cp, sp = ca.cos(psi / 2), ca.sin(psi / 2)
    return ca.vertcat(
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    )
