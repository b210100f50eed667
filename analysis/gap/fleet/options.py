"""The options every flight of a fleet is diagnosed with: those of ``alioth diagnose`` that apply.

:class:`FleetOptions` is what a worker needs beside a log's bytes, and (:meth:`FleetOptions.digest`)
what a stored result depends on: a flight diagnosed with other options is diagnosed again.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

from model.parameters import Parameters

from ..diagnose import Settings
from ..log.validate import Checks

__all__ = ["FleetOptions", "FLEET_VERSION"]

#: Bumped when what a stored flight or fleet result holds changes: older results are not reused.
FLEET_VERSION = 1


@dataclass(frozen=True)
class FleetOptions:
    """How each flight is read and diagnosed.

    Attributes
    ----------
    params : tuple of (str, float)
        ``--param`` overrides of the nominal model.
    settings : Settings
        The diagnosis' settings (the ceiling, the noise source, the refusal checks skipped).
    max_gap, min_duration : float
        Validation (:class:`~analysis.gap.log.validate.Checks`).
    omega_scale, beta, tilt_channel : optional
        ULog options.
    surface_z : float, ``"auto"`` or None
        ``--surface-z``, for every flight (None: estimated for a ULog, ``z = 0`` for a CSV).
    window_s : float
        Simulation window of the fleet's gap (s).
    max_windows : int
        Most simulation windows of the fleet's gap, over all flights.
    """

    params: tuple = ()
    settings: Settings = field(default_factory=Settings)
    max_gap: float = 0.1
    min_duration: float = 20.0
    omega_scale: float | None = None
    beta: float | None = None
    tilt_channel: int | None = None
    surface_z: float | str | None = None
    window_s: float = 1.0
    max_windows: int = 240

    def __post_init__(self):
        items = self.params.items() if hasattr(self.params, "items") else self.params
        object.__setattr__(self, "params", tuple(sorted((str(k), float(v)) for k, v in items)))
        self.parameters()  # unknown names and impossible values fail here

    def parameters(self) -> Parameters:
        """The nominal model: Table I with the overrides."""
        return Parameters(dict(self.params))

    def checks(self) -> Checks:
        return Checks(max_gap=self.max_gap, min_duration=self.min_duration)

    def digest(self) -> str:
        """SHA-256 of everything a flight's diagnosis depends on besides its log."""
        text = repr((FLEET_VERSION, self.params, self.settings, self.max_gap, self.min_duration, self.omega_scale,
                     self.beta, self.tilt_channel, self.surface_z))
        return hashlib.sha256(text.encode()).hexdigest()

    def fleet_digest(self) -> str:
        """SHA-256 of what the fleet's own diagnosis depends on besides its flights."""
        return hashlib.sha256(f"{self.digest()}|{self.window_s}|{self.max_windows}".encode()).hexdigest()
