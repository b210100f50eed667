"""Fly the standard mission on a foreign plant and return its flight log.

The project's controller (``analysis.mission.Controller``) flies the mission believing the
NOMINAL parameters (``model.parameters.Parameters()``). It sees the true state (as it would
see an estimator's) and a medium it infers itself from the CoB depth it sees, with the
project's boundaries ``0``, ``z_delta`` and band ``z_hyst`` (:class:`surface.MediumMemory`):
never the plant's wetness (by default with no upward band: see ``Flight.belief_hyst``). Its commands, plus the excitation of :mod:`excitation`, clipped to
``[0, omega_max]`` of the believed medium (2500 rad/s dry, 150 rad/s wet, ``docs/model.md``)
and the tilt to ``[-pi/2, pi/2]``, are held for one control period (the log's sample period)
and logged as commanded. The plant is integrated by RK4 in equal sub-steps of at most
``h_max`` (2.5 ms) per period.

The log returned is clean: noise and other faults are applied by :mod:`faults`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from analysis.mission import Controller, Waypoint, standard_mission
from model.parameters import Parameters

from .config import PlantConfig
from .excitation import Dither, dither_sequences
from .plant import Plant, state_from_euler
from .surface import AIR, WATER, MediumMemory

__all__ = ["Flight", "FlightResult", "fly", "mission", "STATE_COLUMNS", "COMMAND_COLUMNS"]

STATE_COLUMNS = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
COMMAND_COLUMNS = ["omega1", "omega2", "omega3", "omega4", "beta"]
OMEGA_MAX = {"dry": 2500.0, "wet": 150.0}
MISSIONS = ("standard", "tilts", "twice", "skim", "skim_twice", "air", "water")


@dataclass(frozen=True)
class Flight:
    """One flight: the plant, the mission, the rates, the excitation.

    Parameters
    ----------
    config : PlantConfig
    mission : str
        ``"standard"`` (the project's 100-s mission) or ``"tilts"`` (the same with every wet
        tilt scaled by 0.75: -pi/4 down, pi/4 up, the sweep to -3 pi/8).
    rate : float
        Control and logging rate (Hz).
    duration : float or None
        Seconds flown (None: the mission's 100 s).
    h_max : float
        Longest RK4 sub-step (s).
    dither : Dither
    measured : bool
        Also log ``omega_meas1..4`` and ``beta_meas`` (the plant's actual values, clean).
    belief_hyst : float or None
        Upward band (m) of the controller's medium belief; None: the project's ``z_hyst``.
        Default 0: with the 1-cm band the controller cannot take off from a hull that loses
        its buoyancy at ``z = 0`` (it believes the buoyancy still holds in the band, asks for
        too little thrust, and the vehicle stays at the surface).
    """

    config: PlantConfig = field(default_factory=PlantConfig)
    mission: str = "standard"
    rate: float = 100.0
    duration: float | None = None
    h_max: float = 0.0025
    dither: Dither = field(default_factory=Dither)
    measured: bool = False
    belief_hyst: float | None = None


@dataclass
class FlightResult:
    """A flown flight: the clean log, the plant's actual actuators, and the wetness."""

    log: pd.DataFrame
    actual: pd.DataFrame  # t, Omega1..4, beta_actual, f_b, s1..s4, belief
    flight: Flight
    seed: int


def mission(name: str):
    """The mission flown: the standard one or a variant (:data:`MISSIONS`; ``air`` and ``water``:
    a fleet's flights that never leave one medium)."""
    m = standard_mission()
    if name == "standard":
        return m
    if name == "tilts":
        wps = tuple(replace(w, beta=0.75 * w.beta,
                            beta_end=None if w.beta_end is None else 0.75 * w.beta_end) for w in m.waypoints)
        return replace(m, waypoints=wps)
    if name == "twice":  # flown twice back to back (it ends where it starts): two of each crossing
        return _twice(m)
    if name in ("skim", "skim_twice"):  # after the take-off, 5 s skimming 8 cm above the water
        wps = []
        for w in m.waypoints:
            if w.t == 74.0:  # the take-off's waypoint: low over the water instead of 0.3 m
                wps += [replace(w, pos=(*w.pos[:2], -0.08)),
                        replace(w, t=79.0, pos=(*w.pos[:2], -0.08))]
            else:
                wps.append(w)
        m = replace(m, waypoints=tuple(wps))
        return m if name == "skim" else _twice(m)
    if name == "air":  # a fleet's air-only flight: the standard mission's hover and dashes, 40 s
        return _air(m)
    if name == "water":  # a fleet's dive: the standard mission's underwater part, started submerged
        return _water(m)
    raise ValueError(f"unknown mission {name!r}; known: {', '.join(MISSIONS)}")


def _air(m):
    """40 s in air: the standard mission's hover, dash and yaw, then dashes back at other heights."""
    deg = math.pi / 180
    b = m.waypoints[0].beta
    pts = ((0.0, (0.0, 0.0, -1.5), 0.0), (4.0, (0.0, 0.0, -1.5), 0.0), (9.0, (6.0, 0.0, -1.5), 0.0),
           (13.0, (6.0, 0.0, -1.5), 30 * deg), (18.0, (6.0, 3.0, -2.0), 30 * deg),
           (24.0, (0.0, 3.0, -1.2), 90 * deg), (29.0, (0.0, 0.0, -1.8), 0.0), (35.0, (4.0, 0.0, -1.5), 0.0),
           (40.0, (0.0, 0.0, -1.5), 0.0))
    return replace(m, waypoints=tuple(Waypoint(t, pos, psi, b) for t, pos, psi in pts), duration=40.0)


def _water(m):
    """The standard mission's underwater part (from the dive to the ascent's start), started at
    rest 0.6 m deep: translation, a yaw turn, the tilt sweep, depth changes; 48 s."""
    t0, t1 = 16.0, 64.0
    wps = tuple(replace(w, t=w.t - t0) for w in m.waypoints if t0 <= w.t <= t1)
    x, y, z = wps[0].pos
    start = (x, y, z, 0.0, 0.0, wps[0].psi, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return replace(m, waypoints=wps, duration=t1 - t0, initial_state=start)


def _twice(m):
    """The mission flown twice back to back (it ends where it starts): two of each crossing."""
    wps = m.waypoints + tuple(replace(w, t=w.t + m.duration) for w in m.waypoints)
    return replace(m, waypoints=wps, duration=2 * m.duration)


def _delayed(rows: np.ndarray, k: int, t_mid: float, period: float, delays) -> np.ndarray:
    """The command each actuator gets at ``t_mid``: the one logged ``delays[c]`` earlier (held
    from its row's time; the first row before the start)."""
    out = np.empty(5)
    for c, d in enumerate(delays):
        j = min(max(int(math.floor((t_mid - d) / period + 1e-9)), 0), k)
        out[c] = rows[j, 12 + c]
    return out


def fly(flight: Flight, seed: int) -> FlightResult:
    """Fly ``flight`` with the excitation drawn from ``seed``; reproducible bit for bit."""
    rng = np.random.default_rng(seed)
    mis = mission(flight.mission)
    believed = Parameters()
    ctrl = Controller(believed, mis)
    hyst = believed["z_hyst"] if flight.belief_hyst is None else flight.belief_hyst
    belief = MediumMemory(believed["z_delta"], hyst)
    plant = Plant(flight.config)
    duration = mis.duration if flight.duration is None else flight.duration
    period = 1.0 / flight.rate
    n = int(round(duration * flight.rate)) + 1
    sub = max(1, math.ceil(period / flight.h_max - 1e-9))
    h = period / sub
    d_motor, d_beta = dither_sequences(flight.dither, n, period, rng)

    y0 = list(mis.initial_state)
    s = None
    rows = np.empty((n, 17))
    act = np.empty((n, 11))
    for k in range(n):
        t = k * period
        y = y0 if s is None else plant.outputs(s)
        medium = belief.update(y[2])
        cmd = np.asarray(ctrl(t, y, medium), dtype=float)
        wet = medium != AIR
        cmd[:4] += d_motor[k] * (flight.dither.omega_wet if medium == WATER else flight.dither.omega_dry)
        cmd[:4] = np.clip(cmd[:4], 0.0, OMEGA_MAX["wet" if medium == WATER else "dry"])
        if wet:
            cmd[4] += d_beta[k]
        cmd[4] = min(max(cmd[4], -math.pi / 2), math.pi / 2)
        if s is None:
            s = state_from_euler(y0, cmd[:4], cmd[4])
            y = plant.outputs(s)
        fb, wetness = plant.wetness(t, s)
        rows[k, :12] = y
        rows[k, 12:] = cmd
        act[k] = [*s[13:17], s[21], fb, *wetness, medium]
        if not np.all(np.isfinite(s)):
            raise FloatingPointError(f"the foreign plant diverged at t = {t:.3f} s")
        if k == n - 1:
            break
        delay = flight.config.actuator_delay
        for j in range(sub):
            u = cmd if delay is None else _delayed(rows, k, t + (j + 0.5) * h, period, (*delay.motors, delay.servo))
            s = plant.step(t + j * h, s, u, h)
    log = pd.DataFrame(rows, columns=STATE_COLUMNS + COMMAND_COLUMNS)
    log.insert(0, "t", np.arange(n) * period)
    actual = pd.DataFrame(act[:, :10], columns=["Omega1", "Omega2", "Omega3", "Omega4", "beta_actual",
                                               "f_b", "s1", "s2", "s3", "s4"])
    actual["belief"] = act[:, 10].astype(int)
    actual.insert(0, "t", log["t"].to_numpy())
    if flight.measured:
        for i in range(4):
            log[f"omega_meas{i + 1}"] = actual[f"Omega{i + 1}"].to_numpy()
        log["beta_meas"] = actual["beta_actual"].to_numpy()
    return FlightResult(log, actual, flight, seed)
