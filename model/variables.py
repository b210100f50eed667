"""The one variable table of the FMU: every variable, its value reference and what it maps to.

:func:`build_table` joins the parameter table (:data:`model.parameters.TABLE`), the signals of
the state-space model (states, inputs, outputs of :mod:`model.system`; the FMU's states are the
truth plant's 18 of :mod:`model.effects`), the initial-state parameters ``*_start`` and the
options of the initial state (:data:`START_OPTIONS`), the settings of the FMU's internal solver
and the discrete variables (``medium``...) into one :class:`VariableTable`. ``modelDescription.xml``, the C
value-reference header and the table in ``docs/fmu.md`` are all generated from it
(:mod:`fmu_build.describe`), so they cannot disagree.

Value references are given explicitly, never taken from declaration order: the parameters carry
theirs in :data:`model.parameters.TABLE` (1..999); every other signal has a row in
:data:`SIGNALS` (1000 and up). A state, input or output of the model that has no row here is an
error naming it: adding a state to the model means adding its row.

A state whose name is also an output (``x``, ``u``...) is represented by that output variable
(the FMU reports the state itself); states that are not outputs (the quaternion ``qw``..``qz``,
the actual motor speeds ``Omega[i]`` and tilt ``beta_a`` of the lags) are ``local`` variables.
Each state ``s`` has a derivative ``der(s)``.

An input may be *delayed*: the co-simulation FMU hands it to the plant late, by the value of a
parameter (``command_delay``: the commands :data:`DELAYED_INPUTS`, by ``delay_s``). Its row
names that parameter (:attr:`Variable.delay`); the spec turns it into the FMU's input delay
(:mod:`fmu_build.spec`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

from . import effects, parameters, system

__all__ = [
    "Signal",
    "Setting",
    "StartOption",
    "Variable",
    "VariableTable",
    "VariableTableError",
    "SIGNALS",
    "SOLVER_SETTINGS",
    "START_OPTIONS",
    "DEFAULT_STARTS",
    "LAG_INPUTS",
    "DELAYED_INPUTS",
    "DISCRETE_OUTPUTS",
    "KINDS",
    "build_table",
    "default_table",
]

#: What a variable maps to (the ``kind`` of a :class:`Variable`), with its storage in the FMU.
KINDS = {
    "param": "model parameter, element ``index`` of the parameter vector ``p``",
    "start": "initial-state parameter, element ``index`` of the start vector ``s``",
    "solver": "setting ``index`` of the co-simulation solver",
    "input": "input, element ``index`` of the input vector ``u``",
    "output": "output, element ``index`` of ``y = outputs(x)`` (and state ``state`` if set)",
    "state": "continuous state ``index`` (not an output)",
    "derivative": "derivative of continuous state ``index``",
    "medium": "the medium, the discrete state (0 air, 1 transition, 2 water)",
    "n_switch": "number of medium changes since initialisation",
    "t_switch": "time of the latest medium change",
    "n_rhs": "number of right-hand side evaluations",
    "variant": "the right-hand side variant in use (chosen from the parameters)",
    "time": "the independent variable (FMI 3.0 only, :mod:`model.variables3`)",
    "indicator": "event indicator ``index`` (FMI 3.0 only: there the indicators are variables)",
}


class VariableTableError(ValueError):
    """The variable table cannot be built: a missing row, a duplicate name or value reference."""


@dataclass(frozen=True)
class Signal:
    """Metadata of one signal of the state-space model (a state, input or output).

    Attributes
    ----------
    model_name : str
        Its name in :mod:`model.system` (``"omega1"``, ``"qw"``, ``"x"``).
    fmu_name : str
        The FMU variable name (``"omega[1]"``).
    vr : int
        Value reference of the variable (output, input or local state).
    unit : str
        SI unit, FMI unit string (``"1"`` for dimensionless).
    nominal : float
        Nominal magnitude (used to scale the solver's error norm).
    description : str
        One line.
    start : float
        Start value of an input, default initial value of a state (its ``*_start`` parameter).
    der_vr : int or None
        For a state: value reference of ``der(name)``.
    start_vr : int or None
        For a signal that has an initial-state parameter ``{fmu_name}_start``: its value
        reference.
    min, max : float or None
        Bounds of an input (checked by the FMU).
    array : str or None
        FMI 3.0: the signal is an element of the array variable of this name (a key of
        :data:`model.variables3.ARRAYS`), in the order of the rows; FMI 2.0 keeps the scalar.
    """

    model_name: str
    fmu_name: str
    vr: int
    unit: str
    nominal: float
    description: str
    start: float = 0.0
    der_vr: int | None = None
    start_vr: int | None = None
    min: float | None = None
    max: float | None = None
    array: str | None = None


@dataclass(frozen=True)
class Setting:
    """One setting of the FMU's co-simulation solver (a tunable Real parameter)."""

    key: str
    name: str
    vr: int
    value: float
    unit: str
    domain: str
    description: str


@dataclass(frozen=True)
class StartOption:
    """An element of the start vector ``s`` that is not a signal's initial value: an option
    of how the initial state is computed (a fixed Real parameter, bounded to [min, max])."""

    name: str
    vr: int
    value: float
    unit: str
    min: float
    max: float
    description: str


@dataclass(frozen=True)
class Variable:
    """One FMU variable.

    Attributes
    ----------
    name, vr, type, causality, variability, initial, unit, start, nominal, description :
        As in ``modelDescription.xml`` (``initial`` and ``start`` may be None, ``unit`` "").
    kind : str
        What it maps to, a key of :data:`KINDS`.
    index : int
        Position in the vector of its kind (for ``derivative``: the state index).
    state : int or None
        Index in the continuous state vector if the variable is a state (or its derivative).
    domain : str
        ``"positive"``, ``"nonnegative"``, ``"negative"``, ``"nonpositive"`` or ``"any"``:
        values outside are rejected by the FMU.
    min, max : float or None
        Bounds written to the XML and checked by the FMU.
    source : str
        Where the row comes from (parameter source, ``"model.system"``, ...).
    latex : str
        Symbol for the docs.
    array : str or None
        FMI 3.0: the array variable this scalar is an element of (see :class:`Signal`).
    shape : tuple of int
        Dimensions of an array variable (FMI 3.0 view only, :mod:`model.variables3`; its
        ``start`` is then a tuple, one value per element); () for a scalar.
    delay : str or None
        For an input: the parameter by which the co-simulation FMU delays it (at ``t`` the
        plant gets the value set at ``t - delay``), or None.
    """

    name: str
    vr: int
    type: str
    causality: str
    variability: str
    initial: str | None
    unit: str
    start: float | None
    nominal: float | None
    description: str
    kind: str
    index: int
    state: int | None = None
    domain: str = "any"
    min: float | None = None
    max: float | None = None
    source: str = ""
    latex: str = ""
    array: str | None = None
    shape: tuple[int, ...] = ()
    delay: str | None = None


@dataclass(frozen=True)
class VariableTable:
    """The FMU's variables in declaration order, with the sizes of the model's vectors.

    Attributes
    ----------
    variables : tuple of Variable
    states, inputs, outputs, starts : tuple of str
        Model names, in the order of the vectors ``x``, ``u``, ``y``, ``s``.
    params : tuple of str
        Parameter names, in the order of ``p``.
    settings : tuple of Setting
        The solver settings, in order.
    nominals : tuple of float
        Nominal of each state (in state order).
    """

    variables: tuple[Variable, ...]
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    starts: tuple[str, ...]
    params: tuple[str, ...]
    settings: tuple[Setting, ...]
    nominals: tuple[float, ...]
    _by_name: Mapping[str, Variable] = field(default=None, repr=False, compare=False)  # type: ignore[assignment]

    def __post_init__(self):
        object.__setattr__(self, "_by_name", {v.name: v for v in self.variables})

    def __iter__(self):
        return iter(self.variables)

    def __len__(self) -> int:
        return len(self.variables)

    def __getitem__(self, name: str) -> Variable:
        try:
            return self._by_name[name]
        except KeyError:
            raise VariableTableError(f"no FMU variable named {name!r}") from None

    def of_kind(self, *kinds: str) -> tuple[Variable, ...]:
        """Variables of the given kinds, in declaration order."""
        return tuple(v for v in self.variables if v.kind in kinds)

    def state_variable(self, i: int) -> Variable:
        """The variable holding continuous state ``i`` (an output or a local)."""
        for v in self.variables:
            if v.state == i and v.kind != "derivative":
                return v
        raise VariableTableError(f"no variable holds state {i}")

    def derivative_variable(self, i: int) -> Variable:
        """The variable ``der(state i)``."""
        for v in self.variables:
            if v.kind == "derivative" and v.index == i:
                return v
        raise VariableTableError(f"no derivative variable for state {i}")


def _sig(model_name, fmu_name, vr, unit, nominal, description, **kw) -> Signal:
    return Signal(model_name, fmu_name, vr, unit, nominal, description, **kw)


_POS = "position of the body origin (CoB), earth frame NED"
_EUL = "ZYX Euler angle"
_VEL = "body-frame linear velocity of the origin"
_RATE = "body-frame angular velocity"

# fmt: off
#: Metadata of the model's signals, by model name. VRs: outputs 1101.., local states 1201..,
#: derivatives 1301.., initial-state parameters 1401.., inputs 1001.. Rows of signals a model
#: does not have (the plant's lags) are simply not used.
SIGNALS: tuple[Signal, ...] = (
    # outputs (and the states of the same name)
    _sig("x", "x", 1101, "m", 1.0, f"north {_POS}", der_vr=1301, start_vr=1401),
    _sig("y", "y", 1102, "m", 1.0, f"east {_POS}", der_vr=1302, start_vr=1402),
    _sig("z", "z", 1103, "m", 1.0, f"depth (down) {_POS}; z > 0 under water", start=-1.0, der_vr=1303, start_vr=1403),
    _sig("phi", "phi", 1104, "rad", 1.0, f"roll, {_EUL}", start_vr=1404),
    _sig("theta", "theta", 1105, "rad", 1.0, f"pitch, {_EUL}", start_vr=1405),
    _sig("psi", "psi", 1106, "rad", 1.0, f"yaw, {_EUL}", start_vr=1406),
    _sig("u", "u", 1107, "m/s", 1.0, f"surge, {_VEL}", der_vr=1308, start_vr=1407),
    _sig("v", "v", 1108, "m/s", 1.0, f"sway, {_VEL}", der_vr=1309, start_vr=1408),
    _sig("w", "w", 1109, "m/s", 1.0, f"heave, {_VEL}", der_vr=1310, start_vr=1409),
    _sig("p", "p", 1110, "rad/s", 1.0, f"roll rate, {_RATE}", der_vr=1311, start_vr=1410),
    _sig("q", "q", 1111, "rad/s", 1.0, f"pitch rate, {_RATE}", der_vr=1312, start_vr=1411),
    _sig("r", "r", 1112, "rad/s", 1.0, f"yaw rate, {_RATE}", der_vr=1313, start_vr=1412),
    # states that are not outputs
    _sig("qw", "qw", 1201, "1", 1.0, "attitude quaternion (Hamilton, scalar first, body to earth), scalar part", der_vr=1304),
    _sig("qx", "qx", 1202, "1", 1.0, "attitude quaternion, x part", der_vr=1305),
    _sig("qy", "qy", 1203, "1", 1.0, "attitude quaternion, y part", der_vr=1306),
    _sig("qz", "qz", 1204, "1", 1.0, "attitude quaternion, z part", der_vr=1307),
    # states of the truth plant (model.effects): motor and servo lags, frozen while their lag is off
    _sig("Omega1", "Omega[1]", 1205, "rad/s", 1000.0, "actual speed of motor 1 (motor_lag; frozen while the lag is off)", der_vr=1314, start_vr=1413),
    _sig("Omega2", "Omega[2]", 1206, "rad/s", 1000.0, "actual speed of motor 2", der_vr=1315, start_vr=1414),
    _sig("Omega3", "Omega[3]", 1207, "rad/s", 1000.0, "actual speed of motor 3", der_vr=1316, start_vr=1415),
    _sig("Omega4", "Omega[4]", 1208, "rad/s", 1000.0, "actual speed of motor 4", der_vr=1317, start_vr=1416),
    _sig("beta_a", "beta_a", 1209, "rad", 1.0, "actual tilt angle (servo_lag; frozen while the lag is off)", start=math.pi / 2, der_vr=1318, start_vr=1417),
    # inputs
    _sig("omega1", "omega[1]", 1001, "rad/s", 1000.0, "motor 1 (front right) speed, signed: thrust goes with omega|omega|", array="omega"),
    _sig("omega2", "omega[2]", 1002, "rad/s", 1000.0, "motor 2 (rear left) speed, signed", array="omega"),
    _sig("omega3", "omega[3]", 1003, "rad/s", 1000.0, "motor 3 (front left) speed, signed", array="omega"),
    _sig("omega4", "omega[4]", 1004, "rad/s", 1000.0, "motor 4 (rear right) speed, signed", array="omega"),
    _sig("beta", "beta", 1005, "rad", 1.0, "symmetric thrust tilt angle", min=-math.pi / 2, max=math.pi / 2),
    _sig("tau_ext1", "tau_ext[1]", 1006, "N", 1.0, "external force on the body origin, body x (tau_Delta)", array="tau_ext"),
    _sig("tau_ext2", "tau_ext[2]", 1007, "N", 1.0, "external force on the body origin, body y", array="tau_ext"),
    _sig("tau_ext3", "tau_ext[3]", 1008, "N", 1.0, "external force on the body origin, body z", array="tau_ext"),
    _sig("tau_ext4", "tau_ext[4]", 1009, "N.m", 1.0, "external moment about the body origin, body x", array="tau_ext"),
    _sig("tau_ext5", "tau_ext[5]", 1010, "N.m", 1.0, "external moment about the body origin, body y", array="tau_ext"),
    _sig("tau_ext6", "tau_ext[6]", 1011, "N.m", 1.0, "external moment about the body origin, body z", array="tau_ext"),
)

#: Settings of the co-simulation solver (Dormand-Prince 5(4) with event location; see
#: docs/fmu.md). Keys are the names the C integrator uses.
SOLVER_SETTINGS: tuple[Setting, ...] = (
    Setting("RTOL", "solver.rtol", 1501, 1e-6, "1", "positive",
            "co-simulation: relative tolerance of the Dormand-Prince 5(4) error control (fmi2SetupExperiment's tolerance sets it)"),
    Setting("ATOL", "solver.atol", 1502, 1e-8, "1", "positive",
            "co-simulation: absolute tolerance, multiplied by each state's nominal"),
    Setting("MAX_STEP", "solver.max_step", 1503, 0.0, "s", "nonnegative",
            "co-simulation: largest internal step (0: no limit but the communication step)"),
    Setting("EVENT_TOL", "solver.event_tol", 1504, 1e-12, "s", "positive",
            "co-simulation: width of the time bracket to which a depth crossing is located"),
)

#: Options of the initial state (elements of the start vector after the signals' ``*_start``).
START_OPTIONS: tuple[StartOption, ...] = (
    StartOption("lags_start_at_inputs", 1418, 1.0, "1", 0.0, 1.0,
                "1: the lag states Omega[i], beta_a start at the inputs omega[i], beta given at initialisation "
                "(no spin-up transient); 0: at Omega_start[i], beta_a_start (in between: the blend)"),
)
# fmt: on

#: Model names of the start vector of the FMU (the 12 Euler-form starts first, then the lags'),
#: and the lag states with the inputs they start at when ``lags_start_at_inputs`` is 1.
DEFAULT_STARTS: tuple[str, ...] = system.STATES_EULER + effects.PLANT_STATES[13:]
LAG_INPUTS: Mapping[str, str] = {"Omega1": "omega1", "Omega2": "omega2", "Omega3": "omega3", "Omega4": "omega4",
                                 "beta_a": "beta"}

#: The inputs the co-simulation FMU delays, with the parameter that delays them: the commands
#: of ``command_delay`` (:mod:`model.effects`), the motor speeds and the tilt; the external
#: wrench ``tau_ext`` is not a command and is not delayed.
DELAYED_INPUTS: Mapping[str, str] = {"omega1": "delay_s", "omega2": "delay_s", "omega3": "delay_s",
                                     "omega4": "delay_s", "beta": "delay_s"}

#: The discrete variables: (kind, name, vr, type, causality, unit, description).
DISCRETE_OUTPUTS: tuple[tuple[str, str, int, str, str, str, str], ...] = (
    ("medium", "medium", 1601, "Integer", "output", "",
     "medium, the discrete state: 0 air, 1 transition (body wet, propellers dry), 2 water"),
    ("n_switch", "n_switch", 1602, "Integer", "output", "", "number of medium changes since initialisation"),
    ("t_switch", "t_switch", 1603, "Real", "output", "s",
     "time of the latest medium change (start time until the first); co-simulation locates it inside a step"),
    ("n_rhs", "solver.n_rhs", 1604, "Real", "local", "1",
     "number of right-hand side evaluations since instantiation or reset (a count, for benchmarks)"),
    ("variant", "solver.rhs_variant", 1605, "Integer", "local", "",
     "right-hand side in use, chosen from the parameters: 0 the paper's model (every effect off, the fast one), "
     "1 the plant with the unmodelled effects"),
)

_BY_MODEL_NAME = {s.model_name: s for s in SIGNALS}


def _signal(name: str, what: str, signals: Mapping[str, Signal]) -> Signal:
    try:
        return signals[name]
    except KeyError:
        raise VariableTableError(
            f"{what} {name!r} of the model has no row in model.variables.SIGNALS: add one "
            f"(FMU name, value reference, unit, nominal, description)"
        ) from None


def _param_rows(params: Sequence[parameters.Param]) -> list[Variable]:
    rows = []
    for i, p in enumerate(params):
        lo = 0.0 if p.domain in ("positive", "nonnegative") else None
        hi = 0.0 if p.domain in ("negative", "nonpositive") else None
        rows.append(Variable(p.name, p.vr, "Real", "parameter", "tunable", "exact", p.unit, p.value, None,
                             p.description, "param", i, domain=p.domain, min=lo, max=hi, source=p.source,
                             latex=p.latex))
    return rows


def build_table(
    states: Sequence[str] = system.STATES_QUAT,
    inputs: Sequence[str] = system.INPUTS,
    outputs: Sequence[str] = system.OUTPUTS,
    starts: Sequence[str] = system.STATES_EULER,
    params: Sequence[parameters.Param] = parameters.TABLE,
    signals: Iterable[Signal] = SIGNALS,
    settings: Sequence[Setting] = SOLVER_SETTINGS,
    start_options: Sequence[StartOption] = (),
    delays: Mapping[str, str] | None = None,
) -> VariableTable:
    """Assemble the variable table of a model.

    Parameters
    ----------
    states, inputs, outputs : sequence of str
        Model names of the vectors ``x``, ``u``, ``y`` in their order.
    starts : sequence of str
        Model names of the signals that have an initial-state parameter ``NAME_start``, in the
        order of the start vector ``s`` (the argument of the model's initial-state Function).
    start_options : sequence of StartOption
        Further elements of ``s``, after those of ``starts`` (options of the initial state).
    params : sequence of Param
        Parameter rows, in the order of the parameter vector ``p``.
    signals : iterable of Signal
        Metadata of the signals (default :data:`SIGNALS`).
    settings : sequence of Setting
        Solver settings.
    delays : mapping of str to str, optional
        Inputs the co-simulation FMU delays (model name -> the parameter giving the delay, s),
        e.g. :data:`DELAYED_INPUTS`; their rows carry it (:attr:`Variable.delay`) and say so.

    Returns
    -------
    VariableTable

    Raises
    ------
    VariableTableError
        A signal without a metadata row, a duplicate name or a duplicate value reference; a
        delayed input that is not an input, or whose delay is not a parameter in seconds.
    """
    sig = {s.model_name: s for s in signals}
    delays = _checked_delays(delays or {}, inputs, params)
    state_index = {n: i for i, n in enumerate(states)}
    rows = _param_rows(params)
    for i, n in enumerate(starts):
        s = _signal(n, "start signal", sig)
        if s.start_vr is None:
            raise VariableTableError(f"signal {n!r} is listed as having a start parameter but its start_vr is None")
        rows.append(Variable(_start_name(s.fmu_name), s.start_vr, "Real", "parameter", "fixed", "exact", s.unit,
                             s.start, None, f"initial value of {s.fmu_name}: {s.description}", "start", i,
                             source="initial state", latex=f"{s.fmu_name}_0"))
    for i, o in enumerate(start_options, start=len(starts)):
        rows.append(Variable(o.name, o.vr, "Real", "parameter", "fixed", "exact", o.unit, o.value, None,
                             o.description, "start", i, domain="nonnegative" if o.min >= 0 else "any",
                             min=o.min, max=o.max, source="initial state"))
    for i, st in enumerate(settings):
        rows.append(Variable(st.name, st.vr, "Real", "parameter", "tunable", "exact", st.unit, st.value, None,
                             st.description, "solver", i, domain=st.domain,
                             min=0.0 if st.domain in ("positive", "nonnegative") else None, source="solver"))
    for i, n in enumerate(inputs):
        s = _signal(n, "input", sig)
        late = delays.get(n)
        desc = s.description + (f"; co-simulation: the plant receives it {late} later" if late else "")
        rows.append(Variable(s.fmu_name, s.vr, "Real", "input", "continuous", None, s.unit, s.start, s.nominal,
                             desc, "input", i, min=s.min, max=s.max, source="model.system", array=s.array,
                             delay=late))
    for i, n in enumerate(outputs):
        s = _signal(n, "output", sig)
        rows.append(Variable(s.fmu_name, s.vr, "Real", "output", "continuous", "calculated", s.unit, None,
                             s.nominal, s.description, "output", i, state=state_index.get(n), source="model.system"))
    for i, n in enumerate(states):
        if n in outputs:
            continue
        s = _signal(n, "state", sig)
        rows.append(Variable(s.fmu_name, s.vr, "Real", "local", "continuous", "calculated", s.unit, None,
                             s.nominal, s.description, "state", i, state=i, source="model.system"))
    nominals = []
    for i, n in enumerate(states):
        s = _signal(n, "state", sig)
        if s.der_vr is None:
            raise VariableTableError(f"state {n!r} has no der_vr in model.variables.SIGNALS")
        unit = _rate_unit(s.unit)
        rows.append(Variable(f"der({s.fmu_name})", s.der_vr, "Real", "local", "continuous", "calculated", unit, None,
                             None, f"time derivative of {s.fmu_name}", "derivative", i, state=i, source="model.system"))
        nominals.append(s.nominal)
    for kind, name, vr, typ, causality, unit, desc in DISCRETE_OUTPUTS:
        rows.append(Variable(name, vr, typ, causality, "discrete", "calculated", unit, None, None, desc, kind, 0,
                             source="model.media" if causality == "output" else "solver"))
    _check_unique(rows)
    return VariableTable(tuple(rows), tuple(states), tuple(inputs), tuple(outputs),
                         tuple(starts) + tuple(o.name for o in start_options),
                         tuple(p.name for p in params), tuple(settings), tuple(nominals))


def _checked_delays(delays: Mapping[str, str], inputs: Sequence[str],
                    params: Sequence[parameters.Param]) -> dict[str, str]:
    """``delays`` checked: each key an input, each value a parameter in seconds."""
    units = {p.name: p.unit for p in params}
    for n, by in delays.items():
        if n not in inputs:
            raise VariableTableError(f"{n!r} is listed as a delayed input but is not an input of the model "
                                     f"(inputs: {', '.join(inputs)})")
        if units.get(by) != "s":
            raise VariableTableError(f"input {n!r} is delayed by {by!r}, which is not a parameter in s of the table")
    return dict(delays)


def _start_name(fmu_name: str) -> str:
    """``x_start``; for an array element ``Omega[1]``: ``Omega_start[1]``."""
    if fmu_name.endswith("]") and "[" in fmu_name:
        base, _, index = fmu_name.partition("[")
        return f"{base}_start[{index}"
    return f"{fmu_name}_start"


def _rate_unit(unit: str) -> str:
    """Unit of a time derivative: ``m`` -> ``m/s``, ``m/s`` -> ``m/s2``, ``1`` -> ``1/s``."""
    if unit in ("", "1"):
        return "1/s"
    if unit.endswith("/s"):
        return unit + "2"
    if "/" not in unit:
        return unit + "/s"
    return unit + ".s-1"


def _check_unique(rows: Sequence[Variable]) -> None:
    names, vrs = {}, {}
    for v in rows:
        if v.name in names:
            raise VariableTableError(f"FMU variable name {v.name!r} is used twice")
        names[v.name] = v
        key = (v.type, v.vr)
        if key in vrs:
            raise VariableTableError(
                f"value reference {v.vr} ({v.type}) is used by both {vrs[key].name!r} and {v.name!r}"
            )
        vrs[key] = v


def default_table() -> VariableTable:
    """The variable table of the standard FMU (``MirsAlioth``): the plant's 18 states
    (quaternion form, motor and servo lags), every parameter, the lags' start options, the
    commands delayed by ``delay_s``."""
    return build_table(states=effects.PLANT_STATES, starts=DEFAULT_STARTS, start_options=START_OPTIONS,
                       delays=DELAYED_INPUTS)
