"""The win64 binaries: the DLLs export only the FMI functions and import only the Windows C
runtime; the portable C master (fmu_build/examples/master.c), cross-compiled with mingw-w64
and run under wine64, flies the drop and a manoeuvre like linux64 under fmpy (1e-9); a
serialised state written by the Windows build continues in the Linux build, and back; each
without and with the command delay (``delay_s`` 25 ms: the state carries the inputs' history)."""

from __future__ import annotations

import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from conftest import EXAMPLES, compile_c
from windows import compile_exe, dll_info

#: What the DLLs may import: the Windows C runtime and the kernel.
ALLOWED_IMPORTS = {"kernel32.dll", "msvcrt.dll"}
OUT = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
TOL = 1e-9  # absolute, in m, rad, m/s, rad/s: the bound


def test_fmu_holds_both_platforms(fmu_path, fmu3_path):
    with zipfile.ZipFile(fmu_path) as zf:
        assert {"binaries/linux64/MirsAlioth.so", "binaries/win64/MirsAlioth.dll"} <= set(zf.namelist())
    with zipfile.ZipFile(fmu3_path) as zf:
        assert {"binaries/x86_64-linux/MirsAlioth.so", "binaries/x86_64-windows/MirsAlioth.dll"} <= set(zf.namelist())


@pytest.mark.parametrize("version, folder, n", [(2, "win64", 44), (3, "x86_64-windows", 75)])
def test_dll_exports_only_fmi_functions_and_imports_only_the_c_runtime(windows_tools, fmu_dir, fmu3_dir, version,
                                                                        folder, n):
    root = fmu_dir if version == 2 else fmu3_dir
    exports, imports = dll_info(windows_tools, root / "binaries" / folder / "MirsAlioth.dll")
    assert len(exports) == n  # every function of the standard's header, nothing else
    assert all(name.startswith(f"fmi{version}") for name in exports), [e for e in exports if not e.startswith("fmi")]
    assert imports and {i.lower() for i in imports} <= ALLOWED_IMPORTS, imports  # no libgcc, no winpthread


def _trace(stdout: str) -> np.ndarray:
    rows = [line.split()[1:] for line in stdout.splitlines() if line.startswith("trace ")]
    return np.array(rows, dtype=float)


@pytest.fixture(scope="module")
def work(fmu_dir, tmp_path_factory):
    """A folder holding a copy of the unzipped FMU as ``fmu/``: the masters run there."""
    d = tmp_path_factory.mktemp("windows")
    shutil.copytree(fmu_dir, d / "fmu")
    return d / "fmu"


@pytest.fixture(scope="module")
def masters(windows_tools, work):
    """master.c built for Linux (gcc) and for Windows (mingw-w64), both with strict warnings."""
    d = work.parent
    linux = compile_c([EXAMPLES / "master.c"], d / "master", work / "sources", ["-ldl"])
    windows = compile_exe(windows_tools, [EXAMPLES / "master.c"], d / "master.exe", work / "sources")
    return linux, windows


def _run_linux(master, fmu_dir, *args) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(master), str(fmu_dir), *map(str, args)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def _run_windows(wine, master, fmu_dir, *args) -> subprocess.CompletedProcess:
    # relative paths: the folder and the state files as seen from the program's cwd
    proc = wine.run(master, [fmu_dir.name, *args], cwd=fmu_dir.parent)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    return proc


DELAYS = (0.0, 0.025)


@pytest.fixture(scope="module", params=DELAYS, ids=["no_delay", "delay_25ms"])
def delay(request):
    return request.param


@pytest.fixture(scope="module")
def windows_flight(wine, masters, work, delay):
    return _trace(_run_windows(wine, masters[1], work, "--trace", "--delay", delay).stdout)


def _fmpy_replay(fmu_dir, md, inputs: np.ndarray, delay: float) -> np.ndarray:
    """The flight through fmpy on linux64, each step with the inputs the master applied."""
    from fmpy.fmi2 import FMU2Slave

    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(fmu_dir), modelIdentifier="MirsAlioth", instanceName="replay")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["z_start"], vr["delay_s"]], [-0.5, delay])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    refs = [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]]
    outs = [vr[n] for n in OUT]
    rows = []
    for k, u in enumerate(inputs):
        fmu.setReal(refs, list(u))
        fmu.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=0.01)
        rows.append(fmu.getReal(outs) + fmu.getInteger([vr["medium"]]))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(rows, dtype=float)


def test_windows_master_agrees_with_linux_fmpy(windows_flight, fmu_dir, model_description, delay):
    w = windows_flight
    assert w.shape == (300, 1 + 5 + 12 + 1)
    media = w[:, -1]
    assert list(dict.fromkeys(media.astype(int))) == [0, 1, 2]  # the drop into the water, then under water
    assert np.ptp(w[100:, 1 + 5 + 5]) > 0.5  # the manoeuvre turns (psi changes by more than 0.5 rad)
    assert np.ptp(w[100:, 1 + 5 + 2]) > 0.1  # and dives (z by more than 0.1 m)
    linux = _fmpy_replay(fmu_dir, model_description, w[:, 1:6], delay)
    assert np.array_equal(linux[:, -1], media)
    diff = np.max(np.abs(linux[:, :12] - w[:, 6:18]))
    assert diff <= TOL, diff


def _continuation(windows_flight, k: int) -> np.ndarray:
    return windows_flight[k:, 6:19]


@pytest.mark.parametrize("writer", ["windows", "linux"])
def test_serialised_state_crosses_platforms(wine, masters, work, windows_flight, writer, delay):
    """The state at 1.5 s (under water, in the manoeuvre), serialised by one build and restored
    by the other, continues as the uninterrupted flight does. With the delay, the state at
    2.01 s: the turn commanded at 2 s is still on its way (in the state's history)."""
    k = 150 if delay == 0.0 else 201
    linux_master, windows_master = masters
    state = work.parent / f"state-{writer}-{delay}.bin"
    if writer == "windows":
        _run_windows(wine, windows_master, work, "--save", state.name, k, "--delay", delay)
        rest = _trace(_run_linux(linux_master, work, "--load", state, "--trace").stdout)
    else:
        _run_linux(linux_master, work, "--save", state, k, "--delay", delay)
        rest = _trace(_run_windows(wine, windows_master, work, "--load", state.name, "--trace").stdout)
    assert state.stat().st_size > 500 and state.read_bytes()[:8] == b"FMI2STAT"
    assert rest.shape[0] == 300 - k and abs(rest[0, 0] - (k + 1) * 0.01) < 1e-12
    full = _continuation(windows_flight, k)
    assert np.array_equal(rest[:, -1], full[:, -1])
    diff = np.max(np.abs(rest[:, 6:18] - full[:, :12]))
    assert diff <= TOL, diff


def test_missing_tools_fail_naming_what_to_install(monkeypatch):
    """Without mingw-w64 or wine64 the Windows tests fail (CI installs them) and say what to
    install; only ALIOTH_SKIP_WINDOWS=1 turns that into a skip."""
    import windows

    monkeypatch.setattr(windows, "_first", lambda *names: None)
    monkeypatch.delenv(windows.SKIP_ENV, raising=False)
    with pytest.raises(pytest.fail.Exception, match="apt-get install gcc-mingw-w64-x86-64 wine64"):
        windows.require_tools()
    monkeypatch.setenv(windows.SKIP_ENV, "1")
    with pytest.raises(pytest.skip.Exception, match="ALIOTH_SKIP_WINDOWS=1"):
        windows.require_tools()
