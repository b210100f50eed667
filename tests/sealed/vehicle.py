"""The sealed plant's vehicle: Table I typed from the paper, and the dimensions the paper lacks.

Table I is typed again here from ``/work/shared/seed/mirs-alioth-paper.md`` (not imported from
``model/``); a test compares it with ``model.parameters.Parameters()`` so a typo on either side
shows. ``g``, ``z_delta`` and ``z_hyst`` are the project's additions (``docs/model.md``): standard
gravity, the CoB depth at which a level vehicle's propeller plane reaches the surface, and the
1-cm band of the project's switching law.

:data:`SHAPE` holds what the effects need and Table I does not give: sizes a real 0.7-kg vehicle
of this layout would have (half wheelbase 0.125 m, 4-inch propellers, a fuselage of 0.665 l).
Each is an assumption, stated with its reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

__all__ = ["TABLE_I", "SHAPE", "Shape", "table", "water_density", "SQRT_HALF"]

SQRT_HALF = math.sqrt(0.5)

#: Table I (SI units), plus g, z_delta and z_hyst.
TABLE_I = MappingProxyType({
    "m": 0.7, "m_p": 0.019, "l": 0.125, "d_0": 0.082,
    "z_bf": 0.0675, "z_bp": 0.0232, "z_gf": 0.0550, "z_gp": 0.0264, "z_t": 0.0525,
    "B": 7.03, "V_p": 9.493e-6, "V_f": 6.650e-4,
    "I_xxf": 0.122, "I_yyf": 0.104, "I_zzf": 0.072,
    "I_xxp": 2.15e-4, "I_yyp": 2.15e-4, "I_zzp": 2.68e-4,
    "K_0T": 1.0989e-6, "K_0M": 1.5789e-9, "K_1T": 0.7041e-3, "K_1M": 0.9160e-5,
    "X_u": 7.3339, "Y_v": 9.7790, "Z_w": 10.2610, "K_p": 0.0037, "M_q": 0.0040, "N_r": 0.0127,
    "X_udot": -0.5495, "X_qdot": 3.76e-3, "Y_pdot": -4.53e-3, "Y_vdot": -0.6190,
    "Z_wdot": -0.4608, "K_pdot": -0.0043, "M_qdot": -0.0035, "N_rdot": -0.0008,
    "g": 9.80665, "z_delta": 0.0525, "z_hyst": 0.01,
})


@dataclass(frozen=True)
class Shape:
    """Dimensions of the vehicle that Table I does not give (assumed; SI units).

    Attributes
    ----------
    hull_axes : (a, b, c)
        Semi-axes of the fuselage taken as an ellipsoid centred on its centroid (forward, right,
        down): its volume ``4/3 pi a b c`` equals Table I's ``V_f`` (6.65e-4 m^3), 9 cm tall and
        12 cm across, a flat hull that holds the battery and electronics.
    prop_radius : float
        Propeller radius: 4-inch propellers (0.0508 m) fit the 0.177-m spacing of neighbouring
        hubs (``l sqrt 2``) with a margin.
    unit_radius : float
        Radius of the disc a propulsion unit (motor bell, hub, blade roots and guard ring)
        presents to the water along its thrust axis.
    unit_height : float
        Height of a unit (its volume ``V_p`` wets across it).
    arm_height, arm_width : float
        Cross-section of the four arms (carbon tube and wiring) between the hull and the units.
    frontal_area, top_area : float
        Areas the whole vehicle presents to a flow along x or y, and along z, in air (the hull,
        arms, units and propeller discs seen from the side and from above).
    rho_air : float
        Air density at 20 C and sea level (kg/m^3).
    """

    hull_axes: tuple[float, float, float] = (0.0594, 0.0594, 0.0450)
    prop_radius: float = 0.0508
    unit_radius: float = 0.038
    unit_height: float = 0.030
    arm_height: float = 0.012
    arm_width: float = 0.018
    frontal_area: float = 0.016
    top_area: float = 0.045
    rho_air: float = 1.204


SHAPE = Shape()


def table(**overrides: float) -> dict:
    """A fresh copy of :data:`TABLE_I` with ``overrides`` (an unknown name raises ``KeyError``)."""
    p = dict(TABLE_I)
    for name, value in overrides.items():
        if name not in p:
            raise KeyError(f"unknown Table I parameter {name!r}; known: {', '.join(p)}")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"Table I parameter {name} = {value} is not finite")
        p[name] = value
    return p


def water_density(p) -> float:
    """Water density (kg/m^3) that Table I's buoyancy and volumes imply: ``B / (g (4 V_p + V_f))``."""
    return p["B"] / (p["g"] * (4.0 * p["V_p"] + p["V_f"]))
