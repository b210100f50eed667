"""What one sealed plant is made of: Table I (with any errors in it), its effects, its switching law."""

from __future__ import annotations

from dataclasses import dataclass, field

from .actuators import Motors, Servo
from .air import AirDrag
from .outside import Battery, Current, HeldWater
from .propellers import Damage, Inflow, ThrustLoss
from .surface import ClingBand, DiscImmersion, ProjectLaw, ShallowSwitch
from .vehicle import table
from .water import HullDrag, UnitHydro, WettingHull

__all__ = ["PlantConfig", "EFFECTS"]

#: effect field -> (class, the CONTRACTS effect name it stands for, or None if outside them)
EFFECTS = {
    "hull_drag": (HullDrag, "quadratic_damping"),
    "air_drag": (AirDrag, "air_drag"),
    "unit_hydro": (UnitHydro, "beta_hydrodynamics"),
    "motors": (Motors, "motor_lag"),
    "servo": (Servo, "servo_lag"),
    "wetting": (WettingHull, "partial_submersion"),
    "thrust_loss": (ThrustLoss, "surface_thrust_loss"),
    "current": (Current, None),
    "battery": (Battery, None),
    "held_water": (HeldWater, None),
    "inflow": (Inflow, None),
    "damage": (Damage, None),
}
LAWS = (ProjectLaw, DiscImmersion, ClingBand, ShallowSwitch)


@dataclass(frozen=True)
class PlantConfig:
    """A sealed plant.

    Parameters
    ----------
    overrides : mapping or tuple of (name, value)
        Table I values that differ from the paper's (``parameter_error``), kept sorted.
    hull_drag, air_drag, unit_hydro, motors, servo, wetting, thrust_loss
        The library's kinds of physics, each in this world's own form (None: off).
    current, battery, held_water, inflow, damage
        Physics outside the library's names (None: off).
    switching : ProjectLaw, DiscImmersion, ClingBand or ShallowSwitch
        How the propellers change medium (``DiscImmersion``: ``surface_switching``).
    delay : float
        Seconds by which the actuators get the commands late (``command_delay``; applied by
        :mod:`tests.sealed.world`).
    """

    overrides: tuple = ()
    hull_drag: HullDrag | None = None
    air_drag: AirDrag | None = None
    unit_hydro: UnitHydro | None = None
    motors: Motors | None = None
    servo: Servo | None = None
    wetting: WettingHull | None = None
    thrust_loss: ThrustLoss | None = None
    current: Current | None = None
    battery: Battery | None = None
    held_water: HeldWater | None = None
    inflow: Inflow | None = None
    damage: Damage | None = None
    switching: object = field(default_factory=ProjectLaw)
    delay: float = 0.0

    def __post_init__(self):
        items = self.overrides.items() if hasattr(self.overrides, "items") else self.overrides
        object.__setattr__(self, "overrides", tuple(sorted((str(k), float(v)) for k, v in items)))
        table(**dict(self.overrides))  # unknown names fail here
        if not isinstance(self.switching, LAWS):
            raise TypeError(f"switching must be one of {', '.join(c.__name__ for c in LAWS)}, "
                            f"not {type(self.switching).__name__}")
        if not self.delay >= 0.0:
            raise ValueError(f"the command delay must be >= 0 s, not {self.delay}")
        for name, (cls, _) in EFFECTS.items():
            value = getattr(self, name)
            if value is not None and not isinstance(value, cls):
                raise TypeError(f"{name} must be a {cls.__name__} or None, not {type(value).__name__}")

    @property
    def params(self) -> dict:
        """Table I with the overrides."""
        return table(**dict(self.overrides))

    def library_names(self) -> set[str]:
        """The CONTRACTS effect names this plant's physics stands for."""
        out = {lib for name, (_, lib) in EFFECTS.items() if lib and getattr(self, name) is not None}
        if self.overrides:
            out.add("parameter_error")
        if isinstance(self.switching, (DiscImmersion, ClingBand, ShallowSwitch)):
            out.add("surface_switching")
        if self.delay > 0:
            out.add("command_delay")
        return out

    def outside_names(self) -> set[str]:
        """The fields of physics outside the library that are on."""
        return {name for name, (_, lib) in EFFECTS.items() if lib is None and getattr(self, name) is not None}

    def is_nominal(self) -> bool:
        """Every effect off, the project's switching law, Table I as printed."""
        return not self.library_names() and not self.outside_names()

