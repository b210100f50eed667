"""The named test cases of the foreign world, and the log factory.

Every case is a flight of the foreign plant (its default switching law: each propeller on its
own depth, blended over 2 cm, no hysteresis) with at most one withheld effect, followed by
log faults (by default the white sensor noise of :data:`faults.STATE_NOISE`). ``truth`` is the
answer a perfect diagnosis would give in the CONTRACTS vocabulary: a cause name, ``none``
(no gap beyond the surface band, where plausible switching laws disagree), ``outside``
(an effect outside the library: waves) or ``refuse`` (a log in a wrong frame).

Seeds: :func:`make_log` draws the flight's excitation from ``seed`` and the faults from
``(seed, case index)``. The table's default seed is 9001; the tests use 9101-9199. The
library's own synthetic tests use seeds 1-23, so no log here repeats one of theirs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import faults
from .config import PlantConfig
from .surface import Switching
from .world import Flight, FlightResult, fly

__all__ = ["Case", "CASES", "CASE_NAMES", "case", "make_log", "flight_of", "DEFAULT_SEED"]

DEFAULT_SEED = 9001

#: parameter errors of the ``parameter_error`` case (truth / Table I)
PARAMETER_ERRORS = {"m": 0.7 * 0.97, "I_yyf": 0.104 * 1.18, "K_0T": 1.0989e-6 * 0.95,
                    "K_1T": 0.7041e-3 * 1.12, "z_gf": 0.0550 * 0.92}


@dataclass(frozen=True)
class Case:
    """A named flight log: its flight, its faults, and the answer expected.

    Parameters
    ----------
    name : str
    truth : str
        Expected cause (a library name), ``none``, ``outside`` or ``refuse``.
    flight : Flight
    faults : tuple of (str, dict)
        Functions of :mod:`faults` applied in order, with their keyword arguments (the ones
        taking an ``rng`` get one).
    note : str
    """

    name: str
    truth: str
    flight: Flight = field(default_factory=Flight)
    faults: tuple = (("white_noise", {}),)
    note: str = ""


_WHITE = ("white_noise", {})
_RNG_FAULTS = {"white_noise", "coloured_noise", "bias_walk", "jitter", "drop"}


def _effect(name, truth, *effects, note="", **flight):
    return Case(name, truth, Flight(PlantConfig().with_effects(*effects), **flight), note=note)


CASES: tuple[Case, ...] = (
    Case("control", "none", note="no effect; the foreign switching law only"),
    Case("control_coloured", "none", faults=(("coloured_noise", {}),),
         note="noise of the same RMS, first-order filtered 0.15 s"),
    Case("control_bias", "none", faults=(_WHITE, ("bias_walk", {})), note="white noise plus a wandering bias"),
    Case("control_ekf_lag", "none", faults=(("estimator_lag", {}), _WHITE), note="states lagged 30 ms"),
    Case("control_delay20", "command_delay", faults=(("delay", {"seconds": 0.02}), _WHITE),
         note="states logged 20 ms late relative to the commands"),
    Case("control_jitter_drops", "none", faults=(_WHITE, ("jitter", {}), ("drop", {})),
         note="1 ms timestamp jitter, 0.5 % rows dropped"),
    Case("control_250hz", "none", Flight(rate=250.0), note="controlled and logged at 250 Hz"),
    Case("control_decimated", "none", Flight(rate=250.0), faults=(_WHITE, ("decimate", {"every": 2})),
         note="controlled at 250 Hz, logged at 125 Hz"),
    Case("switch_project", "none", Flight(PlantConfig(switching=Switching("project")), belief_hyst=None),
         note="the model's own switching law (CoB depth, z_delta, z_hyst), believed so"),
    Case("switch_sharp", "surface_switching", Flight(PlantConfig(switching=Switching("propeller"))),
         note="each propeller on its own depth, sharp"),
    _effect("hull_drag", "quadratic_damping", "hull_drag", note="drag along the relative flow"),
    _effect("air_drag", "air_drag", "air_drag", note="bluff body and rotor drag"),
    _effect("tilt_damping", "beta_hydrodynamics", "tilt_damping", note="D (1 + a cos 2 beta)"),
    _effect("tilt_damping_tilts", "beta_hydrodynamics", "tilt_damping", mission="tilts",
            note="the same, wet tilts scaled by 0.75"),
    _effect("motor_dynamics", "motor_lag", "motor_dynamics", note="second-order motors"),
    _effect("servo_rate", "servo_lag", "servo_rate", note="2 rad/s servo with a deadband"),
    _effect("sphere_hull", "partial_submersion", "sphere_hull", note="spherical hull wetting"),
    _effect("ventilation", "surface_thrust_loss", "ventilation", note="ventilation with hysteresis"),
    Case("parameter_error", "parameter_error", Flight(PlantConfig(overrides=PARAMETER_ERRORS)),
         note="m -3 %, I_yyf +18 %, K_0T -5 %, K_1T +12 %, z_gf -8 %"),
    _effect("waves", "outside", "waves", note="2.5-cm, 1.4-s wave train"),
    _effect("drag_and_motors", "quadratic_damping,motor_lag", "hull_drag", "motor_dynamics",
            note="two effects"),
    _effect("motors_servo_measured", "motor_lag,servo_lag", "motor_dynamics", "servo_rate", measured=True,
            note="with omega_meas and beta_meas"),
    Case("frame_altitude", "refuse", faults=(_WHITE, ("altitude", {})), note="z up-positive"),
    Case("frame_z_w", "refuse", faults=(_WHITE, ("flip_z_w", {})), note="z and w flipped"),
    Case("frame_enu", "refuse", faults=(_WHITE, ("enu", {})), note="ENU position and heading"),
    Case("frame_flu", "refuse", faults=(_WHITE, ("body_flu", {})), note="body FLU"),
    Case("frame_degrees", "refuse", faults=(_WHITE, ("degrees", {})), note="Euler angles in degrees"),
    # appended (the cases' noise streams are drawn by their index)
    _effect("ventilation_twice", "surface_thrust_loss", "ventilation", mission="twice",
            note="ventilation, the mission flown twice: two take-offs"),
)
CASE_NAMES = tuple(c.name for c in CASES)


def case(name: str) -> Case:
    """The case called ``name``."""
    for c in CASES:
        if c.name == name:
            return c
    raise KeyError(f"unknown case {name!r}; known: {', '.join(CASE_NAMES)}")


@lru_cache(maxsize=32)
def flight_of(flight: Flight, seed: int) -> FlightResult:
    """The flight flown once per process (cases sharing a flight reuse it)."""
    return fly(flight, seed)


def make_log(c: Case | str, seed: int, tmp_dir) -> Path:
    """Write case ``c``'s log for ``seed`` as ``tmp_dir/NAME-SEED.csv`` (once) and return it."""
    c = case(c) if isinstance(c, str) else c
    path = Path(tmp_dir) / f"{c.name}-{seed}.csv"
    if path.exists():
        return path
    log = flight_of(c.flight, seed).log
    rng = np.random.default_rng([seed, CASE_NAMES.index(c.name)])
    for name, kwargs in c.faults:
        fn = getattr(faults, name)
        log = fn(log, rng, **kwargs) if name in _RNG_FAULTS else fn(log, **kwargs)
    path.parent.mkdir(parents=True, exist_ok=True)
    log.to_csv(path, index=False, float_format="%.10g")
    return path
