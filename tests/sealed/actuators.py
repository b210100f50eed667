"""Actuator dynamics: the motors with their ESCs (``motor_lag``) and the tilt servo (``servo_lag``).

With an effect off, the plant's actuators follow their commands exactly, as in the model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Motors", "Servo"]


@dataclass(frozen=True)
class Motors:
    """Brushless motors on open-loop ESCs: a DC machine driving the propeller's load.

    The permanent-magnet machine averaged over commutation (Krause, Wasynczuk and Sudhoff 2002,
    *Analysis of Electric Machinery*, ch. 8; for multirotors Bangura, Lim, Kim and Mahony 2014,
    *Aerodynamic power control for multirotor aerial vehicles*, ICRA), the winding inductance
    neglected (its time constant is tens of microseconds):
    ``J Omega' = k_t i - Q(Omega)``, ``i = (V - k_e Omega) / R`` limited to ``+-i_max`` by the ESC,
    ``Q = K_M Omega|Omega|`` the propeller's torque in the medium it is in (Table I's ``K_0M`` or
    ``K_1M``, blended by its wet share). The ESC sets ``V = k_e omega_c + R Q_c / k_t`` (the
    steady state of the command ``omega_c`` in the medium the flight software believes, so the
    motor settles on the command), within ``[0, V_bus]``.

    Values: a 2204-size 2300-KV motor (``k_e = k_t = 60 / (2 pi 2300) V s/rad``), winding and
    ESC resistance 0.2 ohm, rotor bell and 4-inch propeller ``J = 3.2e-6 kg m^2``, plus the
    water the blades entrain when wet (``J_water = 4e-6 kg m^2``: the added polar inertia of a
    propeller, Carlton 2012, *Marine Propellers and Propulsion*, ch. 20), a 30-A ESC, a 3S bus
    (11.1 V). Time constant at hover in air ``J R / k_t k_e`` about 37 ms; in water the load's
    slope ``2 K_1M Omega`` makes it faster, but the current limit caps the torque at
    ``k_t i_max = 0.125 N m`` (``Omega`` below ``sqrt(0.125 / K_1M) = 117 rad/s``).
    """

    kv_rpm: float = 2300.0
    resistance: float = 0.2
    inertia: float = 3.2e-6
    inertia_water: float = 4.0e-6
    current_max: float = 30.0
    bus_voltage: float = 11.1

    @property
    def k_e(self) -> float:
        """Back-EMF constant (V s/rad), equal to the torque constant (N m/A)."""
        return 60.0 / (2.0 * math.pi * self.kv_rpm)

    def accelerations(self, ctx, omega_cmd, loads, KM_cal, voltage_gain: float = 1.0) -> list[float]:
        """``Omega'`` of the four motors.

        Parameters
        ----------
        ctx
            The plant's context (actual speeds ``ctx.Omega``, wet shares ``ctx.wet``).
        omega_cmd : 4 floats
            Commanded speeds (rad/s).
        loads : 4 floats
            Each propeller's torque on its motor now (N m; ``K_M Omega|Omega|`` where it is).
        KM_cal : float
            The torque coefficient of the medium the ESC calibration assumes.
        voltage_gain : float
            Battery voltage over the calibration's (1: the bus as calibrated).
        """
        ke, R = self.k_e, self.resistance
        vmax = self.bus_voltage * voltage_gain
        out = []
        for i in range(4):
            wc = omega_cmd[i]
            V = voltage_gain * (ke * wc + R * KM_cal * wc * abs(wc) / ke)
            V = min(max(V, 0.0), vmax)
            Om = ctx.Omega[i]
            cur = min(max((V - ke * Om) / R, -self.current_max), self.current_max)
            J = self.inertia + ctx.wet[i] * self.inertia_water
            out.append((ke * cur - loads[i]) / J)
        return out


@dataclass(frozen=True)
class Servo:
    """A hobby servo's position loop with a speed limit (all four units on one servo).

    The servo's controller drives its DC motor towards the commanded angle with a proportional
    speed demand, saturated at the loaded no-load speed; the motor and gear train follow the
    demand with their mechanical time constant (Franklin, Powell and Emami-Naeini 2019, *Feedback
    Control of Dynamic Systems*, sec. 2.3 and 3.1, the DC-motor position servo):
    ``beta'' = (sat(K (beta_c - beta), +-w_max) - beta') / tau_m``, a second-order response
    (``omega_n = sqrt(K / tau_m) = 20 rad/s``, ``zeta = 0.83``) that is rate-limited for large
    steps. ``w_max`` is 5.2 rad/s in air (0.2 s per 60 degrees, a waterproof 6-V servo carrying
    the four units) and 3.5 rad/s once the units move through water (their drag loads it).
    """

    gain: float = 12.0
    tau: float = 0.03
    rate_dry: float = 5.2
    rate_wet: float = 3.5

    def acceleration(self, beta: float, beta_dot: float, beta_cmd: float, wet: float) -> float:
        """``beta''`` with the hull's wet share ``wet`` (0..1) setting the speed limit."""
        w_max = self.rate_dry + wet * (self.rate_wet - self.rate_dry)
        demand = min(max(self.gain * (beta_cmd - beta), -w_max), w_max)
        return (demand - beta_dot) / self.tau
