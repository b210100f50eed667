"""Build the FMU: generate, compile with strict warnings for each platform, zip.

The archive holds ``modelDescription.xml``, the binaries (FMI 2.0: ``binaries/linux64/<id>.so``
and, where mingw-w64 is installed, ``binaries/win64/<id>.dll``; FMI 3.0: ``x86_64-linux`` and
``x86_64-windows``) and ``sources/`` (every C file and header, the compile units listed in the
XML's ``SourceFiles`` for FMI 2.0 and in ``sources/buildDescription.xml`` for FMI 3.0), from
which fmpy or any user compiles the FMU on another platform (``casadi_model.c`` is not a compile
unit: ``casadi_unit.c`` includes it).
"""

from __future__ import annotations

import shutil
import tempfile
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from model.variables3 import fmi3_variables

from . import codegen, describe, describe3
from . import platforms as _platforms
from .platforms import PLATFORMS, BuildError, Platform, available, compile_libraries, native
from .spec import ModelSpec, default_spec

__all__ = ["BuildError", "BuildReport", "CFLAGS", "COMPILE_UNITS", "FMI_VERSIONS", "units", "write_sources",
           "compile_library", "build_fmu", "platform_folder"]

C_DIR = Path(__file__).parent / "c"

#: The strict flags of the linux64 build (:data:`fmu_build.platforms.CFLAGS` and ``-fPIC``).
CFLAGS = _platforms.CFLAGS + _platforms.PLATFORMS["linux64"].flags

#: The translation units every FMI version shares: the generic machinery (fmu.h), the
#: integrator, the history of the delayed inputs, the model adapter and the generated code.
COMMON_UNITS = ("calls.c", "logging.c", "lifecycle.c", "values.c", "exchange.c", "stepping.c", "sensitivity.c",
                "fmustate.c", "cosim.c", "ode.c", "delay.c", "adapter.c", "casadi_unit.c")
COMMON_HEADERS = ("fmu.h", "model.h", "cosim.h", "ode.h", "delay.h")
_WRAPPER_UNITS = {2: ("fmi2_wrapper.c",), 3: ("fmi3_calls.c", "fmi3_wrapper.c", "fmi3_absent.c")}
_FMI_HEADERS = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
                3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h", "fmi3_calls.h")}

#: The FMI versions the build knows.
FMI_VERSIONS = (2, 3)

#: The FMI 2.0 translation units, in the order listed in modelDescription.xml.
COMPILE_UNITS = _WRAPPER_UNITS[2] + COMMON_UNITS

_PLACEHOLDER_GUID = "{00000000-0000-0000-0000-000000000000}"


def _check_version(fmi_version: int) -> int:
    if fmi_version not in FMI_VERSIONS:
        raise BuildError(f"unknown FMI version {fmi_version!r}: expected 2 or 3")
    return int(fmi_version)


def units(fmi_version: int = 2) -> tuple[str, ...]:
    """The translation units of an FMU of this FMI version, in build order."""
    return _WRAPPER_UNITS[_check_version(fmi_version)] + COMMON_UNITS


def _headers(fmi_version: int) -> tuple[str, ...]:
    return _FMI_HEADERS[fmi_version] + COMMON_HEADERS


@dataclass(frozen=True)
class BuildReport:
    """What :func:`build_fmu` made.

    Attributes
    ----------
    path : Path
        The FMU.
    guid : str
        Its GUID (FMI 2.0) or instantiation token (FMI 3.0).
    seconds : float
        Wall time of the whole build (code generation, compilation, zip).
    codegen_seconds, compile_seconds : float
        Code generation, and compilation of every platform (they compile in parallel).
    platform_seconds : dict
        Wall time of each platform's compilation, by platform name.
    platforms : tuple of str
        The platforms the FMU has binaries for.
    notes : tuple of str
        What could not be built, and why (e.g. ``mingw-w64 not found, building linux64 only``).
    fmi_version : int
    """

    path: Path
    guid: str
    seconds: float
    codegen_seconds: float
    compile_seconds: float
    platform_seconds: dict = field(default_factory=dict)
    platforms: tuple = ()
    notes: tuple = ()
    fmi_version: int = 2


def platform_folder() -> str:
    """The FMI 2.0 binaries folder of this machine (``linux64``)."""
    return native().folders[2]


