"""The Windows tools of the tests: mingw-w64 (compile), objdump (inspect a DLL), wine64 (run).

CI installs them (``.ci/run``: gcc-mingw-w64-x86-64, wine64). Where one is missing the tests
that need it fail, naming what to install, unless ``ALIOTH_SKIP_WINDOWS=1`` is set, which skips
them explicitly. wine runs with a throw-away prefix (``WINEPREFIX``) and ``WINEDEBUG=-all``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

SKIP_ENV = "ALIOTH_SKIP_WINDOWS"
MINGW = "x86_64-w64-mingw32-gcc"
OBJDUMP = "x86_64-w64-mingw32-objdump"


@dataclass(frozen=True)
class Tools:
    gcc: str
    objdump: str
    wine: str | None
    wineserver: str | None


def _first(*candidates: str) -> str | None:
    for c in candidates:
        path = shutil.which(c) if "/" not in c else (c if os.access(c, os.X_OK) else None)
        if path:
            return path
    return None


def require_tools(need_wine: bool = True) -> Tools:
    """The tools, or a failure that says what to install (a skip only with ALIOTH_SKIP_WINDOWS=1)."""
    tools = Tools(_first(MINGW), _first(OBJDUMP), _first("wine64", "/usr/lib/wine/wine64", "wine"),
                  _first("wineserver", "/usr/lib/wine/wineserver64", "/usr/lib/wine/wineserver"))
    missing = [name for name, path, pkg in ((MINGW, tools.gcc, "gcc-mingw-w64-x86-64"),
                                            (OBJDUMP, tools.objdump, "binutils-mingw-w64-x86-64"),
                                            ("wine64", tools.wine, "wine64")) if path is None]
    if not need_wine and "wine64" in missing:
        missing.remove("wine64")
    if missing:
        message = (f"{', '.join(missing)} not found: install the Debian packages gcc-mingw-w64-x86-64 and wine64 "
                   f"(apt-get install gcc-mingw-w64-x86-64 wine64; .ci/run does), or set {SKIP_ENV}=1 to skip the "
                   "Windows tests")
        if os.environ.get(SKIP_ENV) == "1":
            pytest.skip(f"{SKIP_ENV}=1: {message}")
        pytest.fail(message)
    return tools


def compile_exe(tools: Tools, sources, output: Path, include: Path) -> Path:
    """A Windows program, compiled with mingw-w64 and the host programs' strict warnings."""
    from conftest import compile_c

    return compile_c(sources, output, include, cc=tools.gcc)


def dll_info(tools: Tools, dll: Path) -> tuple[list[str], list[str]]:
    """The names a DLL exports and the DLLs it imports (``objdump -p``)."""
    text = subprocess.run([tools.objdump, "-p", str(dll)], capture_output=True, text=True, check=True).stdout
    imports = [line.split(":", 1)[1].strip() for line in text.splitlines() if "DLL Name:" in line]
    exports, table = [], False
    for line in text.splitlines():
        if line.startswith("[Ordinal/Name Pointer] Table"):
            table = True
            continue
        if table:
            if not line.strip().startswith("["):
                break
            exports.append(line.split("]", 1)[1].strip())
    return exports, imports


class Wine:
    """wine64 with its own prefix; :meth:`run` runs a Windows program."""

    def __init__(self, tools: Tools, prefix: Path, scratch: Path):
        self.tools = tools
        self.env = {**os.environ, "WINEPREFIX": str(prefix), "WINEDEBUG": "-all", "WINEDLLOVERRIDES": "mscoree,mshtml="}
        self.env.pop("DISPLAY", None)
        src = scratch / "noop.c"
        src.write_text("int main(void) { return 0; }\n")
        noop = compile_exe(tools, [src], scratch / "noop.exe", scratch)
        proc = self.run(noop, [], scratch, timeout=300)  # the first start creates the prefix
        assert proc.returncode == 0, f"wine could not run a trivial program: {proc.stderr[-2000:]}"

    def run(self, exe: Path, args, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
        return subprocess.run([self.tools.wine, str(exe), *map(str, args)], cwd=cwd, env=self.env, capture_output=True,
                              text=True, timeout=timeout)

    def close(self) -> None:
        if self.tools.wineserver:
            subprocess.run([self.tools.wineserver, "-k"], env=self.env, capture_output=True, timeout=60)
