"""No foreign form is one of the library's: each foreign effect against each library effect.

The foreign world (``tests/foreign/``) is meant to surprise the diagnosis, so none of its effect
forms may be a library form (``model/effects.py``) under any parameters. Here every foreign
effect is compared with every library effect of the same kind, the library's parameters fitted
to it by least squares (several starts, within their physical domains), and the best fit must
leave more than :data:`LIMIT` of the foreign effect unexplained:

* **wrench forms** (drags, hull wetting, the surface law, ventilation, parameter errors, and
  the effects outside the library): the change of the accelerations ``d nu_dot`` each causes
  at a grid of states of the medium where it acts (random velocities, rates, attitudes, tilts,
  motor speeds, depths), the foreign plant with the effect against without, the library's plant
  with the fitted parameters against the nominal one. Each DOF is scaled by the foreign
  effect's own RMS in it, at least :data:`FLOOR` of its largest DOF's (a form that gets the
  heave right and the pitch wrong is not the same form), and the relative RMS is
  ``|f - l| / |f|`` over every sample and DOF;
* **actuator forms** (motor and servo dynamics, delays): the actuator's response to a random
  command sequence, the foreign one against the library's lag or delay (``|f - l| / |f - c|``,
  ``c`` the command: the part of the response the effect makes).

A lag or a delay changes the inputs, not the wrench at a state (it produces nothing on a state
grid), and a drag has no response to a command: the two kinds are not compared with each other.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.signal import lsim, lti

from model import functions
from model.effects import EFFECT_PARAMS, delayed_commands
from model.parameters import Parameters
from tests.foreign.catalogue import PARAMETER_ERRORS
from tests.foreign.config import PlantConfig
from tests.foreign.effects import MotorDynamics, ServoRate, ActuatorDelay, deadband
from tests.foreign.plant import Plant, state_from_euler
from tests.foreign.surface import Switching

pytestmark = pytest.mark.slow

#: A foreign form must leave more than this share (relative RMS) unexplained by every library form.
LIMIT = 0.05
#: A DOF is scaled by the foreign effect's RMS in it, but by no less than FLOOR times its largest
#: DOF's (a DOF where the effect does next to nothing does not decide alone).
FLOOR = 0.1
N = 120
P0 = Parameters()

#: library wrench effects and the parameters fitted (their physical domains)
LIBRARY = {
    "quadratic_damping": EFFECT_PARAMS["quadratic_damping"],
    "air_drag": EFFECT_PARAMS["air_drag"],
    "beta_hydrodynamics": EFFECT_PARAMS["beta_hydrodynamics"],
    "partial_submersion": ("h_sub",),
    "surface_thrust_loss": ("eta_in", "eta_out", "w_surf"),
    "surface_switching": ("w_switch", "d_switch"),
    "surface_switching_cob": ("z_delta", "z_hyst"),
    "parameter_error": EFFECT_PARAMS["parameter_error"],
}
BOUNDS = {"h_sub": (0.005, 0.5), "w_surf": (0.003, 0.2), "eta_in": (0.0, 1.0), "eta_out": (0.0, 1.0),
          "w_switch": (0.0005, 0.1), "d_switch": (-0.1, 0.1), "z_delta": (0.0, 0.15), "z_hyst": (0.0, 0.05)}

#: foreign wrench effect -> the states it is compared on
WRENCH = {
    "hull_drag": "water", "unit_drag": "water", "current": "water", "air_drag": "air",
    "ground_effect": "low_air", "sphere_hull": "surface", "ventilation": "surface", "own_law": "surface",
    "waves": "surface", "battery_sag": "any", "parameter_error": "any",
}


def _states(kind: str, rng: np.random.Generator):
    """``N`` states ``(t, y12, cmd5)`` of the medium ``kind``."""
    out = []
    for _ in range(N):
        wet = kind in ("water", "surface") or (kind == "any" and rng.random() < 0.5)
        z = {"water": 1.0, "air": -1.5, "low_air": rng.uniform(-0.35, -0.07), "surface": rng.uniform(-0.12, 0.2),
             "any": 1.0 if wet else -1.5}[kind]
        v = rng.uniform(-0.4, 0.4, 3) if wet else rng.uniform(-2.0, 2.0, 3)
        rates = rng.uniform(-0.6, 0.6, 3)
        att = [rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-math.pi, math.pi)]
        beta = rng.uniform(-math.pi / 2, math.pi / 2) if wet else math.pi / 2 + rng.uniform(-0.3, 0.0)
        omega = rng.uniform(20.0, 150.0, 4) if wet and kind != "surface" else rng.uniform(100.0, 1300.0, 4)
        y = [rng.uniform(-3, 3), rng.uniform(-3, 3), z, *att, *v, *rates]
        out.append((rng.uniform(0.0, 100.0), y, [*omega, beta]))
    return out


def _project_medium(z: float) -> int:
    """The medium of (15) reached from above (descending): the memory of both plants."""
    return 2 if z >= P0["z_delta"] else 1 if z >= 0.0 else 0


def _foreign(config: PlantConfig, states, vent_rng=None) -> np.ndarray:
    """``nu_dot`` (N, 6) of a foreign plant at the states (the project law's memory set from the
    depth; ventilation flags drawn where its hysteresis leaves them open)."""
    plant = Plant(config)
    out = np.empty((len(states), 6))
    for k, (t, y, cmd) in enumerate(states):
        s = state_from_euler(y, cmd[:4], cmd[4])
        plant.memory.medium = _project_medium(y[2])
        if config.ventilation is not None:
            v = config.ventilation
            for i, d in enumerate(plant.propeller_depths(t, s)):
                plant.ventilated[i] = True if d < v.on * v.radius else False if d > v.off * v.radius \
                    else bool(vent_rng.random() < 0.5)
        out[k] = plant.deriv(t, s, cmd)[7:13]
    return out


class _Library:
    """The library plant's ``nu_dot`` at the states, for any parameters (batched)."""

    def __init__(self, states):
        f = functions.get("plant_rhs").map(len(states))
        self.f = f
        x = np.zeros((18, len(states)))
        u = np.zeros((11, len(states)))
        for k, (_, y, cmd) in enumerate(states):
            s = state_from_euler(y, cmd[:4], cmd[4])
            x[0:3, k], x[3, k], x[4:7, k], x[7:13, k] = s[0:3], s[6], s[3:6], s[7:13]
            x[13:17, k], x[17, k] = cmd[:4], cmd[4]
            u[0:5, k] = cmd
        self.x, self.u = x, u
        self.z = np.array([y[2] for _, y, _ in states])

    def __call__(self, P: Parameters) -> np.ndarray:
        zd, zh = P["z_delta"], P["z_hyst"]
        m = np.where(self.z >= zd, 2, np.where(self.z >= 0.0, 1, 0)).astype(float)
        del zh  # descending: the band does not act
        return np.asarray(self.f(self.x, self.u, np.tile(P.vector(), (len(m), 1)).T, m.reshape(1, -1)))[7:13].T


