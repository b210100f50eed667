"""Fly the standard mission on a sealed plant and return its clean flight log.

The project's controller (``analysis.mission.Controller``) flies the mission believing the
nominal parameters (``model.parameters.Parameters()``). It sees the plant's true state (as an
estimator's output would be) and a medium it infers from the CoB depth it sees by the project's
law (boundaries ``0``, ``z_delta``, upward band ``z_hyst``; ``Flight.belief_hyst`` may narrow the
band), never the plant's own wetness. Its commands, plus the excitation of
:mod:`tests.sealed.excitation` scaled for the believed medium, are clipped to ``[0, omega_max]``
of that medium (``model.parameters.LIMITS``) and the tilt to ``[-pi/2, pi/2]``, held for one
control period and logged as commanded. With a command delay the plant gets each command
``delay`` seconds after it is logged. The plant is integrated in RK4 steps of at most
``h_max`` (:class:`Flight`).

The log is clean; sensor noise and log faults come from :mod:`tests.sealed.faults`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from analysis.mission import Controller, standard_mission
from model.parameters import LIMITS, Parameters

from .config import PlantConfig
from .excitation import PATTERNS, Excitation, sequences
from .plant import Plant
from .state import BETA, CHARGE, HELD_WATER, initial_state, outputs
from .surface import AIR, WATER, next_medium

__all__ = ["Flight", "FlightResult", "fly", "mission", "STATES", "COMMANDS", "MISSIONS"]

STATES = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
COMMANDS = ["omega1", "omega2", "omega3", "omega4", "beta"]
MISSIONS = ("standard", "twice")


@dataclass(frozen=True)
class Flight:
    """One flight.

    Parameters
    ----------
    config : PlantConfig
    mission : str
        ``"standard"`` (the project's 100-s mission) or ``"twice"`` (flown twice back to back:
        it ends where it starts, so every crossing of the surface happens twice).
    rate : float
        Control and logging rate (Hz).
    duration : float or None
        Seconds flown (None: the whole mission).
    h_max : float or None
        Longest RK4 step (s); None: 10 ms (one step per control period at 100 Hz: the fastest
        rigid-body and fluid mode, 9 1/s, is integrated to 1e-7 per step), 5 ms with the
        motors' dynamics (their water time constant is a few ms).
    excitation : Excitation
    belief_hyst : float or None
        Upward band (m) of the controller's medium belief (None: the project's ``z_hyst``).
    start : float
        Mission time (s) to start from: at rest on the reference there (position, heading),
        level, with the reference velocity (0: the mission's initial state).
    """

    config: PlantConfig = field(default_factory=PlantConfig)
    mission: str = "standard"
    rate: float = 100.0
    duration: float | None = None
    h_max: float | None = None
    excitation: Excitation = field(default_factory=Excitation)
    belief_hyst: float | None = None
    start: float = 0.0


@dataclass
class FlightResult:
    """A flown flight: the clean log and what the plant really did at each sample."""

    log: pd.DataFrame
    truth: pd.DataFrame  # t, Omega1..4, beta_actual, medium, belief, wet1..4, hull, air1..4, charge, held_water
    flight: Flight
    seed: int


def mission(name: str):
    """The mission flown: the standard one, or the standard one twice."""
    m = standard_mission()
    if name == "standard":
        return m
    if name == "twice":
        wps = m.waypoints + tuple(replace(w, t=w.t + m.duration) for w in m.waypoints[1:])
        return replace(m, waypoints=wps, duration=2 * m.duration)
    raise ValueError(f"unknown mission {name!r}; known: {', '.join(MISSIONS)}")


def _start_state(mis, t: float) -> list[float]:
    """Outputs at rest on the mission's reference at time ``t``: level, with its heading and velocity."""
    pos, vel, psi, _ = mis.reference(t)
    c, s = math.cos(psi), math.sin(psi)
    body = (c * vel[0] + s * vel[1], -s * vel[0] + c * vel[1], float(vel[2]))
    return [*map(float, pos), 0.0, 0.0, float(psi), *body, 0.0, 0.0, 0.0]


def _observe(plant: Plant, t, s, cmd, d) -> list[float]:
    """What the plant really does at a sample: speeds, tilt, media, wet shares, states."""
    ctx = plant.context(t, s, cmd, d)
    c = plant.config
    hull = c.wetting.state(ctx)[0] if c.wetting is not None else ctx.fh
    if c.motors is None:
        gain = plant.voltage_gain(ctx, cmd)[0]
        speeds = [gain * float(v) for v in cmd[0:4]]
    else:
        speeds = [float(v) for v in s[13:17]]
    beta = float(s[BETA]) if c.servo is not None else float(cmd[4])
    return [*speeds, beta, d[0], *ctx.wet, hull, *(float(v) for v in s[19:23]), float(s[CHARGE]),
            float(s[HELD_WATER])]


TRUTH = ["Omega1", "Omega2", "Omega3", "Omega4", "beta_actual", "medium", "wet1", "wet2", "wet3", "wet4", "hull",
         "air1", "air2", "air3", "air4", "charge", "held_water"]


def fly(flight: Flight, seed: int) -> FlightResult:
    """Fly ``flight`` with the excitation drawn from ``seed``; reproducible bit for bit."""
    rng = np.random.default_rng(seed)
    mis = mission(flight.mission)
    believed = Parameters()
    ctrl = Controller(believed, mis)
    z_delta = believed["z_delta"]
    hyst = believed["z_hyst"] if flight.belief_hyst is None else flight.belief_hyst
    plant = Plant(flight.config)
    h_max = flight.h_max or (0.005 if flight.config.motors is not None else 0.01)
    duration = mis.duration - flight.start if flight.duration is None else flight.duration
    period = 1.0 / flight.rate
    n = int(round(duration * flight.rate)) + 1
    times = flight.start + np.arange(n) * period
    axes, tilt = sequences(flight.excitation, times, rng)
    exc = flight.excitation
    dry, wet = np.array(exc.dry), np.array(exc.wet)
    delay = flight.config.delay
    whole, part = divmod(delay, period) if delay > 0 else (0, 0.0)
    whole = int(whole)

    y0 = list(mis.initial_state) if flight.start == 0 else _start_state(mis, flight.start)
    s = d = None
    belief = None
    rows = np.empty((n, 17))
    truth = np.empty((n, len(TRUTH) + 1))
    cmds = np.empty((n, 5))
    for k in range(n):
        t = float(times[k])
        y = y0 if s is None else outputs(s)
        belief = next_medium(belief, y[2], z_delta, hyst)
        cmd = np.asarray(ctrl(t, y, belief), dtype=float)
        amp = wet if belief == WATER else dry
        cmd[:4] += PATTERNS.T @ (amp * axes[k])
        limit = LIMITS["omega_max_water"] if belief == WATER else LIMITS["omega_max_air"]
        cmd[:4] = np.clip(cmd[:4], 0.0, limit)
        if belief != AIR:
            cmd[4] += exc.tilt * tilt[k]
        cmd[4] = min(max(cmd[4], -math.pi / 2), math.pi / 2)
        cmds[k] = cmd
        if s is None:
            air = 1.0 if y0[2] < z_delta else 0.0  # starting under water: no air around the propellers
            s = plant.settle(initial_state(y0, cmd[:4], cmd[4], air), cmd)
            d = plant.initial_discrete(s)
            y = outputs(s)
        applied = cmds[max(k - whole, 0)]
        rows[k, :12] = y
        rows[k, 12:] = cmd
        truth[k, :-1] = _observe(plant, t, s, applied, d)
        truth[k, -1] = belief
        if not np.all(np.isfinite(s)):
            raise FloatingPointError(f"the sealed plant diverged at t = {t:.3f} s")
        if k == n - 1:
            break
        if delay > 0:
            first, second = cmds[max(k - whole - 1, 0)], cmds[max(k - whole, 0)]
            if part > 1e-12:
                s, d = plant.advance(t, s, d, first, part, h_max)
            if period - part > 1e-12:
                s, d = plant.advance(t + part, s, d, second, period - part, h_max)
        else:
            s, d = plant.advance(t, s, d, cmd, period, h_max)
    log = pd.DataFrame(rows, columns=STATES + COMMANDS)
    log.insert(0, "t", times)
    tr = pd.DataFrame(truth, columns=TRUTH + ["belief"])
    tr.insert(0, "t", times)
    for col in ("medium", "belief"):
        tr[col] = tr[col].astype(int)
    return FlightResult(log, tr, flight, seed)
