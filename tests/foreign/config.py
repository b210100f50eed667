"""What a foreign plant is made of: Table I (with any parameter errors), effects, switching law."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .effects import (ActuatorDelay, AirDrag, BatterySag, Current, GroundEffect, HullDrag, MotorDynamics,
                      ServoRate, SphereHull, UnitDrag, Ventilation, Waves)
from .params import nominal
from .surface import Switching

__all__ = ["PlantConfig", "EFFECT_FIELDS"]

#: the effect fields of :class:`PlantConfig` and their settings classes
EFFECT_FIELDS = {
    "hull_drag": HullDrag, "air_drag": AirDrag, "unit_drag": UnitDrag,
    "motor_dynamics": MotorDynamics, "servo_rate": ServoRate, "sphere_hull": SphereHull,
    "ventilation": Ventilation, "actuator_delay": ActuatorDelay, "waves": Waves,
    "ground_effect": GroundEffect, "current": Current, "battery_sag": BatterySag,
}


@dataclass(frozen=True)
class PlantConfig:
    """A foreign plant.

    Parameters
    ----------
    overrides : mapping or tuple of (name, value)
        Table I values changed (parameter errors), by name (kept as a sorted tuple, so a
        config is hashable).
    hull_drag, air_drag, unit_drag, motor_dynamics, servo_rate, sphere_hull, ventilation,
    actuator_delay, waves, ground_effect, current, battery_sag
        Settings of each effect, or None (off).
    switching : Switching
        Where the propellers change medium (default: the project's law; ``"loading"``: each
        propeller by the immersed share of its blade loading).
    """

    overrides: tuple = ()
    hull_drag: HullDrag | None = None
    air_drag: AirDrag | None = None
    unit_drag: UnitDrag | None = None
    motor_dynamics: MotorDynamics | None = None
    servo_rate: ServoRate | None = None
    sphere_hull: SphereHull | None = None
    ventilation: Ventilation | None = None
    actuator_delay: ActuatorDelay | None = None
    waves: Waves | None = None
    ground_effect: GroundEffect | None = None
    current: Current | None = None
    battery_sag: BatterySag | None = None
    switching: Switching = field(default_factory=Switching)

    def __post_init__(self):
        items = self.overrides.items() if hasattr(self.overrides, "items") else self.overrides
        object.__setattr__(self, "overrides", tuple(sorted((str(k), float(v)) for k, v in items)))
        nominal(**dict(self.overrides))  # unknown names fail here

    @property
    def params(self) -> dict:
        """Table I with the overrides."""
        return nominal(**dict(self.overrides))

    def with_effects(self, *names: str) -> "PlantConfig":
        """A copy with the named effects switched on at their default magnitude."""
        unknown = [n for n in names if n not in EFFECT_FIELDS]
        if unknown:
            raise KeyError(f"unknown effects {unknown}; known: {', '.join(EFFECT_FIELDS)}")
        return replace(self, **{n: EFFECT_FIELDS[n]() for n in names})
