"""The model spec: everything the FMU is built from, in one object.

A :class:`ModelSpec` holds the variable table and the model's CasADi Functions in the
normalised signatures the C wrapper expects. Every size (states, inputs, parameters, outputs,
event indicators, media) is taken from the Functions and checked against the table, so a model
with more states or parameters reaches the FMU through its table rows and its Functions, with
no change to the C code.

==================  ========================================  ==============================
Function            signature                                 what
==================  ========================================  ==============================
``rhs``             x(nx), u(nu), p(np), medium -> xdot(nx)   the right-hand side
``outputs``         x, u, p -> y(ny)                          continuous outputs
``indicators``      x, p -> ind(nz)                           event indicators
``next_medium``     medium, x, p -> medium                    the switching logic
``initial_state``   s(ns), p -> x0(nx)                        state from ``*_start``
==================  ========================================  ==============================
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from model import effects, functions, parameters, system
from model.frames import euler_to_quat
from model.variables import SIGNALS, VariableTable, build_table

__all__ = ["ModelSpec", "SpecError", "build_spec", "default_spec", "plant_spec", "euler_initial_state",
           "used_parameters"]


class SpecError(ValueError):
    """The Functions of a spec do not fit its variable table."""


@dataclass(frozen=True)
class ModelSpec:
    """A model ready to be turned into an FMU.

    Attributes
    ----------
    identifier : str
        FMI model identifier (the shared library's name).
    description : str
        One line for ``modelDescription.xml``.
    table : VariableTable
        The FMU's variables.
    rhs, outputs, indicators, next_medium, initial_state : casadi.Function
        See the module table.
    n_media : int
        Number of media codes ``0 .. n_media - 1``.
    """

    identifier: str
    description: str
    table: VariableTable
    rhs: ca.Function
    outputs: ca.Function
    indicators: ca.Function
    next_medium: ca.Function
    initial_state: ca.Function
    n_media: int = 3

    @property
    def sizes(self) -> dict[str, int]:
        """``nx, nu, np, ny, nz, ns`` from the Functions."""
        return {
            "nx": self.rhs.size1_in(0),
            "nu": self.rhs.size1_in(1),
            "np": self.rhs.size1_in(2),
            "ny": self.outputs.size1_out(0),
            "nz": self.indicators.size1_out(0),
            "ns": self.initial_state.size1_in(0),
        }

    def check(self) -> "ModelSpec":
        """Check that the Functions and the table agree; return self.

        Raises
        ------
        SpecError
            A size mismatch, or an output declared to be a state that is not that state.
        """
        n = self.sizes
        t = self.table
        expect = {
            "nx": len(t.states), "nu": len(t.inputs), "np": len(t.params), "ny": len(t.outputs),
            "ns": len(t.starts),
        }
        for key, value in expect.items():
            if n[key] != value:
                raise SpecError(f"{key}: the variable table has {value} but the Functions have {n[key]}")
        sigs = {
            "rhs": (self.rhs, [n["nx"], n["nu"], n["np"], 1], [n["nx"]]),
            "outputs": (self.outputs, [n["nx"], n["nu"], n["np"]], [n["ny"]]),
            "indicators": (self.indicators, [n["nx"], n["np"]], [n["nz"]]),
            "next_medium": (self.next_medium, [1, n["nx"], n["np"]], [1]),
            "initial_state": (self.initial_state, [n["ns"], n["np"]], [n["nx"]]),
        }
        for name, (f, ins, outs) in sigs.items():
            got_in = [f.size1_in(i) * f.size2_in(i) for i in range(f.n_in())]
            got_out = [f.size1_out(i) * f.size2_out(i) for i in range(f.n_out())]
            if got_in != ins or got_out != outs:
                raise SpecError(f"Function {name!r}: expected inputs {ins} -> {outs} but got {got_in} -> {got_out}")
        x = ca.SX.sym("x", n["nx"])
        u = ca.SX.sym("u", n["nu"])
        p = ca.SX.sym("p", n["np"])
        y = self.outputs(x, u, p)
        for v in t.of_kind("output"):
            if v.state is not None and not ca.is_equal(y[v.index], x[v.state]):
                raise SpecError(f"output {v.name!r} is declared to be state {v.state} but outputs() computes it otherwise")
        return self


def euler_initial_state(states, starts, n_params: int) -> ca.Function:
    """``(s, p) -> x0``: each state from its ``*_start``, the quaternion from the Euler angles.

    Parameters
    ----------
    states : sequence of str
        Model state names; ``qw qx qy qz`` are computed from ``phi theta psi``.
    starts : sequence of str
        Names of the start vector's elements.
    n_params : int
        Size of the parameter vector (an argument the base model does not use).

    Raises
    ------
    SpecError
        A state that is neither a quaternion part nor in ``starts``.
    """
    s = ca.SX.sym("s", len(starts))
    p = ca.SX.sym("p", n_params)
    at = {n: s[i] for i, n in enumerate(starts)}
    quat = None
    x0 = []
    for n in states:
        if n in ("qw", "qx", "qy", "qz"):
            if quat is None:
                try:
                    quat = euler_to_quat(at["phi"], at["theta"], at["psi"])
                except KeyError as exc:
                    raise SpecError(f"the quaternion states need a start parameter for {exc.args[0]!r}") from None
            x0.append(quat["wxyz".index(n[1])])
        elif n in at:
            x0.append(at[n])
        else:
            raise SpecError(f"state {n!r} has no start parameter; add {n!r} to the start names")
    return ca.Function("initial_state", [s, p], [ca.vertcat(*x0)], ["s", "p"], ["x0"])


def used_parameters(functions: list[ca.Function], n_params: int) -> list[int]:
    """Indices of the parameters that any of ``functions`` (each taking ``p`` as its input
    named ``p``) depends on, structurally."""
    used: set[int] = set()
    for f in functions:
        args = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
        k = f.name_in().index("p")
        for out in f.call(args):
            sp = ca.jacobian_sparsity(out, args[k])
            used.update(int(j) for j in set(sp.get_col()))
    return sorted(j for j in used if j < n_params)


def build_spec(identifier: str, description: str, *, rhs: ca.Function, outputs: ca.Function,
               indicators: ca.Function, next_medium: ca.Function, initial_state: ca.Function,
               states, inputs, output_names, starts, params=parameters.TABLE, signals=SIGNALS,
               n_media: int = 3) -> ModelSpec:
    """A spec from Functions in the normalised signatures, all taking the full parameter
    vector of ``params``.

    Only the parameters the Functions use become FMU parameters: the others are fixed at their
    table values (e.g. the unmodelled effects' parameters, whose defaults switch them off, in
    a model without the effects). Sizes come from the Functions; the table from the names.
    """
    funcs = [rhs, outputs, indicators, next_medium, initial_state]
    keep = used_parameters(funcs, len(params))
    p_small = ca.SX.sym("p", len(keep))
    at = {j: i for i, j in enumerate(keep)}
    p_full = ca.vertcat(*(p_small[at[j]] if j in at else ca.SX(row.value) for j, row in enumerate(params)))

    def narrow(f: ca.Function) -> ca.Function:
        args = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
        k = f.name_in().index("p")
        full = list(args)
        full[k] = p_full
        args[k] = p_small
        return ca.Function(f.name(), args, f.call(full), f.name_in(), f.name_out())

    table = build_table(states, inputs, output_names, starts, [params[j] for j in keep], signals)
    return ModelSpec(identifier, description, table, narrow(rhs), narrow(outputs), narrow(indicators),
                     narrow(next_medium), narrow(initial_state), n_media).check()


def _normalised(rhs: ca.Function, outputs: ca.Function, states) -> dict:
    """The model's Functions in the spec's signatures (full parameter vector)."""
    nx, nu, npar = rhs.size1_in(0), rhs.size1_in(1), rhs.size1_in(2)
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", nu)
    p = ca.SX.sym("p", npar)
    medium = ca.SX.sym("medium")
    z = x[list(states).index("z")]
    return {
        "rhs": rhs,
        "outputs": ca.Function("outputs", [x, u, p], [outputs(x)], ["x", "u", "p"], ["y"]),
        "indicators": ca.Function("indicators", [x, p], [functions.get("event_indicators")(x[0:13], p)],
                                  ["x", "p"], ["ind"]),
        "next_medium": ca.Function("next_medium", [medium, x, p], [functions.get("next_medium")(medium, z, p)],
                                   ["medium", "x", "p"], ["medium_next"]),
    }


def default_spec() -> ModelSpec:
    """The spec of the paper's model: quaternion states, its parameters, depth events."""
    states, starts = system.STATES_QUAT, system.STATES_EULER
    f = _normalised(functions.get("rhs"), functions.get("outputs"), states)
    return build_spec(
        "MirsAlioth",
        "Mirs-Alioth morphable aerial-aquatic quadrotor: hybrid model with depth-triggered media",
        initial_state=euler_initial_state(states, starts, len(parameters.TABLE)),
        states=states, inputs=system.INPUTS, output_names=system.OUTPUTS, starts=starts, **f,
    )


def plant_spec(identifier: str = "MirsAliothPlant") -> ModelSpec:
    """The spec of the truth plant (:mod:`model.effects`): the paper's model with the
    unmodelled effects, 18 states (motor speeds and tilt lag added), every effect parameter."""
    states = effects.PLANT_STATES
    starts = system.STATES_EULER + states[13:]
    f = _normalised(functions.get("plant_rhs"), functions.get("plant_outputs"), states)
    return build_spec(
        identifier,
        "Mirs-Alioth truth plant: the paper's model with the unmodelled effects of model.effects",
        initial_state=euler_initial_state(states, starts, len(parameters.TABLE)),
        states=states, inputs=system.INPUTS, output_names=system.OUTPUTS, starts=starts, **f,
    )
