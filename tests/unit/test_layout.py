"""The layout of ``analysis/``: rooms by concern, imports one way, short modules; inside
``analysis/gap``, stages in the order a log goes through them.

Reads every module's imports (including those inside functions) with :mod:`ast`, so a lazy
import cannot hide a wrong-way dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ANALYSIS = ROOT / "analysis"
ROOMS = ("linear", "mission", "gap", "sweep")
#: room -> the rooms of analysis it may import (besides itself and model)
ALLOWED = {"linear": set(), "mission": set(), "gap": {"mission"}, "sweep": {"mission"}}
#: the shared top-level modules a room may use (its command line; the Dask clusters of the rooms
#: that run in parallel)
SHARED = {"cli", "params_cli", "cluster"}
MAX_LINES = 600
GAP = ANALYSIS / "gap"
#: analysis/gap in order: the errors and the plant (the base every stage uses), the five stages,
#: then the pipeline (a fleet's, many logs diagnosed together, once it exists) and the command
#: line; a module imports only from its own place and before
GAP_ORDER = ("errors", "plant", "log", "checks", "evidence", "causes", "output", "diagnose", "fleet", "cli")
GAP_STAGES = ("log", "checks", "evidence", "causes", "output")
GAP_OPTIONAL = {"fleet"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Absolute names of the modules ``path`` imports, anywhere in it."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = _module_name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.add(mod)
            found.update(f"{mod}.{a.name}" for a in node.names)
    return found


def _analysis_modules():
    return sorted(p for p in ANALYSIS.rglob("*.py") if "__pycache__" not in p.parts)


def test_top_level_holds_at_most_three_modules_besides_the_rooms():
    modules = sorted(p.stem for p in ANALYSIS.glob("*.py") if p.name != "__init__.py")
    rooms = sorted(p.name for p in ANALYSIS.iterdir() if p.is_dir() and (p / "__init__.py").exists())
    assert rooms == sorted(ROOMS)
    assert len(modules) <= 3, modules
    assert "cli" in modules


@pytest.mark.parametrize("room", ROOMS)
def test_each_room_says_what_it_holds_and_may_import(room):
    doc = ast.get_docstring(ast.parse((ANALYSIS / room / "__init__.py").read_text(encoding="utf-8")))
    assert doc and "import" in doc, f"analysis/{room}/__init__.py needs a docstring naming what it may import"


@pytest.mark.parametrize("path", _analysis_modules(), ids=lambda p: str(p.relative_to(ROOT)))
def test_imports_run_one_way(path):
    parts = path.relative_to(ANALYSIS).parts
    room = parts[0] if len(parts) > 1 else None
    bad = []
    for name in _imports(path):
        if not name.startswith("analysis."):
            continue
        target = name.split(".")[1]
        if room is None:  # the top level serves the rooms, never imports them except to dispatch
            if target in ROOMS:
                bad.append(name)
        elif target in ROOMS:
            if target != room and target not in ALLOWED[room]:
                bad.append(name)
        elif target not in SHARED:
            bad.append(name)
        elif room == "linear" and parts[-1] not in ("cli.py", "inspect.py"):
            bad.append(name)  # the linear analysis itself uses model only
    assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)} against the layout"


def test_no_circular_imports_inside_analysis():
    graph = {}
    for path in _analysis_modules():
        me = _module_name(path)
        graph[me] = {n for n in _imports(path) if n.startswith("analysis")} - {me}
    known = set(graph)
    graph = {m: {n for n in deps if n in known and not (m.startswith(n + ".") and n in graph)}
             for m, deps in graph.items()}

    def cycle_from(start):
        stack, seen = [(start, [start])], set()
        while stack:
            node, trail = stack.pop()
            for nxt in graph.get(node, ()):
                if nxt == start:
                    return trail + [start]
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append((nxt, trail + [nxt]))
        return None

    cycles = [c for m in graph if (c := cycle_from(m))]
    assert not cycles, " -> ".join(cycles[0])


@pytest.mark.parametrize("path", _analysis_modules(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_module_over_600_lines(path):
    n = len(path.read_text(encoding="utf-8").splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(ROOT)} has {n} lines (at most {MAX_LINES})"


# --- analysis/gap by stage -------------------------------------------------------------------

def _gap_place(name: str) -> str | None:
    """The place in :data:`GAP_ORDER` of module ``analysis.gap.X...`` (None for the room itself)."""
    parts = name.split(".")
    return parts[2] if len(parts) > 2 and parts[:2] == ["analysis", "gap"] else None


def _gap_modules():
    return [p for p in _analysis_modules() if p.is_relative_to(GAP) and p != GAP / "__init__.py"]


def test_gap_holds_its_stages_and_nothing_else():
    places = sorted(p.stem if p.is_file() else p.name for p in GAP.iterdir()
                    if p.name != "__pycache__" and p.name != "__init__.py" and (p.suffix == ".py" or p.is_dir()))
    assert set(places) <= set(GAP_ORDER), f"analysis/gap holds {sorted(set(places) - set(GAP_ORDER))}: give it a place"
    assert set(GAP_ORDER) - GAP_OPTIONAL <= set(places), sorted(set(GAP_ORDER) - set(places))


@pytest.mark.parametrize("stage", GAP_ORDER[1:7])
def test_each_gap_stage_says_its_job_and_what_it_may_import(stage):
    doc = ast.get_docstring(ast.parse((GAP / stage / "__init__.py").read_text(encoding="utf-8")))
    assert doc and "May import" in doc, f"analysis/gap/{stage}/__init__.py: a docstring, its job and what it may import"


@pytest.mark.parametrize("path", _gap_modules(), ids=lambda p: str(p.relative_to(ROOT)))
def test_gap_imports_only_from_earlier_stages(path):
    me = _gap_place(_module_name(path))
    bad = [n for n in _imports(path) if (t := _gap_place(n)) is not None and GAP_ORDER.index(t) > GAP_ORDER.index(me)]
    assert not bad, f"{path.relative_to(ROOT)} ({me}) imports {sorted(bad)} from a later stage"


@pytest.mark.parametrize("path", [p for p in _gap_modules() if _gap_place(_module_name(p)) in GAP_STAGES],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_a_stage_takes_from_an_earlier_one_only_its_objects_and_constants(path):
    """A stage reads what an earlier stage found from the objects it hands forward (a class:
    ``Evidence``, ``FlightLog``...) and its vocabulary (constants: ``DOFS``, ``ZONES``), never by
    calling its functions; the base (``errors``, ``plant``) is everyone's."""
    me = _gap_place(_module_name(path))
    package = _module_name(path).split(".")[:-1]
    bad = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.ImportFrom):
            continue
        mod = ".".join(package[: len(package) - node.level + 1] + [node.module or ""]) if node.level else node.module
        there = _gap_place(mod or "")
        if there not in GAP_STAGES or there == me:
            continue
        for a in node.names:
            constant = a.name.isupper()
            a_class = a.name[0].isupper() and not a.name.isupper()
            if not (constant or a_class):
                bad.append(f"{mod}.{a.name}")
    assert not bad, f"{path.relative_to(ROOT)} ({me}) takes functions of an earlier stage: {bad}"


def test_the_pipeline_reads_top_to_bottom():
    """``diagnose()`` calls the stages in their order: every call of a function it imports from a
    stage comes after the calls of the stages before."""
    tree = ast.parse((GAP / "diagnose.py").read_text(encoding="utf-8"))
    stage_of = {}
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            place = node.module.split(".")[0]
            if place in GAP_STAGES:
                stage_of.update({a.asname or a.name: place for a in node.names})
    fn = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "diagnose")
    calls = sorted((c.lineno, c.col_offset, c.func.id) for c in ast.walk(fn)
                   if isinstance(c, ast.Call) and isinstance(c.func, ast.Name) and c.func.id in stage_of)
    order = [GAP_STAGES.index(stage_of[name]) for _, _, name in calls]
    assert len(set(order)) >= 3, calls
    assert order == sorted(order), [(name, stage_of[name]) for _, _, name in calls]

