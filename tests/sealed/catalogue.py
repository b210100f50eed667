"""The sealed cases: what each flight is made of, and the answer physics expects of a diagnosis.

A case names the kind of physics it holds (never its form), its category, its expected answer
in CONTRACTS' vocabulary and the media where its physics acts:

- a set of effect names: exactly those causes (verdict ``explained`` or ``partly_explained``);
- ``none``: verdict ``no_gap``;
- ``outside``: no library cause (verdict ``unexplained``, with a ``remainder``);
- ``refuse``: the log is refused (exit code 2).

:func:`make_log` flies a case from a seed, applies its sensor noise and faults and writes the
CSV of CONTRACTS. The seed of each case is drawn from the table's seed and the case's name, so
a case's log does not depend on which other cases run.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from . import faults
from .actuators import Motors, Servo
from .air import AirDrag
from .config import PlantConfig
from .outside import Battery, Current, HeldWater
from .propellers import Damage, Inflow, ThrustLoss
from .surface import ClingBand, DiscImmersion, ShallowSwitch
from .water import HullDrag, UnitHydro, WettingHull
from .world import Flight, fly

__all__ = ["Case", "CASES", "CATEGORIES", "case", "case_seed", "make_log", "COLUMNS"]

COLUMNS = ["t", *faults.STATES, *faults.COMMANDS]
#: category -> what it holds
CATEGORIES = {
    "one": "one library effect",
    "several": "two or three library effects",
    "outside": "physics outside the library",
    "switching": "a switching law unlike the model's",
    "faulty": "an effect in a faulty log",
    "control": "no effect, with each kind of fault",
}
SPECIAL = ("none", "outside", "refuse")


@dataclass(frozen=True)
class Case:
    """One sealed case.

    Parameters
    ----------
    name : str
        Short, says the kind of physics (``hull-drag``, ``control-dropouts``...).
    category : str
        A key of :data:`CATEGORIES`.
    expected : frozenset of str, or str
        The library causes, or one of ``none``, ``outside``, ``refuse``.
    media : tuple of str
        Where the physics acts (``air``, ``transition``, ``water``); empty for a control.
    flight : Flight
    noise : str
        ``white`` or ``coloured`` (:mod:`tests.sealed.faults`).
    faults : tuple of (str, dict)
        Faults applied after the noise, in order: a function of :mod:`faults` and its
        arguments (``rng`` is passed to those that draw).
    """

    name: str
    category: str
    expected: frozenset | str
    media: tuple[str, ...]
    flight: Flight = field(default_factory=Flight)
    noise: str = "white"
    faults: tuple = ()

    def __post_init__(self):
        if self.category not in CATEGORIES:
            raise ValueError(f"case {self.name}: unknown category {self.category!r}")
        if isinstance(self.expected, str):
            if self.expected not in SPECIAL:
                raise ValueError(f"case {self.name}: expected must be a set of causes or one of {SPECIAL}")
        else:
            object.__setattr__(self, "expected", frozenset(self.expected))
        if self.noise not in ("white", "coloured"):
            raise ValueError(f"case {self.name}: noise must be 'white' or 'coloured'")

    @property
    def expected_text(self) -> str:
        """The expected answer as one string (causes joined by ``+``, sorted)."""
        return self.expected if isinstance(self.expected, str) else "+".join(sorted(self.expected))


def _flight(mission="standard", **effects) -> Flight:
    return Flight(config=PlantConfig(**effects), mission=mission)


#: the library's kinds of physics, in this world's forms and magnitudes
HULL, AIR_, UNITS = dict(hull_drag=HullDrag()), dict(air_drag=AirDrag()), dict(unit_hydro=UnitHydro())
MOTORS, SERVO, WETTING = dict(motors=Motors()), dict(servo=Servo()), dict(wetting=WettingHull())
LOSS, SWITCH, DELAY = dict(thrust_loss=ThrustLoss()), dict(switching=DiscImmersion()), dict(delay=0.045)
#: a heavier battery, worn air propellers, a water propeller that grips less, more surge drag
TABLE = dict(overrides={"m": 0.735, "K_0T": 1.0989e-6 * 0.93, "K_1T": 0.7041e-3 * 0.88, "X_u": 7.3339 * 1.2})


def _cases() -> tuple[Case, ...]:
    one = [
        Case("hull-drag", "one", {"quadratic_damping"}, ("water", "transition"), _flight(**HULL)),
        Case("air-drag", "one", {"air_drag"}, ("air",), _flight(**AIR_)),
        Case("tilt-hydrodynamics", "one", {"beta_hydrodynamics"}, ("water",), _flight(**UNITS)),
        Case("motor-dynamics", "one", {"motor_lag"}, ("air", "water"), _flight(**MOTORS)),
        Case("servo-dynamics", "one", {"servo_lag"}, ("water", "transition"), _flight(**SERVO)),
        Case("gradual-wetting", "one", {"partial_submersion"}, ("transition",), _flight("twice", **WETTING)),
        Case("surface-thrust-loss", "one", {"surface_thrust_loss"}, ("transition", "water"),
             _flight("twice", **LOSS)),
        Case("propeller-medium-change", "one", {"surface_switching"}, ("transition",), _flight("twice", **SWITCH)),
        Case("command-latency", "one", {"command_delay"}, ("air", "transition", "water"), _flight(**DELAY)),
        Case("table-values-off", "one", {"parameter_error"}, ("air", "transition", "water"), _flight(**TABLE)),
    ]
    several = [
        Case("hull-drag+motor-dynamics", "several", {"quadratic_damping", "motor_lag"}, ("water", "air"),
             _flight(**HULL, **MOTORS)),
        Case("air-drag+command-latency", "several", {"air_drag", "command_delay"}, ("air", "water"),
             _flight(**AIR_, **DELAY)),
        Case("tilt-hydrodynamics+servo-dynamics", "several", {"beta_hydrodynamics", "servo_lag"}, ("water",),
             _flight(**UNITS, **SERVO)),
        Case("gradual-wetting+surface-thrust-loss", "several", {"partial_submersion", "surface_thrust_loss"},
             ("transition", "water"), _flight(**WETTING, **LOSS)),
        Case("propeller-medium-change+table-values-off", "several", {"surface_switching", "parameter_error"},
             ("transition", "air", "water"), _flight(**SWITCH, **TABLE)),
        Case("hull-drag+air-drag+motor-dynamics", "several", {"quadratic_damping", "air_drag", "motor_lag"},
             ("water", "air"), _flight(**HULL, **AIR_, **MOTORS)),
        Case("gradual-wetting+propeller-medium-change+command-latency", "several",
             {"partial_submersion", "surface_switching", "command_delay"}, ("transition", "air", "water"),
             _flight(**WETTING, **SWITCH, **DELAY)),
    ]
    outside = [
        Case("water-current", "outside", "outside", ("water", "transition"), _flight(current=Current())),
        Case("battery-drain", "outside", "outside", ("air", "water"), _flight(battery=Battery())),
        Case("water-held-after-exit", "outside", "outside", ("air",), _flight(held_water=HeldWater())),
        Case("thrust-vs-inflow", "outside", "outside", ("water", "air"), _flight(inflow=Inflow())),
        Case("blade-damage-at-entry", "outside", "outside", ("air", "water"), _flight(damage=Damage())),
    ]
    switching = [
        Case("other-switching-law-1", "switching", {"surface_switching"}, ("transition",),
             _flight("twice", switching=ClingBand())),
        Case("other-switching-law-2", "switching", {"surface_switching"}, ("transition",),
             _flight(switching=ShallowSwitch())),
    ]
    faulty = [
        Case("motor-dynamics@50Hz-coloured", "faulty", {"motor_lag"}, ("air", "water"), _flight(**MOTORS),
             noise="coloured", faults=(("decimate", {"every": 2}),)),
        Case("hull-drag@depth-reference-drift", "faulty", {"quadratic_damping"}, ("water", "transition"),
             _flight(**HULL), faults=(("drift", {}), ("depth_offset", {"offset": "draw"}))),
        Case("air-drag@dropouts-jitter", "faulty", {"air_drag"}, ("air",), _flight(**AIR_),
             faults=(("dropouts", {}), ("jitter", {}))),
        Case("servo-dynamics@20Hz", "faulty", {"servo_lag"}, ("water", "transition"), _flight(**SERVO),
             faults=(("decimate", {"every": 5}),)),
        # states logged late: in the log's time base the commands act late, CONTRACTS'
        # command_delay ("the logged commands reach the actuators delay_s later")
        Case("estimator-latency", "faulty", {"command_delay"}, ("air", "transition", "water"), _flight(),
             faults=(("states_late", {"seconds": 0.03}),)),
    ]
    control = [
        Case("control", "control", "none", (), _flight()),
        Case("control-coloured", "control", "none", (), _flight(), noise="coloured"),
        Case("control-drift", "control", "none", (), _flight(), faults=(("drift", {}),)),
        Case("control-depth-reference", "control", "none", (), _flight(),
             faults=(("depth_offset", {"offset": "draw"}),)),
        Case("control-commands-late", "control", "none", (), _flight(), faults=(("commands_late", {"rows": 2}),)),
        Case("control-25Hz", "control", "none", (), _flight(), faults=(("decimate", {"every": 4}),)),
        Case("control-dropouts", "control", "none", (), _flight(), faults=(("dropouts", {}),)),
        Case("control-jitter", "control", "none", (), _flight(), faults=(("jitter", {}),)),
        Case("control-altitude", "control", "refuse", (), _flight(), faults=(("altitude", {}),)),
        Case("control-enu", "control", "refuse", (), _flight(), faults=(("enu", {}),)),
        Case("control-flu", "control", "refuse", (), _flight(), faults=(("flu", {}),)),
    ]
    return tuple(one + several + outside + switching + faulty + control)


CASES = _cases()
_BY_NAME = {c.name: c for c in CASES}


def case(name: str) -> Case:
    """The case called ``name``."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown sealed case {name!r}; known: {', '.join(_BY_NAME)}") from None


