"""``alioth inspect`` as CONTRACTS fixes it."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from analysis.cli import main
from model import functions
from model.parameters import Parameters

KEYS = {"beta", "dz", "z_b", "z_g", "z_delta", "inertia", "M_rb", "M_add", "D", "B_air", "B_water"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_inspect_json_keys_and_values(capsys):
    code, out, _ = run(capsys, "inspect", "--beta", "0.3", "--json")
    assert code == 0
    d = json.loads(out)
    assert set(d) == KEYS
    p = Parameters()
    assert d["dz"] == pytest.approx(d["z_b"] - d["z_g"], rel=1e-14)
    assert np.shape(d["M_rb"]) == (6, 6) and np.shape(d["B_water"]) == (6, 4)
    M = np.array(functions.get("mass_matrix")(0.3, p.vector(), 2))
    assert np.allclose(np.array(d["M_rb"]) + np.array(d["M_add"]), M, atol=1e-15)
    assert np.allclose(np.diag(d["D"]), [p[n] for n in ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r")])
    assert np.array(d["B_water"])[2, 0] == pytest.approx(-math.sin(0.3) * p["K_1T"], rel=1e-14)
    assert d["M_rb"][0][4] == pytest.approx(p["m"] * d["dz"], rel=1e-14)


def test_inspect_writes_a_file_and_takes_overrides(tmp_path, capsys):
    target = tmp_path / "i.json"
    code, _, _ = run(capsys, "inspect", "--beta", "-1.5707963267948966", "--json", str(target), "--param", "m=0.8")
    assert code == 0
    d = json.loads(target.read_text())
    assert d["M_rb"][0][0] == 0.8


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--beta", "2"], "beta must be a finite angle in [-pi/2, pi/2] rad but was 2.0"),
        (["--beta", "nan"], "beta must be a finite angle"),
        (["--beta", "0", "--param", "mass=1"], "unknown parameter(s) 'mass'"),
        (["--beta", "0", "--param", "m=-1"], "parameter 'm': expected > 0 but got -1.0"),
        (["--beta", "0", "--param", "m"], "--param expects NAME=VALUE but got 'm'"),
    ],
)
def test_inspect_bad_input_is_one_clear_line(argv, message, capsys):
    code, out, err = run(capsys, "inspect", *argv, "--json")
    assert code == 2 and out == ""
    assert message in err and "Traceback" not in err


def test_alioth_is_installed_as_a_command():
    r = subprocess.run([sys.executable, "-m", "analysis.cli", "inspect", "--beta", "0", "--json"],
                       capture_output=True, text=True, check=True)
    assert json.loads(r.stdout)["beta"] == 0.0
