"""``alioth synth``: a synthetic flight log of the standard mission flown by the truth plant.

The standard mission (:func:`analysis.mission.standard_mission`) is flown closed loop by the
:class:`analysis.mission.Controller`, which believes the NOMINAL parameters, on the truth plant:
the library's plant (:func:`model.effects.plant_rhs`) with the effects' parameters of
:data:`model.effects.TRUTH` switched on. As a real log would, the commands carry a dither (a
random multi-sine per motor and on the tilt, :class:`Dither`) and the logged states carry
white sensor noise (:class:`Noise`). The log holds the COMMANDED motor speeds and tilt, at
100 Hz. Everything random is drawn from one seed: the same seed gives the same log, bit for bit.

Extension of CONTRACTS: the effect ``surface_waves`` is outside the library. It is a periodic
wave force near the surface, applied as the external wrench ``tau_ext`` (the plant stays the
library's), to check that the diagnosis does not name a wrong effect (:class:`SurfaceWaves`).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from analysis.mission.flight import Flight, fly
from analysis.mission import Controller, standard_mission
from model.dynamics import AIR, WATER
from model.effects import EFFECTS, TRUTH
from model.parameters import LIMITS, Parameters

from ..errors import EffectNameError
from ..plant.inputs import motor_speeds, sensed_speeds, servo_tilt
from .csvlog import write_csv
from .flightlog import COMMAND_COLUMNS, STATE_COLUMNS, FlightLog

__all__ = [
    "EXTENSIONS",
    "Dither",
    "Noise",
    "SurfaceWaves",
    "SynthResult",
    "parse_effects",
    "truth_parameters",
    "synth",
    "write_synth",
]

#: Effects outside the library that ``alioth synth`` can inject (an extension of CONTRACTS).
EXTENSIONS = ("surface_waves",)


@dataclass(frozen=True)
class Dither:
    """Excitation added to the controller's commands: a random-phase multi-sine per channel.

    Attributes
    ----------
    omega_air, omega_water : float
        RMS of the motor-speed dither (rad/s) with the propellers in air (about 1.5 % of hover)
        and wet (transition and water: the propellers are at or near the water).
    beta : float
        RMS of the tilt dither (rad).
    f_min, f_max : float
        Band of the multi-sine (Hz), log-spaced lines.
    n_lines : int
        Lines per channel.
    """

    omega_air: float = 20.0
    omega_water: float = 3.0
    beta: float = 0.03
    f_min: float = 0.2
    f_max: float = 8.0
    n_lines: int = 20


@dataclass(frozen=True)
class Noise:
    """Standard deviations of the white sensor noise on the logged states.

    Attributes
    ----------
    position : float
        x y z (m).
    angle : float
        phi theta (rad).
    yaw : float
        psi (rad).
    velocity : float
        u v w (m/s).
    rate : float
        p q r (rad/s).
    """

    position: float = 0.005
    angle: float = 0.001
    yaw: float = 0.002
    velocity: float = 0.01
    rate: float = 0.01

    def sigmas(self) -> np.ndarray:
        """The 12 standard deviations in the order of the state columns."""
        return np.array([self.position] * 3 + [self.angle, self.angle, self.yaw]
                        + [self.velocity] * 3 + [self.rate] * 3)


@dataclass(frozen=True)
class SurfaceWaves:
    """A periodic wave force near the surface (out of the library): orbital wave motion.

    The force in earth axes is ``A [0.5 cos(2 pi f t), 0, sin(2 pi f t)] s(z) exp(-max(z, 0) / depth)``
    with ``s(z) = clamp(1/2 + z / 0.1, 0, 1)`` (the hull in contact with the water), applied at
    the body origin as ``tau_ext``.

    Attributes
    ----------
    amplitude : float
        Heave force amplitude (N).
    frequency : float
        Wave frequency (Hz).
    depth : float
        e-folding depth of the orbital motion (m).
    """

    amplitude: float = 1.2
    frequency: float = 0.7
    depth: float = 0.5

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        z = float(x[2])
        s = min(1.0, max(0.0, 0.5 + z / 0.1)) * math.exp(-max(z, 0.0) / self.depth)
        if s == 0.0:
            return np.zeros(6)
        ph = 2 * math.pi * self.frequency * t
        f_earth = self.amplitude * s * np.array([0.5 * math.cos(ph), 0.0, math.sin(ph)])
        w, qx, qy, qz = x[3:7] / np.linalg.norm(x[3:7])
        R = np.array([
            [w * w + qx * qx - qy * qy - qz * qz, 2 * (qx * qy - w * qz), 2 * (qx * qz + w * qy)],
            [2 * (qx * qy + w * qz), w * w - qx * qx + qy * qy - qz * qz, 2 * (qy * qz - w * qx)],
            [2 * (qx * qz - w * qy), 2 * (qy * qz + w * qx), w * w - qx * qx - qy * qy + qz * qz],
        ])
        return np.concatenate([R.T @ f_earth, np.zeros(3)])


@dataclass
class SynthResult:
    """A synthetic log and how it was made.

    Attributes
    ----------
    log : FlightLog
        The noisy log with the commanded inputs (what ``alioth synth`` writes).
    flight : Flight
        The noise-free flight of the truth plant (plant states, actual inputs).
    effects : tuple of str
    truth : dict
        The truth plant's parameter overrides.
    meta : dict
        Seed, noise, dither and extension settings (the sidecar JSON).
    """

    log: FlightLog
    flight: Flight
    effects: tuple
    truth: dict
    meta: dict = field(default_factory=dict)


def parse_effects(text: str | Sequence[str]) -> tuple[str, ...]:
    """Effect names of ``--effect``: ``none``, or names separated by commas.

    Raises
    ------
    EffectNameError
        For an unknown or repeated name.
    """
    items = [s.strip() for s in (text.split(",") if isinstance(text, str) else text)]
    items = [s for s in items if s]
    if not items:
        raise EffectNameError("--effect: give 'none' or effect names separated by commas")
    if items == ["none"]:
        return ()
    known = EFFECTS + EXTENSIONS
    for s in items:
        if s not in known:
            raise EffectNameError(f"unknown effect {s!r}; known: none, {', '.join(known)}")
    if len(set(items)) != len(items):
        raise EffectNameError(f"effect repeated in {','.join(items)}")
    return tuple(items)


def truth_parameters(effects: Sequence[str]) -> dict:
    """The truth plant's parameter overrides for library effects (TRUTH merged)."""
    out: dict = {}
    for e in effects:
        if e in TRUTH:
            out.update(TRUTH[e])
    return out


