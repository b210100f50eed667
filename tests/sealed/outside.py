"""Effects outside the library's names: a current, the battery, water held in the frame.

(The propellers' inflow dependence and a damaged blade are in :mod:`tests.sealed.propellers`.)
None of these is any of CONTRACTS' effect names; a diagnosis should find no library cause for
them and say what the gap depends on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .vehicle import SHAPE

__all__ = ["Current", "Battery", "HeldWater"]


@dataclass(frozen=True)
class Current:
    """A horizontal current that weakens with depth (depends on where the vehicle is).

    A surface-driven drift (wind, or a pool's return flow along the surface) decaying with
    depth, ``V_c(z) = U_s exp(-z / d) (cos chi, sin chi, 0)`` in NED for the CoB depth ``z >= 0``
    (``U_s`` at the surface, held above it): 0.08 m/s at the surface, the 3 % of a 2.7-m/s
    breeze a wind drift carries (Wu 1975, *Wind-induced drift currents*, J. Fluid Mech. 68),
    e-folding over 0.7 m. The hydrodynamic forces act on the velocity relative to the water
    ``nu_r = nu - [R^T V_c; 0]`` and the added mass on its rate ``nu_r'`` (Fossen 2011, *Handbook
    of Marine Craft Hydrodynamics and Motion Control*, sec. 10.3): the plant uses ``nu_r`` in the
    damping, the added-mass Coriolis terms and every wet effect, and adds ``M_A nu_c'`` with
    ``v_c' = -omega x v_c + R^T V_c'(z) z'``.
    """

    surface_speed: float = 0.08
    depth_scale: float = 0.7
    heading: float = math.radians(60.0)

    def velocity(self, ctx) -> tuple[tuple, tuple]:
        """``(v_c, v_c')``: the current and its rate along the path, body axes."""
        z = ctx.s[2]
        decay = math.exp(-max(z, 0.0) / self.depth_scale)
        U = self.surface_speed * decay
        E = (U * math.cos(self.heading), U * math.sin(self.heading), 0.0)
        R = ctx.R
        vc = (R[0] * E[0] + R[3] * E[1], R[1] * E[0] + R[4] * E[1], R[2] * E[0] + R[5] * E[1])
        zdot = R[6] * ctx.v[0] + R[7] * ctx.v[1] + R[8] * ctx.v[2]
        g = -zdot / self.depth_scale if z > 0.0 else 0.0  # d/dt of the decay, per unit decay
        dE = (E[0] * g, E[1] * g, 0.0)
        w = ctx.om
        wxv = (w[1] * vc[2] - w[2] * vc[1], w[2] * vc[0] - w[0] * vc[2], w[0] * vc[1] - w[1] * vc[0])
        dvc = (-wxv[0] + R[0] * dE[0] + R[3] * dE[1], -wxv[1] + R[1] * dE[0] + R[4] * dE[1],
               -wxv[2] + R[2] * dE[0] + R[5] * dE[1])
        return vc, dvc


@dataclass(frozen=True)
class Battery:
    """A battery that sags and runs down under open-loop ESCs (depends on time and load).

    The ESCs' throttle-to-speed map was taken at the start of the flight, in hover; a motor on
    an open-loop ESC turns at a speed proportional to its supply voltage, so the motors turn at
    ``omega_c V / V_ref``. The battery is a Thevenin model without its RC branch (Chen and
    Rincon-Mora 2006, *Accurate electrical battery model capable of predicting runtime and I-V
    performance*, IEEE Trans. Energy Conv. 21): ``V = n (V_oc(SoC) - R_0 I)``, ``V_oc = 3.45 +
    0.75 SoC`` per cell (a LiPo's discharge plateau, linearised), ``SoC = SoC_0 - q / Q``,
    ``q' = I``. The current is the rotors' shaft power by momentum theory with a figure of
    merit, ``P_i = T_i^1.5 / (FM sqrt(2 rho A))`` (Leishman 2006, ch. 2), over the drive
    efficiency, plus the avionics, at the open-circuit voltage: a 3S 450-mAh pack, aged
    (``R_0`` 25 mOhm per cell), 90 % charged. Hover draws 11 A: the voltage sags 0.83 V and
    falls 0.15 V per 10 s of hover (the speeds, and the thrust twice as much, by 1.3 % per
    10 s); under water the rotors draw almost nothing and the voltage recovers above ``V_ref``
    (the speeds run 5-7 % high).
    """

    cells: int = 3
    capacity_ah: float = 0.45
    r0_cell: float = 0.025
    soc0: float = 0.9
    figure_of_merit: float = 0.6
    efficiency: float = 0.8
    avionics_w: float = 3.0

    def open_circuit(self, charge: float) -> float:
        soc = self.soc0 - charge / (3600.0 * self.capacity_ah)
        return self.cells * (3.45 + 0.75 * soc)

    def current(self, thrusts, wet, charge: float, rho_water: float) -> float:
        """Battery current (A) for rotor thrusts (N) with wet shares ``wet``."""
        A = math.pi * SHAPE.prop_radius ** 2
        power = self.avionics_w
        for T, w in zip(thrusts, wet):
            T = abs(T)
            ideal_air = T ** 1.5 / math.sqrt(2.0 * SHAPE.rho_air * A)
            ideal_water = T ** 1.5 / math.sqrt(2.0 * rho_water * A)
            power += ((1.0 - w) * ideal_air + w * ideal_water) / (self.figure_of_merit * self.efficiency)
        return power / self.open_circuit(charge)

    def voltage(self, current: float, charge: float) -> float:
        return self.open_circuit(charge) - self.cells * self.r0_cell * current

    def reference(self, hover_thrust: float, rho_water: float) -> float:
        """``V_ref``: the voltage at the start, hovering in air (the ESCs' calibration)."""
        i = self.current([hover_thrust] * 4, [0.0] * 4, 0.0, rho_water)
        return self.voltage(i, 0.0)


@dataclass(frozen=True)
class HeldWater:
    """Water held in the frame after each exit, draining away (depends on the surface crossings).

    Motor bells, the hollow arms and the gaps around the hull flood under water; their water
    is neutral there (it is water) but weighs once the vehicle is in air, and drains through
    the openings with a first-order law (Torricelli's outflow linearised over a small head):
    ``m_w' = -m_w / tau`` from ``m_w = m_0`` when the hull leaves the water, 25 g (3.6 % of the
    mass, about 25 ml of free-flooding space) draining in 2.5 s, at the hull's centroid.
    """

    mass: float = 0.025
    tau: float = 2.5
