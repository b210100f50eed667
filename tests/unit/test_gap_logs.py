"""Log reading and validation: every kind of malformed log gives an error naming the problem."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.gap.errors import (
    DegreesError,
    LogFormatError,
    MediumError,
    MissingColumnError,
    NonFiniteError,
    NonNumericError,
    SampleGapError,
    SampleRateError,
    ShortLogError,
    TimeOrderError,
)
from analysis.gap.log.csvlog import write_csv
from analysis.gap.log.flightlog import REQUIRED, FlightLog
from analysis.gap.log.read import read_log


def _log(n=3001, dt=0.01, seed=0, roll=0.1, roll_hz=0.5) -> pd.DataFrame:
    """A plausible log: a slow yaw turn with a roll oscillation, consistent kinematics."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    phi = roll * np.sin(roll_hz * t)
    p = roll * roll_hz * np.cos(roll_hz * t)
    r = np.full(n, 0.2)
    psi = (0.2 * t + math.pi) % (2 * math.pi) - math.pi
    frame = pd.DataFrame({c: np.zeros(n) for c in REQUIRED})
    frame["t"] = t
    frame["z"] = -1.0
    frame["phi"], frame["psi"] = phi, psi
    frame["p"] = p
    frame["q"] = np.sin(phi) * 0.0
    frame["r"] = r / np.cos(phi)  # psi_dot = (sin(phi) q + cos(phi) r) / cos(theta) = 0.2
    frame["omega1"] = frame["omega2"] = frame["omega3"] = frame["omega4"] = 1250 + rng.normal(0, 5, n)
    frame["beta"] = math.pi / 2
    return frame


def _write(tmp_path, frame, name="log.csv"):
    path = tmp_path / name
    frame.to_csv(path, index=False)
    return path


def test_valid_log_reads_and_keeps_extra_columns(tmp_path):
    frame = _log()
    frame["omega_meas1"] = 1240.0
    frame["note"] = "x"
    log = read_log(_write(tmp_path, frame))
    assert len(log) == len(frame)
    assert np.allclose(log.column("omega_meas1"), 1240.0)
    assert list(log.extra) == ["omega_meas1", "note"]
    out = tmp_path / "again.csv"
    write_csv(log, out)
    back = pd.read_csv(out)
    assert list(back.columns) == list(frame.columns)


def test_missing_column_is_named(tmp_path):
    with pytest.raises(MissingColumnError, match="missing column.*theta"):
        read_log(_write(tmp_path, _log().drop(columns=["theta"])))


@pytest.mark.parametrize("value,word", [(np.nan, "NaN"), (np.inf, "infinite")])
def test_non_finite_value_names_row_and_column(tmp_path, value, word):
    frame = _log()
    frame.loc[123, "q"] = value
    with pytest.raises(NonFiniteError, match=rf"data row 124 .*column 'q'.*{word}"):
        read_log(_write(tmp_path, frame))


def test_non_numeric_cell_is_named(tmp_path):
    frame = _log().astype({"w": object})
    frame.loc[7, "w"] = "fast"
    with pytest.raises(NonNumericError, match=r"data row 8 .*column 'w'.*'fast'"):
        read_log(_write(tmp_path, frame))


@pytest.mark.parametrize("delta", [0.0, -0.005])
def test_time_not_strictly_increasing_names_the_row(tmp_path, delta):
    frame = _log()
    frame.loc[500, "t"] = frame.loc[499, "t"] + delta
    with pytest.raises(TimeOrderError, match=r"does not increase strictly at data row 501"):
        read_log(_write(tmp_path, frame))


def test_a_gap_splits_the_log_into_pieces(tmp_path):
    """A gap longer than ``max_gap`` is a break: the log is kept, its pieces in ``meta``."""
    frame = _log()
    frame.loc[1500:, "t"] += 0.5
    log = read_log(_write(tmp_path, frame))
    assert log.meta["max_gap"] == 0.1
    assert log.meta["pieces"] == [(0.0, pytest.approx(14.99)), (pytest.approx(15.5), pytest.approx(30.5))]