#: library forms linear in their parameters (their least squares is solved once, exactly)
LINEAR = {"quadratic_damping", "air_drag", "beta_hydrodynamics"}


def _bounds(names):
    lo = np.array([BOUNDS.get(n, (-np.inf, np.inf))[0] for n in names])
    hi = np.array([BOUNDS.get(n, (-np.inf, np.inf))[1] for n in names])
    for j, n in enumerate(names):  # Table I values within +-60 %; other coefficients non-negative
        if n in EFFECT_PARAMS["parameter_error"]:
            lo[j], hi[j] = sorted((0.4 * P0[n], 1.6 * P0[n]))
        elif n not in BOUNDS and not n.endswith(("_s1", "_c2")):
            lo[j], hi[j] = 0.0, np.inf
    return lo, hi


def _best_fit(effect: np.ndarray, lib: _Library, base: np.ndarray, name: str, rng) -> float:
    """Least relative RMS of ``effect`` by the library form ``name`` (its parameters fitted)."""
    from scipy.optimize import lsq_linear

    names = LIBRARY[name]
    lo, hi = _bounds(names)
    rms = np.sqrt(np.mean(effect**2, axis=0))
    scale = np.maximum(rms, FLOOR * rms.max())
    norm = float(np.sqrt(np.mean((effect / scale) ** 2)))
    target = (effect / scale).ravel()
    if name in LINEAR:  # exact: the columns are the form's response to each unit parameter
        cols = [((lib(P0.replace(**{n: 1.0})) - base) / scale).ravel() for n in names]
        r = lsq_linear(np.column_stack(cols), target, bounds=(lo, hi))
        return float(np.sqrt(np.mean((target - np.column_stack(cols) @ r.x) ** 2)) / norm)

    def resid(theta):
        return target - ((lib(P0.replace(**dict(zip(names, theta)))) - base) / scale).ravel()

    best = math.inf
    for _ in range(3):
        finite = np.isfinite(lo) & np.isfinite(hi)
        x0 = np.where(finite, lo + rng.random(len(lo)) * np.where(finite, hi - lo, 0.0), rng.random(len(lo)))
        r = least_squares(resid, np.clip(x0, lo, hi), bounds=(lo, hi), x_scale="jac", max_nfev=60)
        best = min(best, float(np.sqrt(np.mean(r.fun**2)) / norm))
    return best


