"""Fixtures of the FMU tests: the FMU (FMI 2.0, linux64 and win64 binaries) and the FMI 3.0 FMU,
each built once per session into a temporary folder, their unzipped copies, a raw ctypes binding
of the FMI 2.0 library (for calls fmpy would not make: NULL pointers, out-of-sequence calls; the
FMI 3.0 one is in ``fmi3raw.py``), a C compiler helper for the harnesses, and the Windows tools
(mingw-w64, wine64 with a throw-away prefix, ``windows.py``)."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HARNESS = ROOT / "fmu_build" / "harness"
EXAMPLES = ROOT / "fmu_build" / "examples"

fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal = 0, 1, 2, 3, 4
ME, CS = 0, 1


@pytest.fixture(scope="session")
def fmu_path(tmp_path_factory) -> Path:
    """``MirsAlioth.fmu`` built from the current sources (not a prior ``make``)."""
    from fmu_build.package import build_fmu

    path = tmp_path_factory.mktemp("fmu") / "MirsAlioth.fmu"
    build_fmu(path)
    return path


@pytest.fixture(scope="session")
def fmu_dir(fmu_path, tmp_path_factory) -> Path:
    """The FMU unzipped."""
    target = tmp_path_factory.mktemp("unzipped")
    with zipfile.ZipFile(fmu_path) as zf:
        zf.extractall(target)
    return target


@pytest.fixture(scope="session")
def fmu_lib(fmu_dir) -> Path:
    """The FMU's shared library."""
    return fmu_dir / "binaries" / "linux64" / "MirsAlioth.so"


