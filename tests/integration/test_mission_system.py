"""The closed-loop mission as a system (``alioth build-fmu --mission``): the SSP 1.0 archive and
the container FMU fly the standard mission.

Tolerances, all at 10 ms communication steps, over the whole 100-s mission:

* the container FMU under fmpy against ``alioth mission`` (the Python controller in the loop of
  the plant FMU, :func:`analysis.mission.cli.fly_fmu`): 1e-9 m. Both masters give the plant,
  over [t_k, t_k+1], the command computed from its outputs at t_k: the container applies the
  connections plant -> pilot, then pilot -> plant, after every step, and the pilot's outputs
  follow its inputs at once (direct feedthrough).
* the SSP under fmpy's SSP master (``fmpy.ssp.simulation.simulate_ssp``) against the same
  master algorithm with the Python controller (:func:`_jacobi_reference`): 1e-9 m. That master
  steps each FMU, then reads its outputs, then applies every connection: the pilot samples the
  plant's outputs at t_k during its step (its memory is right) but the command it shows after
  the step is computed at t_k+1 from those same outputs, and the plant applies it over
  [t_k+1, t_k+2]: the command lags the state by one step (10 ms); in the first step every
  connector is 0 (the plant gets no thrust for 10 ms). So this flight differs from
  ``alioth mission`` by centimetres (bounded here at 5 cm), yet crosses the same media.
"""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from analysis.mission import Controller, standard_mission
from analysis.mission.cli import OUTPUTS, fly_fmu
from fmu_build.system import CONNECTIONS
from model.parameters import Parameters

TOL = 1e-9  # m and rad, same master algorithm
JACOBI_VS_MISSION = 0.05  # m, fmpy's SSP master against alioth mission (a 10-ms command lag)
CMD = ("omega[1]", "omega[2]", "omega[3]", "omega[4]", "beta")


def _sequence(medium) -> list[int]:
    seq = [int(medium[0])]
    for m in medium[1:]:
        if m != seq[-1]:
            seq.append(int(m))
    return seq


@pytest.fixture(scope="module")
def system(tmp_path_factory) -> dict:
    """The SSP and container FMU written by the CLI, and the FMUs inside the SSP."""
    folder = tmp_path_factory.mktemp("mission")
    ssp = folder / "MirsAliothMission.ssp"
    alioth = Path(sys.executable).with_name("alioth")
    proc = subprocess.run([str(alioth), "build-fmu", "--mission", "-o", str(ssp)], capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with zipfile.ZipFile(ssp) as zf:
        zf.extractall(folder / "ssp")
    return {"ssp": ssp, "container": folder / "MirsAliothMission.fmu",
            "plant": folder / "ssp" / "resources" / "MirsAlioth.fmu",
            "pilot": folder / "ssp" / "resources" / "MirsAliothPilot.fmu"}


@pytest.fixture(scope="module")
def mission_flight(system):
    """``alioth mission``: the Python controller in the loop of the plant FMU."""
    return fly_fmu(system["plant"])


def test_ssd_and_ssv_validate_against_the_ssp_schema(system):
    from fmpy.ssp.ssd import read_ssd, read_ssv

    ssd = read_ssd(str(system["ssp"]), validate=True)  # fmpy ships the SSP 1.0 schema
    assert ssd.version == "1.0"
    names = sorted(c.name for c in ssd.system.elements)
    assert names == ["pilot", "plant"]
    links = [(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections]
    assert links == list(CONNECTIONS)
    values = read_ssv(str(system["ssp"]), "resources/MirsAliothMission.ssv", validate=True)
    by = {p.name: float(p.value) for p in values.parameters}
    assert by["plant.z_start"] == -1.5 and by["pilot.mission.n"] == 16.0
    assert by["pilot.mission.t[5]"] == 16.0 and by["pilot.mission.z[6]"] == 1.5


def test_every_connector_names_a_variable_of_its_fmu(system):
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(system["ssp"]))
    for comp in ssd.system.elements:
        md = read_model_description(str(system[comp.name]))
        by = {v.name: v for v in md.modelVariables}
        for connector in comp.connectors:
            v = by[connector.name]
            assert connector.kind == v.causality, (comp.name, connector.name)


def test_container_fmu_flies_alioth_mission(system, mission_flight):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(system["container"])) == []
    r = simulate_fmu(str(system["container"]), stop_time=100.0, step_size=0.01, output_interval=0.01)
    assert len(r) == len(mission_flight.t) == 10001
    y = np.stack([r[n] for n in OUTPUTS], axis=1)
    assert np.max(np.abs(y - mission_flight.y)) < TOL
    assert np.array_equal(r["medium"], mission_flight.medium)
    assert _sequence(r["medium"]) == [0, 1, 2, 1, 0]  # air -> transition -> water -> transition -> air
    cmd = np.stack([r[n] for n in CMD], axis=1)
    assert np.max(np.abs(cmd[:, 4] - mission_flight.commands[:, 4])) < TOL
    assert np.linalg.norm(y[-1, :3] - [0.0, 0.0, -1.5]) < 0.1  # home


