"""The variable table -> ``modelDescription.xml`` and the C headers of the value references.

One table (:mod:`model.variables`), three renderings that cannot disagree:

* :func:`model_description` writes ``modelDescription.xml`` (FMI 2.0, both interfaces, units,
  log categories, ModelStructure with dependencies);
* :func:`vars_header` writes ``model_vars.h`` (sizes, GUID, solver-setting indices, log
  categories, the number of delayed inputs and the name of their delay) and
  :func:`table_header` writes ``model_table.h`` (the variable table as C data, sorted by type
  and value reference, with defaults and nominals, and which inputs are delayed) for the C
  wrapper.
"""

from __future__ import annotations

import hashlib
import re
import xml.etree.ElementTree as ET
from typing import Sequence

import casadi as ca

from model.variables import Variable

from .codegen import GeneratedCode
from .spec import ModelSpec
from .structure import dependencies

__all__ = ["LOG_CATEGORIES", "UnitError", "base_units", "guid_of", "model_description", "vars_header", "table_header"]

#: Log categories: (name, description). The C wrapper refers to them as LOG_<NAME>.
LOG_CATEGORIES: tuple[tuple[str, str], ...] = (
    ("logEvents", "Medium changes (time, old and new medium) and initialisation."),
    ("logStatusWarning", "Warnings."),
    ("logStatusDiscard", "A communication step that could not be completed (always logged)."),
    ("logStatusError", "Errors: bad arguments, illegal call sequence, failed steps (always logged)."),
    ("logStatusFatal", "Fatal errors (always logged)."),
    ("logCalls", "A trace of every FMI call (only when named explicitly or by logAll)."),
    ("logAll", "Every category."),
)

#: FMI interface capabilities.
CAPABILITIES = {
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
    "providesDirectionalDerivative": "true",
}
ME_CAPABILITIES = {"completedIntegratorStepNotNeeded": "true"}
CS_CAPABILITIES = {
    "canHandleVariableCommunicationStepSize": "true",
    "canInterpolateInputs": "false",
    "maxOutputDerivativeOrder": "0",
}

KIND_CODES = {
    "param": "KIND_PARAM", "start": "KIND_START", "solver": "KIND_SOLVER", "input": "KIND_INPUT",
    "output": "KIND_OUTPUT", "state": "KIND_STATE", "derivative": "KIND_DERIVATIVE", "medium": "KIND_MEDIUM",
    "n_switch": "KIND_N_SWITCH", "t_switch": "KIND_T_SWITCH", "n_rhs": "KIND_N_RHS", "variant": "KIND_VARIANT",
    "time": "KIND_TIME", "indicator": "KIND_INDICATOR",
}
CAUSALITY_CODES = {"parameter": "CAUS_PARAMETER", "input": "CAUS_INPUT", "output": "CAUS_OUTPUT", "local": "CAUS_LOCAL",
                   "independent": "CAUS_INDEPENDENT"}
VARIABILITY_CODES = {"fixed": "VARI_FIXED", "tunable": "VARI_TUNABLE", "discrete": "VARI_DISCRETE",
                     "continuous": "VARI_CONTINUOUS"}
DOMAIN_CODES = {"any": "DOM_ANY", "positive": "DOM_POSITIVE", "nonnegative": "DOM_NONNEGATIVE",
                "negative": "DOM_NEGATIVE", "nonpositive": "DOM_NONPOSITIVE"}
TYPE_CODES = {"Real": "TYPE_REAL", "Integer": "TYPE_INTEGER"}
_TYPE_ORDER = {"Real": 0, "Integer": 1}


class UnitError(ValueError):
    """A unit string that the FMU's unit parser does not understand."""


