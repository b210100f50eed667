"""Candidate fits: an effect injected exactly into the residual is recovered; bounds hold."""

from __future__ import annotations

import pytest

from analysis.gap.causes.fitting import FitContext, fit_candidate
from analysis.gap.causes.library import LIBRARY, combine
from analysis.gap.evidence.evidence import Evidence
from analysis.gap.evidence.prepare import prepare
from analysis.gap.evidence.residuals import residuals
from analysis.gap.evidence.segments import make_segments
from analysis.gap.plant.engine import Engine


@pytest.fixture(scope="module")
def base():
    from analysis.gap.log.synth import synth

    prep = prepare(synth((), seed=9).log)
    eng = Engine()
    return prep, residuals(prep, eng), eng


def _inject(base, **truth):
    """Residuals of a log whose plant had ``truth`` switched on, built by adding the model's own
    change to the nominal residuals (the noise stays that of the log)."""
    prep, res, eng = base
    inc = prep.increments(prep.params.replace(**truth), eng)
    res2 = type(res)(**{**res.__dict__})
    res2.r = res.r + prep.smooth(inc - res.pred)
    return res2


def _context(prep, res, eng) -> FitContext:
    """The fits' context of the residuals ``res``: every interval's excess counts (no residual
    map; the switching check and the map are not read by the fits)."""
    return FitContext(Evidence(prep, res, None, None, make_segments(prep), eng))


@pytest.mark.parametrize("name,truth,tol", [
    ("quadratic_damping", {"Z_ww": 8.0}, 0.03),
    ("air_drag", {"X_uu_air": 0.25, "Y_vv_air": 0.25, "Z_ww_air": 0.35}, 0.05),
    ("servo_lag", {"tau_servo": 0.2}, 0.03),
    ("parameter_error", {"m": 0.742, "K_0T": 1.022e-6}, 0.01),
])
def test_injected_effect_is_recovered(base, name, truth, tol):
    prep, _, eng = base
    res = _inject(base, **truth)
    fit = fit_candidate(_context(prep, res, eng), LIBRARY[name])
    for k, v in truth.items():
        assert fit.params[k] == pytest.approx(v, rel=tol), (k, fit.params[k])
    assert fit.held_out_explained > 0.9
    se = fit.standard_errors()
    assert set(se) == set(fit.params)


def test_bounds_hold_when_the_data_push_beyond(base):
    prep, _, eng = base
    res = _inject(base, Z_ww=8.0)
    res.r = -res.r  # a residual only negative damping would explain
    fit = fit_candidate(_context(prep, res, eng), LIBRARY["quadratic_damping"])
    assert all(v >= 0.0 for v in fit.params.values())


def test_joint_fit_recovers_two_effects(base):
    prep, _, eng = base
    res = _inject(base, Z_ww=8.0, tau_servo=0.2)
    ctx = _context(prep, res, eng)
    first = fit_candidate(ctx, LIBRARY["servo_lag"])
    joint = fit_candidate(ctx, combine(first.candidate, first.point, first.theta, LIBRARY["quadratic_damping"]))
    assert joint.params["tau_servo"] == pytest.approx(0.2, rel=0.03)
    assert joint.params["Z_ww"] == pytest.approx(8.0, rel=0.05)
    assert joint.held_out_explained > first.held_out_explained
