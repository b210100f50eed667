"""The closed-loop mission as a system of two FMUs: the plant (``MirsAlioth.fmu``) and the
pilot (``MirsAliothPilot.fmu``), as an SSP 1.0 archive and as one container FMU.

* :func:`write_ssp`: ``MirsAliothMission.ssp``: ``SystemStructure.ssd`` (the two components,
  their connectors, the connections of :data:`CONNECTIONS`), both FMUs under ``resources/``
  and the mission's parameter values in ``resources/MirsAliothMission.ssv`` (SSV), bound to
  the system: the plant's initial state ``plant.x_start`` ... and the pilot's mission table.
* :func:`write_container`: ``MirsAliothMission.fmu``: the same loop as one FMI 2.0
  co-simulation FMU made with fmpy's container support (``fmpy.container_fmu``), for tools
  without SSP; its outputs are the plant's outputs and the pilot's commands, its parameters the
  plant's initial state (started at the mission's).

The connections run plant -> pilot first, then pilot -> plant: a master that applies them in
that order at a communication point (fmpy's container does, after every step and at the end of
initialisation) gives the plant the pilot's command computed from the plant's outputs at that
same point, as ``alioth mission`` does.
"""

from __future__ import annotations

import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from .describe import guid_of

__all__ = ["PLANT", "PILOT", "CONNECTIONS", "STEP", "mission_parameters", "ssd_xml", "ssv_xml", "write_ssp",
           "write_container"]

#: Component names in the system.
PLANT, PILOT = "plant", "pilot"
#: Communication step of the system (s).
STEP = 0.01
_OUTPUTS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
_COMMANDS = ("omega[1]", "omega[2]", "omega[3]", "omega[4]", "beta")
#: (from component, variable, to component, variable), in the order a master should apply them.
CONNECTIONS: tuple[tuple[str, str, str, str], ...] = tuple(
    [(PLANT, n, PILOT, n) for n in (*_OUTPUTS, "medium")] + [(PILOT, n, PLANT, n) for n in _COMMANDS])
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
SSV_NAME = "resources/MirsAliothMission.ssv"


def mission_parameters(mission=None) -> list[tuple[str, str, float]]:
    """``(component, variable, value)`` of the mission: the plant's initial state and the
    pilot's mission table (default the standard mission)."""
    from analysis.mission.pilot import mission_params
    from analysis.mission.standard import standard_mission

    mission = mission or standard_mission()
    out = [(PLANT, f"{n}_start", float(v)) for n, v in zip(_OUTPUTS, mission.initial_state)]
    out += [(PILOT, r.name, float(r.value)) for r in mission_params(mission)]
    return out


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _variables(fmu: Path) -> dict:
    from fmpy import read_model_description

    return {v.name: v for v in read_model_description(str(fmu)).modelVariables}


