"""Fly a mission closed-loop on the Python simulator (the FMU-free twin of ``alioth mission``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from model import functions
from model.effects import NX_PLANT
from model.frames import euler_to_quat
from model.parameters import Parameters

from .simulate import Simulator

__all__ = ["Flight", "fly", "initial_plant_state"]


@dataclass
class Flight:
    """A flown trajectory, sampled at the control period.

    Attributes
    ----------
    t : ndarray (N,)
    x : ndarray (N, 18)
        Plant states.
    y : ndarray (N, 12)
        Outputs ``x y z phi theta psi u v w p q r``.
    u : ndarray (N, 11)
        Commands held from ``t[k]`` to ``t[k+1]`` (``omega1..4, beta, tau_ext1..6``).
    medium : ndarray (N,) of int
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    medium: np.ndarray


def initial_plant_state(y0, params: Parameters) -> np.ndarray:
    """The plant state of outputs ``y0`` (12), motors and servo at rest at beta = pi/2."""
    y0 = np.asarray(y0, dtype=float)
    q = np.asarray(euler_to_quat(*y0[3:6]), dtype=float).ravel()
    x = np.zeros(NX_PLANT)
    x[0:3], x[3:7], x[7:13] = y0[0:3], q, y0[6:12]
    x[17] = np.pi / 2
    return x


def fly(controller, params: Parameters, duration: float | None = None, dt: float = 0.01,
        y0=None, disturbance=None, hover_start: bool = True) -> Flight:
    """Fly ``controller`` on the plant with ``params`` (effects switched on by their parameters).

    Parameters
    ----------
    controller : callable
        ``controller(t, y, medium) -> [omega1..4, beta]``.
    params : Parameters
        The plant's parameters.
    duration : float, optional
        Default: the controller's mission duration.
    dt : float
        Control (and sampling) period (s).
    y0 : sequence of 12 float, optional
        Initial outputs; default the mission's initial state.
    disturbance : callable, optional
        ``disturbance(t, x) -> tau_ext (6)``, an external wrench (unknown to the controller).
    hover_start : bool
        Start the motor states at the first command (no spin-up transient).
    """
    mission = controller.mission
    duration = mission.duration if duration is None else duration
    y0 = mission.initial_state if y0 is None else y0
    sim = Simulator(params, "plant_rhs")
    out = functions.get("plant_outputs")
    x = initial_plant_state(y0, params)
    medium = int(float(functions.get("next_medium")(0, float(x[2]), params.vector())))
    n = int(round(duration / dt)) + 1
    T = np.arange(n) * dt
    X = np.zeros((n, NX_PLANT))
    Y = np.zeros((n, 12))
    U = np.zeros((n, 11))
    M = np.zeros(n, dtype=int)
    delay = float(params["delay_s"])  # command_delay: the actuators get the commands this late
    whole, part = divmod(delay, dt) if delay > 0 else (0, 0.0)
    whole = int(whole)
    for k, t in enumerate(T):
        y = np.asarray(out(x), dtype=float).ravel()
        cmd = controller(t, y, medium)
        tau = np.zeros(6) if disturbance is None else np.asarray(disturbance(t, x), dtype=float)
        u = np.concatenate([cmd, tau])
        if k == 0 and hover_start:
            x[13:17], x[17] = cmd[0:4], cmd[4]
        X[k], Y[k], U[k], M[k] = x, y, u, medium
        if k + 1 < n:
            if delay > 0:  # over [t, t + dt) the plant gets the command of t - delay: two in turn
                x, medium = _advance_delayed(sim, x, medium, U, k, whole, part, dt)
            else:
                x, medium, _ = sim.advance(x, medium, u, dt)
            if not np.all(np.isfinite(x)):
                raise FloatingPointError(f"the simulation diverged at t = {t:.3f} s")
    return Flight(T, X, Y, U, M)


def _advance_delayed(sim, x, medium, U, k, whole, part, dt):
    """Advance one control period with the inputs delayed by ``whole * dt + part``: the plant
    gets ``U[k - whole - 1]`` for ``part`` seconds, then ``U[k - whole]`` (the first row before
    the start); the external wrench is not delayed."""
    first, second = U[max(k - whole - 1, 0)].copy(), U[max(k - whole, 0)].copy()
    first[5:], second[5:] = U[k, 5:], U[k, 5:]
    if part > 1e-12:
        x, medium, _ = sim.advance(x, medium, first, part)
    if dt - part > 1e-12:
        x, medium, _ = sim.advance(x, medium, second, dt - part)
    return x, medium
