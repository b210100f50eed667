"""``make bench``: run every benchmark module and write ``out/bench.json``.

Each module ``bench/bench_*.py`` exposes ``run() -> list[dict]`` returning result rows
``{"name", "value", "unit", "target", "meets", "baseline", "ratio"}`` (``baseline`` and
``ratio`` only where a comparison is measured in the same run). A benchmark not built yet is
absent. A module that fails is reported on stderr and leaves its rows out.
"""

from __future__ import annotations

import importlib
import json
import os
import pkgutil
import platform
import sys
import traceback
from pathlib import Path


def machine() -> str:
    """A one-line description of this machine."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, {cpu}, Python {platform.python_version()}"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    only = set(argv)
    out = Path("out")
    out.mkdir(exist_ok=True)
    results, failed = [], 0
    pkg = Path(__file__).parent
    for info in sorted(pkgutil.iter_modules([str(pkg)]), key=lambda m: m.name):
        if not info.name.startswith("bench_") or (only and info.name not in only):
            continue
        print(f"[bench] {info.name} ...", file=sys.stderr, flush=True)
        try:
            rows = importlib.import_module(f"bench.{info.name}").run()
        except Exception:  # noqa: BLE001 - one broken benchmark must not hide the others
            failed += 1
            traceback.print_exc()
            continue
        for row in rows:
            print(f"[bench]   {row['name']} = {row['value']:.4g} {row['unit']} (target {row.get('target')}, meets {row.get('meets')})",
                  file=sys.stderr)
        results.extend(rows)
    path = out / "bench.json"
    path.write_text(json.dumps({"machine": machine(), "results": results}, indent=2) + "\n")
    print(f"[bench] wrote {path} ({len(results)} results, {failed} module(s) failed)", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
