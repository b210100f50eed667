"""Where the propellers and the hull change medium: the switching laws of the foreign plant.

``Switching.law``:

- ``"project"`` (default): the project's law (``docs/model.md``): all propellers and the hull
  switch together on the CoB depth, boundaries ``0`` and ``z_delta``, left upwards only
  ``z_hyst`` beyond them (a memory, :class:`MediumMemory`).
- ``"loading"``: each propeller by the share of its blade loading that is under water
  (:func:`tests.foreign.effects.loading_share`): its disc, of radius ``radius``, is cut by the
  surface (the wave height where it is) across its half-height ``H = radius sqrt(1 - t_z^2)``,
  ``t_z`` the vertical part of its thrust axis: a level disc (thrust up) switches at once as
  its hub crosses, a vertical one (``beta = 0``) over its whole diameter. The thrust and torque
  coefficients blend as ``K = K_0 + s (K_1 - K_0)``, no hysteresis. The hull is wet for a CoB
  depth (below the local surface) ``>= 0`` (a step, or the sphere fraction of
  :class:`tests.foreign.effects.SphereHull`).

:class:`MediumMemory` is also the controller's belief of the medium (from the depth it sees).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Switching", "MediumMemory", "AIR", "TRANSITION", "WATER", "LAWS"]

AIR, TRANSITION, WATER = 0, 1, 2
LAWS = ("project", "loading")


@dataclass(frozen=True)
class Switching:
    """The switching law and, for ``"loading"``, the propellers' radius (m)."""

    law: str = "project"
    radius: float = 0.0635

    def __post_init__(self):
        if self.law not in LAWS:
            raise ValueError(f"unknown switching law {self.law!r}; known: {', '.join(LAWS)}")
        if not self.radius > 0:
            raise ValueError("the propeller radius must be positive")


class MediumMemory:
    """Medium from the CoB depth, with boundaries ``0`` and ``z_delta`` and an upward band.

    A deeper medium is entered as soon as its boundary is reached; a medium is left upwards
    only ``z_hyst`` above its boundary.
    """

    def __init__(self, z_delta: float, z_hyst: float, medium: int | None = None):
        self.z_delta, self.z_hyst = float(z_delta), float(z_hyst)
        self.medium = medium

    def _fresh(self, z: float) -> int:
        return WATER if z >= self.z_delta else TRANSITION if z >= 0.0 else AIR

    def update(self, z: float) -> int:
        """The medium after seeing depth ``z`` (m, NED)."""
        if self.medium is None:
            self.medium = self._fresh(z)
            return self.medium
        m = self.medium
        while m < WATER and z >= (0.0 if m == AIR else self.z_delta):
            m += 1
        while m > AIR and z < (0.0 if m == TRANSITION else self.z_delta) - self.z_hyst:
            m -= 1
        self.medium = m
        return m
