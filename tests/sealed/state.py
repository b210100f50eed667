"""The sealed plant's state vector, and the attitude conversions it needs.

State (25 floats)::

    0-2    x y z            NED position of the CoB (m)
    3-6    qw qx qy qz      unit quaternion, body (FRD) to earth (NED), Hamilton, scalar first
    7-9    u v w            body velocity (m/s)
    10-12  p q r            body rates (rad/s)
    13-16  Omega1..4        actual motor speeds (rad/s; the commands when motor dynamics are off)
    17     beta             actual tilt (rad; the command when the servo is ideal)
    18     beta_dot         its rate (rad/s)
    19-22  a1..a4           air fraction around each propeller (ventilation), 0..1
    23     charge           charge drawn from the battery (C)
    24     water            water held in the frame after leaving the water (kg)
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["NX", "OMEGA", "BETA", "BETA_DOT", "AIR_FRACTION", "CHARGE", "HELD_WATER", "rotation",
           "quaternion_from_euler", "euler_from_rotation", "initial_state", "outputs"]

NX = 25
OMEGA = slice(13, 17)
BETA, BETA_DOT = 17, 18
AIR_FRACTION = slice(19, 23)
CHARGE, HELD_WATER = 23, 24


def rotation(qw: float, qx: float, qy: float, qz: float) -> tuple:
    """Row-major body-to-earth rotation ``R`` of a unit quaternion (scalar first)."""
    return (1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy),
            2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx),
            2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy))


def quaternion_from_euler(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """``(qw, qx, qy, qz)`` of ZYX Euler angles (``R = Rz(psi) Ry(theta) Rx(phi)``)."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def euler_from_rotation(R) -> tuple[float, float, float]:
    """ZYX Euler angles ``(phi, theta, psi)`` of a row-major rotation (9 values or 3x3)."""
    R = np.asarray(R, dtype=float).reshape(3, 3)
    theta = -math.asin(max(-1.0, min(1.0, float(R[2, 0]))))
    return math.atan2(R[2, 1], R[2, 2]), theta, math.atan2(R[1, 0], R[0, 0])


def initial_state(y12, omega=(0.0, 0.0, 0.0, 0.0), beta: float = math.pi / 2, air: float = 1.0) -> np.ndarray:
    """A plant state from outputs ``x y z phi theta psi u v w p q r``, motor speeds and tilt.

    The propellers start with the air fraction ``air`` around them (1: in air), the battery
    as charged as it starts (no charge drawn) and the frame dry.
    """
    s = np.zeros(NX)
    s[0:3] = y12[0:3]
    s[3:7] = quaternion_from_euler(*y12[3:6])
    s[7:13] = y12[6:12]
    s[OMEGA] = omega
    s[BETA] = beta
    s[AIR_FRACTION] = air
    return s


def outputs(s) -> list[float]:
    """``x y z phi theta psi u v w p q r`` of a state."""
    phi, theta, psi = euler_from_rotation(rotation(*(float(v) for v in s[3:7])))
    return [float(s[0]), float(s[1]), float(s[2]), phi, theta, psi, *(float(v) for v in s[7:13])]