def case_seed(seed: int, name: str) -> int:
    """The seed of case ``name`` in a table drawn from ``seed``."""
    return (int(seed) * 1_000_003 + zlib.crc32(name.encode())) % 2**32


_DRAWING = {"white", "coloured", "drift", "dropouts", "jitter"}


def apply_faults(log: pd.DataFrame, c: Case, rng: np.random.Generator) -> pd.DataFrame:
    """``log`` with the case's sensor noise and faults, in order."""
    out = getattr(faults, c.noise)(log, rng)
    for name, kwargs in c.faults:
        kwargs = dict(kwargs)
        if kwargs.get("offset") == "draw":  # the estimator's origin 0.3-1.2 m from the surface
            kwargs["offset"] = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 1.2))
        fn = getattr(faults, name)
        out = fn(out, rng, **kwargs) if name in _DRAWING else fn(out, **kwargs)
    return out


def make_log(c: Case | str, seed: int, directory: Path) -> Path:
    """Fly case ``c`` from the table seed ``seed``, write ``<directory>/<name>.csv``; its path."""
    c = case(c) if isinstance(c, str) else c
    s = case_seed(seed, c.name)
    result = fly(c.flight, s)
    log = apply_faults(result.log, c, np.random.default_rng([s, 1]))
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{c.name}.csv"
    log[COLUMNS].to_csv(path, index=False, float_format="%.9g")
    return path


def with_flight(c: Case, **changes) -> Case:
    """A copy of ``c`` with its flight changed (for tests: shorter flights)."""
    return replace(c, flight=replace(c.flight, **changes))