def _config(name: str) -> PlantConfig:
    if name == "parameter_error":
        return PlantConfig(overrides=PARAMETER_ERRORS)
    if name == "own_law":
        return PlantConfig(switching=Switching("loading"))
    return PlantConfig().with_effects(name)


@pytest.mark.parametrize("foreign", sorted(WRENCH))
def test_no_foreign_wrench_form_is_a_library_form(foreign):
    rng = np.random.default_rng(9300 + sorted(WRENCH).index(foreign))
    states = _states(WRENCH[foreign], rng)
    vent_rng = np.random.default_rng(1)
    effect = _foreign(_config(foreign), states, vent_rng) - _foreign(PlantConfig(), states, np.random.default_rng(1))
    assert np.sqrt(np.mean(effect**2)) > 1e-4, "the effect does nothing on its states"
    lib = _Library(states)
    base = lib(P0)
    assert np.abs(base - _foreign(PlantConfig(), states)).max() < 1e-6  # the two plants agree, effects off
    fits = {name: _best_fit(effect, lib, base, name, rng) for name in LIBRARY}
    closest = min(fits, key=fits.get)
    print(f"{foreign}: closest {closest} {fits[closest]:.3f}; " + ", ".join(f"{k} {v:.2f}" for k, v in fits.items()))
    assert fits[closest] > LIMIT, (foreign, closest, fits)


# -- actuator forms ----------------------------------------------------------------------------

DT = 0.001
T = np.arange(0.0, 20.0, DT)


def _telegraph(rng, level, amplitude, dwell):
    flips = np.cumsum(rng.exponential(dwell, int(3 * T[-1] / dwell)))
    sign = (-1.0) ** np.searchsorted(flips, T)
    return level + amplitude * sign


def _lag(cmd, tau):
    return lsim(lti([1.0], [tau, 1.0]), cmd - cmd[0], T)[1] + cmd[0]


def _shift(cmd, delay):
    return delayed_commands(T, cmd[:, None], delay)[:, 0]


def _motor(cmd, md: MotorDynamics, wet: bool):
    wn, ze = (md.wn_water, md.zeta_water) if wet else (md.wn_air, md.zeta_air)
    return lsim(lti([wn * wn], [1.0, 2 * ze * wn, wn * wn]), cmd - cmd[0], T)[1] + cmd[0]


def _servo(cmd, sv: ServoRate):
    out = np.empty_like(cmd)
    b = cmd[0]
    for k, c in enumerate(cmd):
        out[k] = b
        b += DT * min(max(sv.gain * deadband(c - b, sv.deadband), -sv.rate), sv.rate)
    return out


