"""The paper's equations exactly as printed, for docs/errata.md and its tests.

Nothing in the model uses this module: each function transcribes a printed equation, misprints
included, so that a test can show where (and by how much) the print disagrees with the
derivation in :mod:`model.frames`, :mod:`model.morphing`, :mod:`model.actuation` and
:mod:`model.dynamics`.
"""

from __future__ import annotations

import math

import numpy as np

from .actuation import E_PHI, E_PSI, E_THETA, E_X, E_Y, E_Z

__all__ = [
    "rot_zyx_printed",
    "rot_p_to_b_printed",
    "control_effectiveness_printed",
    "restoring_printed",
    "added_mass_printed",
    "rigid_body_mass_printed",
    "c_rb_printed_shape",
    "medium_printed",
]


def rot_zyx_printed(phi, theta, psi):
    """(1) as printed: entries (1,2) and (2,2) carry ``c_theta`` where ``s_theta`` belongs."""
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    return np.array(
        [
            [cp * ct, cp * ct * sf - sp * cf, sp * sf + cp * cf * st],
            [sp * ct, sp * ct * sf + cp * cf, -cp * sf + sp * cf * st],
            [-st, ct * sf, ct * cf],
        ]
    )


def rot_p_to_b_printed(beta):
    """(3) as printed."""
    cb, sb = math.cos(beta), math.sin(beta)
    r2 = math.sqrt(2.0)
    return r2 / 2 * np.array([[1, cb - sb, cb], [1, -sb, cb], [0, r2 * cb, -r2 * sb]])


def control_effectiveness_printed(beta, K_T, K_M, l, z_t):
    """(10)-(13) as printed: rows X Y Z K M N, columns motors 1..4."""
    cb, sb = math.cos(beta), math.sin(beta)
    r2 = math.sqrt(2.0)
    k1 = l * sb * K_T + cb * (K_M - z_t * K_T)  # (11)
    k2 = -l * sb * K_T + cb * (K_M + z_t * K_T)  # (12)
    k3 = K_T * l * cb - sb * K_M  # (13)
    rows = [
        cb * K_T * np.array(E_X),
        cb * K_T * np.array(E_Y),
        -r2 * sb * K_T * np.array(E_Z),
        k1 * np.array(E_PHI),
        k2 * np.array(E_THETA),
        r2 * k3 * np.array(E_PSI),
    ]
    return r2 / 2 * np.array(rows, dtype=float)


def restoring_printed(phi, theta, G, B, dz, k):
    """(14) as printed."""
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    n = G - k * B
    return np.array([n * st, -n * ct * sf, -n * ct * cf, -dz * B * ct * sf, -dz * B * st, 0.0])


def added_mass_printed(P):
    """(33) as printed (not symmetric: (1,5) holds Y_pdot and (2,4) X_qdot)."""
    return -np.array(
        [
            [P["X_udot"], 0, 0, 0, P["Y_pdot"], 0],
            [0, P["Y_vdot"], 0, P["X_qdot"], 0, 0],
            [0, 0, P["Z_wdot"], 0, 0, 0],
            [0, P["Y_pdot"], 0, P["K_pdot"], 0, 0],
            [P["X_qdot"], 0, 0, 0, P["M_qdot"], 0],
            [0, 0, 0, 0, 0, P["N_rdot"]],
        ],
        dtype=float,
    )


def rigid_body_mass_printed(m, dz, inertia):
    """(30) as printed: the CoG inertia on the diagonal, with the couplings of a CoB origin."""
    Ixx, Iyy, Izz = inertia
    return np.array(
        [
            [m, 0, 0, 0, m * dz, 0],
            [0, m, 0, -m * dz, 0, 0],
            [0, 0, m, 0, 0, 0],
            [0, -m * dz, 0, Ixx, 0, 0],
            [m * dz, 0, 0, 0, Iyy, 0],
            [0, 0, 0, 0, 0, Izz],
        ],
        dtype=float,
    )


def c_rb_printed_shape():
    """Rows and columns of the printed (31): 12 rows of 6, not a 6x6 matrix."""
    return (12, 6)


def medium_printed(z, z_delta):
    """The media (15a)-(15c) claims for depth ``z``, as printed: a set, since (15a) overlaps (15b)."""
    claims = set()
    if z >= 0:
        claims.add("aquatic")  # (15a)
    if z_delta > z >= 0:
        claims.add("aquatic (B_0)")  # (15b)
    if z < 0:
        claims.add("aerial")  # (15c)
    return claims
