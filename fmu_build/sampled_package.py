"""A sampled model's FMU: its ``modelDescription.xml`` (FMI 2.0 or 3.0, co-simulation only),
its sources and the built archive.

The FMU has the plant's layout (``modelDescription.xml``, ``binaries/<platform>/<id>``,
``sources/``) and is compiled with the same strict flags for the same platforms
(:mod:`fmu_build.platforms`); its library is the generic FMI machinery with the sampled
adapter and step (:mod:`fmu_build.sampled`). The outputs depend on the inputs directly (direct
feedthrough, declared in ModelStructure): a master that orders its calls by the dependencies
closes a loop through the FMU without a delay.
"""

from __future__ import annotations

import dataclasses
import shutil
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Sequence

import casadi as ca
import numpy as np

from model.variables import Variable
from model.variables3 import fmi3_variables

from . import describe, describe3
from .package import C_DIR, COMMON_UNITS, BuildReport, _check_version, _headers, _targets, assemble
from .sampled import SampledSpec, generate, table_header, vars_header

__all__ = ["SAMPLED_UNITS", "units", "model_description", "write_sources", "build_sampled_fmu"]

_PLACEHOLDER_GUID = "{00000000-0000-0000-0000-000000000000}"
#: The translation units of a sampled model besides the FMI wrapper's: the plant's shared ones
#: with the sampled step and adapter in place of the integrator and the plant's adapter.
_REPLACED = ("cosim.c", "ode.c", "adapter.c", "casadi_unit.c")
SAMPLED_UNITS = tuple(u for u in COMMON_UNITS if u not in _REPLACED) + ("sampled_step.c", "sampled_adapter.c",
                                                                          "casadi_unit.c")
_WRAPPERS = {2: ("fmi2_wrapper.c",), 3: ("fmi3_calls.c", "fmi3_wrapper.c", "fmi3_absent.c")}
CS2 = {"canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
       "maxOutputDerivativeOrder": "0", "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true",
       "providesDirectionalDerivative": "true"}
CS3 = {"canHandleVariableCommunicationStepSize": "true", "hasEventMode": "false",
       "mightReturnEarlyFromDoStep": "false", "canReturnEarlyAfterIntermediateUpdate": "false",
       "providesIntermediateUpdate": "false", "maxOutputDerivativeOrder": "0", "canGetAndSetFMUState": "true",
       "canSerializeFMUState": "true", "providesDirectionalDerivatives": "true"}


def units(fmi_version: int = 2) -> tuple[str, ...]:
    """The translation units of a sampled model's FMU, in build order."""
    return _WRAPPERS[_check_version(fmi_version)] + SAMPLED_UNITS


def _dependencies(spec: SampledSpec) -> tuple[list[list[int]], list[list[int]]]:
    """Per output: the inputs it depends on, and the parameters (structural)."""
    t, u, x, p, w = spec.symbols().values()
    y = spec.step(t, u, x, p, spec.prep(p))[0]

    def rows(wrt):
        sp = ca.jacobian_sparsity(y, wrt)
        dense = np.array(ca.DM(sp, 1).full(), dtype=bool) if sp.nnz() else np.zeros(sp.shape, dtype=bool)
        return [[int(j) for j in np.flatnonzero(r)] for r in dense]

    return rows(u), rows(p)


def _scalar_variable(v: Variable, idx: dict, table) -> ET.Element:
    """The FMI 2.0 ScalarVariable of :func:`fmu_build.describe._scalar_variable`, an Integer's
    bounds written as integers."""
    sv = describe._scalar_variable(v, idx, table)
    if v.type == "Integer":
        for key in ("min", "max"):
            if key in sv[0].attrib:
                sv[0].set(key, str(int(float(sv[0].get(key)))))
    return sv


def _fmi3_rows(spec: SampledSpec) -> tuple[Variable, ...]:
    """The FMI 3.0 variables: an array of outputs has no start (its elements are calculated)."""
    rows = fmi3_variables(spec.table, 0)
    return tuple(dataclasses.replace(v, start=None) if v.shape and v.causality == "output" else v for v in rows)


