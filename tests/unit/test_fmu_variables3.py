"""The FMI 3.0 view of the variable table: arrays from the scalars the table marks, the
independent variable, the event indicators, and the errors of arrays that cannot be one."""

from __future__ import annotations

import dataclasses

import pytest

from model.variables import SIGNALS, VariableTableError, build_table, default_table
from model.variables3 import ARRAYS, INDICATOR_VR0, fmi3_variables


@pytest.fixture(scope="module")
def rows():
    return {v.name: v for v in fmi3_variables(default_table(), 4)}


def test_arrays_gather_the_fmi2_scalars(rows):
    table = default_table()
    omega, tau = rows["omega"], rows["tau_ext"]
    assert omega.shape == (4,) and omega.vr == table["omega[1]"].vr and omega.unit == "rad/s"
    assert omega.start == tuple(table[f"omega[{i}]"].start for i in range(1, 5))
    assert omega.index == table["omega[1]"].index and omega.causality == "input"
    assert tau.shape == (6,) and tau.vr == table["tau_ext[1]"].vr and tau.unit == ""  # N and N.m: no common unit
    assert not any(name.startswith(("omega[", "tau_ext[")) for name in rows)


def test_every_other_row_is_the_fmi2_row(rows):
    for v in default_table().variables:
        if v.array is None:
            assert rows[v.name] == v


def test_time_and_event_indicators(rows):
    assert rows["time"].vr == 0 and rows["time"].causality == "independent" and rows["time"].start is None
    for k in range(4):
        v = rows[f"event_indicator[{k + 1}]"]
        assert (v.vr, v.kind, v.index, v.causality) == (INDICATOR_VR0 + k, "indicator", k, "local")
    assert list(rows)[0] == "time"


def test_an_array_of_mixed_units_must_say_so(monkeypatch):
    monkeypatch.setitem(ARRAYS, "tau_ext", dataclasses.replace(ARRAYS["tau_ext"], unit=None))
    with pytest.raises(VariableTableError, match='has unit .N.m.*declare the array with unit=""'):
        fmi3_variables(default_table(), 4)


def test_elements_must_be_contiguous_and_declared():
    beta_too = [dataclasses.replace(s, array="omega") if s.model_name == "beta" else s for s in SIGNALS]
    with pytest.raises(VariableTableError, match="element 5 is 'beta'"):
        fmi3_variables(build_table(signals=beta_too), 4)
    unknown = [dataclasses.replace(s, array="thrust") if s.model_name == "beta" else s for s in SIGNALS]
    with pytest.raises(VariableTableError, match="array 'thrust'.*does not declare"):
        fmi3_variables(build_table(signals=unknown), 4)


def test_a_delayed_array_says_so_and_its_elements_must_agree():
    table = default_table()
    omega = next(v for v in fmi3_variables(table, 4) if v.name == "omega")
    assert omega.delay == "delay_s" and "later" in omega.description
    rows = tuple(dataclasses.replace(v, delay=None) if v.name == "omega[2]" else v for v in table.variables)
    with pytest.raises(VariableTableError, match="differs from 'omega\\[1\\]'.*delay"):
        fmi3_variables(dataclasses.replace(table, variables=rows), 4)
