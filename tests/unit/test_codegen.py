"""CasADi-generated C of the rhs, compiled with strict flags and loaded back (check_codegen style)."""

import ctypes
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest

from model import functions
from model.parameters import Parameters

STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
          # CasADi gives every generated function the same signature; some leave arguments unused
          "-Wno-unused-parameter"]


@pytest.fixture(scope="module")
def compiled_rhs(tmp_path_factory):
    assert shutil.which("gcc"), "gcc is required (installed by .ci/run)"
    d = tmp_path_factory.mktemp("codegen")
    gen = ca.CodeGenerator("rhs_gen.c", {"with_header": True})
    gen.add(functions.get("rhs"))
    gen.generate(str(d) + "/")
    lib = d / "rhs_gen.so"
    subprocess.run(["gcc", *STRICT, "-fPIC", "-shared", "-o", str(lib), str(d / "rhs_gen.c"), "-lm"], check=True)
    return ctypes.CDLL(str(lib))


def _call(lib, x, u, p, medium):
    n_arg, n_res, n_iw, n_w = (ctypes.c_longlong() for _ in range(4))
    lib.rhs_work(ctypes.byref(n_arg), ctypes.byref(n_res), ctypes.byref(n_iw), ctypes.byref(n_w))
    D = ctypes.POINTER(ctypes.c_double)
    bufs = [np.ascontiguousarray(a, dtype=float) for a in (x, u, p, [medium])]
    arg = (D * max(n_arg.value, 4))(*[b.ctypes.data_as(D) for b in bufs])
    out = np.zeros(13)
    res = (D * max(n_res.value, 1))(out.ctypes.data_as(D))
    iw = (ctypes.c_longlong * max(n_iw.value, 1))()
    w = (ctypes.c_double * max(n_w.value, 1))()
    assert lib.rhs(arg, res, iw, w, 0) == 0
    return out


def test_generated_c_matches_the_symbolic_function(compiled_rhs):
    """1000 random points, every medium: within 1e-12 relative (plus 1e-12 absolute near zero)."""
    f = functions.get("rhs")
    rng = np.random.default_rng(2024)
    base = np.asarray(Parameters().vector())
    worst = 0.0
    for i in range(1000):
        x = rng.normal(size=13)
        x[2] = rng.uniform(-0.2, 0.2)
        u = np.r_[rng.uniform(-800, 2000, 4), rng.uniform(-1.57, 1.57), rng.normal(size=6)]
        p = base * rng.uniform(0.8, 1.2, size=base.size)  # the parameters are inputs: vary them
        medium = i % 3
        c = _call(compiled_rhs, x, u, p, medium)
        s = np.asarray(f(x, u, p, medium)).ravel()
        worst = max(worst, float(np.max(np.abs(c - s) / (np.abs(s) + 1.0))))
    assert worst < 1e-12
