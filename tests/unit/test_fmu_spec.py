"""The model spec: sizes from the Functions, parameters the Functions use, variants and their
selector, the initial state, ModelStructure."""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from fmu_build.codegen import active_states
from fmu_build.spec import SpecError, default_spec, paper_spec, plant_spec
from fmu_build.structure import dependencies
from model import parameters
from model.effects import EFFECT_PARAMS, EFFECTS, TRUTH

LAGS = ("Omega1", "Omega2", "Omega3", "Omega4", "beta_a")


def test_sizes_come_from_the_functions():
    spec = default_spec()
    # the plant's 18 states; the 12 Euler-form starts, the lags' 5 and their start option
    assert spec.sizes == {"nx": 18, "nu": 11, "np": len(spec.table.params), "ny": 12, "nz": 4, "ns": 18}
    assert spec.table.states[13:] == LAGS and spec.table.starts[-1] == "lags_start_at_inputs"
    assert paper_spec().sizes == {"nx": 13, "nu": 11, "np": 39, "ny": 12, "nz": 4, "ns": 12}


def test_only_used_parameters_become_fmu_parameters():
    paper, plant, standard = paper_spec(), plant_spec(), default_spec()
    # the effects' parameters do nothing in the paper's model, so its FMU does not offer them
    assert "X_uu" not in paper.table.params and "tau_m_air" not in paper.table.params
    assert {"m", "g", "z_delta", "z_hyst"} <= set(paper.table.params)
    # the standard FMU offers every parameter of the table: Table I and all the effects'
    assert standard.table.params == parameters.NAMES == plant.table.params
    assert plant.sizes["nx"] == 18 and plant.table.states[13:] == LAGS


def test_variants_and_the_selector():
    spec = default_spec()
    fast, full = spec.variants
    rng = np.random.default_rng(3)
    x, u = rng.normal(size=18), np.r_[rng.uniform(0, 900, 4), rng.normal(size=7)]
    p_on = np.array([v.start for v in spec.table.of_kind("param")])
    for k, v in TRUTH["motor_lag"].items():
        p_on[spec.table.params.index(k)] = v
    assert np.array_equal(np.asarray(full(x, u, p_on, 2)), np.asarray(spec.rhs(x, u, p_on, 2)))  # the plant
    # the fast variant is the paper's model: 13 active states, the lags frozen (zero derivative)
    assert active_states(fast) == 13 and active_states(full) == 18
    p0 = np.array([v.start for v in spec.table.of_kind("param")])
    assert float(spec.select(p0)) == 0.0
    names = spec.table.params
    for effect in EFFECTS:
        p = p0.copy()
        for k, v in TRUTH[effect].items():
            p[names.index(k)] = v
        # any effect on selects the plant; a parameter error alone keeps the paper's model, and
        # a command delay acts on the inputs, not in the rhs
        assert float(spec.select(p)) == (0.0 if effect in ("parameter_error", "command_delay") else 1.0), effect
        # each effect parameter alone selects it (the paper's own, e.g. the switching depths
        # of surface_switching, keep the paper's model)
        own = [n for n in EFFECT_PARAMS.get(effect, ()) if parameters.param(n).source.startswith("effect:")]
        for name in own if effect != "command_delay" else ():
            one = p0.copy()
            one[names.index(name)] = p0[names.index(name)] + 0.01
            assert float(spec.select(one)) == 1.0, name
    assert len(plant_spec().variants) == 1 and float(plant_spec().select(p0)) == 0.0  # no variants


def _symbols(spec):
    n = spec.sizes
    return ca.SX.sym("x", n["nx"]), ca.SX.sym("u", n["nu"]), ca.SX.sym("p", n["np"]), ca.SX.sym("m")


def test_check_rejects_a_variant_that_is_not_the_model():
    spec = default_spec()
    fast, full = spec.variants
    x, u, p, m = _symbols(spec)
    off = ca.Function("paper_rhs", [x, u, p, m], [fast(x, u, p, m) * 1.001], ["x", "u", "p", "medium"], ["xdot"])
    with pytest.raises(SpecError, match="differs from rhs"):
        dataclasses.replace(spec, rhs_variants=(off, full)).check()


def test_lag_states_start_at_the_inputs_unless_told_otherwise():
    spec = default_spec()
    n = spec.sizes
    s = np.array([v.start for v in spec.table.of_kind("start")])
    p = np.array([v.start for v in spec.table.of_kind("param")])
    u = np.r_[800.0, 810.0, 820.0, 830.0, 1.2, np.zeros(6)]
    x0 = np.asarray(spec.initial_state(s, p, u)).ravel()
    assert list(x0[13:]) == [800.0, 810.0, 820.0, 830.0, 1.2]
    s[spec.table.starts.index("lags_start_at_inputs")] = 0.0
    x0 = np.asarray(spec.initial_state(s, p, u)).ravel()
    assert list(x0[13:]) == [0.0, 0.0, 0.0, 0.0, math.pi / 2]  # Omega_start[i], beta_a_start
    assert n["nx"] == len(x0)


