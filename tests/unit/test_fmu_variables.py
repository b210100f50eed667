"""The one variable table: CONTRACTS names, explicit value references, errors, units, docs."""

from __future__ import annotations

from pathlib import Path

import pytest

from fmu_build.describe import UnitError, base_units
from fmu_build.docs import docs_are_current
from fmu_build.spec import default_spec
from model import effects, parameters, system
from model.variables import SIGNALS, VariableTableError, build_table, default_table

ROOT = Path(__file__).resolve().parents[2]
TABLE_I = ("m", "m_p", "l", "d_0", "z_bf", "z_bp", "z_gf", "z_gp", "z_t", "B", "V_p", "V_f", "K_0T", "K_0M",
           "K_1T", "K_1M", "X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r", "X_udot", "Y_vdot", "Z_wdot", "K_pdot",
           "M_qdot", "N_rdot", "I_xxf", "I_yyf", "I_zzf", "I_xxp", "I_yyp", "I_zzp")
EULER = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")


@pytest.fixture(scope="module")
def table():
    return default_spec().table


def test_contract_names(table):
    names = {v.name: v for v in table.variables}
    for i in range(1, 5):
        assert names[f"omega[{i}]"].causality == "input" and names[f"omega[{i}]"].unit == "rad/s"
    for i in range(1, 7):
        assert names[f"tau_ext[{i}]"].causality == "input"
    assert names["beta"].causality == "input" and names["beta"].unit == "rad"
    for n in EULER:
        assert names[n].causality == "output" and names[n].type == "Real"
        assert names[f"{n}_start"].causality == "parameter"
    assert names["medium"].causality == "output" and names["medium"].type == "Integer"
    for n in TABLE_I + ("g", "z_delta", "z_hyst"):
        assert names[n].causality == "parameter" and names[n].variability == "tunable", n
    assert {"phi_start", "theta_start", "psi_start"} <= set(names)
    assert names["phi_start"].unit == "rad"


def test_value_references_are_explicit_and_unique(table):
    by_row = {p.name: p.vr for p in parameters.TABLE}
    for v in table.of_kind("param"):
        assert v.vr == by_row[v.name]  # the parameter table's VR, not a position
    keys = [(v.type, v.vr) for v in table.variables]
    assert len(keys) == len(set(keys))
    sig = {s.model_name: s.vr for s in SIGNALS}
    assert table["omega[1]"].vr == sig["omega1"] and table["x"].vr == sig["x"]


def test_states_map_to_outputs_or_locals(table):
    assert table.states == effects.PLANT_STATES  # the paper's 13, then the lags' 5
    assert table["x"].state == 0 and table["qw"].kind == "state" and table["qw"].causality == "local"
    fmu_names = system.STATES_QUAT + ("Omega[1]", "Omega[2]", "Omega[3]", "Omega[4]", "beta_a")
    for i, name in enumerate(fmu_names):
        assert table.derivative_variable(i).name == f"der({name})"
        assert table.state_variable(i).name == name
        assert table.state_variable(i).causality == ("output" if name in EULER else "local")
    assert table["Omega_start[1]"].kind == "start" and table["beta_a_start"].start == pytest.approx(1.5707963267948966)
    option = table["lags_start_at_inputs"]
    assert (option.kind, option.variability, option.start, option.min, option.max) == ("start", "fixed", 1.0, 0.0, 1.0)
    assert table["solver.rhs_variant"].type == "Integer" and table["solver.rhs_variant"].causality == "local"


def test_effect_parameters_are_tunable_with_units_and_descriptions(table):
    for row in parameters.TABLE:
        if not row.source.startswith("effect: "):
            continue
        v = table[row.name]
        assert (v.causality, v.variability, v.unit, v.description, v.start) == (
            "parameter", "tunable", row.unit, row.description, row.value), row.name


def test_default_table_is_the_fmus(table):
    # the docs and the sweep read default_table(): it is the standard FMU's table
    rows = [(v.name, v.vr, v.kind, v.index) for v in default_table()]
    assert rows == [(v.name, v.vr, v.kind, v.index) for v in table]


def test_missing_signal_row_names_it():
    with pytest.raises(VariableTableError, match="state 'omega_m9'.*SIGNALS"):
        build_table(states=system.STATES_QUAT + ("omega_m9",))


def test_duplicate_value_reference_is_rejected():
    rows = list(parameters.TABLE)
    rows.append(parameters.Param("dup", 1.0, "m", "a duplicate", "test", "any", rows[0].vr))
    with pytest.raises(VariableTableError, match=f"value reference {rows[0].vr}"):
        build_table(params=rows)


def test_unit_parser():
    assert base_units("kg.m2/s") == {"kg": 1, "m": 2, "s": -1}
    assert base_units("N.m.s2") == {"kg": 1, "m": 2}
    assert base_units("rad/s2") == {"rad": 1, "s": -2}
    assert base_units("1") == {} and base_units("1/s") == {"s": -1}
    with pytest.raises(UnitError, match="furlong"):
        base_units("furlong/s")


def test_docs_table_is_current():
    # regenerate with: alioth build-fmu --docs docs/fmu.md
    assert docs_are_current(ROOT / "docs" / "fmu.md")


def test_delayed_inputs_are_checked():
    from model.variables import DELAYED_INPUTS

    rows = {v.name: v.delay for v in default_table().of_kind("input")}
    assert [n for n, d in rows.items() if d] == ["omega[1]", "omega[2]", "omega[3]", "omega[4]", "beta"]
    assert set(DELAYED_INPUTS.values()) == {"delay_s"}
    with pytest.raises(VariableTableError, match="'omega9' is listed as a delayed input but is not an input"):
        build_table(delays={"omega9": "delay_s"})
    with pytest.raises(VariableTableError, match="delayed by 'm', which is not a parameter in s"):
        build_table(delays={"beta": "m"})
    with pytest.raises(VariableTableError, match="delayed by 'nope'"):
        build_table(delays={"beta": "nope"})
