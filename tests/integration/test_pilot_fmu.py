"""The pilot FMU (``alioth build-fmu --pilot``): fmpy validates it, it is co-simulation only and
exports only fmi2* symbols; its outputs equal the CasADi pilot (the Python twin of
:mod:`analysis.mission.pilot`) along random input sequences and steps; a bad medium or mission
table is refused naming it; FMU states and directional derivatives; the randomised call
sequence and instantiate/free cycles under valgrind (``harness/stress.c``, as for the plant);
the FMI 3.0 pilot (``--fmi-version 3``) agrees with the FMI 2.0 one."""

from __future__ import annotations

import ctypes
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import CS, HARNESS, ME, RawFMU, compile_c, doubles, fmi2Error, fmi2OK, link_fmu, vrs

from analysis.mission.pilot import PilotTwin
from model.parameters import LIMITS, Parameters

OUT = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
CMD = ("omega[1]", "omega[2]", "omega[3]", "omega[4]", "beta")
ROUND_OFF = 1e-13  # of omega_max^2, and rad


@pytest.fixture(scope="module")
def pilot_path(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("pilot") / "MirsAliothPilot.fmu"
    alioth = Path(sys.executable).with_name("alioth")
    proc = subprocess.run([str(alioth), "build-fmu", "--pilot", "-o", str(path)], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0 and "FMI 2.0" in proc.stdout, proc.stdout + proc.stderr
    return path


@pytest.fixture(scope="module")
def pilot_dir(pilot_path, tmp_path_factory) -> Path:
    target = tmp_path_factory.mktemp("pilot_unzipped")
    with zipfile.ZipFile(pilot_path) as zf:
        zf.extractall(target)
    return target


@pytest.fixture(scope="module")
def md(pilot_path):
    from fmpy import read_model_description

    return read_model_description(str(pilot_path))


@pytest.fixture(scope="module")
def vr(md) -> dict:
    return {v.name: v.valueReference for v in md.modelVariables}


@pytest.fixture()
def raw(pilot_dir, md) -> RawFMU:
    return RawFMU(pilot_dir / "binaries" / "linux64" / "MirsAliothPilot.so", md.guid)


def test_validate_fmu_reports_no_problem_and_the_interface_is_the_plants(pilot_path, md):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(pilot_path)) == []
    assert md.modelExchange is None and md.coSimulation.modelIdentifier == "MirsAliothPilot"
    by = {v.name: v for v in md.modelVariables}
    assert [v.name for v in md.modelVariables if v.causality == "input"] == [*OUT, "medium"]
    assert [v.name for v in md.modelVariables if v.causality == "output"] == list(CMD)
    assert by["medium"].type == "Integer" and by["z"].start == "-1.5"  # the mission's start
    # direct feedthrough, declared: every command depends on the inputs
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs}
    assert deps["omega[1]"] >= {"z", "w", "phi", "medium"} and deps["beta"] >= {"medium"}
    # the model parameters the pilot believes carry the plant's names
    assert {"m", "K_0T", "Z_w", "z_delta", "air.wn_pos", "mission.t[16]"} <= set(by)


def test_library_exports_only_fmi2_symbols(pilot_dir):
    lib = pilot_dir / "binaries" / "linux64" / "MirsAliothPilot.so"
    out = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True, check=True).stdout
    names = [line.split()[-1] for line in out.splitlines() if line.split()[1] in "TDBR"]
    assert names and all(n.startswith("fmi2") for n in names), [n for n in names if not n.startswith("fmi2")]
    assert (pilot_dir / "binaries" / "win64" / "MirsAliothPilot.dll").is_file()


def test_dll_exports_only_fmi2_functions_and_imports_only_the_c_runtime(windows_tools, pilot_dir):
    from windows import dll_info

    exports, imports = dll_info(windows_tools, pilot_dir / "binaries" / "win64" / "MirsAliothPilot.dll")
    assert len(exports) == 44 and all(name.startswith("fmi2") for name in exports)  # the plant's 44
    assert imports and {i.lower() for i in imports} <= {"kernel32.dll", "msvcrt.dll"}, imports


def test_model_exchange_is_refused_naming_the_interface(raw):
    c = raw.f.fmi2Instantiate(b"me", ME, raw.guid.encode(), None, ctypes.byref(raw.callbacks), 0, 0)
    assert not c and "co-simulation only" in raw.last_error()


def _start(raw, vr, start=None):
    c = raw.instantiate(CS)
    assert raw.f.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == fmi2OK
    for name, value in (start or {}).items():
        assert raw.f.fmi2SetReal(c, vrs([vr[name]]), 1, doubles([value])) == fmi2OK
    assert raw.f.fmi2EnterInitializationMode(c) == fmi2OK
    return c


def _set_inputs(raw, c, vr, y, medium):
    assert raw.f.fmi2SetReal(c, vrs(vr[n] for n in OUT), 12, doubles(y)) == fmi2OK
    assert raw.f.fmi2SetInteger(c, vrs([vr["medium"]]), 1, (ctypes.c_int * 1)(medium)) == fmi2OK


