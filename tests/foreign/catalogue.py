"""The named test cases of the foreign world, their expected answers, and the log factory.

Every case is a flight of the foreign plant (by default with the project's own switching law,
so that an effect is seen alone; the ``own_law`` cases switch each propeller by the immersed
share of its blade loading) with its withheld effects, followed by log faults (by default the
white sensor noise of :data:`faults.STATE_NOISE`).

Each case carries its expected answer from physics (:class:`Expect`), in the CONTRACTS
vocabulary: the set of causes a perfect diagnosis names (library effect names), or ``none``
(no gap), ``outside`` (an effect outside the library: no library cause, a ``remainder`` that
names what the gap depends on), or ``refuse`` (exit 2); the media where the leading ``where``
entry may lie; and, where the foreign form has a physical equivalent in a library parameter,
that value with a tolerance (e.g. the hull's heave drag ``1/2 rho CdA``).

Seeds: :func:`make_log` draws the flight's excitation from ``seed`` and the faults from
``(seed, case name)``. The table's default seed is 9001 (development); the tests use a seed no
development run used (``tests/integration/test_gap_foreign.py``). The library's own synthetic
tests use seeds 1-30, so no log here repeats one of theirs.
"""

from __future__ import annotations

import itertools
import zlib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import faults
from .config import PlantConfig
from .params import TABLE_I, water_density
from .surface import Switching
from .world import Flight, FlightResult, fly

__all__ = ["Expect", "Case", "CASES", "CASE_NAMES", "SMOKE", "case", "make_log", "flight_of", "DEFAULT_SEED",
           "FOREIGN_OF", "COVERING"]

DEFAULT_SEED = 9001
_RHO = water_density(TABLE_I)

#: parameter errors of the ``parameter_error`` case (truth / Table I): five of the library's
#: seven, and two it does not fit (the yaw torque coefficient, the surge added mass)
PARAMETER_ERRORS = {"m": 0.7 * 0.97, "I_yyf": 0.104 * 1.18, "K_0T": 1.0989e-6 * 0.95,
                    "K_1T": 0.7041e-3 * 1.12, "z_gf": 0.0550 * 0.92, "K_0M": 1.5789e-9 * 1.15,
                    "X_udot": -0.5495 * 1.25}


@dataclass(frozen=True)
class Expect:
    """The answer a perfect diagnosis gives on a case.

    Parameters
    ----------
    kind : str
        ``cause`` (``causes`` named), ``none``, ``outside`` or ``refuse``.
    causes : frozenset of str
        The library effects named (``cause`` only).
    media : frozenset of str
        Media the leading ``where`` entry may lie in (empty: any).
    params : tuple of (str, float, float)
        ``(name, value, relative tolerance)``: a fitted library parameter with a physical
        equivalent in the foreign form.
    dependence : str or None
        ``outside``: the dependence the leading ``remainder`` entry names.
    """

    kind: str
    causes: frozenset = frozenset()
    media: frozenset = frozenset()
    params: tuple = ()
    dependence: str | None = None

    @property
    def truth(self) -> str:
        """The answer in one word (the table's column): the causes, or the kind."""
        return ",".join(sorted(self.causes)) if self.kind == "cause" else self.kind


@dataclass(frozen=True)
class Case:
    """A named flight log: its flight, its faults, and the answer expected.

    Parameters
    ----------
    name : str
    expect : Expect
    flight : Flight
    faults : tuple of (str, dict)
        Functions of :mod:`faults` applied in order, with their keyword arguments (the ones
        taking an ``rng`` get one).
    note : str
    options : tuple of str
        Options ``alioth diagnose`` needs for this log (e.g. ``--max-gap``).
    """

    name: str
    expect: Expect
    flight: Flight = field(default_factory=Flight)
    faults: tuple = (("white_noise", {}),)
    note: str = ""
    options: tuple = ()

    @property
    def truth(self) -> str:
        return self.expect.truth


_WHITE = ("white_noise", {})
_RNG_FAULTS = {"white_noise", "coloured_noise", "bias_walk", "jitter", "drop", "drop_bursts"}
_ANY = frozenset()
_WATER = frozenset({"water", "transition"})
_AIR = frozenset({"air"})
_SURFACE = frozenset({"transition"})

