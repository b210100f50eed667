"""The state-space model: kinematics (1), (2), (6) joined to the dynamics (5).

Two state layouts, one model:

* the quaternion form (13 states, integrated by the FMU and the simulators: no gimbal lock)
  ``x = [x y z | qw qx qy qz | u v w | p q r]``;
* the Euler form (12 states, for trim and linearisation)
  ``x = [x y z | phi theta psi | u v w | p q r]``, ``eta_dot = J(eta) nu`` of (6).

Inputs, both forms: ``u = [omega1..omega4 | beta | tau_ext1..tau_ext6]``.
"""

from __future__ import annotations

import casadi as ca

from .dynamics import nu_dot
from .frames import euler_rate_matrix, quat_rate, quat_to_euler, quat_to_rot, rot_zyx

__all__ = [
    "STATES_QUAT",
    "STATES_EULER",
    "INPUTS",
    "OUTPUTS",
    "NX_QUAT",
    "NX_EULER",
    "NU",
    "split_inputs",
    "rhs_quat",
    "rhs_euler",
    "outputs_quat",
]

STATES_QUAT = ("x", "y", "z", "qw", "qx", "qy", "qz", "u", "v", "w", "p", "q", "r")
STATES_EULER = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
INPUTS = ("omega1", "omega2", "omega3", "omega4", "beta") + tuple(f"tau_ext{i}" for i in range(1, 7))
OUTPUTS = STATES_EULER
NX_QUAT, NX_EULER, NU = len(STATES_QUAT), len(STATES_EULER), len(INPUTS)


def split_inputs(u):
    """``(omega, beta, tau_ext)`` of an input vector."""
    return u[0:4], u[4], u[5:11]


def rhs_quat(x, u, P, medium):
    """``x_dot`` of the quaternion form for a medium (0 air, 1 transition, 2 water).

    Parameters
    ----------
    x : expression (13)
    u : expression (11)
    P : mapping
        Parameters by name.
    medium : number or expression
    """
    q, v, w = x[3:7], x[7:10], x[10:13]
    omega, beta, tau_ext = split_inputs(u)
    R = quat_to_rot(q)
    acc = nu_dot(ca.vertcat(v, w), R[2, :].T, beta, omega, tau_ext, P, medium)
    return ca.vertcat(R @ v, quat_rate(q, w), acc)


def rhs_euler(x, u, P, medium):
    """``x_dot`` of the Euler form, (6) with ``J = diag(R, T)`` of (1), (2)."""
    phi, theta, psi = x[3], x[4], x[5]
    v, w = x[6:9], x[9:12]
    omega, beta, tau_ext = split_inputs(u)
    R = rot_zyx(phi, theta, psi)
    acc = nu_dot(ca.vertcat(v, w), R[2, :].T, beta, omega, tau_ext, P, medium)
    return ca.vertcat(R @ v, euler_rate_matrix(phi, theta) @ w, acc)


def outputs_quat(x):
    """Outputs ``[x y z phi theta psi u v w p q r]`` of a quaternion-form state."""
    return ca.vertcat(x[0:3], quat_to_euler(x[3:7]), x[7:13])
