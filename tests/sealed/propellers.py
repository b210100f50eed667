"""What changes a propeller's thrust besides its speed and medium.

- :class:`ThrustLoss` (``surface_thrust_loss``): a wet propeller close under the surface, and
  the air it drags in;
- :class:`Inflow` (outside the library): thrust and torque falling with the axial speed
  through the disc;
- :class:`Damage` (outside the library): a blade chipped at the first water entry.

Each gives, per propeller, factors on the thrust and torque the plant computes from
``K omega|omega|``, or (:class:`Inflow`) corrections to ``omega|omega|``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .vehicle import SHAPE

__all__ = ["ThrustLoss", "Inflow", "Damage", "surface_proximity"]


def surface_proximity(h_over_r: float) -> float:
    """Thrust share of a submerged propeller whose hub is ``h_over_r`` radii under a free surface.

    Cheeseman and Bennett's image method (1955, *The effect of the ground on a helicopter
    rotor in forward flight*, ARC R&M 3021) with the image of a free surface: the slipstream of
    a propeller is fast against the surface's waves (Froude number ``U / sqrt(g h)`` of order 3),
    so the surface holds the pressure (``phi = 0``, Faltinsen 1990, *Sea Loads on Ships and
    Offshore Structures*, ch. 2) and its image sink has the sign opposite to a ground's: where
    the ground gives ``1 / (1 - (R / 4h)^2)``, the surface gives ``1 / (1 + (R / 4h)^2)``. Held at
    its value for ``h = R / 2`` closer to the surface, where the disc emerges (that is where the
    propeller changes medium, not this effect).
    """
    h = max(h_over_r, 0.5)
    return 1.0 / (1.0 + (0.25 / h) ** 2)


@dataclass(frozen=True)
class ThrustLoss:
    """``surface_thrust_loss``: a wet propeller close under the surface, and the air it draws in.

    While a propeller is wet (its share of water coefficients ``ctx.wet[i]``), its water thrust
    and torque are multiplied by ``surface_proximity(h_i / R) (1 - lam a_i)``. ``h_i`` is its hub
    depth, ``R`` the propeller radius, ``a_i`` the air fraction around it (a state): while the
    propeller is shallower than ``h_vent R`` it draws air down from the surface along its blades
    (ventilation inception), filling in ``tau_in``; deeper, the air is washed out in
    ``tau_out``; in air ``a_i`` tends to 1, so a propeller enters the water ventilated. A fully
    ventilated propeller keeps ``1 - lam`` of its thrust (Koushan 2006, *Dynamics of ventilated
    propeller blade loading on thrusters*, WMTC; Smogeli 2006, *Control of Marine Propellers*,
    PhD thesis NTNU, sec. 2.4: losses of 50-80 % once ventilated, recovering more slowly than
    they start; Kozlowska, Steen and Koushan 2009, SMP'09).
    """

    lam: float = 0.5
    h_vent: float = 1.0
    tau_in: float = 0.04
    tau_out: float = 0.5

    def factors(self, ctx) -> list[float]:
        R = SHAPE.prop_radius
        out = []
        for i in range(4):
            out.append(surface_proximity(ctx.hub_depths[i] / R) * (1.0 - self.lam * ctx.air[i]))
        return out

    def air_rates(self, ctx) -> list[float]:
        R = SHAPE.prop_radius
        out = []
        for i in range(4):
            a = ctx.air[i]
            if ctx.wet[i] < 0.5 or ctx.hub_depths[i] < self.h_vent * R:
                out.append((1.0 - a) / self.tau_in)
            else:
                out.append(-a / self.tau_out)
        return out


@dataclass(frozen=True)
class Inflow:
    """Thrust and torque that fall with the advance ratio (open-water characteristics).

    A propeller advancing at ``V_a`` along its axis sees its blades' angle of attack fall:
    ``K_T(J) = K_T0 (1 - J / J_T)``, ``K_Q(J) = K_Q0 (1 - J / J_Q)`` with ``J = V_a / (n D)``,
    ``n = |Omega| / 2 pi`` (the linear fit of open-water curves, Carlton 2012, *Marine
    Propellers and Propulsion*, ch. 6; Fossen 2011, sec. 6.7). Table I's coefficients are
    bollard values (``J = 0``). ``V_a = t_i . (v + omega x r_i)`` (relative to the water where
    wet). ``J_T = 0.95``, ``J_Q = 1.15`` (a 4-inch propeller of pitch ratio near 1). Then
    ``Omega|Omega| K_T(J)/K_T0 = Omega|Omega| - 2 pi V_a |Omega| / (D J_T)``: the correction
    returned, clipped to keep the thrust between 0 and 1.5 times its bollard value.
    """

    j_thrust: float = 0.95
    j_torque: float = 1.15

    def corrections(self, ctx) -> tuple[list[float], list[float]]:
        """``(du_T, du_Q)``: corrections to ``Omega|Omega|`` for the thrust and the torque."""
        D = 2.0 * SHAPE.prop_radius
        om = ctx.om
        duT, duQ = [], []
        for i in range(4):
            r = ctx.hubs[i]
            t = ctx.axes[i]
            vr = ctx.vr if ctx.wet[i] > 0.5 else ctx.v
            vx = vr[0] + om[1] * r[2] - om[2] * r[1]
            vy = vr[1] + om[2] * r[0] - om[0] * r[2]
            vz = vr[2] + om[0] * r[1] - om[1] * r[0]
            va = t[0] * vx + t[1] * vy + t[2] * vz
            Om = ctx.Omega[i]
            u = Om * abs(Om)
            base = 2.0 * math.pi * va * abs(Om) / D
            lo, hi = (0.0, 1.5 * u) if u >= 0 else (1.5 * u, 0.0)
            dT = min(max(u - base / self.j_thrust, lo), hi) - u
            dQ = min(max(u - base / self.j_torque, lo), hi) - u
            duT.append(dT)
            duQ.append(dQ)
        return duT, duQ


@dataclass(frozen=True)
class Damage:
    """One propeller chipped when the propellers first enter the water.

    Striking the surface at speed can break a blade tip. A blade's loading grows as ``r^2``
    along its span (blade-element theory, Leishman 2006, ch. 3), so a blade that loses the outer
    16 % of its span keeps ``0.84^3 = 0.6`` of its thrust; with the other blade whole, the
    propeller keeps 0.8: ``loss`` 0.2 on that propeller's thrust and torque from the entry on
    (the imbalance also shakes it: left out).
    """

    motor: int = 3
    loss: float = 0.2

    def factor(self, i: int, entered: bool) -> float:
        return 1.0 - self.loss if entered and i == self.motor - 1 else 1.0