_BASE = {
    "kg": {"kg": 1}, "m": {"m": 1}, "s": {"s": 1}, "rad": {"rad": 1}, "A": {"A": 1}, "K": {"K": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
}
_TOKEN = re.compile(r"^([A-Za-z]+)(-?\d+)?$")


def base_units(unit: str) -> dict[str, int]:
    """SI base exponents of a unit string like ``kg.m2/s`` or ``N.m.s2`` (``1``: none).

    Raises
    ------
    UnitError
        For a token that is not ``kg m s rad A K N`` with an optional integer exponent.
    """
    out: dict[str, int] = {}
    num, _, den = unit.partition("/")
    for sign, part in ((1, num), (-1, den)):
        for token in filter(None, part.split(".")):
            if token == "1":
                continue
            match = _TOKEN.match(token)
            if not match or match.group(1) not in _BASE:
                raise UnitError(f"unit {unit!r}: unknown token {token!r}; expected kg, m, s, rad, A, K or N with an exponent")
            power = int(match.group(2) or 1) * sign
            for base, e in _BASE[match.group(1)].items():
                out[base] = out.get(base, 0) + e * power
    return {k: v for k, v in out.items() if v}


def _num(x: float) -> str:
    return repr(float(x))


def _indices(table) -> dict[str, int]:
    return {v.name: i + 1 for i, v in enumerate(table.variables)}


def _known_indices(spec: ModelSpec, idx: dict[str, int]) -> dict[str, list[int]]:
    t = spec.table
    by_kind = {k: {v.index: idx[v.name] for v in t.of_kind(k)} for k in ("start", "param", "input")}
    return {"s": by_kind["start"], "p": by_kind["param"], "u": by_kind["input"]}


def _deps(indices: Sequence[int]) -> str:
    return " ".join(str(i) for i in sorted(set(indices)))


def _structure(spec: ModelSpec, idx: dict[str, int]) -> ET.Element:
    t = spec.table
    dep = dependencies(spec)
    state_var = [idx[t.state_variable(i).name] for i in range(len(t.states))]
    input_var = {v.index: idx[v.name] for v in t.of_kind("input")}
    known = _known_indices(spec, idx)
    root = ET.Element("ModelStructure")
    outputs = ET.SubElement(root, "Outputs")
    for v in t.variables:
        if v.causality != "output":
            continue
        if v.kind == "output":
            d = [state_var[j] for j in dep.output_on_x[v.index]] + [input_var[k] for k in dep.output_on_u[v.index]]
        else:
            d = []  # discrete outputs change at events only
        ET.SubElement(outputs, "Unknown", index=str(idx[v.name]), dependencies=_deps(d))
    derivs = ET.SubElement(root, "Derivatives")
    for i in range(len(t.states)):
        v = t.derivative_variable(i)
        d = [state_var[j] for j in dep.derivative_on_x[i]] + [input_var[k] for k in dep.derivative_on_u[i]]
        ET.SubElement(derivs, "Unknown", index=str(idx[v.name]), dependencies=_deps(d))
    initial = []
    for v in t.variables:
        if v.initial != "calculated":
            continue
        if v.kind == "output":
            src = dep.initial["y"][v.index]
        elif v.kind == "state":
            src = dep.initial["x"][v.index]
        elif v.kind == "derivative":
            src = dep.initial["xdot"][v.index]
        elif v.kind == "medium":
            src = dep.initial["medium"][0]
        elif v.causality == "output":
            src = {"s": (), "p": (), "u": ()}
        else:
            continue  # locals that are not states: not initial unknowns
        d = [known[k][j] for k in ("s", "p", "u") for j in src[k]]
        initial.append((idx[v.name], d))
    init = ET.SubElement(root, "InitialUnknowns")
    for i, d in sorted(initial):
        ET.SubElement(init, "Unknown", index=str(i), dependencies=_deps(d))
    return root


def _scalar_variable(v: Variable, idx: dict[str, int], table) -> ET.Element:
    attrs = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
             "causality": v.causality, "variability": v.variability}
    if v.initial is not None and not (v.causality == "input"):
        attrs["initial"] = v.initial
    sv = ET.Element("ScalarVariable", attrs)
    t = {}
    if v.type == "Real":
        if v.unit:
            t["unit"] = v.unit
        if v.kind == "derivative":
            t["derivative"] = str(idx[table.state_variable(v.index).name])
    if v.start is not None:
        t["start"] = _num(v.start) if v.type == "Real" else str(int(v.start))
    if v.type == "Real" and v.nominal is not None:
        t["nominal"] = _num(v.nominal)
    if v.min is not None:
        t["min"] = _num(v.min)
    if v.max is not None:
        t["max"] = _num(v.max)
    ET.SubElement(sv, v.type, t)
    return sv


def _append_units_categories_experiment(root: ET.Element, variables: Sequence[Variable]) -> None:
    """Append UnitDefinitions (the units of the Real ``variables``), LogCategories and
    DefaultExperiment to ``root``: the same elements in FMI 2.0 and 3.0."""
    units = ET.SubElement(root, "UnitDefinitions")
    for unit in sorted({v.unit for v in variables if v.unit and v.type == "Real"}):
        u = ET.SubElement(units, "Unit", name=unit)
        ET.SubElement(u, "BaseUnit", {k: str(e) for k, e in base_units(unit).items()})
    cats = ET.SubElement(root, "LogCategories")
    for name, desc in LOG_CATEGORIES:
        ET.SubElement(cats, "Category", name=name, description=desc)
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime="10.0", stepSize="0.01")


