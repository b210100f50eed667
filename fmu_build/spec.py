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
``initial_state``   s(ns), p, u -> x0(nx)                     state from ``*_start`` (and the
                                                              inputs at initialisation)
``variants[j]``     as ``rhs``                                cheaper forms of ``rhs``, each
                                                              equal to it where selected
``selector``        p -> j                                    which variant the parameters
                                                              call for
``input_delay``     p -> delay                                by how much co-simulation
                                                              delays the delayed inputs (s)
==================  ========================================  ==============================

Variants: the FMU integrates (and differentiates) ``variants[selector(p)]``, re-selected
whenever a parameter changes. The standard FMU (:func:`default_spec`) has two: the paper's
model embedded in the plant's 18 states (its 13 derivatives and 5 zeros), chosen while every
unmodelled effect is off, and the full truth plant of :mod:`model.effects`. The C code knows
only "variant j": no effect names.

Input delay: a pure delay is not a term of the right-hand side, so it is not in ``rhs``. The
table's delayed inputs (rows with :attr:`~model.variables.Variable.delay`, from the
``delayed_inputs`` of :func:`build_spec`) reach the plant ``input_delay(p)`` seconds after they
are set: the co-simulation wrapper keeps a history of them (``docs/fmu.md``, "The command
delay"). The standard FMU delays the commands (motor speeds, tilt) by ``delay_s``
(``command_delay``). The C code knows only "these inputs, by this delay".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from model import effects, functions, parameters, system
from model.frames import euler_to_quat
from model.variables import (DEFAULT_STARTS, DELAYED_INPUTS, LAG_INPUTS, SIGNALS, START_OPTIONS, StartOption,
                             VariableTable, build_table)

__all__ = ["ModelSpec", "SpecError", "build_spec", "default_spec", "paper_spec", "plant_spec",
           "euler_initial_state", "used_parameters", "default_selector"]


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
    rhs_variants : tuple of casadi.Function
        Right-hand sides in the signature of ``rhs``, each equal to ``rhs`` wherever the
        selector picks it (empty: ``rhs`` alone). See :attr:`variants`.
    selector : casadi.Function or None
        ``p -> j``, the index of the variant to integrate (None: always 0).
    input_delay : casadi.Function or None
        ``p -> delay`` (s), by which co-simulation delays the table's delayed inputs (None:
        no input is delayed). See :attr:`delayed_inputs`.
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
    rhs_variants: tuple = ()
    selector: ca.Function | None = None
    input_delay: ca.Function | None = None

    @property
    def variants(self) -> tuple:
        """The right-hand sides the FMU chooses from (``(rhs,)`` without variants)."""
        return tuple(self.rhs_variants) or (self.rhs,)

    @property
    def select(self) -> ca.Function:
        """``p -> j`` (a constant 0 without a selector)."""
        if self.selector is not None:
            return self.selector
        p = ca.SX.sym("p", self.rhs.size1_in(2))
        return ca.Function("selector", [p], [ca.SX(0)], ["p"], ["variant"])

    @property
    def delay(self) -> ca.Function:
        """``p -> delay`` (a constant 0 without an input delay)."""
        if self.input_delay is not None:
            return self.input_delay
        p = ca.SX.sym("p", self.rhs.size1_in(2))
        return ca.Function("input_delay", [p], [ca.SX(0)], ["p"], ["delay"])

    @property
    def delayed_inputs(self) -> tuple[int, ...]:
        """Indices in ``u`` of the inputs co-simulation delays (the table's rows with a delay)."""
        return tuple(v.index for v in self.table.of_kind("input") if v.delay is not None)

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

    def symbols(self) -> dict[str, ca.SX]:
        """Fresh SX symbols sized for the spec: ``x, u, p, s`` (start vector), ``medium``."""
        n = self.sizes
        return {"x": ca.SX.sym("x", n["nx"]), "u": ca.SX.sym("u", n["nu"]), "p": ca.SX.sym("p", n["np"]),
                "s": ca.SX.sym("s", n["ns"]), "medium": ca.SX.sym("medium")}

    def check(self) -> "ModelSpec":
        """Check that the Functions and the table agree; return self.

        Raises
        ------
        SpecError
            A size mismatch, an output declared to be a state that is not that state, or a
            variant selected at the default parameters that differs from ``rhs`` there.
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
            "initial_state": (self.initial_state, [n["ns"], n["np"], n["nu"]], [n["nx"]]),
            "selector": (self.select, [n["np"]], [1]),
            "input_delay": (self.delay, [n["np"]], [1]),
        }
        for j, f in enumerate(self.variants):
            sigs[f"variants[{j}]"] = (f, [n["nx"], n["nu"], n["np"], 1], [n["nx"]])
        for name, (f, ins, outs) in sigs.items():
            got_in = [f.size1_in(i) * f.size2_in(i) for i in range(f.n_in())]
            got_out = [f.size1_out(i) * f.size2_out(i) for i in range(f.n_out())]
            if got_in != ins or got_out != outs:
                raise SpecError(f"Function {name!r}: expected inputs {ins} -> {outs} but got {got_in} -> {got_out}")
        sym = self.symbols()
        x = sym["x"]
        y = self.outputs(x, sym["u"], sym["p"])
        for v in t.of_kind("output"):
            if v.state is not None and not ca.is_equal(y[v.index], x[v.state]):
                raise SpecError(f"output {v.name!r} is declared to be state {v.state} but outputs() computes it otherwise")
        self._check_delay(y, sym["u"], sym["p"])
        self._check_variants()
        return self

    def _check_delay(self, y: ca.SX, u: ca.SX, p: ca.SX) -> None:
        """Delayed inputs and ``input_delay`` go together; the delay depends only on the
        parameters the table names; no output depends on a delayed input (the wrapper
        evaluates the outputs with the inputs as set, so a direct feedthrough would not be
        delayed)."""
        delayed = self.delayed_inputs
        if bool(delayed) != (self.input_delay is not None):
            raise SpecError("the table delays inputs but the spec has no input_delay Function" if delayed else
                            "the spec has an input_delay Function but the table delays no input")
        if not delayed:
            return
        named = {v.delay for v in self.table.of_kind("input") if v.delay is not None}
        uses = {self.table.params[j] for j in used_parameters([self.input_delay], self.sizes["np"])}
        if not uses <= named:
            raise SpecError(f"input_delay depends on {sorted(uses - named)}, which the table does not name as the "
                            f"delay of its inputs ({sorted(named)})")
        feed = ca.jacobian_sparsity(y, u[list(delayed)])
        if feed.nnz():
            out = self.table.of_kind("output")[int(feed.get_triplet()[0][0])].name
            raise SpecError(f"output {out!r} depends on a delayed input: the FMU would not delay that feedthrough")

    def _check_variants(self, n_points: int = 4, seed: int = 0) -> None:
        """At the default parameters, perturbed in the parameters the selected variant uses
        (random states and inputs, every medium), the selected variant equals ``rhs``."""
        if not self.rhs_variants:
            return
        n = self.sizes
        rng = np.random.default_rng(seed)
        p0 = np.array([v.start for v in self.table.of_kind("param")], dtype=float)
        k = int(round(float(self.select(p0))))
        if not 0 <= k < len(self.variants):
            raise SpecError(f"the selector picks variant {k} at the default parameters; "
                            f"expected 0 .. {len(self.variants) - 1}")
        f = self.variants[k]
        keep = used_parameters([f], n["np"])
        for _ in range(n_points):
            p = p0.copy()
            p[keep] *= rng.uniform(0.9, 1.1, len(keep))
            if int(round(float(self.select(p)))) != k:
                raise SpecError(f"the selector leaves variant {k} when parameters that variant uses change "
                                "(by 10 % about the defaults): it must depend on the others only")
            x = rng.normal(size=n["nx"])
            u = np.concatenate([rng.uniform(0, 1500, min(4, n["nu"])), rng.normal(size=max(0, n["nu"] - 4))])
            for medium in range(self.n_media):
                a = np.asarray(f(x, u, p, medium), dtype=float).ravel()
                b = np.asarray(self.rhs(x, u, p, medium), dtype=float).ravel()
                if not np.allclose(a, b, rtol=1e-12, atol=1e-12 * max(1.0, float(np.max(np.abs(b))))):
                    raise SpecError(f"variant {k}, selected at the default parameters, differs from rhs in "
                                    f"medium {medium}")


def euler_initial_state(states, starts, n_params: int, inputs: Sequence[str] = system.INPUTS,
                        follow: Mapping[str, str] | None = None, weight: str | None = None) -> ca.Function:
    """``(s, p, u) -> x0``: each state from its ``*_start``, the quaternion from the Euler angles.

    Parameters
    ----------
    states : sequence of str
        Model state names; ``qw qx qy qz`` are computed from ``phi theta psi``.
    starts : sequence of str
        Names of the start vector's elements.
    n_params : int
        Size of the parameter vector (an argument the base model does not use).
    inputs : sequence of str
        Names of the input vector's elements.
    follow : mapping, optional
        States that start at an input (``{"Omega1": "omega1"}``): ``x0 = w u + (1 - w) s``
        with ``w`` the start element named ``weight``.
    weight : str, optional
        The start element weighting ``follow`` (1: at the inputs, 0: at the start values).

    Raises
    ------
    SpecError
        A state that is neither a quaternion part nor in ``starts``, an unknown input or weight.
    """
    s = ca.SX.sym("s", len(starts))
    p = ca.SX.sym("p", n_params)
    u = ca.SX.sym("u", len(inputs))
    at = {n: s[i] for i, n in enumerate(starts)}
    follow = dict(follow or {})
    if follow and weight not in at:
        raise SpecError(f"states {sorted(follow)} follow inputs but the weight {weight!r} is not a start element")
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
            if n in follow:
                if follow[n] not in inputs:
                    raise SpecError(f"state {n!r} follows input {follow[n]!r}, which is not an input")
                w = at[weight]
                x0.append(w * u[list(inputs).index(follow[n])] + (1 - w) * at[n])
            else:
                x0.append(at[n])
        else:
            raise SpecError(f"state {n!r} has no start parameter; add {n!r} to the start names")
    return ca.Function("initial_state", [s, p, u], [ca.vertcat(*x0)], ["s", "p", "u"], ["x0"])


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


def default_selector(fast: ca.Function, full: ca.Function, params: Sequence[parameters.Param]) -> ca.Function:
    """``p -> 0`` while every parameter that ``full`` uses and ``fast`` does not is at its
    table value, else ``1``.

    For the plant those are the unmodelled effects' parameters, whose table values switch the
    effects off: the fast variant is picked exactly when the plant equals the paper's model (a
    parameter that does nothing on its own, like ``w_surf`` without ``eta_in``, still selects
    the full variant: slower, never wrong).
    """
    n = len(params)
    extra = sorted(set(used_parameters([full], n)) - set(used_parameters([fast], n)))
    p = ca.SX.sym("p", n)
    on = ca.SX(0)
    for j in extra:
        on = ca.logic_or(on, p[j] != float(params[j].value))
    return ca.Function("selector", [p], [ca.if_else(on, 1, 0)], ["p"], ["variant"])


def build_spec(identifier: str, description: str, *, rhs: ca.Function, outputs: ca.Function,
               indicators: ca.Function, next_medium: ca.Function, initial_state: ca.Function,
               states, inputs, output_names, starts, params=parameters.TABLE, signals=SIGNALS,
               n_media: int = 3, variants: Sequence[ca.Function] = (), selector: ca.Function | None = None,
               start_options: Sequence[StartOption] = (), delayed_inputs: Mapping[str, str] | None = None) -> ModelSpec:
    """A spec from Functions in the normalised signatures, all taking the full parameter
    vector of ``params``.

    Only the parameters the Functions use become FMU parameters: the others are fixed at their
    table values (e.g. the unmodelled effects' parameters, whose defaults switch them off, in
    a model without the effects). Sizes come from the Functions; the table from the names.
    ``variants`` and ``selector`` (optional) as in :class:`ModelSpec`. ``delayed_inputs``
    (optional, e.g. :data:`model.variables.DELAYED_INPUTS`): input name -> the parameter by
    which co-simulation delays it (one parameter for all; it becomes an FMU parameter).

    Raises
    ------
    SpecError
        Delayed inputs named with different delay parameters, or a delay parameter that is not
        in ``params``; and what :meth:`ModelSpec.check` raises.
    """
    delayed_inputs = dict(delayed_inputs or {})
    delay = _input_delay(delayed_inputs, params)
    funcs = [rhs, outputs, indicators, next_medium, initial_state, *variants] + ([selector] if selector else [])
    funcs += [delay] if delay is not None else []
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

    table = build_table(states, inputs, output_names, starts, [params[j] for j in keep], signals,
                        start_options=start_options, delays=delayed_inputs)
    return ModelSpec(identifier, description, table, narrow(rhs), narrow(outputs), narrow(indicators),
                     narrow(next_medium), narrow(initial_state), n_media, tuple(narrow(f) for f in variants),
                     narrow(selector) if selector is not None else None,
                     narrow(delay) if delay is not None else None).check()


def _input_delay(delayed_inputs: Mapping[str, str], params: Sequence[parameters.Param]) -> ca.Function | None:
    """``p -> p[k]`` for the one parameter ``k`` that delays the inputs (None: no delay)."""
    by = sorted(set(delayed_inputs.values()))
    if not by:
        return None
    if len(by) > 1:
        raise SpecError(f"the inputs are delayed by {by}: the FMU delays all its delayed inputs by one parameter")
    names = [row.name for row in params]
    if by[0] not in names:
        raise SpecError(f"the inputs are delayed by {by[0]!r}, which is not a parameter")
    p = ca.SX.sym("p", len(params))
    return ca.Function("input_delay", [p], [p[names.index(by[0])]], ["p"], ["delay"])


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


def _paper_in_plant_states() -> ca.Function:
    """The paper's rhs on the plant's 18 states: its 13 derivatives, then 5 zeros (the lag
    states frozen, as in the plant with the lags off)."""
    f = functions.get("rhs")
    x = ca.SX.sym("x", effects.NX_PLANT)
    u = ca.SX.sym("u", system.NU)
    p = ca.SX.sym("p", len(parameters.TABLE))
    medium = ca.SX.sym("medium")
    xdot = ca.vertcat(f(x[0:13], u, p, medium), ca.SX.zeros(effects.NX_PLANT - 13))
    return ca.Function("paper_rhs", [x, u, p, medium], [xdot], ["x", "u", "p", "medium"], ["xdot"])


def default_spec() -> ModelSpec:
    """The spec of the standard FMU ``MirsAlioth``: the plant's 18 states (quaternion form,
    motor and servo lags), every parameter (the effects' switched off by default), depth
    events; two right-hand side variants, the paper's model while every effect is off (fast)
    and the full plant, chosen by :func:`default_selector`. The lag states start at the inputs
    given at initialisation unless ``lags_start_at_inputs`` is 0. The commands (motor speeds,
    tilt) reach the plant ``delay_s`` late in co-simulation (``command_delay``)."""
    states = effects.PLANT_STATES
    plant = functions.get("plant_rhs")
    fast = _paper_in_plant_states()
    f = _normalised(plant, functions.get("plant_outputs"), states)
    follow_weight = START_OPTIONS[0].name
    return build_spec(
        "MirsAlioth",
        "Mirs-Alioth morphable aerial-aquatic quadrotor: hybrid model with depth-triggered media and "
        "switchable unmodelled effects",
        initial_state=euler_initial_state(states, DEFAULT_STARTS + (follow_weight,), len(parameters.TABLE),
                                          follow=LAG_INPUTS, weight=follow_weight),
        states=states, inputs=system.INPUTS, output_names=system.OUTPUTS, starts=DEFAULT_STARTS,
        variants=(fast, plant), selector=default_selector(fast, plant, parameters.TABLE),
        start_options=START_OPTIONS, delayed_inputs=DELAYED_INPUTS, **f,
    )


def paper_spec(identifier: str = "MirsAliothPaper") -> ModelSpec:
    """The spec of the paper's model alone: 13 quaternion states, its 39 parameters, depth
    events (the standard FMU before the effects; kept as a reference and to test that a
    smaller model reaches an FMU through its tables alone)."""
    states, starts = system.STATES_QUAT, system.STATES_EULER
    f = _normalised(functions.get("rhs"), functions.get("outputs"), states)
    return build_spec(
        identifier,
        "Mirs-Alioth morphable aerial-aquatic quadrotor: the paper's hybrid model with depth-triggered media",
        initial_state=euler_initial_state(states, starts, len(parameters.TABLE)),
        states=states, inputs=system.INPUTS, output_names=system.OUTPUTS, starts=starts, **f,
    )


def plant_spec(identifier: str = "MirsAliothPlant") -> ModelSpec:
    """The spec of the truth plant (:mod:`model.effects`) alone, one right-hand side (no
    variants), the lag states from ``Omega_start[i]``, ``beta_a_start``, the commands delayed
    by ``delay_s``."""
    states = effects.PLANT_STATES
    f = _normalised(functions.get("plant_rhs"), functions.get("plant_outputs"), states)
    return build_spec(
        identifier,
        "Mirs-Alioth truth plant: the paper's model with the unmodelled effects of model.effects",
        initial_state=euler_initial_state(states, DEFAULT_STARTS, len(parameters.TABLE)),
        states=states, inputs=system.INPUTS, output_names=system.OUTPUTS, starts=DEFAULT_STARTS,
        delayed_inputs=DELAYED_INPUTS, **f,
    )