def ssd_xml(plant_fmu: Path, pilot_fmu: Path, params, stop_time: float) -> str:
    """``SystemStructure.ssd``: the components with the connectors that are connected or
    bound to a parameter value, the connections, the parameter binding, a default experiment."""
    for prefix, uri in NS.items():
        ET.register_namespace(prefix, uri)
    root = ET.Element(_q("ssd", "SystemStructureDescription"), version="1.0", name="MirsAliothMission")
    system = ET.SubElement(root, _q("ssd", "System"), name="MirsAliothMission",
                           description="the standard mission, closed loop: the plant FMU flown by the pilot FMU")
    bindings = ET.SubElement(system, _q("ssd", "ParameterBindings"))
    ET.SubElement(bindings, _q("ssd", "ParameterBinding"), source=SSV_NAME)
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    for name, fmu in ((PLANT, plant_fmu), (PILOT, pilot_fmu)):
        variables = _variables(fmu)
        comp = ET.SubElement(elements, _q("ssd", "Component"), name=name, type="application/x-fmu-sharedlibrary",
                             source=f"resources/{Path(fmu).name}")
        connectors = ET.SubElement(comp, _q("ssd", "Connectors"))
        used = [c[1] for c in CONNECTIONS if c[0] == name] + [c[3] for c in CONNECTIONS if c[2] == name]
        used += [v for (c, v, _) in params if c == name]
        for var in dict.fromkeys(used):
            v = variables[var]
            kind = "parameter" if v.causality == "parameter" else v.causality
            conn = ET.SubElement(connectors, _q("ssd", "Connector"), name=var, kind=kind)
            ET.SubElement(conn, _q("ssc", "Integer" if v.type == "Integer" else "Real"))
    links = ET.SubElement(system, _q("ssd", "Connections"))
    for a, va, b, vb in CONNECTIONS:
        ET.SubElement(links, _q("ssd", "Connection"), startElement=a, startConnector=va, endElement=b, endConnector=vb)
    ET.SubElement(root, _q("ssd", "DefaultExperiment"), startTime="0.0", stopTime=repr(float(stop_time)))
    ET.indent(root, "  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def ssv_xml(params) -> str:
    """The SSV parameter set: ``component.variable`` names, relative to the system."""
    ET.register_namespace("ssv", NS["ssv"])
    root = ET.Element(_q("ssv", "ParameterSet"), version="1.0", name="standard mission")
    ps = ET.SubElement(root, _q("ssv", "Parameters"))
    for comp, var, value in params:
        p = ET.SubElement(ps, _q("ssv", "Parameter"), name=f"{comp}.{var}")
        ET.SubElement(p, _q("ssv", "Real"), value=repr(float(value)))
    ET.indent(root, "  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_ssp(path: str | Path, plant_fmu: str | Path, pilot_fmu: str | Path, mission=None) -> Path:
    """Write the SSP 1.0 archive of the closed loop (module docstring)."""
    from analysis.mission.standard import standard_mission

    mission = mission or standard_mission()
    path, plant_fmu, pilot_fmu = Path(path), Path(plant_fmu), Path(pilot_fmu)
    params = mission_parameters(mission)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".part")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd_xml(plant_fmu, pilot_fmu, params, mission.duration))
        zf.writestr(SSV_NAME, ssv_xml(params))
        for fmu in (plant_fmu, pilot_fmu):
            zf.write(fmu, f"resources/{fmu.name}")
    tmp.replace(path)
    return path


def _typed(v):
    """A copy of an FMI 2.0 variable with its FMI 3.0 type name (Float64, Int32): fmpy 0.3.32's
    ``write_configuration`` maps the type names of the container's variables but copies those
    of the connections as they are, and its container reads only the FMI 3.0 names."""
    import copy

    out = copy.copy(v)
    out.type = {"Real": "Float64", "Integer": "Int32"}.get(v.type, v.type)
    return out


