"""The FMI 3.0 ``modelDescription.xml`` and ``sources/buildDescription.xml``.

Rendered from the FMI 3.0 view of the one variable table (:func:`model.variables3.fmi3_variables`:
the same rows, names, value references, units and start values as FMI 2.0, with the arrays
``omega`` and ``tau_ext``, the independent variable ``time`` and the event indicators as
variables). FMI 3.0's ModelStructure refers to value references (FMI 2.0: 1-based indices); a
dependency on an element of an array is a dependency on the array. The unit definitions, log
categories and default experiment are those of :mod:`fmu_build.describe`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Sequence

import casadi as ca

from model.variables import Variable

from .describe import _append_units_categories_experiment, _deps, _num
from .spec import ModelSpec
from .structure import dependencies

__all__ = ["CAPABILITIES", "ME_CAPABILITIES", "CS_CAPABILITIES", "model_description", "build_description"]

#: FMI 3.0 interface capabilities (both interfaces).
CAPABILITIES = {
    "canGetAndSetFMUState": "true",
    "canSerializeFMUState": "true",
    "providesDirectionalDerivatives": "true",
}
ME_CAPABILITIES = {"needsCompletedIntegratorStep": "false"}
#: Co-simulation: events (medium changes) are located inside fmi3DoStep; with eventModeUsed the
#: FMU reports them (eventHandlingNeeded), with earlyReturnAllowed too it stops at them.
CS_CAPABILITIES = {
    "canHandleVariableCommunicationStepSize": "true",
    "hasEventMode": "true",
    "mightReturnEarlyFromDoStep": "true",
    "canReturnEarlyAfterIntermediateUpdate": "false",
    "providesIntermediateUpdate": "false",
    "maxOutputDerivativeOrder": "0",
}
TYPE_TAGS = {"Real": "Float64", "Integer": "Int32"}


def _start(v: Variable) -> str:
    values = v.start if isinstance(v.start, tuple) else (v.start,)
    return " ".join(_num(x) if v.type == "Real" else str(int(x)) for x in values)


def _variable(v: Variable, state_vr: dict[int, int]) -> ET.Element:
    attrs = {"name": v.name, "valueReference": str(v.vr), "description": v.description, "causality": v.causality,
             "variability": v.variability}
    if v.initial is not None and v.causality not in ("input", "independent"):
        attrs["initial"] = v.initial
    if v.type == "Real" and v.unit:
        attrs["unit"] = v.unit
    if v.kind == "derivative":
        attrs["derivative"] = str(state_vr[v.index])
    if v.start is not None:
        attrs["start"] = _start(v)
    if v.type == "Real" and v.nominal is not None:
        attrs["nominal"] = _num(v.nominal)
    if v.min is not None:
        attrs["min"] = _num(v.min) if v.type == "Real" else str(int(v.min))
    if v.max is not None:
        attrs["max"] = _num(v.max) if v.type == "Real" else str(int(v.max))
    el = ET.Element(TYPE_TAGS[v.type], attrs)
    for d in v.shape:
        ET.SubElement(el, "Dimension", start=str(d))
    return el


class _Refs:
    """Value references of the model vectors' elements (an array element: the array's)."""

    def __init__(self, spec: ModelSpec, variables: Sequence[Variable]):
        t = spec.table
        by_name = {v.name: v for v in variables}
        array_of = {e.name: e.array for e in t.variables if e.array is not None}

        def ref(v: Variable) -> int:
            return by_name[array_of[v.name]].vr if v.name in array_of else v.vr

        self.x = [t.state_variable(i).vr for i in range(len(t.states))]
        self.u = {v.index: ref(v) for v in t.of_kind("input")}
        self.p = {v.index: ref(v) for v in t.of_kind("param")}
        self.s = {v.index: ref(v) for v in t.of_kind("start")}

    def known(self, src: dict) -> list[int]:
        return [self.s[j] for j in src["s"]] + [self.p[j] for j in src["p"]] + [self.u[j] for j in src["u"]]


def _structure(spec: ModelSpec, variables: Sequence[Variable]) -> ET.Element:
    t = spec.table
    dep = dependencies(spec)
    refs = _Refs(spec, variables)
    root = ET.Element("ModelStructure")
    for v in variables:
        if v.causality != "output":
            continue
        d = []
        if v.kind == "output":  # discrete outputs change at events only
            d = [refs.x[j] for j in dep.output_on_x[v.index]] + [refs.u[k] for k in dep.output_on_u[v.index]]
        ET.SubElement(root, "Output", valueReference=str(v.vr), dependencies=_deps(d))
    for i in range(len(t.states)):
        d = [refs.x[j] for j in dep.derivative_on_x[i]] + [refs.u[k] for k in dep.derivative_on_u[i]]
        ET.SubElement(root, "ContinuousStateDerivative", valueReference=str(t.derivative_variable(i).vr),
                      dependencies=_deps(d))
    initial = []
    for v in variables:
        if v.initial != "calculated":
            continue
        src = None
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
        if src is not None:
            initial.append((v.vr, refs.known(src)))
    for vr, d in sorted(initial):
        ET.SubElement(root, "InitialUnknown", valueReference=str(vr), dependencies=_deps(d))
    for v in variables:
        if v.kind == "indicator":
            d = [refs.x[j] for j in dep.indicator_on_x[v.index]]
            ET.SubElement(root, "EventIndicator", valueReference=str(v.vr), dependencies=_deps(d))
    return root


def model_description(spec: ModelSpec, variables: Sequence[Variable], token: str, version: str = "0.1.0") -> str:
    """The FMI 3.0 ``modelDescription.xml``.

    Parameters
    ----------
    spec : ModelSpec
    variables : sequence of Variable
        :func:`model.variables3.fmi3_variables` of the spec's table.
    token : str
        The instantiation token (the GUID of the build).
    version : str
        Model version.

    Returns
    -------
    str
    """
    t = spec.table
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": spec.identifier, "instantiationToken": token,
        "description": spec.description, "version": version,
        "generationTool": f"mirs-alioth fmu_build (CasADi {ca.__version__})", "variableNamingConvention": "structured",
    })
    for tag, extra in (("ModelExchange", ME_CAPABILITIES), ("CoSimulation", CS_CAPABILITIES)):
        ET.SubElement(root, tag, {"modelIdentifier": spec.identifier, **CAPABILITIES, **extra})
    _append_units_categories_experiment(root, variables)
    mv = ET.SubElement(root, "ModelVariables")
    state_vr = {i: t.state_variable(i).vr for i in range(len(t.states))}
    for v in variables:
        mv.append(_variable(v, state_vr))
    root.append(_structure(spec, variables))
    ET.indent(root, "  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def build_description(spec: ModelSpec, sources: Sequence[str]) -> str:
    """``sources/buildDescription.xml``: the compile units of the FMU's library (FMI 3.0)."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    config = ET.SubElement(root, "BuildConfiguration", modelIdentifier=spec.identifier)
    files = ET.SubElement(config, "SourceFileSet", language="C99")
    for name in sources:
        ET.SubElement(files, "SourceFile", name=name)
    ET.indent(root, "  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