@pytest.fixture(scope="session")
def fmu3_path(tmp_path_factory) -> Path:
    """``MirsAlioth3.fmu`` (FMI 3.0) built from the current sources by the command users run,
    ``alioth build-fmu --fmi-version 3 -o PATH``."""
    path = tmp_path_factory.mktemp("fmu3") / "MirsAlioth3.fmu"
    alioth = Path(sys.executable).with_name("alioth")  # the entry point installed in the venv
    proc = subprocess.run([str(alioth), "build-fmu", "--fmi-version", "3", "-o", str(path)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0 and "FMI 3.0" in proc.stdout, proc.stdout + proc.stderr
    return path


@pytest.fixture(scope="session")
def fmu3_dir(fmu3_path, tmp_path_factory) -> Path:
    """The FMI 3.0 FMU unzipped."""
    target = tmp_path_factory.mktemp("unzipped3")
    with zipfile.ZipFile(fmu3_path) as zf:
        zf.extractall(target)
    return target


@pytest.fixture(scope="session")
def fmu3_lib(fmu3_dir) -> Path:
    """The FMI 3.0 FMU's shared library."""
    return fmu3_dir / "binaries" / "x86_64-linux" / "MirsAlioth.so"


@pytest.fixture(scope="session")
def windows_tools():
    """The mingw-w64 compiler and objdump (fails naming what to install, unless opted out)."""
    from windows import require_tools

    return require_tools(need_wine=False)


@pytest.fixture(scope="session")
def wine(tmp_path_factory):
    """wine64 with a throw-away prefix, created once per session; its wineserver is stopped at
    the end."""
    from windows import Wine, require_tools

    w = Wine(require_tools(need_wine=True), tmp_path_factory.mktemp("wineprefix"), tmp_path_factory.mktemp("wineboot"))
    yield w
    w.close()


@pytest.fixture(scope="session")
def model_description(fmu_path):
    from fmpy import read_model_description

    return read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def vr(model_description) -> dict:
    """Value reference by variable name."""
    return {v.name: v.valueReference for v in model_description.modelVariables}


@pytest.fixture(scope="session")
def md3(fmu3_path):
    """The FMI 3.0 FMU's model description (fmpy)."""
    from fmpy import read_model_description

    return read_model_description(str(fmu3_path))


@pytest.fixture(scope="session")
def vr3(md3) -> dict:
    """The FMI 3.0 FMU's value reference by variable name."""
    return {v.name: v.valueReference for v in md3.modelVariables}


@pytest.fixture()
def raw3(fmu3_lib, md3):
    """A fresh ctypes binding of the FMI 3.0 library (:class:`fmi3raw.RawFMU3`)."""
    from fmi3raw import RawFMU3

    return RawFMU3(fmu3_lib, md3.guid)


def compile_c(sources, output: Path, include: Path, libs=(), flags=("-O2",), cc=None) -> Path:
    """Compile a C program with strict warnings (raises with the compiler output); ``cc``
    default: the host's gcc (or cc)."""
    cc = cc or shutil.which("gcc") or shutil.which("cc")
    cmd = [cc, "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", *flags, f"-I{include}",
           *map(str, sources), "-o", str(output), *libs]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, f"compilation failed: {' '.join(cmd)}\n{proc.stderr}"
    return output


def link_fmu(lib: Path):
    """Linker arguments to link a program against the FMU's library."""
    return [str(lib), f"-Wl,-rpath,{lib.parent}", "-lm"]


# --- a raw ctypes binding -------------------------------------------------------------------------

LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
ALLOC = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
STEP_FINISHED = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", STEP_FINISHED), ("componentEnvironment", ctypes.c_void_p)]


class EventInfo(ctypes.Structure):
    _fields_ = [("newDiscreteStatesNeeded", ctypes.c_int), ("terminateSimulation", ctypes.c_int),
                ("nominalsOfContinuousStatesChanged", ctypes.c_int), ("valuesOfContinuousStatesChanged", ctypes.c_int),
                ("nextEventTimeDefined", ctypes.c_int), ("nextEventTime", ctypes.c_double)]


_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]

P, D, I, U, S = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_uint, ctypes.c_size_t
_PROTOTYPES = {
    "fmi2Instantiate": (P, [ctypes.c_char_p, I, ctypes.c_char_p, ctypes.c_char_p, P, I, I]),
    "fmi2FreeInstance": (None, [P]),
    "fmi2SetDebugLogging": (I, [P, I, S, P]),
    "fmi2SetupExperiment": (I, [P, I, D, D, I, D]),
    "fmi2EnterInitializationMode": (I, [P]),
    "fmi2ExitInitializationMode": (I, [P]),
    "fmi2Terminate": (I, [P]),
    "fmi2Reset": (I, [P]),
    "fmi2GetReal": (I, [P, P, S, P]),
    "fmi2GetInteger": (I, [P, P, S, P]),
    "fmi2GetBoolean": (I, [P, P, S, P]),
    "fmi2GetString": (I, [P, P, S, P]),
    "fmi2SetReal": (I, [P, P, S, P]),
    "fmi2SetInteger": (I, [P, P, S, P]),
    "fmi2SetBoolean": (I, [P, P, S, P]),
    "fmi2SetString": (I, [P, P, S, P]),
    "fmi2GetFMUstate": (I, [P, P]),
    "fmi2SetFMUstate": (I, [P, P]),
    "fmi2FreeFMUstate": (I, [P, P]),
    "fmi2SerializedFMUstateSize": (I, [P, P, P]),
    "fmi2SerializeFMUstate": (I, [P, P, P, S]),
    "fmi2DeSerializeFMUstate": (I, [P, P, S, P]),
    "fmi2GetDirectionalDerivative": (I, [P, P, S, P, S, P, P]),
    "fmi2EnterEventMode": (I, [P]),
    "fmi2NewDiscreteStates": (I, [P, P]),
    "fmi2EnterContinuousTimeMode": (I, [P]),
    "fmi2CompletedIntegratorStep": (I, [P, I, P, P]),
    "fmi2SetTime": (I, [P, D]),
    "fmi2SetContinuousStates": (I, [P, P, S]),
    "fmi2GetDerivatives": (I, [P, P, S]),
    "fmi2GetEventIndicators": (I, [P, P, S]),
    "fmi2GetContinuousStates": (I, [P, P, S]),
    "fmi2GetNominalsOfContinuousStates": (I, [P, P, S]),
    "fmi2SetRealInputDerivatives": (I, [P, P, S, P, P]),
    "fmi2GetRealOutputDerivatives": (I, [P, P, S, P, P]),
    "fmi2DoStep": (I, [P, D, D, I]),
    "fmi2CancelStep": (I, [P]),
    "fmi2GetStatus": (I, [P, I, P]),
    "fmi2GetRealStatus": (I, [P, I, P]),
    "fmi2GetIntegerStatus": (I, [P, I, P]),
    "fmi2GetBooleanStatus": (I, [P, I, P]),
    "fmi2GetStringStatus": (I, [P, I, P]),
}


def doubles(values):
    values = list(values)
    return (ctypes.c_double * max(1, len(values)))(*values)


def vrs(values):
    values = list(values)
    return (ctypes.c_uint * max(1, len(values)))(*values)


class RawFMU:
    """The FMU's library through ctypes, with a logger that records every message.

    ``fmu.f.fmi2DoStep(c, ...)`` calls the C function with any arguments, NULL included;
    ``fmu.messages`` holds ``(status, category, message)`` tuples.
    """

    def __init__(self, lib: Path, guid: str):
        self.lib = ctypes.CDLL(str(lib))
        self.guid = guid
        for name, (res, args) in _PROTOTYPES.items():
            fn = getattr(self.lib, name)
            fn.restype = res
            fn.argtypes = args
        self.f = self.lib
        self.messages: list[tuple[int, str, str]] = []
        self._logger = LOGGER(self._log)
        self._alloc = ALLOC(lambda n, s: _libc.calloc(n, s))
        self._free = FREE(lambda p: _libc.free(p))
        self.callbacks = Callbacks(self._logger, self._alloc, self._free, STEP_FINISHED(), None)

    def _log(self, env, name, status, category, message):
        self.messages.append((status, (category or b"").decode(), (message or b"").decode()))

    def instantiate(self, kind: int = CS, logging: bool = False, name: bytes = b"test"):
        c = self.f.fmi2Instantiate(name, kind, self.guid.encode(), None, ctypes.byref(self.callbacks), 0, int(logging))
        assert c, f"fmi2Instantiate failed: {self.messages[-3:]}"
        return c

    def initialized(self, kind: int = CS, start: dict | None = None, vr: dict | None = None):
        """An instance past fmi2ExitInitializationMode (start values by name, given ``vr``)."""
        c = self.instantiate(kind)
        assert self.f.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == fmi2OK
        if start:
            names = list(start)
            assert self.f.fmi2SetReal(c, vrs(vr[n] for n in names), len(names), doubles(start[n] for n in names)) == fmi2OK
        assert self.f.fmi2EnterInitializationMode(c) == fmi2OK
        assert self.f.fmi2ExitInitializationMode(c) == fmi2OK, self.messages[-3:]
        return c

    def get_real(self, c, refs):
        refs = list(refs)
        out = doubles([0.0] * len(refs))
        status = self.f.fmi2GetReal(c, vrs(refs), len(refs), out)
        assert status == fmi2OK, self.messages[-3:]
        return list(out)[: len(refs)]

    def last_error(self) -> str:
        errors = [m for s, _, m in self.messages if s >= fmi2Discard]
        return errors[-1] if errors else ""


@pytest.fixture()
def raw(fmu_lib, model_description) -> RawFMU:
    """A fresh raw binding (its own message list) of the session's FMU library."""
    return RawFMU(fmu_lib, model_description.guid)


@pytest.fixture(scope="session")
def foreign_log(tmp_path_factory):
    """``foreign_log(case_name, seed) -> Path``: a foreign-world log (``tests/foreign``), each
    flight flown once per session and each log written once (seeds: see
    ``tests/foreign/catalogue.py``)."""
    from tests.foreign.catalogue import make_log

    folder = tmp_path_factory.mktemp("foreign")

    def make(name: str, seed: int) -> Path:
        return make_log(name, seed, folder)

    return make
