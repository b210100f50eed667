"""Are two folders of diagnosis JSONs the same, byte for byte apart from wall-clock times?

    python tools/same_json.py BEFORE_DIR AFTER_DIR [--files]

Every ``*.json`` under ``BEFORE_DIR`` (recursively) is compared with the file of the same
relative path under ``AFTER_DIR``: parsed, then compared exactly, value by value and key by
key in order (floats by their exact value; the JSON text of a float is its shortest repr, so
equal values are equal bytes), except the keys in :data:`TIMING_KEYS`, whose values are
wall-clock times. Every difference is printed as ``file: path: before != after``; a file on
one side only is a difference too. ``--files`` also compares every other file (the logs)
byte for byte, except :data:`RUNNER_FILES` (the wall times of ``tools/reference.py``'s commands).
Exit code: 0 if all agree, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

#: Keys whose values are wall-clock times (s): ``timings_s`` of ``alioth diagnose`` (per step),
#: ``log_s`` and ``diagnose_s`` of the foreign table's rows.
TIMING_KEYS = frozenset({"timings_s", "log_s", "diagnose_s"})
#: Files that hold nothing but wall-clock times.
RUNNER_FILES = frozenset({"commands.log"})


def _same_float(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def differences(a, b, path: str = "") -> list[str]:
    """Where the JSON values ``a`` and ``b`` differ (``path: a != b``), timing keys left out."""
    if type(a) is not type(b):
        return [f"{path or '.'}: {a!r} != {b!r} (types {type(a).__name__}, {type(b).__name__})"]
    if isinstance(a, dict):
        out = []
        ka = [k for k in a if k not in TIMING_KEYS]
        kb = [k for k in b if k not in TIMING_KEYS]
        for k in ka:
            if k not in b:
                out.append(f"{path}/{k}: only before")
            else:
                out += differences(a[k], b[k], f"{path}/{k}")
        out += [f"{path}/{k}: only after" for k in kb if k not in a]
        if not out and ka != kb:
            out.append(f"{path or '.'}: keys in another order ({ka} != {kb})")
        return out
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{path or '.'}: {len(a)} items != {len(b)} items"]
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out += differences(x, y, f"{path}[{i}]")
        return out
    if isinstance(a, float):
        return [] if _same_float(a, b) else [f"{path or '.'}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path or '.'}: {a!r} != {b!r}"]


def compare(before: Path, after: Path, files: bool = False) -> list[str]:
    """Every difference between the two folders (see the module docstring)."""
    out = []
    names = {p.relative_to(before) for p in before.rglob("*") if p.is_file()}
    names |= {p.relative_to(after) for p in after.rglob("*") if p.is_file()}
    for rel in sorted(names):
        is_json = rel.suffix == ".json"
        if (not is_json and not files) or rel.name in RUNNER_FILES:
            continue
        a, b = before / rel, after / rel
        if not a.exists() or not b.exists():
            out.append(f"{rel}: only in {'after' if not a.exists() else 'before'}")
            continue
        if not is_json:
            if a.read_bytes() != b.read_bytes():
                out.append(f"{rel}: the bytes differ")
            continue
        try:
            ja, jb = json.loads(a.read_text()), json.loads(b.read_text())
        except ValueError as exc:
            out.append(f"{rel}: not JSON ({exc})")
            continue
        out += [f"{rel}: {d}" for d in differences(ja, jb)]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python tools/same_json.py", description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--files", action="store_true", help="also compare every other file byte for byte")
    a = ap.parse_args(argv)
    for d in (a.before, a.after):
        if not d.is_dir():
            ap.error(f"{d} is not a folder")
    n = sum(1 for p in a.before.rglob("*.json"))
    diffs = compare(a.before, a.after, a.files)
    for line in diffs:
        print(line)
    print(f"same_json: {n} JSON file(s) in {a.before}; {len(diffs)} difference(s)"
          + (" (timing keys ignored: " + ", ".join(sorted(TIMING_KEYS)) + ")"))
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
