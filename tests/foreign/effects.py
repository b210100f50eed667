"""Unmodelled effects of the foreign plant, each in its own functional form.

Each effect is a frozen dataclass of its settings (defaults: the documented magnitude) and a
function of plain floats that the plant's right-hand side calls. Every form follows a physical
model cited in its docstring, and none of them is one of the diagnosis library's forms (to
better than 5 % RMS with any parameters: ``tests/unit/test_foreign_forms.py`` checks it): the
hull drag acts along the relative flow with a direction-dependent area, each unit's drag is a
flat plate's (quadratic, along its tilting axis), the motors are second order, the servo is
rate-limited with a deadband, the hull is a sphere, the surface loss is a ventilation state
with hysteresis, the command delays differ per actuator, and the propellers change medium by
the share of their blade loading that is immersed (``surface.py``). Four effects are outside
the library on purpose: waves, a ground effect over the water, a current, a sagging battery.

Magnitudes (SI), chosen for a 0.7-kg vehicle of 0.25 m x 0.25 m x 0.1 m with 5-inch-class
propellers:

===================  ==========================================================================
effect               form and magnitude
===================  ==========================================================================
``HullDrag``         hull: ``F = -1/2 rho f_b (sum_j CdA_j v_j^2) / |v| v`` on the relative
                     flow ``v`` (area interpolated over the flow direction, force along it),
                     CdA = (0.020, 0.022, 0.045) m^2; each wet unit: ``-1/2 rho CdA_u |v_i| v_i``
                     at the unit with ``v_i = v + w x r_i``, CdA_u = 1.5e-3 m^2. At 0.3 m/s
                     heave: 1.0 N, 33 % of the linear damping.
``AirDrag``          bluff body ``-1/2 rho_air CdA |v| v``, CdA = 0.03 m^2, rho_air 1.225; rotor
                     (induced) drag of each dry rotor ``-c T_i (v_i - (v_i . t_i) t_i)`` at the
                     rotor, ``c`` = 0.04 s/m (0.28 N per m/s at hover thrust).
``UnitDrag``         each wet unit a flat plate normal to its thrust axis ``t_i``:
                     ``-1/2 rho Cd A (t_i . v_i) |t_i . v_i| t_i``, Cd 1.17, A 3.8e-3 m^2
                     (0.2 N per unit at 0.3 m/s along the axis).
``MotorDynamics``    second order per motor: ``Omega'' = wn^2 (omega_cmd - Omega) -
                     2 zeta wn Omega'``; air wn 30 rad/s, zeta 0.8 (1.5 % overshoot, like a
                     53-ms lag at low frequency); water wn 15 rad/s, zeta 1.0 (133 ms),
                     blended by the propeller's wetness. An optional acceleration limit
                     ``a_max`` (off: with it the closed loop in air goes unstable at 2e4
                     rad/s^2, the clipped second order overshooting without bound).
``ServoRate``        ``beta' = clip(k dead(beta_cmd - beta), +-rate)``, rate 2 rad/s, k 30 1/s,
                     deadband 0.008 rad (``dead(e) = sign(e) max(|e| - d, 0)``).
``SphereHull``       buoyancy, added mass and damping scale with the submerged volume fraction
                     of a sphere of radius 0.054 m (the fuselage's volume) centred at the
                     CoB: ``f = h^2 (3 r - h) / (4 r^3)``, ``h = clip(depth + r, 0, 2 r)``.
``Ventilation``      each propeller's water thrust and torque times ``phi``: ventilated
                     ``phi = 0.4``; else ``1 - 0.3 exp(-d / R)`` (free-surface loss),
                     ``d`` its immersion, R = 0.045 m. A propeller ventilates when
                     ``d < 0.5 R`` (or dry) and re-wets only below ``d > 1.5 R``.
``ActuatorDelay``    each command reaches its actuator late by its own dead time: motors 22,
                     27, 31, 25 ms, the tilt servo 45 ms.
``Waves``            (outside) Airy deep-water train ``eta = A cos(k (x cos chi + y sin chi) -
                     w t)`` (up), A = 0.025 m, period 1.4 s (``k = w^2 / g``, 3.1 m long),
                     heading 30 deg; water velocity ``A w e^(-k d)`` orbital, its acceleration
                     (Froude-Krylov plus added mass, ``(rho V f_b + A_11) a``) and the relative
                     flow in the damping and drag.
``GroundEffect``     (outside) each dry rotor's thrust times ``1 / (1 - (R / 4h)^2)``, ``h``
                     its height above the water, R = 0.0635 m (1.4 % at 13 cm).
``Current``          (outside) the water moves at (0.12, -0.06, 0) m/s NED: the damping and
                     drag act on the relative velocity (0.9 N at rest).
``BatterySag``       (outside) the motors' actual speed is the command times ``1 - 4e-4 t``:
                     thrust 8 % down after 100 s.
===================  ==========================================================================

Parameter errors are not here: they are overrides of Table I (``catalogue.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as _np

__all__ = ["HullDrag", "AirDrag", "UnitDrag", "MotorDynamics", "ServoRate", "SphereHull",
           "Ventilation", "Waves", "ActuatorDelay", "GroundEffect", "Current", "BatterySag",
           "sphere_fraction", "smoothstep", "deadband", "loading_share"]


@dataclass(frozen=True)
class HullDrag:
    """Quadratic drag in water along the relative flow (effect 1)."""

    cda: tuple[float, float, float] = (0.020, 0.022, 0.045)
    cda_unit: float = 1.5e-3


@dataclass(frozen=True)
class AirDrag:
    """Bluff-body drag and rotor induced drag in air (effect 2)."""

    cda: float = 0.03
    c_rotor: float = 0.04
    rho_air: float = 1.225


@dataclass(frozen=True)
class UnitDrag:
    """Cross-flow drag of each wet propulsion unit, a flat plate normal to its thrust axis
    (effect 3): ``f_i = -1/2 rho Cd A (t_i . v_i) |t_i . v_i| t_i`` at the unit, ``v_i`` the
    unit's velocity through the water. Hoerner, *Fluid-Dynamic Drag* (1965), ch. 3: a flat
    plate normal to the flow has ``Cd`` = 1.17; ``A`` is the unit's pod and guard disc. The
    force turns with the tilt, and is quadratic in the flow along the axis."""

    cd: float = 1.17
    area: float = 3.8e-3


@dataclass(frozen=True)
class MotorDynamics:
    """Second-order motor speed response with an acceleration limit, per medium (effect 4)."""

    wn_air: float = 30.0
    zeta_air: float = 0.8
    wn_water: float = 15.0
    zeta_water: float = 1.0
    acc_air: float | None = None
    acc_water: float | None = None


@dataclass(frozen=True)
class ServoRate:
    """Rate-limited tilt servo with a deadband (effect 5)."""

    rate: float = 2.0
    gain: float = 30.0
    deadband: float = 0.008


@dataclass(frozen=True)
class SphereHull:
    """Partial submersion of a spherical hull centred at the CoB (effect 6)."""

    radius: float = 0.054


@dataclass(frozen=True)
class Ventilation:
    """Propeller ventilation at the surface, with hysteresis (effect 7)."""

    radius: float = 0.045
    on: float = 0.5
    off: float = 1.5
    phi_ventilated: float = 0.4
    surface_loss: float = 0.3


@dataclass(frozen=True)
class Waves:
    """A linear deep-water wave train (effect 9, outside the diagnosis library)."""

    amplitude: float = 0.025
    period: float = 1.4
    heading: float = math.radians(30.0)
    phase: float = 0.0


@dataclass(frozen=True)
class ActuatorDelay:
    """Transport delays of the commands (effect 10): each ESC and the tilt servo's bus take
    the command late by their own dead time (s), motors 1..4 then the servo. A digital ESC's
    input filter and PWM frame, a servo's bus frame: tens of ms, different per device."""

    motors: tuple[float, float, float, float] = (0.022, 0.027, 0.031, 0.025)
    servo: float = 0.045


