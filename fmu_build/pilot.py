"""The pilot FMU's spec: the standard mission's controller (:mod:`analysis.mission.pilot`, its
CasADi expressions) as a sampled model (:mod:`fmu_build.sampled`), ``MirsAliothPilot``.

============  ==============================================================  ==============
variables     what                                                            value refs
============  ==============================================================  ==============
inputs        the plant's outputs ``x y z phi theta psi u v w p q r`` (Real)   1001-1012
              and ``medium`` (Integer, 0 air, 1 transition, 2 water)          1013
outputs       ``omega[1]`` .. ``omega[4]`` (rad/s), ``beta`` (rad): the        1101-1105
              plant's inputs
parameters    the gains per medium (``air.wn_pos`` ...), the entry logic and   2001-2309
              motor limits, the mission table (``mission.n``,                  3000-3724
              ``mission.t[k]`` ...), and the model parameters the controller
              believes, with the plant's names and value references           1-999
memory        ``memory.started`` ... ``memory.integral_z`` (discrete locals)   1201-1209
============  ==============================================================  ==============

The inputs start at the standard mission's initial state, so a pilot left alone sees the
vehicle hovering where the mission starts. This module sits above :mod:`analysis.mission`
(the one place where ``fmu_build`` reads the mission room: the pilot is the mission's product).
"""

from __future__ import annotations

import casadi as ca

from analysis.mission.pilot import MAX_WAYPOINTS, MEMORY, pilot_functions, pilot_params
from analysis.mission.standard import Mission, standard_mission
from model import parameters
from model.variables import SIGNALS, Variable, VariableTable, _check_unique, _param_rows

from .sampled import SampledSpec
from .spec import used_parameters

__all__ = ["IDENTIFIER", "INPUTS", "OUTPUTS", "pilot_spec"]

IDENTIFIER = "MirsAliothPilot"
#: The pilot's inputs (the plant's outputs and medium) and outputs (the plant's inputs).
INPUTS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "medium")
OUTPUTS = ("omega[1]", "omega[2]", "omega[3]", "omega[4]", "beta")
_MEMORY_TEXT = {
    "started": ("1", "1 once the pilot has sampled (0: the first sample comes)"),
    "t_last": ("s", "time of the last sample"),
    "wet_last": ("1", "1 if the body was wet at the last sample"),
    "beta_last": ("rad", "tilt commanded at the last sample (the slew starts from it)"),
    "sign": ("1", "sign of the wet tilt (0: not chosen yet)"),
    "mirror_since": ("s", "time of the last choice of the wet tilt's sign"),
    "integral_x": ("m/s2", "position integral, north (an acceleration)"),
    "integral_y": ("m/s2", "position integral, east"),
    "integral_z": ("m/s2", "position integral, down"),
}
CHECK_REASON = (f"the waypoint times mission.t[1] < mission.t[2] < ... must increase over the rows used, and "
                f"mission.n must be a whole number of rows from 1 to {MAX_WAYPOINTS}")


def _table(q_rows, model_rows, mission: Mission) -> VariableTable:
    sig = {s.model_name: s for s in SIGNALS}
    rows = _param_rows(list(q_rows) + list(model_rows))
    for i, name in enumerate(INPUTS[:12]):
        s = sig[name]
        rows.append(Variable(name, 1001 + i, "Real", "input", "continuous", None, s.unit, mission.initial_state[i],
                             s.nominal, f"the plant's output: {s.description}", "input", i, source="plant output"))
    rows.append(Variable("medium", 1013, "Integer", "input", "discrete", None, "", 0, None,
                         "the plant's medium: 0 air, 1 transition (body wet, propellers dry), 2 water", "input", 12,
                         min=0, max=2, source="plant output"))
    for i, name in enumerate(OUTPUTS):
        s = sig[f"omega{i + 1}" if i < 4 else "beta"]
        rows.append(Variable(name, 1101 + i, "Real", "output", "continuous", "calculated", s.unit, None, s.nominal,
                             f"the plant's input: {s.description}", "output", i, source="analysis.mission.pilot",
                             array="omega" if i < 4 else None))
    for i, name in enumerate(MEMORY):
        unit, text = _MEMORY_TEXT[name]
        rows.append(Variable(f"memory.{name}", 1201 + i, "Real", "local", "discrete", "calculated", unit, None, None,
                             text, "state", i, state=i, source="analysis.mission.pilot"))
    _check_unique(rows)
    return VariableTable(tuple(rows), MEMORY, INPUTS, OUTPUTS, (), tuple(r.name for r in (*q_rows, *model_rows)), (),
                         (1.0,) * len(MEMORY))


def pilot_spec(mission: Mission | None = None) -> SampledSpec:
    """The spec of ``MirsAliothPilot.fmu``, its mission table at ``mission`` (default the
    standard mission). Only the model parameters the controller uses become FMU parameters."""
    mission = mission or standard_mission()
    f = pilot_functions()
    q_rows = pilot_params(mission)
    nq, npar = len(q_rows), len(parameters.TABLE)
    keep = used_parameters([f["prep"], f["step"]], npar)
    model_rows = [parameters.TABLE[j] for j in keep]
    p_fmu = ca.SX.sym("p", nq + len(keep))
    q = p_fmu[:nq]
    at = {j: nq + i for i, j in enumerate(keep)}
    p_full = ca.vertcat(*(p_fmu[at[j]] if j in at else ca.SX(row.value) for j, row in enumerate(parameters.TABLE)))
    t, u, x, w = ca.SX.sym("t"), ca.SX.sym("u", len(INPUTS)), ca.SX.sym("x", len(MEMORY)), ca.SX.sym("w", 12)
    command, memory = f["step"](t, u[:12], u[12], x, q, p_full, w)
    step = ca.Function("step", [t, u, x, p_fmu, w], [command, memory], ["t", "u", "x", "p", "w"], ["y", "x_next"])
    prep = ca.Function("prep", [p_fmu], [f["prep"](q, p_full)], ["p"], ["w"])
    names = [r.name for r in q_rows]
    code = f["check"](q)
    first_t = names.index("mission.t[1]")
    bad = ca.if_else(code < 0, names.index("mission.n") + 1, ca.if_else(code > 0, first_t + code, 0))
    check = ca.Function("check", [p_fmu], [bad], ["p"], ["bad"])
    return SampledSpec(IDENTIFIER, "Mirs-Alioth pilot: the standard mission's geometric controller with medium-aware "
                                   "allocation, a sampled controller (co-simulation, direct feedthrough)",
                       _table(q_rows, model_rows, mission), prep, step, check, CHECK_REASON,
                       (0.0,) * len(MEMORY)).validate()
