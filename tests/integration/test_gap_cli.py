"""``alioth diagnose`` on malformed logs: exit code 2 and one line naming the problem; and the
report."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from analysis.cli import main
from analysis.gap.log.csvlog import write_csv
from analysis.gap.log.synth import synth


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    root = tmp_path_factory.mktemp("gap_cli")
    log = root / "base.csv"
    write_csv(synth(("partial_submersion",), seed=5).log, log)
    return root, pd.read_csv(log)


def _bad(root, frame, name):
    path = root / name
    frame.to_csv(path, index=False)
    return path


CASES = {
    "missing_column": (lambda f: f.drop(columns=["omega3"]), "missing column(s) omega3"),
    "nan": (lambda f: f.assign(p=f["p"].where(f.index != 42)), "data row 43 (line 44), column 'p': value is NaN"),
    "time_order": (lambda f: f.assign(t=f["t"].where(f.index != 900, f["t"][899])), "does not increase strictly at data row 901"),
    "degrees": (lambda f: f.assign(phi=np.degrees(f["phi"]), theta=np.degrees(f["theta"]), psi=np.degrees(f["psi"])),
                "look like degrees"),
    "gap": (lambda f: f.drop(index=[i for i in f.index if 0 < i % 300 <= 31]),
            "no piece of the log between its gaps longer than 0.1 s lasts 5 s"),
    "short": (lambda f: f.iloc[:1000], "too short"),
    "medium": (lambda f: f.assign(medium=np.where(f["z"] < 0, "water", "air")), "the medium cannot be derived"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_malformed_log_gives_an_error_naming_it(base, capsys, case):
    root, frame = base
    change, message = CASES[case]
    path = _bad(root, change(frame.copy()), f"{case}.csv")
    code = main(["diagnose", str(path), "--json", str(root / f"{case}.json")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("alioth diagnose: error:")
    assert message in err, err


def test_missing_file_and_garbage(base, capsys, tmp_path):
    assert main(["diagnose", str(tmp_path / "nope.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
    junk = tmp_path / "junk.csv"
    junk.write_text("a,b\n1,2\n")
    assert main(["diagnose", str(junk)]) == 2
    assert "missing column(s) t, x, y, z" in capsys.readouterr().err


def test_diagnose_writes_json_and_a_self_contained_report(base, tmp_path):
    root, frame = base
    out, rep = tmp_path / "d.json", tmp_path / "d.html"
    assert main(["diagnose", str(root / "base.csv"), "--json", str(out), "--report", str(rep)]) == 0
    j = json.loads(out.read_text())
    for key in ("verdict", "where", "cause", "causes", "candidates", "gap"):
        assert key in j
    assert set(j["gap"]) >= {"before", "after", "shrink"}
    assert all(set(c) >= {"name", "held_out_explained", "params"} for c in j["candidates"])
    assert all(set(w) == {"dof", "medium", "share"} for w in j["where"])
    assert j["cause"] == "partial_submersion"
    html = rep.read_text()
    assert html.count("data:image/png;base64,") >= 4
    assert "http://" not in html and "https://" not in html  # self-contained