def write_sources(spec: ModelSpec, directory: str | Path, fmi_version: int = 2) -> str:
    """Write every source file of the FMU into ``directory`` and ``modelDescription.xml``
    beside it; return the GUID (instantiation token).

    Parameters
    ----------
    spec : ModelSpec
    directory : path
        Existing, empty directory (the FMU's ``sources/``).
    fmi_version : {2, 3}
    """
    fmi_version = _check_version(fmi_version)
    directory = Path(directory)
    code = codegen.generate(spec, directory)
    names = units(fmi_version) + _headers(fmi_version)
    for name in names:
        shutil.copyfile(C_DIR / name, directory / name)
    hand = [(C_DIR / name).read_text() for name in names]
    if fmi_version == 2:
        variables = spec.table.variables
        render = lambda guid: describe.model_description(spec, COMPILE_UNITS, guid)  # noqa: E731
    else:
        variables = fmi3_variables(spec.table, spec.sizes["nz"])
        render = lambda guid: describe3.model_description(spec, variables, guid)  # noqa: E731
        (directory / "buildDescription.xml").write_text(describe3.build_description(spec, units(3)))
    guid = describe.guid_of(render(_PLACEHOLDER_GUID), code.c_file.read_text(), *hand)
    (directory / "model_vars.h").write_text(describe.vars_header(spec, code, guid, n_vars=len(variables)))
    (directory / "model_table.h").write_text(describe.table_header(spec, code, variables))
    (directory.parent / "modelDescription.xml").write_text(render(guid))
    return guid


def compile_library(sources: str | Path, output: str | Path, extra_flags: Sequence[str] = (),
                    fmi_version: int = 2, target: str = "linux64") -> float:
    """Compile the units in ``sources`` into the shared library ``output`` (strict flags);
    return the compilation's wall time (s).

    Raises
    ------
    BuildError
        With the compiler's output, if it fails.
    """
    jobs = [(PLATFORMS[target], Path(output))]
    return compile_libraries(jobs, Path(sources), units(fmi_version), extra_flags)[target]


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


def _targets(platforms: Sequence[str] | None) -> tuple[tuple[Platform, ...], tuple[str, ...]]:
    if platforms is None:
        return available()
    unknown = [p for p in platforms if p not in PLATFORMS]
    if unknown or not platforms:
        raise BuildError(f"unknown platform(s) {unknown or list(platforms)}: expected some of {sorted(PLATFORMS)}")
    return tuple(PLATFORMS[p] for p in dict.fromkeys(platforms)), ()


def build_fmu(path: str | Path = "build/MirsAlioth.fmu", spec: ModelSpec | None = None,
              extra_cflags: Sequence[str] = (), documentation: str | Path | None = None, fmi_version: int = 2,
              platforms: Sequence[str] | None = None) -> BuildReport:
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
    fmi_version : {2, 3}
        FMI 2.0 (``MirsAlioth.fmu``) or FMI 3.0 (``MirsAlioth3.fmu``), from the same table and
        generated code.
    platforms : sequence of str, optional
        ``"linux64"``, ``"win64"``. Default: every platform this machine can build (linux64,
        and win64 where mingw-w64 is installed; the report's ``notes`` say what was left out).

    Returns
    -------
    BuildReport

    Raises
    ------
    BuildError
        An unknown FMI version or platform, a missing compiler, a failed compilation.
    """
    fmi_version = _check_version(fmi_version)
    targets, notes = _targets(platforms)
    t0 = time.perf_counter()
    spec = spec or default_spec()
    path = Path(path)
    return assemble(path, spec.identifier, lambda sources: write_sources(spec, sources, fmi_version),
                    units(fmi_version), fmi_version, targets, notes, documentation, extra_cflags, t0)


def assemble(path: Path, identifier: str, write, c_units: Sequence[str], fmi_version: int, targets: tuple,
             notes: tuple, documentation, extra_cflags: Sequence[str], t0: float) -> BuildReport:
    """Write an FMU's sources (``write(sources_dir) -> guid``), compile its C units for the
    ``targets`` (:func:`_targets`, with its ``notes``), add the documentation and zip the archive
    to ``path``; the steps shared by the plant's FMU and the sampled models'
    (:mod:`.sampled_package`). ``t0``: when the build began, for the report's timings."""
    with tempfile.TemporaryDirectory(prefix="fmu-build-") as tmp:
        root = Path(tmp)
        sources = root / "sources"
        sources.mkdir()
        guid = write(sources)
        t1 = time.perf_counter()
        jobs = [(p, p.library(root, identifier, fmi_version)) for p in targets]
        per_platform = compile_libraries(jobs, sources, c_units, extra_cflags)
        t2 = time.perf_counter()
        if documentation is not None and Path(documentation).is_file():
            (root / "documentation").mkdir()
            shutil.copyfile(documentation, root / "documentation" / Path(documentation).name)
        _zip(root, path)
    t3 = time.perf_counter()
    return BuildReport(path, guid, t3 - t0, t1 - t0, t2 - t1, per_platform, tuple(p.name for p in targets), notes,
                       fmi_version)