class _Multisine:
    """Unit-RMS random-phase multi-sines, one per channel."""

    def __init__(self, rng: np.random.Generator, n_channels: int, d: Dither):
        self.f = np.geomspace(d.f_min, d.f_max, d.n_lines)
        # jitter the lines per channel so the channels are not coherent
        self.freqs = self.f[None, :] * np.exp(rng.uniform(-0.05, 0.05, (n_channels, d.n_lines)))
        self.phases = rng.uniform(0, 2 * np.pi, (n_channels, d.n_lines))
        self.scale = math.sqrt(2.0 / d.n_lines)

    def __call__(self, t: float) -> np.ndarray:
        return self.scale * np.sin(2 * np.pi * self.freqs * t + self.phases).sum(axis=1)


class _DitheredController:
    """The mission controller with the multi-sine added to its commands (within the limits)."""

    def __init__(self, controller: Controller, dither: Dither, rng: np.random.Generator):
        self.controller = controller
        self.mission = controller.mission
        self.dither = dither
        self.signal = _Multisine(rng, 5, dither)

    def __call__(self, t: float, y, medium: int) -> np.ndarray:
        cmd = np.array(self.controller(t, y, medium), dtype=float)
        d = self.signal(t)
        wet = medium != AIR
        amp = self.dither.omega_water if wet else self.dither.omega_air
        top = LIMITS["omega_max_water"] if medium == WATER else LIMITS["omega_max_air"]
        cmd[:4] = np.clip(cmd[:4] + amp * d[:4], 0.0, top)
        cmd[4] = float(np.clip(cmd[4] + self.dither.beta * d[4], LIMITS["beta_min"], LIMITS["beta_max"]))
        return cmd


