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

#: case -> why the diagnosis misses it today (measured at SEED; docs/diagnosis.md, section 8)
MISSES: dict[str, str] = {}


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
    assert len(err) == 1 and ": refused (" in err[0], err
    assert not (tmp_path / "out.json").exists()
