"""CasADi -> C: the model's Functions as generated C, the build output the wrapper calls.

The generated file ``casadi_model.c`` (and its header) is never edited: it is rebuilt from the
spec on every build. The C wrapper calls these functions by fixed names:

============================  ============================================  ==================
C function                    arguments -> results                          from
============================  ============================================  ==================
``gen_rhs_v<j>_m<k>``         x, u, p -> xdot                               variant j, medium k
``gen_prep_v<j>_m<k>``        u, p -> w                                     its parts without x
``gen_stage_v<j>_m<k>``       x, u, p, w -> xdot                            the rest
``gen_rhs_jvp_v<j>``          x, u, p, medium, dx, du, dp -> dxdot          exact forward mode
``gen_select``                p -> j                                        ``selector``
``gen_input_delay``           p -> delay                                    ``input_delay``
``gen_outputs``               x, u, p -> y                                  ``outputs``
``gen_indicators``            x, p -> ind                                   ``indicators``
``gen_next_medium``           medium, x, p -> medium                        ``next_medium``
``gen_initial_state``         s, p, u -> x0                                 ``initial_state``
``gen_outputs_jvp``           x, u, p, dx, du, dp -> dy                     exact forward mode
============================  ============================================  ==================

Each right-hand side variant (:attr:`fmu_build.spec.ModelSpec.variants`) is specialised per
medium (the constant medium folds the switches away) and split for the integrator: the inputs
are held over a communication step, so every subexpression that does not depend on the state
(the morphing geometry, the mass matrix and its inverse, the propulsion wrench...) is computed
once per step by ``gen_prep_v<j>_m<k>`` and the stages evaluate only ``gen_stage_v<j>_m<k>``
(CasADi's ``extract_parametric``; the results are the same to the last bit). The directional
derivatives are CasADi's exact forward-mode derivatives (``jtimes``).

A variant's *active states* are its states up to the last one whose derivative is not
structurally zero: the integrator advances only those (the frozen tail, e.g. the lag states
of the paper's model in the plant's state vector, keeps its value), so a variant costs what a
model of its own size would, to the last bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from .spec import ModelSpec

__all__ = ["GeneratedCode", "c_functions", "generate", "active_states"]

PREFIX = "gen_"
C_FILE = "casadi_model.c"
H_FILE = "casadi_model.h"


@dataclass(frozen=True)
class GeneratedCode:
    """What :func:`generate` wrote.

    Attributes
    ----------
    c_file, h_file : Path
        The generated source and header.
    work : dict
        ``sz_arg, sz_res, sz_iw, sz_w``: the largest work sizes over the functions (the
        wrapper allocates one set per instance); ``nw``: the largest ``w`` of a medium.
    names : tuple of str
        The C function names.
    active : tuple of int
        Active states of each variant (see the module docstring).
    """

    c_file: Path
    h_file: Path
    work: dict
    names: tuple[str, ...]
    active: tuple[int, ...] = ()


def active_states(f: ca.Function) -> int:
    """1 + the index of the last derivative of rhs-like ``f`` (x, u, p, medium -> xdot) that
    is not structurally zero."""
    args = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    xdot = ca.SX(f.call(args)[0])
    nz = [i for i in range(xdot.numel()) if not xdot[i].is_zero()]
    return 1 + max(nz) if nz else 1


def c_functions(spec: ModelSpec) -> list[ca.Function]:
    """The Functions to generate, with their C names (see the module table)."""
    n = spec.sizes
    x, u, p, s, medium = spec.symbols().values()
    dx = ca.SX.sym("dx", n["nx"])
    du = ca.SX.sym("du", n["nu"])
    dp = ca.SX.sym("dp", n["np"])
    out = []

    def add(name, args, names, expr, out_name):
        # common subexpression elimination: the rhs shrinks by about a quarter
        out.append(ca.Function(f"{PREFIX}{name}", args, [ca.cse(expr)], names, [out_name]))

    known = ca.vertcat(x, u, p)
    seed = ca.vertcat(dx, du, dp)
    for j, rhs in enumerate(spec.variants):
        for k in range(spec.n_media):
            xdot_k = ca.cse(rhs(x, u, p, k))
            add(f"rhs_v{j}_m{k}", [x, u, p], ["x", "u", "p"], xdot_k, "xdot")
            stage, w, prep = ca.extract_parametric(xdot_k, ca.vertcat(u, p))
            w, prep = ca.vertcat(*w), ca.vertcat(*prep)
            add(f"prep_v{j}_m{k}", [u, p], ["u", "p"], prep, "w")
            add(f"stage_v{j}_m{k}", [x, u, p, w], ["x", "u", "p", "w"], stage, "xdot")
        add(f"rhs_jvp_v{j}", [x, u, p, medium, dx, du, dp], ["x", "u", "p", "medium", "dx", "du", "dp"],
            ca.jtimes(rhs(x, u, p, medium), known, seed), "dxdot")
    add("select", [p], ["p"], spec.select(p), "variant")
    add("input_delay", [p], ["p"], spec.delay(p), "delay")
    y = spec.outputs(x, u, p)
    add("outputs", [x, u, p], ["x", "u", "p"], y, "y")
    add("indicators", [x, p], ["x", "p"], spec.indicators(x, p), "ind")
    add("next_medium", [medium, x, p], ["medium", "x", "p"], spec.next_medium(medium, x, p), "medium_next")
    add("initial_state", [s, p, u], ["s", "p", "u"], spec.initial_state(s, p, u), "x0")
    add("outputs_jvp", [x, u, p, dx, du, dp], ["x", "u", "p", "dx", "du", "dp"], ca.jtimes(y, known, seed), "dy")
    return out


def generate(spec: ModelSpec, directory: str | Path) -> GeneratedCode:
    """Write ``casadi_model.c`` and ``casadi_model.h`` for ``spec`` into ``directory``.

    Parameters
    ----------
    spec : ModelSpec
    directory : path
        Existing output directory.

    Returns
    -------
    GeneratedCode
    """
    directory = Path(directory)
    funcs = c_functions(spec)
    gen = ca.CodeGenerator(C_FILE, {"with_header": True, "prefix": "gen_internal_", "casadi_int": "long long int",
                                    "casadi_real": "double"})
    for f in funcs:
        gen.add(f)
    gen.generate(str(directory) + "/")
    work = {
        "nw": max([f.size1_out(0) for f in funcs if f.name().startswith(f"{PREFIX}prep_v")] + [1]),
        "sz_arg": max(int(f.sz_arg()) for f in funcs),
        "sz_res": max(int(f.sz_res()) for f in funcs),
        "sz_iw": max(int(f.sz_iw()) for f in funcs),
        "sz_w": max(int(f.sz_w()) for f in funcs),
    }
    active = tuple(active_states(f) for f in spec.variants)
    return GeneratedCode(directory / C_FILE, directory / H_FILE, work, tuple(f.name() for f in funcs), active)