def _fit_actuator(foreign, cmd, forms) -> dict:
    """Least ``|f - l| / |f - cmd|`` over each library form's parameters (bounded search)."""
    from scipy.optimize import minimize

    made = np.sqrt(np.mean((foreign - cmd) ** 2))
    out = {}
    for name, (fn, x0, bounds) in forms.items():
        r = minimize(lambda p: np.sqrt(np.mean((foreign - fn(cmd, *p)) ** 2)) / made, x0, bounds=bounds,
                     method="Powell")
        out[name] = float(r.fun)
    return out


_FORMS = {
    "motor_lag": (_lag, [0.05], [(0.001, 1.0)]),
    "command_delay": (_shift, [0.02], [(0.0, 0.3)]),
    "motor_lag+command_delay": (lambda c, tau, d: _lag(_shift(c, d), tau), [0.04, 0.01], [(0.001, 1.0), (0.0, 0.3)]),
}


@pytest.mark.parametrize("wet", [False, True], ids=["air", "water"])
def test_second_order_motors_are_not_a_lag_or_a_delay(wet):
    rng = np.random.default_rng(9320 + wet)
    cmd = _telegraph(rng, 100.0 if wet else 1000.0, 8.0 if wet else 60.0, 0.15)
    fits = _fit_actuator(_motor(cmd, MotorDynamics(), wet), cmd, _FORMS)
    assert min(fits.values()) > LIMIT, fits


def test_rate_limited_servo_is_not_a_lag_or_a_delay():
    rng = np.random.default_rng(9322)
    cmd = _telegraph(rng, 0.0, 0.4, 0.8)
    forms = {"servo_lag": _FORMS["motor_lag"], "command_delay": _FORMS["command_delay"],
             "servo_lag+command_delay": _FORMS["motor_lag+command_delay"]}
    fits = _fit_actuator(_servo(cmd, ServoRate()), cmd, forms)
    assert min(fits.values()) > LIMIT, fits


def test_per_actuator_delays_are_not_one_delay():
    """The foreign delays differ per actuator; the library's one delay of every command fitted
    to all five channels at once leaves more than LIMIT."""
    rng = np.random.default_rng(9323)
    d = ActuatorDelay()
    delays = (*d.motors, d.servo)
    cmds = [_telegraph(rng, 0.0, 1.0, 0.15) for _ in delays]
    foreign = np.concatenate([_shift(c, dl) for c, dl in zip(cmds, delays)])
    cmd = np.concatenate(cmds)

    def one(c, delay):
        return np.concatenate([_shift(ci, delay) for ci in np.split(c, len(delays))])

    fits = _fit_actuator(foreign, cmd, {"command_delay": (one, [0.03], [(0.0, 0.3)])})
    assert min(fits.values()) > LIMIT, fits


def test_the_comparison_finds_a_library_form_in_itself():
    """The fits can find a match: the library's quadratic damping, put in the foreign plant's
    place as its 'effect', is matched to round-off, and a first-order lag's response by the
    motor lag."""
    rng = np.random.default_rng(9324)
    states = _states("water", rng)
    lib = _Library(states)
    base = lib(P0)
    truth = P0.replace(X_uu=6.0, Y_vv=7.0, Z_ww=8.0, K_pp=0.004, M_qq=0.004, N_rr=0.006)
    assert _best_fit(lib(truth) - base, lib, base, "quadratic_damping", rng) < 1e-6
    surface = _Library(_states("surface", rng))
    base = surface(P0)
    assert _best_fit(surface(P0.replace(h_sub=0.08)) - base, surface, base, "partial_submersion", rng) < 1e-3
    cmd = _telegraph(rng, 1000.0, 60.0, 0.15)
    assert _fit_actuator(_lag(cmd, 0.05), cmd, {"motor_lag": _FORMS["motor_lag"]})["motor_lag"] < 1e-3
