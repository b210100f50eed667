"""The model spec: sizes from the Functions, parameters the Functions use, ModelStructure."""

from __future__ import annotations

import dataclasses

import casadi as ca
import pytest

from fmu_build.spec import SpecError, default_spec, plant_spec
from fmu_build.structure import dependencies


def test_sizes_come_from_the_functions():
    spec = default_spec()
    assert spec.sizes == {"nx": 13, "nu": 11, "np": len(spec.table.params), "ny": 12, "nz": 4, "ns": 12}


def test_only_used_parameters_become_fmu_parameters():
    paper, plant = default_spec(), plant_spec()
    # the effects' parameters do nothing in the paper's model, so the FMU does not offer them
    assert "X_uu" not in paper.table.params and "tau_m_air" not in paper.table.params
    assert {"X_uu", "tau_m_air", "h_sub"} <= set(plant.table.params)
    assert {"m", "g", "z_delta", "z_hyst"} <= set(paper.table.params)
    assert plant.sizes["nx"] == 18 and plant.table.states[13:] == ("Omega1", "Omega2", "Omega3", "Omega4", "beta_a")


def test_check_rejects_a_function_that_does_not_fit():
    spec = default_spec()
    x = ca.SX.sym("x", 13)
    p = ca.SX.sym("p", spec.sizes["np"])
    bad = ca.Function("indicators", [x, p], [ca.vertcat(x[2], x[2])], ["x", "p"], ["ind"])
    ok = dataclasses.replace(spec, indicators=bad)
    ok.check()  # two indicators instead of four is still a valid model
    wrong = ca.Function("outputs", [x, ca.SX.sym("u", 11), p], [x[0:11]], ["x", "u", "p"], ["y"])
    with pytest.raises(SpecError, match="ny"):
        dataclasses.replace(spec, outputs=wrong).check()


def test_dependencies_follow_the_equations():
    spec = default_spec()
    dep = dependencies(spec)
    # der(x) = R(q) [u v w]: quaternion and body velocities, no input
    assert set(dep.derivative_on_x[0]) == {3, 4, 5, 6, 7, 8, 9} and dep.derivative_on_u[0] == ()
    # der(w) depends on the motors and the tilt
    assert {0, 1, 2, 3, 4} <= set(dep.derivative_on_u[9])
    # outputs: x is the state x; phi depends on the quaternion only
    assert dep.output_on_x[0] == (0,) and set(dep.output_on_x[3]) == {3, 4, 5, 6}
    # the initial medium depends on z_start and the switching depths
    names = spec.table.params
    init = dep.initial["medium"][0]
    assert init["s"] == (2,) and {names[j] for j in init["p"]} == {"z_delta", "z_hyst"}