def model_description(spec: ModelSpec, sources: Sequence[str], guid: str, version: str = "0.1.0") -> str:
    """``modelDescription.xml`` of the spec.

    Parameters
    ----------
    spec : ModelSpec
    sources : sequence of str
        The C files under ``sources/`` that make up the library (compiled together).
    guid : str
    version : str
        Model version.

    Returns
    -------
    str
        The XML text.
    """
    t = spec.table
    idx = _indices(t)
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": spec.identifier, "guid": guid, "description": spec.description,
        "version": version, "generationTool": f"mirs-alioth fmu_build (CasADi {ca.__version__})",
        "variableNamingConvention": "structured", "numberOfEventIndicators": str(spec.sizes["nz"]),
    })
    for tag, extra in (("ModelExchange", ME_CAPABILITIES), ("CoSimulation", CS_CAPABILITIES)):
        el = ET.SubElement(root, tag, {"modelIdentifier": spec.identifier, **CAPABILITIES, **extra})
        files = ET.SubElement(el, "SourceFiles")
        for name in sources:
            ET.SubElement(files, "File", name=name)
    _append_units_categories_experiment(root, t.variables)
    mv = ET.SubElement(root, "ModelVariables")
    for i, v in enumerate(t.variables):
        mv.append(ET.Comment(f" index {i + 1} "))
        mv.append(_scalar_variable(v, idx, t))
    root.append(_structure(spec, idx))
    ET.indent(root, "  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def guid_of(*texts: str) -> str:
    """A GUID that changes whenever any of ``texts`` (the XML, the generated C) changes."""
    h = hashlib.sha256("\0".join(texts).encode()).hexdigest()
    return "{" + f"{h[0:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}" + "}"


def _macro(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).upper()


def vars_header(spec: ModelSpec, code: GeneratedCode, guid: str, n_vars: int | None = None) -> str:
    """``model_vars.h``: sizes, GUID, solver-setting indices and log categories (``n_vars``:
    the number of rows of ``model_table.h``, default the table's)."""
    n = spec.sizes
    t = spec.table
    lines = [
        "/* model_vars.h: generated by fmu_build/describe.py from model/variables.py. Do not edit. */",
        "#ifndef MODEL_VARS_H", "#define MODEL_VARS_H", "",
        f'#define MODEL_IDENTIFIER_STRING "{spec.identifier}"',
        f'#define MODEL_GUID "{guid}"', "",
    ]
    sizes = {"NX": n["nx"], "NU": n["nu"], "NP": n["np"], "NY": n["ny"], "NZ": n["nz"], "NS": n["ns"],
             "NSET": len(t.settings)}
    for key, value in sizes.items():
        lines.append(f"#define MODEL_{key} {value}")
        lines.append(f"#define MODEL_{key}_ALLOC {max(1, value)}")
    lines += [
        f"#define MODEL_NMEDIA {spec.n_media}",
        f"#define MODEL_NVARIANTS {len(spec.variants)}",
        f"#define MODEL_NVARS {n_vars if n_vars is not None else len(t.variables)}",
        f"#define MODEL_SZ_ARG {max(1, code.work['sz_arg'])}",
        f"#define MODEL_SZ_RES {max(1, code.work['sz_res'])}",
        f"#define MODEL_SZ_IW_ALLOC {max(1, code.work['sz_iw'])}",
        f"#define MODEL_SZ_W_ALLOC {max(1, code.work['sz_w'])}",
        f"#define MODEL_NW_ALLOC {max(1, code.work['nw'])}", "",
        "/* co-simulation input delay: the number of delayed inputs, and what delays them (for messages) */",
        f"#define MODEL_ND {len(spec.delayed_inputs)}",
        f"#define MODEL_ND_ALLOC {max(1, len(spec.delayed_inputs))}",
        f'#define MODEL_DELAY_NAME "{_delay_name(spec)}"', "",
        "/* solver settings: index into ModelData.set */",
    ]
    for i, st in enumerate(t.settings):
        lines.append(f"#define SOLVER_{st.key} {i} /* {st.name} */")
    lines += ["", "/* log categories */"]
    for i, (name, _) in enumerate(LOG_CATEGORIES):
        lines.append(f"#define {_macro(name)} {i}")
    lines.append(f"#define MODEL_N_LOG_CATEGORIES {len(LOG_CATEGORIES)}")
    names = ", ".join(f'"{name}"' for name, _ in LOG_CATEGORIES)
    lines += [f"#define MODEL_LOG_CATEGORY_NAMES {{{names}}}", "", "#endif", ""]
    return "\n".join(lines)


def _delay_name(spec: ModelSpec) -> str:
    """The parameter(s) the input delay is named by in the table ("" without a delay)."""
    return ", ".join(sorted({v.delay for v in spec.table.of_kind("input") if v.delay is not None}))


def _count(v: Variable) -> int:
    n = 1
    for d in v.shape:
        n *= d
    return n


def _c_array(name: str, values: Sequence[float], size_macro: str) -> str:
    body = ", ".join(_num(v) for v in values) if values else "0.0"
    return f"static const double {name}[{size_macro}] = {{{body}}};"


def table_header(spec: ModelSpec, code: GeneratedCode, variables: Sequence[Variable] | None = None) -> str:
    """``model_table.h``: the variable table as C data (for the adapter only).

    Parameters
    ----------
    spec : ModelSpec
    code : GeneratedCode
    variables : sequence of Variable, optional
        The FMU's variables as its FMI version declares them (default: the table's rows, FMI
        2.0; :func:`model.variables3.fmi3_variables` for FMI 3.0). An array row becomes one C
        row of ``count`` elements.
    """
    t = spec.table
    rows = sorted(t.variables if variables is None else variables, key=lambda v: (_TYPE_ORDER[v.type], v.vr))
    lines = [
        "/* model_table.h: generated by fmu_build/describe.py from model/variables.py. Do not edit.",
        " * Included by adapter.c only. Rows sorted by (type, value reference) for binary search. */",
        "#ifndef MODEL_TABLE_H", "#define MODEL_TABLE_H", "",
        "static const VarInfo MODEL_VARS[MODEL_NVARS] = {",
    ]
    for v in rows:
        lines.append(
            f"    {{.vr = {v.vr}u, .type = {TYPE_CODES[v.type]}, .kind = {KIND_CODES[v.kind]}, "
            f".causality = {CAUSALITY_CODES[v.causality]}, .variability = {VARIABILITY_CODES[v.variability]}, "
            f".domain = {DOMAIN_CODES[v.domain]}, .has_min = {int(v.min is not None)}, "
            f".has_max = {int(v.max is not None)}, .index = {v.index}, .count = {_count(v)}, "
            f".state = {-1 if v.state is None else v.state}, .min = {_num(v.min or 0.0)}, "
            f".max = {_num(v.max or 0.0)}, .name = \"{v.name}\"}},"
        )
    lines.append("};")
    lines.append("")
    lines.append(_c_array("MODEL_P_DEFAULT", [v.start for v in t.of_kind("param")], "MODEL_NP_ALLOC"))
    lines.append(_c_array("MODEL_S_DEFAULT", [v.start for v in t.of_kind("start")], "MODEL_NS_ALLOC"))
    lines.append(_c_array("MODEL_SET_DEFAULT", [st.value for st in t.settings], "MODEL_NSET_ALLOC"))
    lines.append(_c_array("MODEL_U_DEFAULT", [v.start for v in t.of_kind("input")], "MODEL_NU_ALLOC"))
    lines.append(_c_array("MODEL_X_NOMINAL", list(t.nominals), "MODEL_NX_ALLOC"))
    delayed = ", ".join(str(i) for i in spec.delayed_inputs) or "0"
    lines.append("/* the inputs co-simulation delays: their indices in u */")
    lines.append(f"static const int MODEL_DELAYED_INPUTS[MODEL_ND_ALLOC] = {{{delayed}}};")
    lines.append("")
    nv = len(spec.variants)
    for kind in ("rhs", "prep", "stage"):
        rows = []
        for j in range(nv):
            names = [name for name in code.names if name.startswith(f"gen_{kind}_v{j}_m")]
            if len(names) != spec.n_media:
                raise ValueError(f"expected {spec.n_media} per-medium {kind} functions of variant {j} but the generated "
                                 f"code has {len(names)}")
            rows.append("{" + ", ".join(names) + "}")
        lines.append(f"#define MODEL_{kind.upper()}_FUNCTIONS {{{', '.join(rows)}}}")
    jvp = [f"gen_rhs_jvp_v{j}" for j in range(nv)]
    missing = [name for name in jvp if name not in code.names]
    if missing or len(code.active) != nv:
        raise ValueError(f"the generated code lacks {missing or 'the active-state counts'} for {nv} variants")
    lines.append(f"#define MODEL_RHS_JVP_FUNCTIONS {{{', '.join(jvp)}}}")
    lines.append("/* per variant: the states it integrates, 0 .. n - 1 (the others are frozen) */")
    lines.append(f"#define MODEL_ACTIVE_STATES {{{', '.join(str(a) for a in code.active)}}}")
    lines += ["", "#endif", ""]
    return "\n".join(lines)