def write_container(path: str | Path, plant_fmu: str | Path, pilot_fmu: str | Path, mission=None,
                    step: float = STEP) -> Path:
    """Write the container FMU of the closed loop (module docstring) with fmpy."""
    from fmpy import read_model_description
    from fmpy.container_fmu.cli import create_container_fmu
    from fmpy.container_fmu.config import Component, Configuration, Connection
    from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown

    from analysis.mission.standard import standard_mission

    mission = mission or standard_mission()
    path = Path(path)
    comps, mds = {}, {}
    for name, fmu in ((PLANT, Path(plant_fmu)), (PILOT, Path(pilot_fmu))):
        mds[name] = read_model_description(str(fmu))
        comps[name] = Component(name=name, filename=fmu, modelDescription=mds[name])
    var = {name: {v.name: v for v in md.modelVariables} for name, md in mds.items()}
    time_var = ModelVariable(name="time", type="Real", causality="independent", variability="continuous",
                             description="simulation time")
    mappings, outputs = {}, []
    for comp, name in [(PLANT, n) for n in (*_OUTPUTS, "medium")] + [(PILOT, n) for n in _COMMANDS]:
        src = var[comp][name]
        v = ModelVariable(name=name, type=src.type, causality="output", initial="calculated",
                          variability=src.variability, unit=src.unit, description=src.description)
        mappings[v] = [(comps[comp], src)]
        outputs.append(v)
    for name, value in zip(_OUTPUTS, mission.initial_state):
        src = var[PLANT][f"{name}_start"]
        v = ModelVariable(name=src.name, type="Real", causality="parameter", variability="fixed", initial="exact",
                          start=repr(float(value)), unit=src.unit, description=src.description)
        mappings[v] = [(comps[PLANT], src)]
    connections = [Connection(comps[a], [_typed(var[a][va])], comps[b], [_typed(var[b][vb])])
                   for a, va, b, vb in CONNECTIONS]
    guid = guid_of(*(md.guid for md in mds.values()), repr(CONNECTIONS), repr(step), repr(mission))
    md = ModelDescription(fmiVersion="2.0", modelName="MirsAliothMission", instantiationToken=guid,
                          description="the standard mission, closed loop: the plant FMU flown by the pilot FMU "
                                      "(an fmpy container FMU)",
                          generationTool="mirs-alioth fmu_build.system (fmpy container_fmu)",
                          defaultExperiment=DefaultExperiment(startTime="0.0", stopTime=repr(float(mission.duration)),
                                                              stepSize=repr(step)),
                          coSimulation=CoSimulation(fixedInternalStepSize=step),
                          unitDefinitions=list({u.name: u for m in mds.values() for u in m.unitDefinitions}.values()),
                          modelVariables=[time_var, *mappings])
    md.outputs = [Unknown(variable=v) for v in outputs]
    md.initialUnknowns = [Unknown(variable=v) for v in outputs]
    config = Configuration(parallelDoStep=False, modelDescription=md, components=[comps[PLANT], comps[PILOT]],
                           connections=connections, variableMappings=mappings)
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="container-") as tmp:
        work = Path(tmp) / "unzipped"
        work.mkdir()
        built = Path(tmp) / "MirsAliothMission.fmu"
        create_container_fmu(config, work, built)
        shutil.move(str(built), str(path))
    return path


def build_mission(ssp_path: str | Path, plant_fmu: str | Path | None = None, pilot_fmu: str | Path | None = None,
                  mission=None) -> tuple[Path, Path, list[str]]:
    """Write ``MirsAliothMission.ssp`` at ``ssp_path`` and ``MirsAliothMission.fmu`` beside it.

    Parameters
    ----------
    ssp_path : path
        The SSP; the container FMU gets the same name with ``.fmu``.
    plant_fmu, pilot_fmu : path, optional
        FMI 2.0 FMUs to put in the system; default: built now from the current sources.
    mission : Mission, optional
        Default the standard mission.

    Returns
    -------
    (ssp, container, notes)
        The two files, and what the builds could not do (e.g. no win64 binaries).
    """
    from .package import build_fmu
    from .pilot import pilot_spec
    from .sampled_package import build_sampled_fmu

    ssp_path = Path(ssp_path)
    notes: list[str] = []
    with tempfile.TemporaryDirectory(prefix="mission-") as tmp:
        if plant_fmu is None:
            plant_fmu = Path(tmp) / "MirsAlioth.fmu"
            notes += build_fmu(plant_fmu).notes
        if pilot_fmu is None:
            pilot_fmu = Path(tmp) / "MirsAliothPilot.fmu"
            notes += build_sampled_fmu(pilot_fmu, pilot_spec(mission)).notes
        for fmu in (plant_fmu, pilot_fmu):
            if not Path(fmu).is_file():
                raise FileNotFoundError(f"{fmu}: no such FMU (build it with alioth build-fmu)")
        ssp = write_ssp(ssp_path, plant_fmu, pilot_fmu, mission)
        container = write_container(ssp_path.with_suffix(".fmu"), plant_fmu, pilot_fmu, mission)
    return ssp, container, sorted(set(notes))
