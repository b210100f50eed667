"""The platforms an FMU's binaries are built for, and their compilers.

==========  ==========================  ======================  ==============  ================
platform    compiler                    FMI 2.0 folder          FMI 3.0 folder  library
==========  ==========================  ======================  ==============  ================
``linux64`` ``gcc`` (or ``cc``)         ``binaries/linux64``    ``x86_64-linux``  ``<id>.so``
``win64``   ``x86_64-w64-mingw32-gcc``  ``binaries/win64``      ``x86_64-windows`` ``<id>.dll``
==========  ==========================  ======================  ==============  ================

Both compile with the same strict flags (:data:`CFLAGS`: ``-Wall -Wextra -Wpedantic -Werror``
and hidden visibility; the FMI headers export the ``fmi2*`` / ``fmi3*`` functions, on Windows
with ``__declspec(dllexport)``, and nothing else is exported). The Windows DLL links libgcc
statically and depends on the Windows C runtime (``msvcrt.dll``) and ``KERNEL32.dll`` only.
``win64`` is cross-compiled with Debian's ``gcc-mingw-w64-x86-64`` where it is installed.
"""

from __future__ import annotations

import platform as _platform
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

__all__ = ["BuildError", "CFLAGS", "Platform", "PLATFORMS", "MINGW", "native", "available", "compile_libraries"]

#: Strict flags of every build (the generated CasADi C is compiled under them too).
CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fvisibility=hidden", "-O2")

#: The mingw-w64 cross compiler (Debian package gcc-mingw-w64-x86-64).
MINGW = "x86_64-w64-mingw32-gcc"


class BuildError(RuntimeError):
    """The C compiler failed or is missing; the message holds its output."""


@dataclass(frozen=True)
class Platform:
    """A target of the build.

    Attributes
    ----------
    name : str
        ``linux64`` or ``win64``.
    compilers : tuple of str
        Candidate compiler commands, the first found is used.
    folders : mapping
        Binaries folder by FMI major version (2, 3).
    suffix : str
        Shared library suffix.
    flags, libs : tuple of str
        Compiler flags (after :data:`CFLAGS`) and link arguments.
    package : str
        What to install where the compiler is missing.
    """

    name: str
    compilers: tuple[str, ...]
    folders: Mapping[int, str]
    suffix: str
    flags: tuple[str, ...]
    libs: tuple[str, ...]
    package: str

    def compiler(self) -> str | None:
        """The compiler's path, or None where it is not installed."""
        for name in self.compilers:
            path = shutil.which(name)
            if path:
                return path
        return None

    def library(self, root: Path, identifier: str, fmi_version: int) -> Path:
        """Where the library goes in the unzipped FMU ``root``."""
        return root / "binaries" / self.folders[fmi_version] / f"{identifier}{self.suffix}"


LINUX64 = Platform("linux64", ("gcc", "cc"), {2: "linux64", 3: "x86_64-linux"}, ".so", ("-fPIC",), ("-lm",), "gcc")
WIN64 = Platform("win64", (MINGW,), {2: "win64", 3: "x86_64-windows"}, ".dll", ("-static-libgcc",),
                 ("-Wl,--exclude-all-symbols",), "gcc-mingw-w64-x86-64")

#: Every platform, by name.
PLATFORMS: Mapping[str, Platform] = {p.name: p for p in (LINUX64, WIN64)}


def native() -> Platform:
    """The platform of this machine.

    Raises
    ------
    BuildError
        On a machine that is not x86_64 Linux (the FMU's ``sources/`` build anywhere).
    """
    system, machine = _platform.system(), _platform.machine().lower()
    if system == "Linux" and machine in ("x86_64", "amd64"):
        return LINUX64
    raise BuildError(f"no FMI binary folder for {system} {machine} here: build from the FMU's sources/ instead "
                     "(fmpy compile MirsAlioth.fmu)")


def available() -> tuple[tuple[Platform, ...], tuple[str, ...]]:
    """The platforms this machine can build (the native one, win64 where mingw-w64 is
    installed) and a note for each one it cannot."""
    here = native()
    found, notes = [here], []
    if WIN64.compiler():
        found.append(WIN64)
    else:
        notes.append(f"mingw-w64 not found, building {here.name} only (install {WIN64.package} for win64)")
    return tuple(found), tuple(notes)


def compile_libraries(jobs: Sequence[tuple[Platform, Path]], sources: Path, units: Sequence[str],
                      extra_flags: Sequence[str] = ()) -> dict[str, float]:
    """Compile ``units`` of ``sources`` into one shared library per (platform, output), the
    platforms in parallel.

    Returns
    -------
    dict
        Wall time of each platform's compilation (s), by platform name.

    Raises
    ------
    BuildError
        A missing compiler, or a compilation that failed (with the compiler's output).
    """
    running = []
    with tempfile.TemporaryFile("w+") as log_a, tempfile.TemporaryFile("w+") as log_b:
        logs = [log_a, log_b]
        if len(jobs) > len(logs):
            raise ValueError(f"compile_libraries: at most {len(logs)} platforms at once, got {len(jobs)}")
        compilers = []  # every one looked up before any compilation starts: none is left running
        for target, _ in jobs:
            cc = target.compiler()
            if cc is None:
                raise BuildError(f"no C compiler for {target.name} ({' or '.join(target.compilers)}): install "
                                 f"{target.package}")
            compilers.append(cc)
        for (target, output), log, cc in zip(jobs, logs, compilers):
            output.parent.mkdir(parents=True, exist_ok=True)
            cmd = [cc, *CFLAGS, *target.flags, *extra_flags, "-shared", "-o", str(output),
                   *(str(sources / u) for u in units), *target.libs]
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, text=True)
            running.append((target, cmd, log, time.perf_counter(), proc))
        seconds: dict[str, float] = {}
        while len(seconds) < len(running):  # each platform's own wall time, not the slowest's
            for target, _, _, t0, proc in running:
                if target.name not in seconds and proc.poll() is not None:
                    seconds[target.name] = time.perf_counter() - t0
            time.sleep(0.005)
        errors = []
        for target, cmd, log, _, proc in running:
            if proc.returncode != 0:
                log.seek(0)
                errors.append(f"compilation for {target.name} failed ({' '.join(cmd)}):\n{log.read()}")
    if errors:
        raise BuildError("\n".join(errors))
    return seconds