def _close(cmd_a, cmd_b, medium):
    cap2 = (LIMITS["omega_max_water"] if medium == 2 else LIMITS["omega_max_air"]) ** 2
    a, b = np.asarray(cmd_a), np.asarray(cmd_b)
    return np.max(np.abs(a[:4] ** 2 - b[:4] ** 2)) / cap2 < ROUND_OFF and abs(a[4] - b[4]) < ROUND_OFF


def test_outputs_equal_the_casadi_pilot_along_random_sequences(raw, vr):
    rng = np.random.default_rng(3)
    twin = PilotTwin(Parameters())
    c = _start(raw, vr)
    t, bad = 0.0, []
    for k in range(400):
        medium = int(rng.integers(0, 3)) if k % 40 else int(rng.integers(0, 3))
        ref = twin.mission.reference(t)[0]
        y = np.concatenate([ref + rng.normal(0, 0.3, 3), rng.normal(0, 0.2, 3), rng.normal(0, 0.4, 6)])
        _set_inputs(raw, c, vr, y, medium)
        if k == 0:
            assert raw.f.fmi2ExitInitializationMode(c) == fmi2OK
        got = raw.get_real(c, [vr[n] for n in CMD])
        if not _close(got, twin.peek(t, y, medium), medium):
            bad.append((k, got, twin.peek(t, y, medium)))
        h = float(rng.choice([0.005, 0.01, 0.02, 0.5]))
        assert raw.f.fmi2DoStep(c, t, h, 1) == fmi2OK, raw.messages[-3:]
        twin(t, y, medium)
        t += h
        memory = raw.get_real(c, [vr[f"memory.{n}"] for n in ("started", "t_last", "beta_last", "integral_z")])
        assert memory[0] == 1.0 and memory[1] == twin.memory[1] and abs(memory[2] - twin.memory[3]) < ROUND_OFF
    assert not bad, bad[:3]
    raw.f.fmi2FreeInstance(c)


def test_bad_medium_and_mission_table_are_refused_naming_them(raw, vr):
    c = _start(raw, vr)
    assert raw.f.fmi2SetInteger(c, vrs([vr["medium"]]), 1, (ctypes.c_int * 1)(3)) == fmi2Error
    assert "'medium'" in raw.last_error() and "expected a value in [0, 2] but got 3" in raw.last_error()
    raw.f.fmi2FreeInstance(c)
    c = _start(raw, vr, {"mission.t[5]": 9.0})  # mission.t[4] is 9.0 too
    assert raw.f.fmi2ExitInitializationMode(c) == fmi2Error
    assert "'mission.t[5]' = 9" in raw.last_error() and "must increase" in raw.last_error()
    raw.f.fmi2FreeInstance(c)
    c = _start(raw, vr, {"mission.n": 30.0})
    assert raw.f.fmi2ExitInitializationMode(c) == fmi2Error and "'mission.n' = 30" in raw.last_error()
    raw.f.fmi2FreeInstance(c)


def test_fmu_state_and_serialisation_continue_bit_identically(raw, vr):
    c = _start(raw, vr)
    y = [0.1, 0.0, -1.4, 0.01, 0.0, 0.02, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0]
    _set_inputs(raw, c, vr, y, 0)
    assert raw.f.fmi2ExitInitializationMode(c) == fmi2OK
    for k in range(50):
        assert raw.f.fmi2DoStep(c, 0.01 * k, 0.01, 1) == fmi2OK
    state = ctypes.c_void_p()
    assert raw.f.fmi2GetFMUstate(c, ctypes.byref(state)) == fmi2OK
    size = ctypes.c_size_t()
    assert raw.f.fmi2SerializedFMUstateSize(c, state, ctypes.byref(size)) == fmi2OK
    buf = (ctypes.c_char * size.value)()
    assert raw.f.fmi2SerializeFMUstate(c, state, buf, size.value) == fmi2OK

    def run(inst, t0):
        out = []
        for k in range(30):
            _set_inputs(raw, inst, vr, [v + 0.01 * k for v in y], 1 if k > 10 else 0)
            out.append(raw.get_real(inst, [vr[n] for n in CMD]))
            assert raw.f.fmi2DoStep(inst, t0 + 0.01 * k, 0.01, 1) == fmi2OK
        return out

    first = run(c, 0.5)
    assert raw.f.fmi2SetFMUstate(c, state) == fmi2OK
    assert run(c, 0.5) == first
    other = _start(raw, vr)
    assert raw.f.fmi2ExitInitializationMode(other) == fmi2OK
    copy = ctypes.c_void_p()
    assert raw.f.fmi2DeSerializeFMUstate(other, buf, size.value, ctypes.byref(copy)) == fmi2OK
    assert raw.f.fmi2SetFMUstate(other, copy) == fmi2OK
    assert run(other, 0.5) == first
    for inst, s in ((c, state), (other, copy)):
        assert raw.f.fmi2FreeFMUstate(inst, ctypes.byref(s)) == fmi2OK
        raw.f.fmi2FreeInstance(inst)


