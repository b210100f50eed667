"""The actual-input model behind the logged commands: exact first-order lags, the torque limit."""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from analysis.gap.plant.inputs import first_order_hold, motor_speeds, servo_tilt
from model.dynamics import AIR, WATER
from model.parameters import Parameters


def test_first_order_hold_is_the_exact_solution_of_the_held_ode():
    rng = np.random.default_rng(1)
    t = np.cumsum(np.r_[0.0, rng.uniform(0.005, 0.015, 199)])  # non-uniform samples
    cmd = rng.normal(0, 1, 200)
    tau = 0.07
    x = first_order_hold(cmd, np.diff(t), tau, 0.3)
    # integrate piecewise with the command held: the same to integration accuracy
    y, ref = 0.3, [0.3]
    for k in range(199):
        sol = solve_ivp(lambda _, s: (cmd[k] - s) / tau, (t[k], t[k + 1]), [y], rtol=1e-10, atol=1e-12)
        y = sol.y[0, -1]
        ref.append(y)
    assert np.max(np.abs(x - np.array(ref))) < 1e-8


def test_zero_time_constant_jumps_to_the_held_command():
    cmd = np.array([1.0, 2.0, 3.0])
    assert np.allclose(first_order_hold(cmd, np.full(2, 0.01), 0.0, 5.0), [5.0, 1.0, 2.0])
    P = Parameters()  # lags off: the actual speeds are the commands themselves
    assert np.allclose(motor_speeds(np.tile(cmd[:, None], (1, 4)), np.full(2, 0.01), np.zeros(3, int), P)[:, 0], cmd)


def test_motor_speeds_per_medium_and_torque_limit():
    P = Parameters().replace(tau_m_air=0.04, tau_m_water=0.12, Q_max_water=0.025)
    n = 400
    h = np.full(n - 1, 0.01)
    medium = np.where(np.arange(n) < 200, AIR, WATER)
    cmd = np.tile(np.where(np.arange(n) < 200, 1000.0, 100.0)[:, None], (1, 4))
    om = motor_speeds(cmd, h, medium, P)
    assert np.allclose(om[150], 1000.0, rtol=1e-4)  # settled in air
    limit = math.sqrt(0.025 / P["K_1M"])
    # in water the command is saturated at the torque limit and the state decays to it with tau_m_water
    k = 200 + 12  # 0.12 s after the switch: one water time constant
    expected = limit + (om[200, 0] - limit) * math.exp(-1.0)
    assert abs(om[k, 0] - expected) < 1e-6 * om[200, 0]
    assert abs(om[-1, 0] - limit) < 1e-3


def test_servo_tilt_lag():
    P = Parameters().replace(tau_servo=0.2)
    beta = np.r_[np.zeros(10), np.ones(300)]
    out = servo_tilt(beta, np.full(309, 0.01), P)
    assert abs(out[10 + 20] - (1 - math.exp(-1))) < 1e-9
    assert np.allclose(servo_tilt(beta, np.full(309, 0.01), Parameters()), beta)


class _Reading(dict):
    """Parameters by name that remember which were read."""

    def __init__(self, values):
        super().__init__(values)
        self.read = set()

    def __getitem__(self, name):
        self.read.add(name)
        return super().__getitem__(name)


def test_actual_inputs_read_only_the_actuator_parameters():
    """:data:`ACTUATOR_PARAMS` (with the switching depths) are all the actual inputs depend on:
    :meth:`Prepared.actual_inputs` keeps them by these values."""
    from analysis.gap.plant.inputs import ACTUATOR_PARAMS
    from model.parameters import NAMES

    base = Parameters().replace(tau_m_air=0.04, tau_m_water=0.12, Q_max_water=0.025, tau_servo=0.2)
    P = _Reading(dict(zip(NAMES, base.vector())))
    n = 300
    rng = np.random.default_rng(4)
    z = np.concatenate([np.linspace(-0.3, 0.4, n // 2), np.linspace(0.4, -0.3, n - n // 2)])
    medium = np.where(z > 0.1, WATER, AIR)
    cmd = rng.uniform(100, 900, (n, 4))
    motor_speeds(cmd, np.full(n - 1, 0.01), medium, P, z)
    servo_tilt(rng.uniform(0, 1.5, n), np.full(n - 1, 0.01), P)
    assert P.read <= set(ACTUATOR_PARAMS) | {"z_delta", "z_hyst"}


def test_prepared_keeps_the_actual_inputs_of_the_same_actuators():
    from analysis.gap.evidence.prepare import prepare
    from analysis.gap.log.synth import synth

    nominal_log = synth((), seed=3, duration=20.0).log
    prep = prepare(nominal_log)
    P = Parameters().replace(tau_m_air=0.04, tau_servo=0.2)
    omega, beta = prep.actual_inputs(P)
    again = prep.actual_inputs(P.replace(X_uu=3.0, K_pp=0.01))  # other than the actuators: kept
    assert again[0] is omega and again[1] is beta
    fresh = prepare(nominal_log).actual_inputs(P.replace(X_uu=3.0))
    assert np.array_equal(fresh[0], omega) and np.array_equal(fresh[1], beta)
    other = prep.actual_inputs(P.replace(tau_m_air=0.05))
    assert not np.array_equal(other[0], omega)
    assert not omega.flags.writeable