@dataclass(frozen=True)
class GroundEffect:
    """Rotor thrust grows near the water surface in air (outside the library): each dry rotor's
    thrust times ``1 / (1 - (R / (4 h))^2)``, ``h`` its hub height above the surface (held at
    ``h >= 0.5 R``). Cheeseman and Bennett, "The effect of the ground on a helicopter rotor in
    forward flight", ARC R&M 3021 (1955), the image-vortex form used for multirotors (e.g.
    Sanchez-Cuevas et al., "Characterization of the aerodynamic ground effect...", Sensors
    2017)."""

    radius: float = 0.0635


@dataclass(frozen=True)
class Current:
    """A steady water current (outside the library): the water moves at ``velocity`` (NED,
    m/s); the hydrodynamic damping and drag act on the velocity relative to it (Fossen,
    *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2011, section 10.3: the
    relative velocity ``nu_r = nu - nu_c``)."""

    velocity: tuple[float, float, float] = (0.12, -0.06, 0.0)


@dataclass(frozen=True)
class BatterySag:
    """The battery's voltage falls through the flight and the ESCs run open loop (outside the
    library): each motor's actual speed is the command times ``V(t) / V0 = 1 - rate t``, so
    thrust and torque fall as ``(1 - rate t)^2``. A LiPo under a constant load falls roughly
    linearly in the middle of its discharge curve (e.g. Chen and Rincon-Mora, "Accurate
    electrical battery model...", IEEE Trans. Energy Conversion 21 (2006)); ``rate`` 4 % per
    100 s."""

    rate: float = 4e-4


def sphere_fraction(depth: float, radius: float) -> float:
    """Submerged volume fraction of a sphere whose centre is ``depth`` below the surface."""
    h = min(max(depth + radius, 0.0), 2.0 * radius)
    return h * h * (3.0 * radius - h) / (4.0 * radius ** 3)


def smoothstep(x: float) -> float:
    """``0`` below 0, ``1`` above 1, ``3 x^2 - 2 x^3`` between (C1)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


def deadband(e: float, width: float) -> float:
    """``sign(e) max(|e| - width, 0)``."""
    if e > width:
        return e - width
    if e < -width:
        return e + width
    return 0.0


def _loading_table(n: int = 801):
    """``(u, F(u))``: the share of a propeller's blade loading that is immersed when the hub is
    ``u`` (in [-1, 1]) of the disc's half-height below the surface. The loading per unit disc
    area grows with the radius (blade-element theory for a constant-chord blade, ``dT/dA ~ r``;
    Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed. 2006, ch. 3); at radius ``r`` the
    circle's part below the surface spans the angle ``2 arccos(-u / r)`` (clipped), and
    ``F(u) = int r^2 arc(u, r) dr / int r^2 2 pi dr`` (``r`` the loading, ``r dr`` the area)."""
    u = _np.linspace(-1.0, 1.0, n)
    r = _np.linspace(0.0, 1.0, 4001)[1:]
    arc = 2.0 * _np.arccos(-_np.clip(u[:, None] / r[None, :], -1.0, 1.0))
    w = r ** 2
    return u, (arc * w).sum(axis=1) / (2.0 * math.pi * w.sum())


_U, _F = _loading_table()


def loading_share(u: float) -> float:
    """The immersed share of a propeller's blade loading (:func:`_loading_table`): ``u`` is the
    hub's depth below the surface over the half-height of its disc across the surface."""
    if u <= -1.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    return float(_np.interp(u, _U, _F))
