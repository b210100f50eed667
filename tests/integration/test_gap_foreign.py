"""The gap diagnosis on the foreign test world: logs the project's own formulas did not make.

``tests/foreign/`` is a second plant written from the paper and its errata without the
candidate library's formulas, its effects in other functional forms (none within 5 % RMS of a
library form: ``test_foreign_forms.py``), flown by the project's controller with its own
excitation and faults (``tests/foreign/README.md``). Each case carries its expected answer from
physics (``tests.foreign.catalogue.Expect``), and each is asserted WHOLE
(``tests.foreign.judge``): the full set of causes, the medium of the leading bin, the physical
equivalents of the fitted parameters within their tolerances, a shrink of at least 0.5 where a
cause is named; no cause and no gap on a flight without an effect; no library cause on an
effect outside the library, and the remainder naming its dependence; a refusal where the log
cannot be right.

The logs are made at :data:`SEED`, a seed no development run used (development uses
9001-9009). ``make test`` diagnoses the cases of ``SMOKE``; ``make validate`` every case
(``-m validate``). A case the diagnosis misses today is a strict xfail with the reason
(:data:`MISSES`): the suite shows every miss and fails when one starts to pass unnoticed.
"""

from __future__ import annotations

import json

import pytest

from analysis.cli import main
from tests.foreign.catalogue import CASES, SMOKE
from tests.foreign.judge import judge

SEED = 9463

#: case -> why the diagnosis misses it today (measured at SEED with ``make validate``;
#: docs/diagnosis.md, section 8). Four patterns: a drag on the unit (``D (1 + a cos 2 beta)``)
#: taken by the hull's quadratic damping; the third of three effects (or the second of a surface
#: pair) not added; where a surface effect and another switching law meet, the law or the effect
#: named for both; a right effect fitted out of its plausible range (absorbing another), not named.
MISSES: dict[str, str] = {
    "control_bias": "an attitude bias (random walk) of the estimator: unexplained, not no_gap (honest)",
    "unit_drag": "the unit's tilt-dependent drag taken by quadratic_damping (wrong)",
    "unit_drag_tilts": "as unit_drag, even flown at more tilts",
    "own_law": "the foreign switching law, seen once a take-off: unexplained (honest)",
    "own_law_sphere": "surface_switching named, the wetted sphere (partial_submersion) not: its windows at the "
                      "surface shrink by 0 %",
    "own_law_ventilation": "unexplained (honest): surface_thrust_loss fitted at the edge of its range (eta_in = 1, "
                           "the whole thrust lost), the law makes a held-out fold worse",
    "hull_drag+air_drag+unit_drag": "surface_switching named alone, the three drags not (wrong): the vehicle holds "
                                    "its depth within 3 mm of z_delta for 20 s, its propellers in the air; one "
                                    "excursion of the depth's noise (3.1 sigmas) decides water, which the hysteresis "
                                    "holds, and a law 5 mm deeper removes that gap",
    "hull_drag+motor_dynamics+servo_rate": "motor_lag only: the damping and the servo not added",
    "hull_drag+sphere_hull+ventilation": "partial_submersion and quadratic_damping right; the ventilation not "
                                         "added",
    "hull_drag+own_law+actuator_delay": "unexplained, no cause (honest)",
    "air_drag+servo_rate+ventilation": "air_drag and servo_lag right; the ventilation not added",
    "air_drag+own_law+parameter_error": "air_drag right; parameter_error fitted out of its range (I_yyf 0.134-0.141 "
                                        "against 0.123, plausible to 0.13) alone and beside it; the law not named",
    "unit_drag+motor_dynamics+ventilation": "motor_lag right; the unit drag taken by quadratic_damping, the "
                                            "ventilation not found",
    "unit_drag+servo_rate+sphere_hull": "servo_lag and partial_submersion right; the unit drag not added",
    "unit_drag+actuator_delay+parameter_error": "command_delay and parameter_error right (K_1T 12 % low); the "
                                                "unit drag not added",
    "air_drag+motor_dynamics+actuator_delay": "command_delay and air_drag right; the motors not added (the delay "
                                              "fitted 0.125 s absorbs their lag)",
    "unit_drag+motor_dynamics+own_law": "unexplained, no cause (honest)",
    "servo_rate+sphere_hull+own_law": "servo_lag right; surface_thrust_loss named for the wetting sphere and "
                                      "the law (wrong)",
    "servo_rate+sphere_hull+actuator_delay": "servo_lag and partial_submersion right; the delay not added",
    "servo_rate+sphere_hull+parameter_error": "unexplained (honest): parameter_error fitted out of physics (K_1T "
                                              "40 % low, the inertias), partial_submersion fits but shrinks the "
                                              "held-out gap by 0 %",
    "ventilation+own_law+actuator_delay": "command_delay right; surface_thrust_loss fitted at the edge of its range "
                                          "(eta_in = 1), the law's re-simulation worse (-21 %, -33 %)",
    "hull_drag+ventilation+parameter_error": "surface_switching named alone for the ventilation, the damping and "
                                             "the parameter errors not (wrong): as hull_drag+air_drag+unit_drag, "
                                             "a dwell at z_delta given water by a 3.6-sigma excursion of the depth",
}


@pytest.fixture(scope="module")
def diagnosed(foreign_log, tmp_path_factory):
    """``case -> diagnosis JSON`` (or ``{"refused": True, "message"}``) at :data:`SEED`."""
    out = tmp_path_factory.mktemp("foreign_diag")
    cache: dict = {}

    def get(c) -> dict:
        if c.name not in cache:
            log = foreign_log(c.name, SEED)
            path = out / f"{c.name}.json"
            code = main(["diagnose", str(log), "--json", str(path), *c.options])
            cache[c.name] = json.loads(path.read_text()) if code == 0 else {"refused": code == 2, "code": code}
            assert code in (0, 2), code
        return cache[c.name]

    return get


def _param(c):
    marks = [] if c.name in SMOKE else [pytest.mark.validate]
    if c.name in MISSES:
        marks.append(pytest.mark.xfail(strict=True, reason=MISSES[c.name]))
    return pytest.param(c, marks=marks, id=c.name)


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_the_whole_answer(diagnosed, case):
    grade, problems = judge(case.expect, diagnosed(case))
    assert grade == "right", (case.truth, grade, problems)


@pytest.mark.parametrize("case", [_param(c) for c in CASES if c.expect.kind == "refuse"])
def test_a_refused_log_says_why_in_one_line(foreign_log, tmp_path, capsys, case):
    log = foreign_log(case.name, SEED)
    assert main(["diagnose", str(log), "--json", str(tmp_path / "out.json")]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if ": error: " in line]
    # one line: a refusal check's (": refused (CHECK)") or the reader's, naming the column
    assert len(err) == 1 and (": refused (" in err[0] or ", column '" in err[0]), err
    assert not (tmp_path / "out.json").exists()
