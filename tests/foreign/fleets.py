"""Fleets of the foreign world: several flights of one foreign vehicle, for ``alioth fleet``.

Each :class:`FleetCase` is a vehicle (or two, before and after a change) flown on several flights,
with the answer expected from physics: the causes the fleet names (library names), those that no
single flight can name (seen once a flight: validated only by another flight), the physical
equivalents of fitted parameters (``catalogue.FOREIGN_OF``), and a change point (the parameter and
the first flight of its new value).

=================  ==========================================================================
fleet              flights
=================  ==========================================================================
``two_effects``    one vehicle with an air drag and a hull drag: two flights in air only
                   (``air``), two under water only (``water``): each effect in other flights
``clean``          no effect: three flights, the standard mission's first 40 s
``new_propeller``  two flights (the mission's first 40 s), then a new propeller: 10 % less
                   thrust in air and water (``K_0T``, ``K_1T``) on the next two
=================  ==========================================================================

:func:`make_fleet` flies each flight (the excitation drawn from the seed and the flight's place)
with white sensor noise and writes the fleet's logs in one folder, in flight order.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import faults
from .catalogue import FOREIGN_OF
from .config import PlantConfig
from .params import TABLE_I
from .world import Flight, fly

__all__ = ["FleetCase", "FLEETS", "fleet", "make_fleet", "THRUST_CHANGE"]

#: The new propeller's thrust (air and water) against the old one's.
THRUST_CHANGE = 0.9


@dataclass(frozen=True)
class FleetCase:
    """A fleet: its flights and the answer expected.

    Parameters
    ----------
    name : str
    flights : tuple of (str, Flight)
        Each flight's label and flight, in order.
    causes : frozenset of str
        The fleet's causes (library names); empty: no gap.
    single_misses : frozenset of str
        Causes that no single flight names.
    params : tuple of (str, float, float)
        ``(name, value, relative tolerance)`` of fitted parameters of the fleet.
    change : tuple of (str, int) or None
        A parameter that changes and the index of the first flight with its new value.
    """

    name: str
    flights: tuple
    causes: frozenset = frozenset()
    single_misses: frozenset = frozenset()
    params: tuple = ()
    change: tuple | None = None
    note: str = field(default="", compare=False)


def _equivalents(effect: str, tol: float) -> tuple:
    return tuple((n, v, tol) for n, v, _ in FOREIGN_OF[effect][2])


_DRAGS = PlantConfig().with_effects("air_drag", "hull_drag")
_NEW = PlantConfig(overrides={"K_0T": TABLE_I["K_0T"] * THRUST_CHANGE, "K_1T": TABLE_I["K_1T"] * THRUST_CHANGE})

FLEETS: tuple[FleetCase, ...] = (
    FleetCase("two_effects", (("air", Flight(_DRAGS, mission="air")), ("air", Flight(_DRAGS, mission="air")),
                              ("water", Flight(_DRAGS, mission="water")), ("water", Flight(_DRAGS, mission="water"))),
              frozenset({"air_drag", "quadratic_damping"}), frozenset(),
              _equivalents("air_drag", 0.25) + _equivalents("hull_drag", 0.25),
              note="an air drag seen in the air flights, a hull drag in the dives"),
    FleetCase("clean", tuple(("standard40", Flight(PlantConfig(), duration=40.0)) for _ in range(3)),
              note="no effect"),
    FleetCase("new_propeller", (("old", Flight(PlantConfig(), duration=40.0)), ("old", Flight(PlantConfig(), duration=40.0)),
                                ("new", Flight(_NEW, duration=40.0)), ("new", Flight(_NEW, duration=40.0))),
              frozenset({"parameter_error"}), change=("K_0T", 2),
              note="10 % less thrust from the third flight on"),
)


def fleet(name: str) -> FleetCase:
    """The fleet called ``name``."""
    for f in FLEETS:
        if f.name == name:
            return f
    raise KeyError(f"unknown fleet {name!r}; known: {', '.join(f.name for f in FLEETS)}")


def make_fleet(case: FleetCase | str, seed: int, tmp_dir) -> Path:
    """Fly the fleet's flights for ``seed`` into ``tmp_dir/NAME-SEED/NN-LABEL.csv`` (once) and
    return the folder."""
    case = fleet(case) if isinstance(case, str) else case
    folder = Path(tmp_dir) / f"{case.name}-{seed}"
    folder.mkdir(parents=True, exist_ok=True)
    for k, (label, flight) in enumerate(case.flights):
        path = folder / f"{k + 1:02d}-{label}.csv"
        if path.exists():
            continue
        log = fly(flight, seed * 16 + k).log
        log = faults.white_noise(log, np.random.default_rng([seed, k, zlib.crc32(case.name.encode())]))
        tmp = path.with_name(f".{path.name}.tmp")
        log.to_csv(tmp, index=False, float_format="%.10g")
        tmp.rename(path)
    return folder