def test_a_log_with_no_usable_piece_is_named_with_its_threshold(tmp_path):
    frame = _log()
    frame.loc[np.arange(0, len(frame), 400), "t"] += 0.0  # keep the rows, open a gap every 4 s
    frame["t"] = frame["t"] + 0.3 * (np.arange(len(frame)) // 400)
    with pytest.raises(SampleGapError, match=r"no piece of the log between its gaps longer than 0.1 s lasts 5 s "
                                             r"\(the first gap, of 0.31 s, between data row 400"):
        read_log(_write(tmp_path, frame))


def test_too_short_log(tmp_path):
    with pytest.raises(ShortLogError, match="too short"):
        read_log(_write(tmp_path, _log(n=1000)))


def test_too_sparse_samples(tmp_path):
    with pytest.raises(SampleRateError, match="20 Hz"):
        read_log(_write(tmp_path, _log(n=500, dt=0.08)))


def test_angles_out_of_range_look_like_degrees(tmp_path):
    frame = _log()
    frame["theta"] = 5.0  # degrees
    with pytest.raises(DegreesError, match=r"'theta'.*look like degrees"):
        read_log(_write(tmp_path, frame))


def test_a_roll_just_past_pi_from_noise_is_not_degrees(tmp_path):
    # an estimator's noise added after the wrap leaves phi 1.3 mrad past -pi (a foreign log
    # refused for it before ANGLE_SLACK); degrees are far outside
    from analysis.gap.log.validate import ANGLE_SLACK

    frame = _log()
    frame.loc[frame.index[len(frame) // 2], "phi"] = -math.pi - 0.0013
    assert len(read_log(_write(tmp_path, frame)).t) == len(frame)
    assert 0.0013 < ANGLE_SLACK <= 0.02


def test_yaw_in_degrees_caught_by_the_kinematics(tmp_path):
    frame = _log()
    frame["psi"] = np.degrees(frame["psi"])  # within +-180: no range to check, 57 x too fast
    with pytest.raises(DegreesError, match=r"'psi'.*look like degrees"):
        read_log(_write(tmp_path, frame))


def test_roll_in_degrees_within_range_caught_by_the_kinematics(tmp_path):
    frame = _log(roll=0.04, roll_hz=2.0)  # +-2.3 degrees: inside +-pi, so only the rates tell
    frame["phi"] = np.degrees(frame["phi"])
    assert frame["phi"].abs().max() < math.pi
    with pytest.raises(DegreesError, match=r"'phi'.*look like degrees"):
        read_log(_write(tmp_path, frame))


def test_rates_in_degrees_per_second(tmp_path):
    frame = _log()
    frame["r"] = np.degrees(frame["r"])
    with pytest.raises(DegreesError, match="deg/s"):
        read_log(_write(tmp_path, frame))


def test_tilt_in_degrees(tmp_path):
    frame = _log()
    frame["beta"] = 90.0
    with pytest.raises(DegreesError, match="'beta'"):
        read_log(_write(tmp_path, frame))


def test_medium_column_with_bad_code(tmp_path):
    frame = _log()
    frame["medium"] = 0
    frame.loc[10, "medium"] = 5
    with pytest.raises(MediumError, match=r"data row 11 .*medium cannot be derived"):
        read_log(_write(tmp_path, frame))


def test_medium_column_with_bad_name(tmp_path):
    frame = _log()
    frame["medium"] = "air"
    frame.loc[3, "medium"] = "mud"
    with pytest.raises(MediumError, match=r"data row 4 .*'mud' is not a medium"):
        read_log(_write(tmp_path, frame))


def test_medium_column_contradicting_the_depth(tmp_path):
    frame = _log()
    frame["medium"] = "water"  # the vehicle is at z = -1 m, in air
    with pytest.raises(MediumError, match=r"says water at depth z = -1 m"):
        read_log(_write(tmp_path, frame))


def test_not_a_log_at_all(tmp_path):
    path = tmp_path / "junk.csv"
    path.write_bytes(b"\x00\x01\x02 not a csv \xff\xfe")
    with pytest.raises((LogFormatError, MissingColumnError)):
        read_log(path)


def test_missing_file():
    from analysis.gap.errors import LogNotFoundError

    with pytest.raises(LogNotFoundError, match="does not exist"):
        read_log("/nonexistent/flight.csv")


def test_ulog_round_trip_and_missing_topic(tmp_path):
    from analysis.gap.log.csvlog import from_frame
    from analysis.gap.log.ulog import write_ulog

    log = from_frame(_log(), "test")
    path = tmp_path / "log.ulg"
    write_ulog(log, path)
    back = read_log(path)
    assert np.allclose(back.t, log.t, atol=1e-6)
    assert np.allclose(back.y, log.y, atol=1e-5)
    assert np.allclose(back.cmd, log.cmd, atol=1e-3)
    # a ULog without the servo topic (renamed in the file): the error names the topic
    data = path.read_bytes().replace(b"actuator_servos", b"actuator_xxxxxx")
    (tmp_path / "bad.ulg").write_bytes(data)
    with pytest.raises(MissingColumnError, match="actuator_servos"):
        read_log(tmp_path / "bad.ulg")


def test_flight_log_column_access():
    log = FlightLog(np.arange(3.0), np.zeros((3, 12)), np.zeros((3, 5)), {"medium": np.zeros(3)})
    assert log.has("medium", "beta") and not log.has("omega_meas1")
    with pytest.raises(MissingColumnError, match="omega_meas1"):
        log.column("omega_meas1")