def model_description(spec: SampledSpec, sources: Sequence[str], guid: str, fmi_version: int = 2,
                      version: str = "0.1.0") -> str:
    """``modelDescription.xml`` of a sampled model (co-simulation only)."""
    t = spec.table
    on_u, on_p = _dependencies(spec)
    tool = f"mirs-alioth fmu_build (CasADi {ca.__version__})"
    if fmi_version == 2:
        root = ET.Element("fmiModelDescription", {
            "fmiVersion": "2.0", "modelName": spec.identifier, "guid": guid, "description": spec.description,
            "version": version, "generationTool": tool, "variableNamingConvention": "structured",
            "numberOfEventIndicators": "0"})
        cs = ET.SubElement(root, "CoSimulation", {"modelIdentifier": spec.identifier, **CS2})
        files = ET.SubElement(cs, "SourceFiles")
        for name in sources:
            ET.SubElement(files, "File", name=name)
        describe._append_units_categories_experiment(root, t.variables)
        idx = {v.name: i + 1 for i, v in enumerate(t.variables)}
        mv = ET.SubElement(root, "ModelVariables")
        for i, v in enumerate(t.variables):
            mv.append(ET.Comment(f" index {i + 1} "))
            mv.append(_scalar_variable(v, idx, t))
        u_ref = {v.index: idx[v.name] for v in t.of_kind("input")}
        p_ref = {v.index: idx[v.name] for v in t.of_kind("param")}
        structure = ET.SubElement(root, "ModelStructure")
        outputs, initial = ET.SubElement(structure, "Outputs"), ET.SubElement(structure, "InitialUnknowns")
        for v in t.of_kind("output"):
            d = [u_ref[j] for j in on_u[v.index]]
            ET.SubElement(outputs, "Unknown", index=str(idx[v.name]), dependencies=describe._deps(d))
        for v in t.of_kind("output"):
            d = [u_ref[j] for j in on_u[v.index]] + [p_ref[j] for j in on_p[v.index]]
            ET.SubElement(initial, "Unknown", index=str(idx[v.name]), dependencies=describe._deps(d))
    else:
        variables = _fmi3_rows(spec)
        root = ET.Element("fmiModelDescription", {
            "fmiVersion": "3.0", "modelName": spec.identifier, "instantiationToken": guid,
            "description": spec.description, "version": version, "generationTool": tool,
            "variableNamingConvention": "structured"})
        ET.SubElement(root, "CoSimulation", {"modelIdentifier": spec.identifier, **CS3})
        describe._append_units_categories_experiment(root, variables)
        mv = ET.SubElement(root, "ModelVariables")
        for v in variables:
            mv.append(describe3._variable(v, {}))
        array_of = {e.name: e.array for e in t.variables if e.array is not None}
        by_name = {v.name: v for v in variables}

        def ref(v):
            return by_name[array_of[v.name]].vr if v.name in array_of else v.vr

        u_ref = {v.index: ref(v) for v in t.of_kind("input")}
        p_ref = {v.index: ref(v) for v in t.of_kind("param")}
        deps, init = {}, {}
        for v in t.of_kind("output"):
            deps.setdefault(ref(v), set()).update(u_ref[j] for j in on_u[v.index])
            init.setdefault(ref(v), set()).update([u_ref[j] for j in on_u[v.index]] + [p_ref[j] for j in on_p[v.index]])
        structure = ET.SubElement(root, "ModelStructure")
        for vr in sorted(deps):
            ET.SubElement(structure, "Output", valueReference=str(vr), dependencies=describe._deps(deps[vr]))
        for vr in sorted(init):
            ET.SubElement(structure, "InitialUnknown", valueReference=str(vr), dependencies=describe._deps(init[vr]))
    ET.indent(root, "  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_sources(spec: SampledSpec, directory: str | Path, fmi_version: int = 2) -> str:
    """Write the FMU's ``sources/`` into ``directory`` and ``modelDescription.xml`` beside it;
    return the GUID (instantiation token)."""
    fmi_version = _check_version(fmi_version)
    directory = Path(directory)
    code = generate(spec, directory)
    names = units(fmi_version) + _headers(fmi_version) + ("sampled.h",)
    for name in names:
        shutil.copyfile(C_DIR / name, directory / name)
    hand = [(C_DIR / name).read_text() for name in names]
    variables = spec.table.variables if fmi_version == 2 else _fmi3_rows(spec)
    if fmi_version == 3:
        (directory / "buildDescription.xml").write_text(describe3.build_description(spec, units(3)))
    render = lambda guid: model_description(spec, units(fmi_version), guid, fmi_version)  # noqa: E731
    guid = describe.guid_of(render(_PLACEHOLDER_GUID), code.c_file.read_text(), *hand)
    (directory / "model_vars.h").write_text(vars_header(spec, code, guid, len(variables)))
    (directory / "model_table.h").write_text(table_header(spec, variables))
    (directory.parent / "modelDescription.xml").write_text(render(guid))
    return guid


def build_sampled_fmu(path: str | Path, spec: SampledSpec, fmi_version: int = 2,
                      platforms: Sequence[str] | None = None, documentation: str | Path | None = None,
                      extra_cflags: Sequence[str] = ()) -> BuildReport:
    """Generate, compile (strict flags, every platform this machine can build) and zip the FMU
    of a sampled model.

    Raises
    ------
    BuildError
        An unknown FMI version or platform, a missing compiler, a failed compilation.
    """
    fmi_version = _check_version(fmi_version)
    targets, notes = _targets(platforms)
    t0 = time.perf_counter()
    return assemble(Path(path), spec.identifier, lambda sources: write_sources(spec.validate(), sources, fmi_version),
                    units(fmi_version), fmi_version, targets, notes, documentation, extra_cflags, t0)
