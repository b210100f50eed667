"""A sampled model (a discrete-time controller such as the pilot) ready to be an FMU: its spec,
its generated C and its C headers.

The plant is a :class:`fmu_build.spec.ModelSpec` (continuous states, an integrator); a sampled
model is a :class:`SampledSpec`: a memory ``x`` that changes only at the samples, one sample
per communication step. It reuses the FMU's generic FMI machinery (``c/fmu.h``, both FMI
wrappers, the value, life-cycle and FMU-state code) with its own adapter
(``c/sampled_adapter.c``) and step (``c/sampled_step.c``) in place of ``adapter.c`` and the
integrator. Co-simulation only.

==================  ===================================================  =========================
Function            signature                                            C name
==================  ===================================================  =========================
``prep``            p -> w                                               ``gen_prep``
``step``            t, u, x, p, w -> y, x_next                           ``gen_step``
``check``           p -> k                                               ``gen_check``
(derived)           t, u, x, p, w, dx, du -> dy (forward mode)           ``gen_jvp``
==================  ===================================================  =========================

``check`` returns 0 for parameters that can be used, else the 1-based index in ``p`` of the
first that cannot; the FMU then refuses to initialise (and to step), naming it and
:attr:`SampledSpec.check_reason`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from model.variables import VariableTable

from .codegen import C_FILE, H_FILE, GeneratedCode
from .describe import CAUSALITY_CODES, DOMAIN_CODES, KIND_CODES, LOG_CATEGORIES, TYPE_CODES, VARIABILITY_CODES, \
    _TYPE_ORDER, _c_array, _count, _macro, _num
from .spec import SpecError

__all__ = ["SampledSpec", "c_functions", "generate", "vars_header", "table_header"]


@dataclass(frozen=True)
class SampledSpec:
    """A sampled model ready to be turned into a co-simulation FMU.

    Attributes
    ----------
    identifier, description : str
    table : VariableTable
        Rows of kind ``param``, ``input`` (Real, or Integer for a whole-number input such as
        a medium), ``output`` and ``state`` (the memory: discrete locals).
    prep, step, check : casadi.Function
        See the module table.
    check_reason : str
        What ``check`` asks of the parameters, for the error message.
    memory_start : tuple of float
        The memory at the start (and after a reset).
    """

    identifier: str
    description: str
    table: VariableTable
    prep: ca.Function
    step: ca.Function
    check: ca.Function
    check_reason: str
    memory_start: tuple

    @property
    def sizes(self) -> dict[str, int]:
        """``nx`` (memory), ``nu``, ``np``, ``ny``, ``nw`` from the Functions."""
        f = self.step
        return {"nx": f.size1_in(2), "nu": f.size1_in(1), "np": f.size1_in(3), "ny": f.size1_out(0),
                "nw": f.size1_in(4)}

    def symbols(self) -> dict[str, ca.SX]:
        """Fresh symbols ``t, u, x, p, w`` sized for the spec."""
        n = self.sizes
        return {"t": ca.SX.sym("t"), "u": ca.SX.sym("u", n["nu"]), "x": ca.SX.sym("x", n["nx"]),
                "p": ca.SX.sym("p", n["np"]), "w": ca.SX.sym("w", n["nw"])}

    def validate(self) -> "SampledSpec":
        """Check that the Functions and the table agree; return self.

        Raises
        ------
        SpecError
            A size that differs between the Functions and the table.
        """
        n, t = self.sizes, self.table
        expect = {"nx": len(t.states), "nu": len(t.inputs), "np": len(t.params), "ny": len(t.outputs)}
        for key, value in expect.items():
            if n[key] != value:
                raise SpecError(f"{key}: the variable table has {value} but the Functions have {n[key]}")
        if len(self.memory_start) != n["nx"]:
            raise SpecError(f"memory_start has {len(self.memory_start)} values for a memory of {n['nx']}")
        sig = {"prep": (self.prep, [n["np"]], [n["nw"]]), "check": (self.check, [n["np"]], [1]),
               "step": (self.step, [1, n["nu"], n["nx"], n["np"], n["nw"]], [n["ny"], n["nx"]])}
        for name, (f, ins, outs) in sig.items():
            got_in = [f.size1_in(i) * f.size2_in(i) for i in range(f.n_in())]
            got_out = [f.size1_out(i) * f.size2_out(i) for i in range(f.n_out())]
            if got_in != ins or got_out != outs:
                raise SpecError(f"Function {name!r}: expected inputs {ins} -> {outs} but got {got_in} -> {got_out}")
        return self


def c_functions(spec: SampledSpec) -> list[ca.Function]:
    """The Functions to generate, with their C names (module table)."""
    t, u, x, p, w = spec.symbols().values()
    dx, du = ca.SX.sym("dx", x.numel()), ca.SX.sym("du", u.numel())
    y, x_next = spec.step(t, u, x, p, w)
    return [
        ca.Function("gen_prep", [p], [ca.cse(spec.prep(p))], ["p"], ["w"]),
        ca.Function("gen_step", [t, u, x, p, w], [ca.cse(y), ca.cse(x_next)], ["t", "u", "x", "p", "w"],
                    ["y", "x_next"]),
        ca.Function("gen_check", [p], [spec.check(p)], ["p"], ["bad"]),
        ca.Function("gen_jvp", [t, u, x, p, w, dx, du], [ca.cse(ca.jtimes(y, ca.vertcat(x, u), ca.vertcat(dx, du)))],
                    ["t", "u", "x", "p", "w", "dx", "du"], ["dy"]),
    ]


def generate(spec: SampledSpec, directory: str | Path) -> GeneratedCode:
    """Write ``casadi_model.c`` and ``casadi_model.h`` of the sampled model into ``directory``."""
    directory = Path(directory)
    funcs = c_functions(spec)
    gen = ca.CodeGenerator(C_FILE, {"with_header": True, "prefix": "gen_internal_", "casadi_int": "long long int",
                                    "casadi_real": "double"})
    for f in funcs:
        gen.add(f)
    gen.generate(str(directory) + "/")
    work = {"nw": spec.sizes["nw"], "sz_arg": max(int(f.sz_arg()) for f in funcs),
            "sz_res": max(int(f.sz_res()) for f in funcs), "sz_iw": max(int(f.sz_iw()) for f in funcs),
            "sz_w": max(int(f.sz_w()) for f in funcs)}
    return GeneratedCode(directory / C_FILE, directory / H_FILE, work, tuple(f.name() for f in funcs))


def vars_header(spec: SampledSpec, code: GeneratedCode, guid: str, n_vars: int) -> str:
    """``model_vars.h`` of a sampled model (``n_vars``: rows of ``model_table.h``)."""
    n = spec.sizes
    lines = ["/* model_vars.h: generated by fmu_build/sampled.py. Do not edit. */", "#ifndef MODEL_VARS_H",
             "#define MODEL_VARS_H", "", f'#define MODEL_IDENTIFIER_STRING "{spec.identifier}"',
             f'#define MODEL_GUID "{guid}"', "",
             "/* a sampled model: co-simulation only, no continuous states, events or solver */",
             "#define MODEL_SAMPLED 1", "#define MODEL_HAS_MODEL_EXCHANGE 0", ""]
    sizes = {"NX": n["nx"], "NU": n["nu"], "NP": n["np"], "NY": n["ny"], "NZ": 0, "NS": 0, "NSET": 0}
    for key, value in sizes.items():
        lines += [f"#define MODEL_{key} {value}", f"#define MODEL_{key}_ALLOC {max(1, value)}"]
    lines += [
        "#define MODEL_NMEDIA 1", "#define MODEL_NVARIANTS 1", f"#define MODEL_NVARS {n_vars}",
        f"#define MODEL_SZ_ARG {max(1, code.work['sz_arg'])}", f"#define MODEL_SZ_RES {max(1, code.work['sz_res'])}",
        f"#define MODEL_SZ_IW_ALLOC {max(1, code.work['sz_iw'])}",
        f"#define MODEL_SZ_W_ALLOC {max(1, code.work['sz_w'])}", f"#define MODEL_NW_ALLOC {max(1, code.work['nw'])}",
        "", "/* fmi2SetupExperiment's tolerance has no solver to set: it lands in an unused slot */",
        "#define SOLVER_RTOL 0", "", "/* log categories */",
    ]
    for i, (name, _) in enumerate(LOG_CATEGORIES):
        lines.append(f"#define {_macro(name)} {i}")
    lines.append(f"#define MODEL_N_LOG_CATEGORIES {len(LOG_CATEGORIES)}")
    names = ", ".join(f'"{name}"' for name, _ in LOG_CATEGORIES)
    lines += [f"#define MODEL_LOG_CATEGORY_NAMES {{{names}}}", "", "#endif", ""]
    return "\n".join(lines)


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def table_header(spec: SampledSpec, variables=None) -> str:
    """``model_table.h`` of a sampled model: the variable table as C data, the defaults, the
    memory at the start and the reason of the parameter check (for the adapter only).

    ``variables``: the rows as the FMU's FMI version declares them (default the table's).
    """
    t = spec.table
    rows = sorted(t.variables if variables is None else variables, key=lambda v: (_TYPE_ORDER[v.type], v.vr))
    lines = ["/* model_table.h: generated by fmu_build/sampled.py. Do not edit. Included by sampled_adapter.c.",
             " * Rows sorted by (type, value reference) for binary search. */", "#ifndef MODEL_TABLE_H",
             "#define MODEL_TABLE_H", "", "static const VarInfo MODEL_VARS[MODEL_NVARS] = {"]
    for v in rows:
        lines.append(
            f"    {{.vr = {v.vr}u, .type = {TYPE_CODES[v.type]}, .kind = {KIND_CODES[v.kind]}, "
            f".causality = {CAUSALITY_CODES[v.causality]}, .variability = {VARIABILITY_CODES[v.variability]}, "
            f".domain = {DOMAIN_CODES[v.domain]}, .has_min = {int(v.min is not None)}, "
            f".has_max = {int(v.max is not None)}, .index = {v.index}, .count = {_count(v)}, "
            f".state = {-1 if v.state is None else v.state}, .min = {_num(v.min or 0.0)}, "
            f".max = {_num(v.max or 0.0)}, .name = \"{v.name}\"}},")
    lines += ["};", ""]
    lines.append(_c_array("MODEL_P_DEFAULT", [v.start for v in t.of_kind("param")], "MODEL_NP_ALLOC"))
    lines.append(_c_array("MODEL_S_DEFAULT", [], "MODEL_NS_ALLOC"))
    lines.append(_c_array("MODEL_SET_DEFAULT", [], "MODEL_NSET_ALLOC"))
    lines.append(_c_array("MODEL_U_DEFAULT", [v.start for v in t.of_kind("input")], "MODEL_NU_ALLOC"))
    lines.append(_c_array("MODEL_X_NOMINAL", [1.0] * len(t.states), "MODEL_NX_ALLOC"))
    lines.append(_c_array("MODEL_X_START", list(spec.memory_start), "MODEL_NX_ALLOC"))
    lines += ["", f"#define MODEL_CHECK_REASON {_c_string(spec.check_reason)}", "", "#endif", ""]
    return "\n".join(lines)
