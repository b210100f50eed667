"""Where the propellers change medium: the switching laws of the sealed plant.

The project's law (``docs/model.md``, the paper's (15) with the errata E8 and a hysteresis band)
is always tracked, as a discrete state: it says whether the hull is wet in the plant (unless
:class:`tests.sealed.water.WettingHull` replaces it), what the ESC calibration and the controller
believe, and when the vehicle enters or leaves the water. The propellers follow one law:

- :class:`ProjectLaw`: all four with the project's medium (wet in water, dry in air and in
  the transition band).
- :class:`DiscImmersion` (``surface_switching``): each propeller by how much of its own disc is
  under the surface, the disc tilted with the unit and the vehicle.
- :class:`ClingBand` (a law unlike the model's): each propeller on its own hub depth, with an
  asymmetric band from the water a spinning propeller drags with it.
- :class:`ShallowSwitch` (a law unlike the model's): all four together, on the CoB depth, at
  another depth than ``z_delta`` and with no band.

The hub depth of propeller ``i`` is ``z + n . r_i`` (``n = R^T e_3``, ``r_i`` its hub).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["AIR", "TRANSITION", "WATER", "next_medium", "ProjectLaw", "DiscImmersion", "ClingBand",
           "ShallowSwitch", "segment_fraction"]

AIR, TRANSITION, WATER = 0, 1, 2


def next_medium(medium: int | None, z: float, z_delta: float, z_hyst: float) -> int:
    """The project's medium after the CoB depth ``z`` is reached from ``medium``.

    Boundaries ``0`` and ``z_delta``; a deeper medium is entered as soon as its boundary is
    reached, a medium is left upwards only ``z_hyst`` above its boundary (``None``: no memory).
    """
    deeper = (z >= 0.0) + (z >= z_delta)
    if medium is None:
        return int(deeper)
    shallower = (z >= -z_hyst) + (z >= z_delta - z_hyst)
    return int(min(max(medium, deeper), shallower))


def segment_fraction(x: float) -> float:
    """Share of a unit disc on one side of a chord at signed distance ``x`` (radii) from the
    centre, the side the centre is on for ``x > 0``: 0 at ``x <= -1``, 1/2 at 0, 1 at ``x >= 1``."""
    if x <= -1.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return (math.acos(-x) + x * math.sqrt(1.0 - x * x)) / math.pi


@dataclass(frozen=True)
class ProjectLaw:
    """The propellers are wet exactly in the project's water medium."""

    discrete = False

    def wetness(self, medium: int, flags, hub_depths, axes, n) -> list[float]:
        """Each propeller's share of water coefficients (0 air, 1 water)."""
        w = 1.0 if medium == WATER else 0.0
        return [w, w, w, w]


@dataclass(frozen=True)
class DiscImmersion:
    """Each propeller works with the water coefficients on the immersed part of its disc.

    Blade-element reasoning (Leishman 2006, *Principles of Helicopter Aerodynamics*, ch. 3): a
    blade's lift is ``1/2 rho c_l c V^2`` of the fluid it is in, so a disc half in water gives
    half the water thrust plus half the air thrust. The immersed share is the circular segment
    of the disc (radius ``prop_radius``, normal the thrust axis ``t_i``) below the surface: the
    disc's lowest point lies ``R sqrt(1 - (t_i . n)^2)`` below its hub, so the chord of the
    waterline is ``x = h_i / (R sqrt(1 - (t_i . n)^2))`` radii from the hub and the share is
    ``segment_fraction(x)``. A disc parallel to the surface (a level vehicle with ``beta = pi/2``)
    changes medium all at once when its hub crosses the surface.
    """

    prop_radius: float = 0.0508
    discrete = False

    def wetness(self, medium, flags, hub_depths, axes, n) -> list[float]:
        out = []
        for h, t in zip(hub_depths, axes):
            c = t[0] * n[0] + t[1] * n[1] + t[2] * n[2]
            half = self.prop_radius * math.sqrt(max(0.0, 1.0 - c * c))
            if half < 1e-9:
                out.append(1.0 if h >= 0.0 else 0.0)
            else:
                out.append(segment_fraction(h / half))
        return out


@dataclass(frozen=True)
class ClingBand:
    """Each propeller switches on its own hub depth: into water once its hub is ``enter`` deep,
    back to air only once it is ``leave`` above the surface.

    A propeller draws the free surface towards its inflow: rising through the surface it lifts
    a hump of water with it and keeps working in it; on the way in, the air it drags down keeps
    the blades in air until the hub is under the surface (free-surface deformation and
    ventilation inception: Kozlowska, Steen and Koushan 2009, *Classification of different type
    of propeller ventilation and ventilation inception mechanism*, SMP'09; Califano and Steen
    2011, Ocean Engineering 38). No blend: the coefficients jump.
    """

    enter: float = 0.008
    leave: float = 0.020
    discrete = True

    def update(self, flags, hub_depths):
        """New flags (1 wet) after the hubs reach ``hub_depths``."""
        out = []
        for f, h in zip(flags, hub_depths):
            if f == 0 and h >= self.enter:
                f = 1
            elif f == 1 and h <= -self.leave:
                f = 0
            out.append(f)
        return tuple(out)

    def wetness(self, medium, flags, hub_depths, axes, n) -> list[float]:
        return [float(f) for f in flags]


@dataclass(frozen=True)
class ShallowSwitch:
    """All four propellers change medium together when the CoB crosses ``depth`` (no band).

    The propeller plane of a real unit is not the hub plane of the model: the guard rings and
    blade tips reach ``z_delta - depth`` below the hubs and take the water first, and the water
    drains off the blades as soon as they rise above it.
    """

    depth: float = 0.030
    discrete = True

    def update(self, flags, hub_depths, z: float):
        w = 1 if z >= self.depth else 0
        return (w, w, w, w)

    def wetness(self, medium, flags, hub_depths, axes, n) -> list[float]:
        return [float(f) for f in flags]