def _jacobi_reference(plant: Path, n_steps: int, dt: float = 0.01):
    """fmpy's SSP master (components in SSD order: plant, then pilot) with the Python
    controller in place of the pilot FMU: the outputs after each step, ``(n_steps, 12)``."""
    import shutil

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    mission = standard_mission()
    ctrl = Controller(Parameters(), mission)
    md = read_model_description(str(plant))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = extract(str(plant))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier="MirsAlioth", instanceName="plant")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr[f"{n}_start"] for n in OUTPUTS], list(mission.initial_state))
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    cmd_in = [vr[n] for n in CMD]
    out = [vr[n] for n in OUTPUTS]
    command, y_seen, medium_seen = [0.0] * 5, np.zeros(12), 0  # connectors start at 0
    rows, time = [], 0.0
    for _ in range(n_steps):
        fmu.setReal(cmd_in, list(command))
        fmu.doStep(currentCommunicationPoint=time, communicationStepSize=dt)
        y, medium = np.array(fmu.getReal(out)), fmu.getInteger([vr["medium"]])[0]
        ctrl(time, y_seen, medium_seen)  # the pilot's step samples its inputs at t_k
        command = ctrl.fork()(time + dt, y_seen, medium_seen)  # what it shows after the step
        y_seen, medium_seen = y, medium
        rows.append(np.concatenate([y, [medium]]))
        time += dt
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(folder, ignore_errors=True)
    return np.array(rows)


def test_ssp_with_fmpy_equals_its_master_with_the_python_controller(system, mission_flight):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(system["ssp"]))
    values = ssd.system.parameterBindings[0].parameterValues[0]  # the SSV, as fmpy reads it
    r = simulate_ssp(str(system["ssp"]), stop_time=100.0, step_size=0.01, parameter_set=values)
    y = np.stack([r[f"plant.{n}"] for n in OUTPUTS], axis=1)  # row k: after the step from r["time"][k]
    ref = _jacobi_reference(system["plant"], len(r))
    assert np.max(np.abs(y - ref[:, :12])) < TOL
    assert np.array_equal(r["plant.medium"], ref[:, 12].astype(int))
    assert _sequence(r["plant.medium"]) == [0, 1, 2, 1, 0]
    # the one-step command lag of this master, against alioth mission
    lag = np.max(np.abs(y[:, :3] - mission_flight.y[1:len(y) + 1, :3]))
    assert 1e-4 < lag < JACOBI_VS_MISSION, lag


def test_alioth_mission_checks_the_container(system, tmp_path):
    alioth = Path(sys.executable).with_name("alioth")
    proc = subprocess.run([str(alioth), "mission", "--container", str(system["container"]), "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "air -> transition -> water -> transition -> air" in proc.stdout
    assert (tmp_path / "mission_container.csv").is_file()


@pytest.mark.parametrize("args, message", [
    (["--pilot", "--mission"], "--pilot and --mission exclude each other"),
    (["--mission", "-o", "x.fmu"], "expected a path ending in .ssp"),
    (["--mission", "--fmi-version", "3"], "FMI 2.0 systems only"),
    (["--plant-fmu", "p.fmu"], "go with --mission"),
])
def test_build_fmu_refuses_bad_combinations(args, message, capsys):
    from analysis.cli import main

    assert main(["build-fmu", *args]) == 2
    assert message in capsys.readouterr().out
