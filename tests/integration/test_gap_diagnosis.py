"""The gap diagnosis on synthetic logs: the cases beside one effect at a random truth
(``test_gap_own_world.py``).

Each log is made by ``alioth synth --effect E --seed S`` (the standard mission flown closed loop
on the truth plant with E switched on at ``model.effects.TRUTH``, dithered commands, sensor
noise) and diagnosed by ``alioth diagnose`` WITHOUT being told E: no effect is ``no_gap``; an
effect outside the library is not explained by a wrong cause; two effects are both named; a
parameter error is not a missing term; a library effect beside an unmodelled one is
``partly_explained``; every log passes the refusal checks with margins; a periodic remainder is
named; look-alikes are reported; every named cause shrinks the gap where it acts.

Logs are synthesised once per module (one seed each) and cached on disk for the session.
"""

from __future__ import annotations

import json

import pytest

from analysis.cli import main

SEEDS = {  # fixed seeds, distinct per log
    "none": 11, "quadratic_damping": 12, "air_drag": 13, "beta_hydrodynamics": 14, "motor_lag": 15,
    "servo_lag": 16, "partial_submersion": 17, "surface_thrust_loss": 18, "parameter_error": 19,
    "surface_waves": 20, "quadratic_damping,motor_lag": 21, "air_drag,servo_lag": 22,
    "partial_submersion,surface_waves": 23, "surface_switching": 24, "command_delay": 25,
}
REPEAT = {"surface_thrust_loss": 2, "surface_switching": 2}

MIN_SHRINK = 0.6


@pytest.fixture(scope="module")
def diagnosed(tmp_path_factory):
    """``name -> (diagnosis JSON, truth JSON)``, each log synthesised and diagnosed once."""
    root = tmp_path_factory.mktemp("gap_logs")
    cache: dict = {}

    def get(name: str):
        if name not in cache:
            log = root / f"{name.replace(',', '+')}.csv"
            out = root / f"{name.replace(',', '+')}.json"
            args = ["synth", "--effect", name, "--out", str(log), "--seed", str(SEEDS[name])]
            if name in REPEAT:
                args += ["--repeat", str(REPEAT[name])]
            assert main(args) == 0
            assert main(["diagnose", str(log), "--json", str(out)]) == 0
            truth = json.loads((root / f"{log.name}.truth.json").read_text())
            cache[name] = (json.loads(out.read_text()), truth)
        return cache[name]

    return get


def test_no_effect_is_no_gap(diagnosed):
    result, _ = diagnosed("none")
    assert result["verdict"] == "no_gap"
    assert result["cause"] is None and result["causes"] == []
    assert result["where"] == []
    assert result["gap"]["before"] <= 3 * result["gap"]["floor"]


def test_out_of_library_effect_is_not_explained_by_a_wrong_cause(diagnosed):
    result, truth = diagnosed("surface_waves")
    assert truth["effects"] == ["surface_waves"]
    assert result["verdict"] in ("unexplained", "partly_explained")
    if result["verdict"] == "unexplained":
        assert result["cause"] is None
    # a periodic force: the residual's spectrum peaks at the wave frequency (0.7 Hz)
    peaks = [s["peak_hz"] for s in result["spectra"] if s["peak_ratio"] > 20]
    assert any(abs(f - truth["surface_waves"]["frequency"]) < 0.1 for f in peaks), result["spectra"]


@pytest.mark.parametrize("pair", ["quadratic_damping,motor_lag", "air_drag,servo_lag"])
def test_two_effects_are_both_reported(diagnosed, pair):
    result, _ = diagnosed(pair)
    assert set(result["causes"]) == set(pair.split(","))
    assert result["verdict"] in ("explained", "partly_explained")
    assert result["gap"]["shrink"] >= MIN_SHRINK


