"""The generated C against the symbolic Functions (CasADi's check_codegen, for the FMU's code).

Generate, compile with the FMU's strict flags, load back, evaluate at random points and
compare with the CasADi Functions: every generated function (each right-hand side variant,
the selector), exact to 1e-12 relative.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest

from fmu_build import codegen
from fmu_build.package import CFLAGS, C_DIR
from fmu_build.spec import default_spec
from model.effects import TRUTH
from model.parameters import EFFECT_NAMES

RTOL = 1e-12  # relative, on max |value| (same arithmetic up to compiler reassociation)


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    spec = default_spec()
    d = tmp_path_factory.mktemp("codegen")
    code = codegen.generate(spec, d)
    shutil.copyfile(C_DIR / "casadi_unit.c", d / "casadi_unit.c")
    wrapper = d / "exports.c"
    # re-export the hidden generated functions for ctypes
    lines = ['#include "casadi_model.h"']
    for name in code.names:
        lines.append(f"__attribute__((visibility(\"default\"))) int x_{name}(const double **a, double **r, "
                     f"long long *iw, double *w, int m) {{ return {name}(a, r, iw, w, m); }}")
    wrapper.write_text("\n".join(lines) + "\n")
    so = d / "gen.so"
    cmd = [shutil.which("gcc"), *CFLAGS, "-shared", "-o", str(so), str(d / "casadi_unit.c"), str(wrapper), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return spec, ctypes.CDLL(str(so)), code


def call(lib, code, name, args, n_out):
    fn = getattr(lib, f"x_{name}")
    arrays = [np.ascontiguousarray(a, dtype=float) for a in args]
    arg = (ctypes.c_void_p * len(arrays))(*(a.ctypes.data for a in arrays))
    out = np.zeros(n_out)
    res = (ctypes.c_void_p * 1)(out.ctypes.data)
    w = np.zeros(max(1, code.work["sz_w"]))
    iw = np.zeros(max(1, code.work["sz_iw"]), dtype=np.int64)
    assert fn(arg, res, ctypes.c_void_p(iw.ctypes.data), ctypes.c_void_p(w.ctypes.data), 0) == 0
    return out


def close(a, b):
    a, b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
    return np.max(np.abs(a - b)) <= RTOL * max(1.0, np.max(np.abs(b)))


def random_point(rng, spec):
    n = spec.sizes
    x = rng.normal(size=n["nx"])
    x[3:7] /= np.linalg.norm(x[3:7])
    u = np.concatenate([rng.uniform(0, 1500, 4), rng.uniform(-1.5, 1.5, 1), rng.normal(size=n["nu"] - 5)])
    p = np.array([v.start for v in spec.table.of_kind("param")])
    paper = np.array([name not in EFFECT_NAMES for name in spec.table.params])
    p[paper] *= rng.uniform(0.8, 1.2, int(paper.sum()))  # the effects stay off (the selector's variant 0)
    return x, u, p


def with_effect(spec, p, name):
    """``p`` with the effect ``name`` switched on at its truth values."""
    p = p.copy()
    for k, v in TRUTH[name].items():
        p[spec.table.params.index(k)] = v
    return p


def test_generated_functions_match_casadi(compiled):
    spec, lib, code = compiled
    n = spec.sizes
    rng = np.random.default_rng(1)
    assert len(spec.variants) == 2 and code.active == (13, 18)  # the paper's model, the plant
    for i in range(20):
        x, u, p = random_point(rng, spec)
        if i % 2:  # half the points with an effect on (the selector then picks the plant)
            p = with_effect(spec, p, ("quadratic_damping", "motor_lag", "partial_submersion", "servo_lag")[i % 4])
        for j, rhs in enumerate(spec.variants):
            for k in range(spec.n_media):
                want = rhs(x, u, p, k)
                assert close(call(lib, code, f"gen_rhs_v{j}_m{k}", [x, u, p], n["nx"]), want)
                # the integrator's split: the parts without x once, the rest per stage; same bits
                w = call(lib, code, f"gen_prep_v{j}_m{k}", [u, p], code.work["nw"])
                split = call(lib, code, f"gen_stage_v{j}_m{k}", [x, u, p, w], n["nx"])
                assert np.array_equal(split, call(lib, code, f"gen_rhs_v{j}_m{k}", [x, u, p], n["nx"]))
                assert close(split, want)
        selected = call(lib, code, "gen_select", [p], 1)[0]
        assert selected == float(spec.select(p)) == (i % 2)
        for k in range(spec.n_media):  # the selected variant is the model
            want = spec.rhs(x, u, p, k)
            assert close(call(lib, code, f"gen_rhs_v{int(selected)}_m{k}", [x, u, p], n["nx"]), want)
        assert close(call(lib, code, "gen_outputs", [x, u, p], n["ny"]), spec.outputs(x, u, p))
        assert close(call(lib, code, "gen_indicators", [x, p], n["nz"]), spec.indicators(x, p))
        for medium in range(spec.n_media):
            for z in (-0.02, -0.005, 0.01, 0.045, 0.06):
                xz = x.copy()
                xz[2] = z
                got = call(lib, code, "gen_next_medium", [[medium], xz, p], 1)
                assert got[0] == float(spec.next_medium(medium, xz, p))
        s = rng.normal(size=n["ns"])
        assert close(call(lib, code, "gen_initial_state", [s, p, u], n["nx"]), spec.initial_state(s, p, u))


def test_generated_directional_derivatives_are_exact(compiled):
    spec, lib, code = compiled
    n = spec.sizes
    rng = np.random.default_rng(2)
    xs, us, ps, ms = (ca.SX.sym("x", n["nx"]), ca.SX.sym("u", n["nu"]), ca.SX.sym("p", n["np"]), ca.SX.sym("m"))
    jacs = []
    for rhs in spec.variants:
        jacs.append((ca.Function("jx", [xs, us, ps, ms], [ca.jacobian(rhs(xs, us, ps, ms), xs)]),
                     ca.Function("ju", [xs, us, ps, ms], [ca.jacobian(rhs(xs, us, ps, ms), us)])))
    jy = ca.Function("jy", [xs, us, ps], [ca.jacobian(spec.outputs(xs, us, ps), xs)])
    for i in range(10):
        x, u, p = random_point(rng, spec)
        if i % 2:
            p = with_effect(spec, p, ("motor_lag", "quadratic_damping")[i % 4 // 2])
        dx, du = rng.normal(size=n["nx"]), rng.normal(size=n["nu"])
        for j, (jac_x, jac_u) in enumerate(jacs):
            for medium in range(spec.n_media):
                want = np.array(jac_x(x, u, p, medium)) @ dx + np.array(jac_u(x, u, p, medium)) @ du
                got = call(lib, code, f"gen_rhs_jvp_v{j}", [x, u, p, [medium], dx, du, np.zeros(n["np"])], n["nx"])
                assert close(got, want)
        want = np.array(jy(x, u, p)) @ dx
        got = call(lib, code, "gen_outputs_jvp", [x, u, p, dx, du, np.zeros(n["np"])], n["ny"])
        assert close(got, want)
