"""The benchmark's timing shim is generated for every function of the FMI 2.0 header."""

from __future__ import annotations

import re

from fmu_build.package import C_DIR
from fmu_build.profile import shim_source


def test_shim_wraps_every_fmi2_function():
    header = (C_DIR / "fmi2FunctionTypes.h").read_text()
    declared = set(re.findall(r"(fmi2\w+)TYPE\s*\(", header))
    src = shim_source(C_DIR / "fmi2FunctionTypes.h")
    defined = set(re.findall(r"^\S.*?\b(fmi2\w+)\(", src, re.M)) - {n + "TYPE" for n in declared}
    assert len(declared) == 44 and declared <= defined
    # unnamed parameters get names, so every wrapper forwards all its arguments
    assert "fmi2Status fmi2SerializeFMUstate(fmi2Component a0, fmi2FMUstate a1, fmi2Byte a2[], size_t a3)" in src
    assert "real_fmi2DoStep(a0, a1, a2, a3)" in src