def test_parameter_error_is_not_a_missing_term(diagnosed):
    result, _ = diagnosed("parameter_error")
    assert result["causes"] == ["parameter_error"]
    others = [c for c in result["candidates"] if c["name"] != "parameter_error"]
    assert all(c["held_out_explained"] < 0.2 for c in others), others


def test_library_effect_with_an_unmodelled_one_is_partly_explained(diagnosed):
    """Partial submersion (in the library) and waves (not): the library effect is named, the
    verdict says a remainder is left (the waves keep the simulation gap open)."""
    result, _ = diagnosed("partial_submersion,surface_waves")
    assert result["verdict"] == "partly_explained"
    assert result["cause"] == "partial_submersion"
    assert "surface_waves" not in result["causes"]


@pytest.mark.parametrize("name", sorted(SEEDS))
def test_synthetic_logs_pass_the_refusal_checks_with_margins(diagnosed, name):
    """Every log above (each effect, the pairs, two flights) passes the refusal checks of
    analysis/gap/checks/refusals.py far from their thresholds (docs/diagnosis.md, Refusals)."""
    result, _ = diagnosed(name)
    checks = {c["name"]: c for c in result["checks"]}
    assert all(c["passed"] is not False for c in checks.values()), checks
    for group in ("position_kinematics", "attitude_kinematics"):
        assert checks[group]["statistics"]["residual_ratio"] > 2.0  # refused below 0.25
    assert 0.8 < checks["air_thrust"]["statistics"]["ratio"] < 1.25  # refused outside 0.33..3
    assert checks["water_thrust"]["statistics"]["median_mg"] < 1.0  # refused above 50


def test_a_periodic_remainder_is_named_in_the_notes(diagnosed):
    """The waves (0.7 Hz) left after partial submersion show as a periodic remainder."""
    result, truth = diagnosed("partial_submersion,surface_waves")
    f = truth["surface_waves"]["frequency"]
    periodic = [n for n in result["notes"] if n.startswith("a periodic remainder at")]
    assert periodic, result["notes"]
    assert any(abs(float(n.split()[4]) - f) < 0.1 for n in periodic), periodic


def test_look_alikes_are_reported_with_what_tells_them_apart():
    """On a quadratic-damping log a parameter error and a tilt-dependent damping explain much
    of the held-out excess too (about 85 % and 73 %, against the cause's 100 %: beyond the
    default margin of 10 %, so the JSON lists none). With the margin widened to 30 %, every
    non-cause within it, and only those, is reported beside the cause, with where the two
    differ most, the tilts compared, and advice."""
    from analysis.gap.causes.lookalikes import TILTS, lookalikes
    from analysis.gap.diagnose import Settings, diagnose
    from analysis.gap.log.synth import synth

    d = diagnose(synth(("quadratic_damping",), seed=SEEDS["quadratic_damping"]).log, settings=Settings(ceiling=False))
    causes = d.attribution.causes
    assert causes == ["quadratic_damping"], causes
    share = {r.name: r.held_out_explained for r in d.attribution.singles}
    margin = 0.3
    expected = {n for n, v in share.items() if n not in causes and v >= max(share[causes[0]] - margin, 0.25)}
    assert expected, share  # the test has look-alikes to find
    found = lookalikes(d.evidence, d.attribution, margin=margin)
    assert {a["name"] for a in found} == expected
    for a in found:
        assert a["of"] == causes[0] and a["held_out_explained"] == pytest.approx(share[a["name"]])
        assert a["differ_most"]["dof"] in "uvwpqr" and a["differ_most"]["samples"] > 0 and a["advice"]
        assert len(a["tilts"]) == len(TILTS) == 7


def test_every_named_cause_shrinks_the_gap_where_it_acts(diagnosed):
    for name in ("quadratic_damping,motor_lag", "air_drag,servo_lag", "motor_lag"):
        result, _ = diagnosed(name)
        assert result["causes"]
        for cause in result["causes"]:
            assert result["cause_shrink"][cause] >= 0.2, (name, result["cause_shrink"])
