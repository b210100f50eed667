"""Build the FMU: generate, compile with strict warnings, zip.

The archive holds ``modelDescription.xml``, ``binaries/linux64/<id>.so`` and ``sources/``
(every C file and header, the compile units listed in the XML's ``SourceFiles``), from which
fmpy or any user compiles the FMU on another platform (``gcc -shared -fPIC sources/*.c`` minus
``casadi_model.c``, which ``casadi_unit.c`` includes).
"""

from __future__ import annotations

import platform
import shutil
import subprocess
import tempfile
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from . import codegen, describe
from .spec import ModelSpec, default_spec

__all__ = ["BuildError", "BuildReport", "CFLAGS", "COMPILE_UNITS", "write_sources", "compile_library", "build_fmu"]

C_DIR = Path(__file__).parent / "c"

#: The translation units, in the order listed in modelDescription.xml.
COMPILE_UNITS = ("fmi2_wrapper.c", "logging.c", "fmustate.c", "cosim.c", "ode.c", "adapter.c", "casadi_unit.c")
HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h", "instance.h", "model.h", "cosim.h", "ode.h")
CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fvisibility=hidden", "-O2", "-fPIC")
_PLACEHOLDER_GUID = "{00000000-0000-0000-0000-000000000000}"


class BuildError(RuntimeError):
    """The C compiler failed or is missing; the message holds its output."""


@dataclass(frozen=True)
class BuildReport:
    """What :func:`build_fmu` made.

    Attributes
    ----------
    path : Path
        The FMU.
    guid : str
    seconds : float
        Wall time of the whole build (code generation, compilation, zip).
    codegen_seconds, compile_seconds : float
    """

    path: Path
    guid: str
    seconds: float
    codegen_seconds: float
    compile_seconds: float


def platform_folder() -> str:
    """The FMI 2.0 binaries folder of this machine (``linux64``)."""
    system, machine = platform.system(), platform.machine().lower()
    if system == "Linux" and machine in ("x86_64", "amd64"):
        return "linux64"
    if system == "Linux" and machine in ("aarch64", "arm64"):
        return "linux64-arm"  # not standard in FMI 2.0; the sources build everywhere
    raise BuildError(f"no FMI 2.0 binary folder for {system} {machine}: build from the FMU's sources/ instead")


def write_sources(spec: ModelSpec, directory: str | Path) -> str:
    """Write every source file of the FMU into ``directory``; return the GUID.

    Parameters
    ----------
    spec : ModelSpec
    directory : path
        Existing, empty directory (the FMU's ``sources/``).
    """
    directory = Path(directory)
    code = codegen.generate(spec, directory)
    for name in COMPILE_UNITS + HEADERS:
        shutil.copyfile(C_DIR / name, directory / name)
    hand = [(C_DIR / name).read_text() for name in COMPILE_UNITS + HEADERS]
    template = describe.model_description(spec, COMPILE_UNITS, _PLACEHOLDER_GUID)
    guid = describe.guid_of(template, code.c_file.read_text(), *hand)
    (directory / "model_vars.h").write_text(describe.vars_header(spec, code, guid))
    (directory / "model_table.h").write_text(describe.table_header(spec, code))
    (directory.parent / "modelDescription.xml").write_text(describe.model_description(spec, COMPILE_UNITS, guid))
    return guid


def compile_library(sources: str | Path, output: str | Path, extra_flags: Sequence[str] = ()) -> None:
    """Compile the units in ``sources`` into the shared library ``output`` (gcc, strict flags).

    Raises
    ------
    BuildError
        With the compiler's output, if it fails.
    """
    sources = Path(sources)
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        raise BuildError("no C compiler found (gcc or cc): install gcc to build the FMU")
    cmd = [cc, *CFLAGS, *extra_flags, "-shared", "-o", str(output), *(str(sources / u) for u in COMPILE_UNITS), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"compilation failed ({' '.join(cmd)}):\n{proc.stdout}{proc.stderr}")


def _zip(root: Path, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_suffix(target.suffix + ".part")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        for path in sorted(p for p in root.rglob("*") if p.is_file()):
            info = zipfile.ZipInfo(path.relative_to(root).as_posix(), date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, path.read_bytes())
    tmp.replace(target)


def build_fmu(path: str | Path = "build/MirsAlioth.fmu", spec: ModelSpec | None = None,
              extra_cflags: Sequence[str] = (), documentation: str | Path | None = None) -> BuildReport:
    """Generate, compile and zip the FMU.

    Parameters
    ----------
    path : path
        The ``.fmu`` to write (its folder is created).
    spec : ModelSpec, optional
        Default: :func:`fmu_build.spec.default_spec`.
    extra_cflags : sequence of str
        Added to the strict flags (e.g. ``-DFMU_PROFILE`` for the benchmark build).
    documentation : path, optional
        A file copied to ``documentation/`` in the archive.

    Returns
    -------
    BuildReport
    """
    t0 = time.perf_counter()
    spec = spec or default_spec()
    path = Path(path)
    with tempfile.TemporaryDirectory(prefix="fmu-build-") as tmp:
        root = Path(tmp)
        sources = root / "sources"
        sources.mkdir()
        guid = write_sources(spec, sources)
        t1 = time.perf_counter()
        binaries = root / "binaries" / platform_folder()
        binaries.mkdir(parents=True)
        compile_library(sources, binaries / f"{spec.identifier}.so", extra_cflags)
        t2 = time.perf_counter()
        if documentation is not None and Path(documentation).is_file():
            (root / "documentation").mkdir()
            shutil.copyfile(documentation, root / "documentation" / Path(documentation).name)
        _zip(root, path)
    t3 = time.perf_counter()
    return BuildReport(path, guid, t3 - t0, t1 - t0, t2 - t1)