def test_directional_derivatives_match_finite_differences(raw, vr):
    c = _start(raw, vr)
    y = np.array([5.9, 0.1, 1.3, 0.05, -0.04, 0.5, 0.1, 0.05, 0.02, 0.01, -0.02, 0.03])
    _set_inputs(raw, c, vr, y, 2)
    assert raw.f.fmi2ExitInitializationMode(c) == fmi2OK
    assert raw.f.fmi2DoStep(c, 0.0, 0.01, 1) == fmi2OK  # one sample under water
    _set_inputs(raw, c, vr, y, 2)
    cmd = [vr[n] for n in CMD]
    for name, h in (("z", 1e-6), ("theta", 1e-7), ("q", 1e-7)):
        out = doubles([0.0] * 5)
        assert raw.f.fmi2GetDirectionalDerivative(c, vrs(cmd), 5, vrs([vr[name]]), 1, doubles([1.0]), out) == fmi2OK
        i = OUT.index(name)
        hi, lo = y.copy(), y.copy()
        hi[i] += h
        lo[i] -= h
        _set_inputs(raw, c, vr, hi, 2)
        a = np.array(raw.get_real(c, cmd))
        _set_inputs(raw, c, vr, lo, 2)
        b = np.array(raw.get_real(c, cmd))
        _set_inputs(raw, c, vr, y, 2)
        fd = (a - b) / (2 * h)
        assert np.any(np.abs(fd) > 1e-3), name  # the commands do depend on it here
        np.testing.assert_allclose(list(out)[:5], fd, rtol=1e-5, atol=1e-4 * max(1.0, np.max(np.abs(fd))))
    raw.f.fmi2FreeInstance(c)


VALGRIND = ["valgrind", "-q", "--error-exitcode=99", "--leak-check=full", "--show-leak-kinds=all",
            "--errors-for-leak-kinds=definite,indirect,possible"]


@pytest.fixture(scope="module")
def stress(pilot_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("pilot_harness") / "stress"
    lib = pilot_dir / "binaries" / "linux64" / "MirsAliothPilot.so"
    # the harness draws solver settings too: a sampled model has none
    return compile_c([HARNESS / "stress.c"], out, pilot_dir / "sources", link_fmu(lib),
                     flags=("-O1", "-g", "-DSOLVER_MAX_STEP=-1"))


def test_random_call_sequence_and_cycles_under_valgrind(stress):
    proc = subprocess.run([*VALGRIND, str(stress), "random", "6000", "1"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "6000 calls" in proc.stdout and "0 failed checks" in proc.stdout
    assert int(proc.stdout.split("OK ")[1].split(",")[0]) > 500  # it gets past the errors
    proc = subprocess.run([*VALGRIND, str(stress), "cycles", "300"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and "cycles: 300" in proc.stdout, proc.stdout + proc.stderr


def test_fmi3_pilot_agrees_with_the_fmi2_pilot(raw, vr, tmp_path):
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave
    from fmpy.validation import validate_fmu

    path = tmp_path / "MirsAliothPilot3.fmu"
    alioth = Path(sys.executable).with_name("alioth")
    proc = subprocess.run([str(alioth), "build-fmu", "--pilot", "--fmi-version", "3", "-o", str(path)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0 and "FMI 3.0" in proc.stdout, proc.stdout + proc.stderr
    assert validate_fmu(str(path)) == []
    md3 = read_model_description(str(path))
    vr3 = {v.name: v.valueReference for v in md3.modelVariables}
    assert md3.modelExchange is None and "omega" in vr3 and "time" in vr3
    s = FMU3Slave(guid=md3.guid, unzipDirectory=extract(str(path)), modelIdentifier="MirsAliothPilot",
                  instanceName="pilot3")
    s.instantiate()
    s.enterInitializationMode(startTime=0.0)
    c = _start(raw, vr)
    rng = np.random.default_rng(5)
    for k in range(60):
        y = np.concatenate([[6.0, 0.0, 1.0] + rng.normal(0, 0.3, 3), rng.normal(0, 0.2, 9)])
        medium = int(rng.integers(0, 3))
        s.setFloat64([vr3[n] for n in OUT], list(y))
        s.setInt32([vr3["medium"]], [medium])
        _set_inputs(raw, c, vr, y, medium)
        if k == 0:
            s.exitInitializationMode()
            assert raw.f.fmi2ExitInitializationMode(c) == fmi2OK
        a = s.getFloat64([vr3["omega"], vr3["beta"]], nValues=5)
        b = raw.get_real(c, [vr[n] for n in CMD])
        assert list(a) == b
        s.doStep(currentCommunicationPoint=0.01 * k, communicationStepSize=0.01)
        assert raw.f.fmi2DoStep(c, 0.01 * k, 0.01, 1) == fmi2OK
    s.terminate()
    s.freeInstance()
    raw.f.fmi2FreeInstance(c)
