"""The gap diagnosis on the library's own synthetic logs, the truth drawn at random.

Each log is made by ``alioth synth --effect E --truth NAME=VALUE ...`` (the standard mission flown
closed loop on the truth plant with E switched on at values drawn here, dithered commands, sensor
noise) and diagnosed by ``alioth diagnose`` WITHOUT being told E. The truth is drawn at random
within the physically plausible ranges of :data:`DRAWS` (a flyable part of each effect's
plausible range: a motor slower than 80 ms in air, say, makes the closed loop itself unstable),
so no search grid of the diagnosis can hold it; each effect at one draw in ``make test``, two more
in ``make validate``. Each test asserts the whole answer: ``explained``, exactly that cause, every
identifiable parameter within its stated tolerance of the truth (:data:`TOLERANCE`), the held-out
simulation gap shrunk by at least :data:`MIN_SHRINK`, the residual map led by a medium and DOF
where the effect acts.

Identifiable from the standard mission (docs/diagnosis.md, section 6; the tolerances follow):
``Z_ww`` and not the other quadratic coefficients (surge underwater below 5 cm/s, small rates);
``eta_in`` not (the controller idles the propellers while they enter the water); ``w_switch``
weakly; the water torque limit only where it binds. Effects seen once a flight (at the take-off)
fly the mission twice (:data:`REPEAT`).

Seeds: the draws from ``numpy.random.default_rng([DRAW_SEED, effect, draw])``, the flights from
:data:`SYNTH_SEEDS`; no development run used either (development uses seed 88).
"""

from __future__ import annotations

import json
import math
import zlib

import numpy as np
import pytest

from analysis.cli import main
from analysis.gap.causes.library import PLAUSIBLE
from model.effects import EFFECTS
from model.parameters import Parameters

DRAW_SEED = 4721
#: synth seed of draw k of effect index i: SYNTH_SEEDS + 10 i + k
SYNTH_SEEDS = 200
REPEAT = {"surface_thrust_loss": 2, "surface_switching": 2}
MIN_SHRINK = 0.6
_P = Parameters()
_K1M = _P["K_1M"]

#: effect -> parameter -> (low, high): the truth is drawn uniformly (log-uniformly for the time
#: constants) in these flyable and visible parts of the plausible ranges: a command delay beyond
#: ~50 ms makes the closed loop itself unstable (the flight leaves the mission: 67 ms took it 6 m
#: deep); a thrust-loss band under 2 cm, or a switching law within 1 cm of the model's, is crossed
#: in two or three samples at the take-off's 0.7 m/s and 100 Hz
DRAWS = {
    "quadratic_damping": {"X_uu": (2.0, 15.0), "Y_vv": (2.0, 15.0), "Z_ww": (3.0, 20.0), "K_pp": (0.001, 0.01),
                          "M_qq": (0.001, 0.01), "N_rr": (0.001, 0.01)},
    "air_drag": {"X_uu_air": (0.1, 0.5), "Y_vv_air": (0.1, 0.5), "Z_ww_air": (0.1, 0.5)},
    "beta_hydrodynamics": {"c_unit": (0.8, 4.0)},
    "motor_lag": {"tau_m_air": (0.02, 0.07), "tau_m_water": (0.06, 0.2), "Q_max_water": (_K1M * 45.0**2, _K1M * 80.0**2)},
    "servo_lag": {"tau_servo": (0.08, 0.4)},
    "partial_submersion": {"h_sub": (0.05, 0.2)},
    "surface_thrust_loss": {"eta_in": (0.1, 0.5), "eta_out": (0.15, 0.5), "w_surf": (0.02, 0.05)},
    "surface_switching": {"w_switch": (0.004, 0.02), "d_switch": (0.01, 0.04)},
    "command_delay": {"delay_s": (0.01, 0.045)},
    "parameter_error": {n: "factor" for n in ("m", "I_xxf", "I_yyf", "I_zzf", "z_gf", "K_0T", "K_1T")},
}
LOG_UNIFORM = {"tau_m_air", "tau_m_water", "tau_servo", "h_sub", "w_surf", "w_switch", "delay_s", "c_unit"}

#: relative tolerance per fitted parameter; None: weakly identifiable, only within the plausible
#: range (a blend's width at a crossing of 0.7 m/s, a band's drag at 5 cm/s of surge)
TOLERANCE = {
    "quadratic_damping": {"Z_ww": 0.1, "X_uu": None, "Y_vv": None, "K_pp": None, "M_qq": None, "N_rr": None},
    "air_drag": {"X_uu_air": 0.15, "Y_vv_air": 0.15, "Z_ww_air": 0.15},
    "beta_hydrodynamics": {"c_unit": 0.1},
    "motor_lag": {"tau_m_air": 0.3, "tau_m_water": 0.25, "Q_max_water": 0.2},
    "servo_lag": {"tau_servo": 0.1},
    "partial_submersion": {"h_sub": 0.15},
    "surface_thrust_loss": {"eta_out": 0.3, "w_surf": 0.3, "eta_in": None},
    "surface_switching": {"d_switch": 0.4, "w_switch": None},
    "command_delay": {"delay_s": 0.1},
    "parameter_error": {"m": 0.02, "I_xxf": 0.1, "I_yyf": 0.1, "I_zzf": 0.15, "z_gf": 0.15, "K_0T": 0.03,
                        "K_1T": 0.05},
}
#: media and DOFs where each effect acts: the first entry of ``where`` must be one of them
ACTS = {
    "quadratic_damping": ({"water", "transition"}, set("uvwpqr")),
    "air_drag": ({"air"}, set("uvw")),
    "beta_hydrodynamics": ({"water", "transition"}, set("uvwpqr")),
    "motor_lag": ({"air", "transition", "water"}, set("uvwpqr")),
    "servo_lag": ({"water", "transition"}, set("uvwpqr")),
    "partial_submersion": ({"transition"}, {"w"}),
    "surface_thrust_loss": ({"transition"}, {"w"}),
    "surface_switching": ({"transition"}, {"w"}),
    "command_delay": ({"air", "transition", "water"}, set("uvwpqr")),
    "parameter_error": ({"air", "transition", "water"}, {"w", "p", "q", "r"}),
}