def test_check_rejects_a_function_that_does_not_fit():
    spec = default_spec()
    x = ca.SX.sym("x", spec.sizes["nx"])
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
    # a motor's speed: its own lag state and command, and how wet its propeller is (its own
    # hub depth: z and the attitude, with surface_switching); its initial value: the command,
    # its start and the start option
    assert set(dep.derivative_on_x[13]) == {2, 3, 4, 5, 6, 13} and 0 in dep.derivative_on_u[13]
    om = dep.initial["x"][13]
    assert om["u"] == (0,) and om["s"] == (12, spec.table.starts.index("lags_start_at_inputs"))


def test_the_commands_are_delayed_by_delay_s():
    spec = default_spec()
    delayed = [v.name for v in spec.table.of_kind("input") if v.delay == "delay_s"]
    assert delayed == ["omega[1]", "omega[2]", "omega[3]", "omega[4]", "beta"]  # not tau_ext
    assert spec.delayed_inputs == (0, 1, 2, 3, 4) and plant_spec().delayed_inputs == (0, 1, 2, 3, 4)
    assert "later" in spec.table["beta"].description and "later" not in spec.table["tau_ext[1]"].description
    p = np.array([v.start for v in spec.table.of_kind("param")])
    assert float(spec.delay(p)) == 0.0  # off by default
    p[spec.table.params.index("delay_s")] = 0.04
    assert float(spec.delay(p)) == 0.04 and float(spec.select(p)) == 0.0  # the rhs does not see it
    assert paper_spec().delayed_inputs == () and "delay_s" not in paper_spec().table.params
    assert float(paper_spec().delay(np.zeros(39))) == 0.0


def test_check_rejects_a_delay_that_does_not_fit():
    spec = default_spec()
    x, u, p, _ = _symbols(spec)
    with pytest.raises(SpecError, match="no input_delay Function"):
        dataclasses.replace(spec, input_delay=None).check()
    paper = paper_spec()
    q = ca.SX.sym("p", paper.sizes["np"])
    with pytest.raises(SpecError, match="delays no input"):
        dataclasses.replace(paper, input_delay=ca.Function("input_delay", [q], [q[0]], ["p"], ["delay"])).check()
    m = spec.table.params.index("m")
    by_mass = ca.Function("input_delay", [p], [p[m] * 0.01], ["p"], ["delay"])
    with pytest.raises(SpecError, match=r"depends on \['m'\], which the table does not name"):
        dataclasses.replace(spec, input_delay=by_mass).check()
    # an output fed through from a delayed input would not be delayed: refused (an output 'r'
    # that is not the state r, so that the feedthrough may be checked)
    rows = tuple(dataclasses.replace(v, state=None) if v.name == "r" else v for v in spec.table.variables)
    spec = dataclasses.replace(spec, table=dataclasses.replace(spec.table, variables=rows))
    y = spec.outputs(x, u, p)
    feed = ca.Function("outputs", [x, u, p], [ca.vertcat(y[0:11], y[11] + 1e-3 * u[4])], ["x", "u", "p"], ["y"])
    with pytest.raises(SpecError, match="output 'r' depends on a delayed input"):
        dataclasses.replace(spec, outputs=feed).check()
    tau = ca.Function("outputs", [x, u, p], [ca.vertcat(y[0:11], y[11] + 1e-3 * u[5])], ["x", "u", "p"], ["y"])
    dataclasses.replace(spec, outputs=tau).check()  # tau_ext is not delayed: a feedthrough of it is fine


def test_build_spec_rejects_two_delays():
    from fmu_build.spec import build_spec

    args = dict(rhs=paper_spec().rhs, outputs=paper_spec().outputs, indicators=paper_spec().indicators,
                next_medium=paper_spec().next_medium, initial_state=paper_spec().initial_state)
    with pytest.raises(SpecError, match=r"delayed by \['delay_s', 'tau_servo'\]: the FMU delays all"):
        build_spec("Two", "two delays", **_full(args), states=paper_spec().table.states,
                   inputs=paper_spec().table.inputs, output_names=paper_spec().table.outputs,
                   starts=paper_spec().table.starts, delayed_inputs={"omega1": "delay_s", "beta": "tau_servo"})


def _full(args):
    """The paper spec's Functions widened back to the full parameter table (build_spec's input)."""
    keep = [parameters.NAMES.index(n) for n in paper_spec().table.params]
    p = ca.SX.sym("p", len(parameters.TABLE))
    out = {}
    for name, f in args.items():
        ins = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
        k = f.name_in().index("p")
        call = list(ins)
        call[k] = p[keep]
        ins[k] = p
        out[name] = ca.Function(f.name(), ins, f.call(call), f.name_in(), f.name_out())
    return out
