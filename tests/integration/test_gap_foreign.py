"""The gap diagnosis on the foreign test world: logs the project's own formulas did not make.

``tests/foreign/`` is a second plant written from the paper and its errata without the
candidate library's formulas, its effects in other functional forms, its propellers switching
medium each on its own depth and blended over 2 cm (no hysteresis band), flown by the project's
controller with its own excitation and faults (tests/foreign/README.md). Its logs are made here
with a seed no development run used (:data:`SEED`), diagnosed with default settings, and judged
by what a right answer is on such data:

* a control flight (no effect) is ``no_gap``, with white noise and with coloured (0.15 s)
  estimator-like noise;
* a single effect is found where it acts (the leading ``where`` entry in its medium), and named
  as its nearest library cause, ``explained`` or, its form being foreign, ``partly_explained``;
* no cause is named that does not shrink the held-out simulation gap by 20 % where it acts;
* logs in a wrong frame are refused in one line (exit 2).

Measured with seeds 9001-9003 (docs/diagnosis.md, "The foreign test world"); the tolerances
below are those verdicts, not fitted values: the foreign forms have no library parameters to
compare with.
"""

from __future__ import annotations

import json

import pytest

from analysis.cli import main

SEED = 9137

#: case -> (nearest library cause, media where its leading `where` entry may lie)
EFFECTS = {
    "hull_drag": ("quadratic_damping", {"water", "transition"}),
    "air_drag": ("air_drag", {"air"}),
    "tilt_damping": ("beta_hydrodynamics", {"water", "transition"}),
    "motor_dynamics": ("motor_lag", {"air", "water", "transition"}),
    "servo_rate": ("servo_lag", {"water", "transition"}),
    "parameter_error": ("parameter_error", {"air", "water", "transition"}),
    # a ventilating propeller is seen at each take-off: two flights, so that it can be validated
    # on a held-out one (at seed 9011 it is `unexplained`, no cause named)
    "ventilation_twice": ("surface_thrust_loss", {"transition"}),
}
FRAMES = ("frame_altitude", "frame_z_w", "frame_enu", "frame_flu")


@pytest.fixture(scope="module")
def diagnosed(foreign_log, tmp_path_factory):
    """``case -> diagnosis JSON`` of the case's log at :data:`SEED`, each diagnosed once."""
    out = tmp_path_factory.mktemp("foreign_diag")
    cache: dict = {}

    def get(case: str) -> dict:
        if case not in cache:
            log = foreign_log(case, SEED)
            path = out / f"{case}.json"
            assert main(["diagnose", str(log), "--json", str(path), "--no-ceiling"]) == 0
            cache[case] = json.loads(path.read_text())
        return cache[case]

    return get


@pytest.mark.parametrize("case", ["control", "control_coloured"])
def test_a_control_flight_has_no_gap(diagnosed, case):
    result = diagnosed(case)
    assert result["verdict"] == "no_gap", (result["where"][:3], result["notes"])
    assert result["cause"] is None and result["causes"] == []


@pytest.mark.parametrize("case", sorted(EFFECTS))
def test_a_foreign_effect_is_found_where_it_acts_and_named_as_its_nearest_cause(diagnosed, case):
    cause, media = EFFECTS[case]
    result = diagnosed(case)
    assert result["verdict"] in ("explained", "partly_explained"), (result["verdict"], result["notes"])
    assert result["cause"] == cause, (result["causes"], result["notes"])
    assert result["where"][0]["medium"] in media, result["where"][:3]
    for name in result["causes"]:
        assert result["cause_shrink"][name] >= 0.2, result["cause_shrink"]
    assert result["gap"]["shrink"] >= 0.2


def test_states_logged_late_are_a_command_delay_not_a_motor_lag(diagnosed):
    """States delayed 20 ms against the commands (a logger's fault): the log cannot tell that
    from commands reaching the actuators 20 ms late, so the cause is ``command_delay`` with the
    log's delay within 5 ms, and no lag is named."""
    result = diagnosed("control_delay20")
    assert result["causes"] == ["command_delay"], (result["causes"], result["notes"])
    assert abs(result["model"]["params"]["delay_s"] - 0.02) <= 0.005, result["model"]["params"]


@pytest.mark.parametrize("case", FRAMES)
def test_a_log_in_a_wrong_frame_is_refused_in_one_line(foreign_log, tmp_path, capsys, case):
    log = foreign_log(case, SEED)
    assert main(["diagnose", str(log), "--json", str(tmp_path / "out.json")]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if ": error: " in line]
    assert len(err) == 1 and ": refused (" in err[0], err
    assert not (tmp_path / "out.json").exists()