def draw(effect: str, k: int) -> dict:
    """Draw ``k`` of the truth of ``effect`` (reproducible; independent of the test order)."""
    rng = np.random.default_rng([DRAW_SEED, zlib.crc32(effect.encode()), k])
    out = {}
    for name, rng_spec in DRAWS[effect].items():
        if rng_spec == "factor":  # a Table I value off by 3-12 % either way
            out[name] = float(_P[name] * (1 + rng.choice((-1, 1)) * rng.uniform(0.03, 0.12)))
            continue
        lo, hi = rng_spec
        out[name] = float(math.exp(rng.uniform(math.log(lo), math.log(hi)))) if name in LOG_UNIFORM \
            else float(rng.uniform(lo, hi))
    return out


@pytest.fixture(scope="module")
def diagnosed(tmp_path_factory):
    root = tmp_path_factory.mktemp("own_world")
    cache = {}

    def get(effect: str, k: int):
        key = (effect, k)
        if key not in cache:
            truth = draw(effect, k)
            log, out = root / f"{effect}-{k}.csv", root / f"{effect}-{k}.json"
            args = ["synth", "--effect", effect, "--out", str(log),
                    "--seed", str(SYNTH_SEEDS + 10 * EFFECTS.index(effect) + k)]
            for name, value in truth.items():
                args += ["--truth", f"{name}={value!r}"]
            if effect in REPEAT:
                args += ["--repeat", str(REPEAT[effect])]
            assert main(args) == 0
            z = np.loadtxt(log, delimiter=",", skiprows=1, usecols=3)
            assert -2.0 < z.min() and z.max() < 2.5, (truth, z.min(), z.max())  # the mission was flown
            assert main(["diagnose", str(log), "--json", str(out)]) == 0
            cache[key] = (json.loads(out.read_text()), truth)
        return cache[key]

    return get


#: ``effect-k`` -> why the diagnosis misses that draw today (measured with ``make validate``;
#: docs/diagnosis.md, section 7); each a strict xfail
MISSES: dict[str, str] = {
    "beta_hydrodynamics-1": "c_unit = 0.86 drawn: explained, but a further term fitted at the edge of its "
                            "plausible range (K_p_c2) keeps the verdict from explained",
    "motor_lag-1": "Q_max_water fitted 0.038 against 0.056 drawn (-32 %): the water torque limit binds little "
                   "in the mission and trades with tau_m_water",
    "motor_lag-2": "Q_max_water fitted 0.076 against 0.053 drawn (+42 %): as motor_lag-1",
    "servo_lag-1": "surface_switching named instead of servo_lag: the lagging tilt at the crossings is taken "
                   "for a switching law 5 mm deeper, which explains more of them",
    "partial_submersion-2": "h_sub = 0.12 fitted, but the held-out simulation gap shrinks by 0 %: the windows "
                            "near the surface are left out by the switching check",
    "surface_switching-2": "surface_switching named, d_switch fitted 0 against 0.027 drawn: the law search "
                           "settles on the model's own offset",
}


def _cases():
    for effect in EFFECTS:
        for k in range(3):
            marks = [pytest.mark.validate] if k else []
            if f"{effect}-{k}" in MISSES:
                marks.append(pytest.mark.xfail(strict=True, reason=MISSES[f"{effect}-{k}"]))
            yield pytest.param(effect, k, marks=marks, id=f"{effect}-{k}")


@pytest.mark.parametrize("effect,k", list(_cases()))
def test_a_random_truth_is_named_fitted_and_closes_the_gap(diagnosed, effect, k):
    result, truth = diagnosed(effect, k)
    assert result["verdict"] == "explained", (truth, result["notes"])
    assert result["causes"] == [effect], result["causes"]
    fitted = result["model"]["params"]
    for name, tol in TOLERANCE[effect].items():
        true = truth[name]
        if tol is None:
            lo, hi, _ = PLAUSIBLE[name]
            assert lo <= fitted[name] <= hi, (name, fitted[name], true)
        else:
            assert abs(fitted[name] - true) <= tol * abs(true), (name, fitted[name], true, tol)
    assert result["gap"]["shrink"] >= MIN_SHRINK, result["gap"]
    media, dofs = ACTS[effect]
    lead = result["where"][0]
    assert lead["medium"] in media and lead["dof"] in dofs, result["where"][:3]


def test_the_draws_lie_inside_the_plausible_ranges():
    """Every draw is inside the diagnosis's own plausible range of its parameter (so a fit there
    is not flagged), and the draws differ from the fixed truths of ``alioth synth``."""
    from model.effects import TRUTH

    for effect in EFFECTS:
        for k in range(3):
            for name, value in draw(effect, k).items():
                lo, hi, _ = PLAUSIBLE[name]
                assert lo < value < hi, (effect, name, value)
                if name in TRUTH.get(effect, {}):
                    assert abs(value - TRUTH[effect][name]) > 1e-6 * abs(TRUTH[effect][name]), (effect, name)