def synth(effects: Sequence[str] = (), seed: int = 0, *, noise: Noise | None = None,
          dither: Dither | None = None, waves: SurfaceWaves | None = None, duration: float | None = None,
          dt: float = 0.01, mission=None, repeat: int = 1, measured: bool = False,
          plant: dict | None = None) -> SynthResult:
    """Fly the mission on the truth plant with ``effects`` and return the noisy log.

    Parameters
    ----------
    effects : sequence of str
        Library effects (:data:`model.effects.EFFECTS`) and extensions (``surface_waves``).
    seed : int
        Seed of the dither and the noise.
    noise : Noise, optional
    dither : Dither, optional
    waves : SurfaceWaves, optional
        Settings of ``surface_waves`` (used only if that effect is named).
    duration : float, optional
        Default: the mission's (100 s).
    dt : float
        Control and logging period (s).
    mission : Mission, optional
        Default: the standard mission.
    repeat : int
        Fly the mission this many times back to back, each flight starting where the last
        ended (the standard mission ends where it starts), with its own dither; one log.
    measured : bool
        Also log the measured motor speeds ``omega_meas1..4`` (the plant's actual speeds, with
        2 rad/s noise) and tilt ``beta_meas`` (5e-3 rad noise), as extra columns.
    plant : dict, optional
        Further truth-plant parameter overrides on top of the effects' (e.g. ``{"z_hyst": 0}``:
        a plant that switches media without a hysteresis band); validated by name.

    Returns
    -------
    SynthResult
    """
    effects = parse_effects(list(effects)) if effects else ()
    noise = noise or Noise()
    dither = dither or Dither()
    truth = truth_parameters(effects)
    truth.update(plant or {})
    plant = Parameters().replace(**truth)
    if int(repeat) < 1:
        raise ValueError(f"repeat must be at least 1 but was {repeat}")
    seeds = np.random.SeedSequence(seed).spawn(int(repeat) + 1)
    rng_noise = np.random.default_rng(seeds[0])
    mission = mission or standard_mission()
    wave = (waves or SurfaceWaves()) if "surface_waves" in effects else None
    flights = []
    y0 = None
    for k in range(int(repeat)):
        controller = _DitheredController(Controller(Parameters(), mission), dither, np.random.default_rng(seeds[k + 1]))
        offset = k * (flights[0].t[-1] if flights else 0.0)
        dist = None if wave is None else (lambda t, x, o=offset: wave(t + o, x))
        f = fly(controller, plant, duration=duration, dt=dt, disturbance=dist, y0=y0)
        if flights:  # the first sample repeats the last one of the previous flight
            f = Flight(f.t[1:] + offset, f.x[1:], f.y[1:], f.u[1:], f.medium[1:])
        flights.append(f)
        y0 = f.y[-1]
    flight = flights[0] if len(flights) == 1 else Flight(*(np.concatenate([getattr(f, a) for f in flights])
                                                           for a in ("t", "x", "y", "u", "medium")))
    y = flight.y + rng_noise.standard_normal(flight.y.shape) * noise.sigmas()[None, :]
    y[:, 5] = (y[:, 5] + math.pi) % (2 * math.pi) - math.pi
    extra = _measured(flight, plant, rng_noise) if measured else {}
    log = FlightLog(flight.t.copy(), y, flight.u[:, :5].copy(), extra, "synth")
    meta = {
        "effects": list(effects),
        "seed": int(seed),
        "truth": truth,
        "noise": asdict(noise),
        "dither": asdict(dither),
        "dt": dt,
        "repeat": int(repeat),
        "measured": dict(MEASURED_NOISE) if measured else None,
        "columns": ["t", *STATE_COLUMNS, *COMMAND_COLUMNS],
    }
    if wave is not None:
        meta["surface_waves"] = asdict(wave)
    return SynthResult(log, flight, effects, truth, meta)


MEASURED_NOISE = {"omega": 2.0, "beta": 0.005}


def _measured(flight: Flight, plant: Parameters, rng: np.random.Generator) -> dict:
    """What an ESC and a servo encoder would report: the plant's actual speeds and tilt."""
    h = np.diff(flight.t)
    om = motor_speeds(flight.u[:, :4], h, flight.medium, plant, flight.x[:, 2])
    q, k = plant["Q_max_water"], plant["K_1M"]
    om = sensed_speeds(om, flight.medium, math.sqrt(q / k) if q > 0 else 0.0)
    om = om + rng.standard_normal(om.shape) * MEASURED_NOISE["omega"]
    beta = servo_tilt(flight.u[:, 4], h, plant) + rng.standard_normal(len(h) + 1) * MEASURED_NOISE["beta"]
    out = {f"omega_meas{i + 1}": om[:, i] for i in range(4)}
    out["beta_meas"] = beta
    return out


def write_synth(result: SynthResult, out) -> Path:
    """Write the log (CSV, or ULog for a ``.ulg`` path) and its sidecar ``<out>.truth.json``."""
    out = Path(out)
    if out.suffix.lower() == ".ulg":
        from .ulog import write_ulog

        write_ulog(result.log, out)
    else:
        write_csv(result.log, out)
    side = out.with_name(out.name + ".truth.json")
    side.write_text(json.dumps(result.meta, indent=2) + "\n", encoding="utf-8")
    return side