#: foreign effect -> (library cause, media where it acts, physical equivalents, flown twice)
FOREIGN_OF = {
    "hull_drag": ("quadratic_damping", _WATER,
                  (("Z_ww", 0.5 * _RHO * (0.045 + 4 * 1.5e-3), 0.3),), False),
    "air_drag": ("air_drag", _AIR, (("X_u_air", 0.04 * 0.7 * 9.80665, 0.35),
                                    ("Y_v_air", 0.04 * 0.7 * 9.80665, 0.35)), False),
    "unit_drag": ("beta_hydrodynamics", _WATER, (), False),
    "motor_dynamics": ("motor_lag", _ANY, (("tau_m_air", 2 * 0.8 / 30, 0.4),
                                           ("tau_m_water", 2 * 1.0 / 15, 0.4)), False),
    "servo_rate": ("servo_lag", _WATER, (), False),
    "sphere_hull": ("partial_submersion", _SURFACE, (("h_sub", 0.09, 0.45),), True),
    "ventilation": ("surface_thrust_loss", _SURFACE, (), True),
    "own_law": ("surface_switching", _SURFACE, (), True),
    "actuator_delay": ("command_delay", _ANY, (("delay_s", 0.026, 0.3),), False),
    "parameter_error": ("parameter_error", _ANY,
                        (("m", PARAMETER_ERRORS["m"], 0.03), ("K_0T", PARAMETER_ERRORS["K_0T"], 0.04),
                         ("K_1T", PARAMETER_ERRORS["K_1T"], 0.08), ("I_yyf", PARAMETER_ERRORS["I_yyf"], 0.15)),
                        False),
}


def _config(names) -> PlantConfig:
    """The plant with the foreign effects ``names`` on (``own_law``: its switching law;
    ``parameter_error``: Table I overridden)."""
    effects = [n for n in names if n not in ("own_law", "parameter_error")]
    cfg = PlantConfig(overrides=PARAMETER_ERRORS if "parameter_error" in names else ())
    cfg = cfg.with_effects(*effects)
    if "own_law" in names:
        from dataclasses import replace

        cfg = replace(cfg, switching=Switching("loading"))
    return cfg


def _flight(names, mission=None, **kw) -> Flight:
    """A flight of the foreign effects ``names``; twice the mission where a surface effect is
    in (a surface effect shows once a flight: two flights let a held-out one check it); the
    controller's medium belief without its upward band under the foreign switching law (with
    the band it cannot take off from a hull that loses its buoyancy at ``z = 0``)."""
    twice = any(FOREIGN_OF[n][3] for n in names if n in FOREIGN_OF)
    own = "own_law" in names
    return Flight(_config(names), mission=mission or ("twice" if twice else "standard"),
                  belief_hyst=0.0 if own else None, **kw)


def _effects(name, *names, note="", mission=None, faults_=(_WHITE,), options=(), **flight) -> Case:
    """A case of foreign effects that each have a library cause: the expected answer is the set
    of those causes, the media of the first one (any if they differ), their equivalents."""
    causes = frozenset(FOREIGN_OF[n][0] for n in names)
    media = {FOREIGN_OF[n][1] for n in names}
    params = tuple(p for n in names for p in FOREIGN_OF[n][2])
    expect = Expect("cause", causes, media.pop() if len(media) == 1 else _ANY, params)
    return Case(name, expect, _flight(names, mission, **flight), faults_, note, options)


def _outside(name, effect, dependence, media, note="", mission="standard") -> Case:
    cfg = PlantConfig().with_effects(effect)
    return Case(name, Expect("outside", media=media, dependence=dependence),
                Flight(cfg, mission=mission, belief_hyst=None), note=note)


def _none(name, faults_=(_WHITE,), note="", options=(), **flight) -> Case:
    return Case(name, Expect("none"), Flight(belief_hyst=None, **flight), faults_, note, options)


def _refuse(name, fault, note="") -> Case:
    return Case(name, Expect("refuse"), Flight(belief_hyst=None), (_WHITE, fault), note)


def _covering(items) -> tuple:
    """Triples of ``items`` that together hold every pair at least once (greedy: each next
    triple covers the most pairs not yet covered, ties in order)."""
    left = set(itertools.combinations(items, 2))
    out = []
    while left:
        best = max(itertools.combinations(items, 3),
                   key=lambda tr: sum(p in left for p in itertools.combinations(tr, 2)))
        out.append(best)
        left -= set(itertools.combinations(best, 2))
    return tuple(out)


#: every pair of the ten library-named foreign effects, in triples
COVERING = _covering(tuple(FOREIGN_OF))

