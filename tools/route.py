"""The route of one ``alioth diagnose`` run through the modules of ``analysis.gap``.

    python tools/route.py LOG [--whole] [--every-call] [--list]

Runs ``alioth diagnose LOG --json TMP`` in this process with a :func:`sys.setprofile` hook and
records, while :func:`analysis.gap.diagnose.diagnose` runs (``--whole``: the whole command,
reading the log and writing the JSON too), the functions of ``analysis/gap`` as they are
called. A reader following the log through the code reads each function once, where it is
first called: the route is the sequence of the modules of those first calls (``--every-call``:
of every call, the machine's route). Comprehensions are part of the function they are in
and are not counted.

* a *stay* is a maximal run of the route inside one module;
* a *return* is a stay in a module the route had already left (stays minus modules).

Printed: the totals, then per module its stays and returns. Then the route by stage
(:func:`stage_of`: the sub-package, or for the flat layout of commit 432556a the stage its
module moved to, :data:`FLAT_STAGES`; the pipeline's top, ``diagnose`` and ``cli``, and the base
the stages share, ``errors`` and ``plant/``, left out), and every call back into an earlier
stage (the caller, the nearest ``analysis/gap`` function up the stack, in a later stage than the
function called; the top counts as the furthest stage reached so far), split into calls through
an object handed forward (a method or property of a class: ``Evidence.increments``) and plain
calls of an earlier stage's module functions (the detours the layout is meant to remove).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GAP = ROOT / "analysis" / "gap"
STAGES = ("log", "checks", "evidence", "causes", "output")
#: Modules outside the stages: the pipeline's top, and the base every stage may use.
TOP, BASE = {"diagnose", "cli", "__init__"}, {"errors", "plant"}
#: The flat layout (commit 432556a): each module's stage in the layout by stage.
FLAT_STAGES = {
    **dict.fromkeys(("flightlog", "logs", "ulog", "px4", "px4var", "ulogwrite", "quat", "surface", "synth"), "log"),
    **dict.fromkeys(("sanity", "consistency"), "checks"),
    **dict.fromkeys(("residuals", "noise", "kinematics", "switching", "where", "segments"), "evidence"),
    **dict.fromkeys(("library", "fitting", "attribution", "ceiling", "timing", "shrink", "lookalikes",
                     "measured"), "causes"),
    **dict.fromkeys(("report", "calibrated"), "output"),
    **dict.fromkeys(("engine", "inputs"), "base"),
}
_COMPREHENSIONS = {"<listcomp>", "<dictcomp>", "<setcomp>", "<genexpr>"}


def module_of(filename: str) -> str | None:
    """``analysis/gap``-relative module path (``evidence/residuals``), None outside it."""
    try:
        rel = Path(filename).resolve().relative_to(GAP)
    except ValueError:
        return None
    return str(rel.with_suffix("")).replace(os.sep, "/")


def stage_of(module: str) -> str:
    """The stage of a module: its sub-package; ``top`` or ``base`` outside the stages."""
    head = module.split("/")[0]
    if head in STAGES or head in TOP or head in BASE:
        return "top" if head in TOP else ("base" if head in BASE else head)
    return FLAT_STAGES.get(head, head)


class Tracer:
    """The profile hook: the gap functions called, in order (first calls only by default)."""

    def __init__(self, every_call: bool, whole: bool):
        self.every_call, self.whole, self.recording = every_call, whole, whole
        self.seen, self.calls, self.modules, self.top = set(), [], {}, None

    def __call__(self, frame, event, arg):
        if event != "call":
            if event == "return" and frame is self.top and not self.whole:
                self.recording, self.top = False, None
            return
        code = frame.f_code
        mod = self.modules.get(code.co_filename, 0)
        if mod == 0:
            mod = self.modules[code.co_filename] = module_of(code.co_filename)
        if mod is None or code.co_name in _COMPREHENSIONS:
            return
        if mod == "diagnose" and code.co_name == "diagnose" and self.top is None:
            self.recording, self.top = True, frame
        if not self.recording:
            return
        if not self.every_call:
            if code in self.seen:
                return
            self.seen.add(code)
        caller, f = None, frame.f_back  # the nearest gap function up the stack
        while f is not None and caller is None:
            caller = self.modules.get(f.f_code.co_filename, 0)
            if caller == 0:
                caller = self.modules[f.f_code.co_filename] = module_of(f.f_code.co_filename)
            f = f.f_back
        self.calls.append((mod, code.co_qualname, caller))


def stays(route: list) -> list:
    """``(module, first function entered)`` of each maximal run of one module."""
    out = []
    for mod, fn, *_ in route:
        if not out or out[-1][0] != mod:
            out.append((mod, fn))
    return out


def through_object(qualname: str) -> bool:
    """A method or property of a (module-level) class, not a module function or a closure."""
    return "." in qualname and "<locals>" not in qualname.split(".")[0]


def report(calls: list, out=sys.stdout) -> dict:
    """Print the tables (module docstring); return the numbers."""
    st = stays(calls)
    per = {}
    for mod, _ in st:
        per[mod] = per.get(mod, 0) + 1
    n_fn = {}
    for mod, *_ in calls:
        n_fn[mod] = n_fn.get(mod, 0) + 1
    total = {"calls": len(calls), "stays": len(st), "modules": len(per), "returns": len(st) - len(per)}
    print(f"route: {total['calls']} function calls, {total['stays']} stays in {total['modules']} modules, "
          f"{total['returns']} returns to a module left before", file=out)
    print(f"  {'module':28} {'stage':9} {'calls':>6} {'stays':>6} {'returns':>8}", file=out)
    for mod in sorted(per, key=lambda m: (-per[m], m)):
        print(f"  {mod:28} {stage_of(mod):9} {n_fn[mod]:6d} {per[mod]:6d} {per[mod] - 1:8d}", file=out)
    # the route by stage (the top and the base left out), and the calls back: a function of an
    # earlier stage called from a later one's (the top counts as the furthest stage reached)
    furthest, seq, back = -1, [], {}
    for mod, fn, caller in calls:
        s = stage_of(mod)
        if s not in STAGES:
            continue
        k = STAGES.index(s)
        c = stage_of(caller) if caller is not None else None
        ck = STAGES.index(c) if c in STAGES else (furthest if c == "top" else -1)
        if k < ck:
            key = ("object" if through_object(fn) else "PLAIN", caller, mod, fn)
            back[key] = back.get(key, 0) + 1
        furthest = max(furthest, k)
        if not seq or seq[-1] != s:
            seq.append(s)
    n_obj = sum(n for key, n in back.items() if key[0] == "object")
    n_plain = sum(n for key, n in back.items() if key[0] == "PLAIN")
    total.update(stage_stays=len(seq), back_through_objects=n_obj, back_plain=n_plain)
    shown = " > ".join(seq[:24]) + (f" > ... ({len(seq) - 24} more)" if len(seq) > 24 else "")
    print(f"by stage (the top and the base left out): {shown or '-'}", file=out)
    print(f"  {len(seq)} stage stays; {n_obj + n_plain} calls back into an earlier stage: {n_obj} through an "
          f"object handed forward, {n_plain} plain calls of its functions", file=out)
    for (kind, caller, mod, fn), n in back.items():
        print(f"    {kind:6} {caller} -> {mod}: {fn}" + (f"  (x {n})" if n > 1 else ""), file=out)
    return total


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python tools/route.py", description=__doc__.splitlines()[0])
    ap.add_argument("log", help="a flight log (e.g. alioth synth --effect motor_lag --seed 3 --out LOG.csv)")
    ap.add_argument("--whole", action="store_true", help="the whole command, not only diagnose()")
    ap.add_argument("--every-call", action="store_true", help="every call, not only each function's first")
    ap.add_argument("--list", action="store_true", help="also print the stays in order")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from analysis.cli import main as alioth

    tracer = Tracer(a.every_call, a.whole)
    with tempfile.TemporaryDirectory() as tmp:
        sys.setprofile(tracer)
        try:
            code = alioth(["diagnose", a.log, "--json", str(Path(tmp) / "d.json")])
        finally:
            sys.setprofile(None)
    if code:
        return code
    if a.list:
        for i, (mod, fn) in enumerate(stays(tracer.calls)):
            print(f"{i + 1:4d} {mod:28} {fn}")
    report(tracer.calls)
    return 0


if __name__ == "__main__":
    sys.exit(main())
