"""Model benchmarks: one evaluation of the generated C rhs and of its state Jacobian, with the
parameters symbolic (inputs), against a plain numpy implementation of the same rhs.

The C side is timed in C (a loop of 200,000 calls compiled with -O2, the best of 5 runs), so
Python's call overhead is not counted; the numpy side is timed in Python, which is how a numpy
model is used. The ratio compares the two as a user meets them.
"""

from __future__ import annotations

import subprocess
import tempfile
import timeit
from pathlib import Path

import casadi as ca
import numpy as np

from model import functions
from model.numpy_rhs import NumpyModel
from model.parameters import Parameters

HARNESS = r"""
#include <stdio.h>
#include <time.h>
#include "gen.h"
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(void) {
  double x[13] = {0.1, -0.2, 1.0, 0.99, 0.05, 0.08, 0.03, 0.1, 0.2, 0.3, 0.1, 0.2, 0.3};
  double u[11] = {100, 110, 120, 130, 0.3, 0, 0, 0, 0, 0, 0};
  double p[NP] = {PVALUES};
  double medium = 2, out[13 * 13];
  const double *arg[8] = {x, u, p, &medium};
  double *res[8] = {out};
  casadi_int iw[64]; double w[4096];
  const int n = 200000;
  double best_f = 1e9, best_j = 1e9, sink = 0;
  for (int rep = 0; rep < 5; rep++) {
    double t0 = now();
    for (int i = 0; i < n; i++) { x[0] = 1e-9 * i; rhs(arg, res, iw, w, 0); sink += out[7]; }
    double t1 = now();
    for (int i = 0; i < n; i++) { x[0] = 1e-9 * i; rhs_jx(arg, res, iw, w, 0); sink += out[7]; }
    double t2 = now();
    if ((t1 - t0) / n < best_f) best_f = (t1 - t0) / n;
    if ((t2 - t1) / n < best_j) best_j = (t2 - t1) / n;
  }
  printf("%.3f %.3f %g\n", best_f * 1e9, best_j * 1e9, sink);
  return 0;
}
"""


def _c_times() -> tuple[float, float]:
    f = functions.get("rhs")
    x, u, p, m = (ca.SX.sym(n, f.sparsity_in(i)) for i, n in enumerate(("x", "u", "p", "m")))
    jx = ca.Function("rhs_jx", [x, u, p, m], [ca.densify(ca.jacobian(f(x, u, p, m), x))])
    pv = Parameters().vector()
    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator("gen.c", {"with_header": True})
        gen.add(f)
        gen.add(jx)
        gen.generate(tmp + "/")
        src = HARNESS.replace("NP", str(len(pv))).replace("PVALUES", ", ".join(repr(v) for v in pv))
        Path(tmp, "main.c").write_text(src)
        exe = Path(tmp, "bench")
        subprocess.run(["gcc", "-O2", "-o", str(exe), str(Path(tmp, "main.c")), str(Path(tmp, "gen.c")), "-lm"],
                       check=True, cwd=tmp)
        out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split()
    return float(out[0]), float(out[1])


def _numpy_time() -> float:
    nm = NumpyModel(Parameters().vector())
    x = np.array([0.1, -0.2, 1.0, 0.1, 0.05, 0.08, 0.1, 0.2, 0.3, 0.1, 0.2, 0.3])
    u = np.array([100, 110, 120, 130, 0.3, 0, 0, 0, 0, 0, 0.0])
    n = 2000
    return min(timeit.repeat(lambda: nm.rhs_euler(x, u, 2), number=n, repeat=5)) / n * 1e9


def run() -> list[dict]:
    """Rows ``rhs_eval_ns``, ``rhs_jac_ns``, ``rhs_speedup_vs_numpy``."""
    f_ns, j_ns = _c_times()
    np_ns = _numpy_time()
    ratio = np_ns / f_ns
    return [
        {"name": "rhs_eval_ns", "value": f_ns, "unit": "ns", "target": 500.0, "meets": f_ns <= 500.0},
        {"name": "rhs_jac_ns", "value": j_ns, "unit": "ns", "target": 2000.0, "meets": j_ns <= 2000.0},
        {"name": "rhs_speedup_vs_numpy", "value": ratio, "unit": "x", "target": 100.0, "meets": ratio >= 100.0,
         "baseline": np_ns, "ratio": ratio},
    ]