CASES: tuple[Case, ...] = (
    # -- no effect, with the faults real logs have --------------------------------------------
    _none("control", note="no effect; the project's switching law"),
    _none("control_coloured", faults_=(("coloured_noise", {}),), note="noise of the same RMS, filtered 0.15 s"),
    _none("control_bias", faults_=(_WHITE, ("bias_walk", {})), note="white noise plus a wandering bias"),
    _none("control_jitter_drops", faults_=(_WHITE, ("jitter", {}), ("drop", {})),
          note="1 ms timestamp jitter, 0.5 % rows dropped"),
    _none("control_250hz", rate=250.0, note="controlled and logged at 250 Hz"),
    _none("control_decimated", faults_=(_WHITE, ("decimate", {"every": 2})), rate=250.0,
          note="controlled at 250 Hz, logged at 125 Hz"),
    _none("control_50hz_gaps", faults_=(_WHITE, ("decimate", {"every": 2}), ("drop_bursts", {})),
          note="logged at 50 Hz, eight dropouts of 0.1-0.4 s"),
    # the log late against the commands: the log cannot tell it from commands acting late
    Case("control_delay20", Expect("cause", frozenset({"command_delay"}), params=(("delay_s", 0.02, 0.25),)),
         Flight(belief_hyst=None), (("delay", {"seconds": 0.02}), _WHITE),
         "states logged 20 ms late relative to the commands"),
    Case("control_ekf_lag", Expect("cause", frozenset({"command_delay"}), params=(("delay_s", 0.03, 0.4),)),
         Flight(belief_hyst=None), (("estimator_lag", {}), _WHITE), "states lagged 30 ms (first order)"),
    # -- one effect each ------------------------------------------------------------------------
    _effects("hull_drag", "hull_drag", note="drag along the relative flow"),
    _effects("air_drag", "air_drag", note="bluff body and rotor drag"),
    _effects("unit_drag", "unit_drag", note="each unit a flat plate across its axis"),
    _effects("unit_drag_tilts", "unit_drag", mission="tilts", note="the same, wet tilts scaled by 0.75"),
    _effects("motor_dynamics", "motor_dynamics", note="second-order motors"),
    _effects("servo_rate", "servo_rate", note="2 rad/s servo with a deadband"),
    _effects("sphere_hull", "sphere_hull", note="spherical hull wetting, two flights"),
    _effects("ventilation", "ventilation", note="ventilation with hysteresis, two flights"),
    _effects("own_law", "own_law", note="each propeller by its immersed blade loading, two flights"),
    _effects("actuator_delay", "actuator_delay", note="ESC dead times 22-31 ms, servo 45 ms"),
    _effects("parameter_error", "parameter_error", note="m -3 %, I_yyf +18 %, K_0T -5 %, K_1T +12 %, "
             "z_gf -8 %, K_0M +15 %, X_udot +25 %"),
    _effects("motors_50hz_gaps", "motor_dynamics", faults_=(_WHITE, ("decimate", {"every": 2}), ("drop_bursts", {})),
             note="second-order motors, logged at 50 Hz with dropouts"),
    # -- a surface law unlike the model's together with a surface effect ---------------------------
    _effects("own_law_sphere", "own_law", "sphere_hull", note="the foreign law and a wetting hull"),
    _effects("own_law_ventilation", "own_law", "ventilation", note="the foreign law and ventilation"),
    # -- outside the library ---------------------------------------------------------------------
    _outside("waves", "waves", None, _SURFACE, note="2.5-cm, 1.4-s wave train"),
    _outside("ground_effect", "ground_effect", "height above the surface", _AIR,
             note="thrust grows near the water, skimming 8 cm above it, two flights", mission="skim_twice"),
    _outside("current", "current", "constant world-frame force", _WATER, note="a 13-cm/s current"),
    _outside("battery_sag", "battery_sag", "time", _ANY, note="thrust 8 % down over the flight"),
    # -- the depth reference and wrong frames ----------------------------------------------------
    _refuse("surface_far", ("offset_z", {"dz": 5000.0}), "the log's z = 0 is 5 km above the water"),
    _refuse("surface_above", ("offset_z", {"dz": 0.8}), "the log's z = 0 is 0.8 m above the water"),
    _refuse("frame_altitude", ("altitude", {}), "z up-positive"),
    _refuse("frame_z_w", ("flip_z_w", {}), "z and w flipped"),
    _refuse("frame_enu", ("enu", {}), "ENU position and heading"),
    _refuse("frame_flu", ("body_flu", {}), "body FLU"),
    _refuse("frame_degrees", ("degrees", {}), "Euler angles in degrees"),
    # -- several effects at once: every pair of the ten, in triples ---------------------------------
    *(_effects("+".join(tr), *tr, note="three effects at once") for tr in COVERING),
    _effects("hull_drag+motor_dynamics", "hull_drag", "motor_dynamics", note="two effects"),
    _effects("motors_servo_measured", "motor_dynamics", "servo_rate", measured=True,
             note="two effects, with omega_meas and beta_meas"),
)
CASE_NAMES = tuple(c.name for c in CASES)
assert len(set(CASE_NAMES)) == len(CASE_NAMES)

#: the cases ``make test`` diagnoses (the others run in ``make validate``)
SMOKE = ("control", "control_coloured", "control_50hz_gaps", "control_delay20", "hull_drag", "air_drag",
         "motor_dynamics", "servo_rate", "actuator_delay", "parameter_error", "current",
         "hull_drag+motor_dynamics", "motors_50hz_gaps", "surface_far", "frame_altitude", "frame_z_w",
         "frame_enu", "frame_flu")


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
    rng = np.random.default_rng([seed, zlib.crc32(c.name.encode())])
    for name, kwargs in c.faults:
        fn = getattr(faults, name)
        log = fn(log, rng, **kwargs) if name in _RNG_FAULTS else fn(log, **kwargs)
    path.parent.mkdir(parents=True, exist_ok=True)
    log.to_csv(path, index=False, float_format="%.10g")
    return path
