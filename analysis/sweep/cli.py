"""``alioth sweep SPEC.toml``: Monte Carlo and parameter sweeps through the FMU."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from analysis.cli import emit_json

from .errors import SpecError

__all__ = ["register", "parse_runs"]


def parse_runs(text: str) -> list[int]:
    """Run indices from ``"0-9,17,20-22"``.

    Raises
    ------
    SpecError
        For an item that is not an index or a range ``a-b`` with ``a <= b``.
    """
    out = []
    for item in text.split(","):
        a, sep, b = item.strip().partition("-")
        try:
            lo, hi = int(a), int(b) if sep else int(a)
        except ValueError:
            raise SpecError(f"--only expects run indices like 0-9,17 but got {item!r}") from None
        if lo < 0 or hi < lo:
            raise SpecError(f"--only: {item!r} is not a range of run indices (expected 0 <= a <= b)")
        out.extend(range(lo, hi + 1))
    return out


def _count(minimum: int):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer but got {text!r}") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum} but got {v}")
        return v

    return parse


def _run(args) -> int:
    from .engine import run_sweep
    from .plan import make_plan
    from .spec import load_spec

    spec = load_spec(args.spec)
    if args.check:
        plan = make_plan(spec)
        varied = ", ".join(spec.varied()) or "none"
        print(f"sweep {spec.name}: spec valid, {len(plan.table)} runs planned and checked; varied: {varied}")
        return 0
    out = Path(args.out) if args.out else Path("out") / "sweeps" / spec.name
    only = parse_runs(args.only) if args.only else None
    try:
        res = run_sweep(spec, out, fmu=args.fmu, scheduler=args.scheduler, workers=args.workers, batch=args.batch,
                        progress=not args.no_progress and sys.stderr.isatty() or args.progress, restart=args.restart,
                        only=only, report=not args.no_report)
    except KeyboardInterrupt:
        print(f"alioth sweep: interrupted; the finished batches are stored in {out}: run the same command "
              f"again to resume", file=sys.stderr)
        return 130
    if args.json is not None:
        emit_json(res.to_json(), args.json)
    else:
        s = res.status
        print(f"sweep {spec.name}: {res.runs} runs ({res.ran} ran, {res.skipped} already stored) in {res.seconds:.1f} s: "
              f"{s.get('ok', 0)} ok, {s.get('diverged', 0)} diverged, {s.get('failed', 0)} failed -> {res.out}/ "
              f"(summary.parquet{', report.md' if res.report else ''})")
    return 0


def register(sub, name: str) -> None:
    """Add the ``sweep`` subcommand."""
    p = sub.add_parser(name, help="Monte Carlo and parameter sweeps through the FMU",
                       description="Run the sweep a TOML spec describes through the FMU (fmpy, co-simulation), in "
                                   "parallel on the local cores (an embedded Dask LocalCluster) or on a Dask cluster. "
                                   "Results go to OUT as Parquet, with a report; an interrupted sweep resumes. "
                                   "See docs/sweep.md.")
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep spec (docs/sweep.md)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/sweeps/<spec name>)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on this Dask scheduler (e.g. tcp://10.0.0.5:8786) instead of an embedded LocalCluster")
    p.add_argument("--workers", type=_count(0), metavar="N",
                   help="worker processes of the embedded cluster (default: one per core; 0: in this process, no Dask)")
    p.add_argument("--batch", type=_count(1), metavar="N", help="runs per task (default: guided, large tasks first and small ones last)")
    p.add_argument("--fmu", metavar="PATH", help="the FMU (default: sweep.fmu of the spec, else build/MirsAlioth.fmu)")
    p.add_argument("--only", metavar="RUNS", help="run only these run indices, e.g. 0-9,17 (reproduce runs alone)")
    p.add_argument("--restart", action="store_true",
                   help="discard results of another spec found in --out instead of refusing to run")
    p.add_argument("--check", action="store_true", help="check the spec and plan every run, then stop (no FMU needed)")
    p.add_argument("--progress", action="store_true", help="show the progress bar even when stderr is not a terminal")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-report", action="store_true", help="skip the Markdown/HTML report and its plots")
    p.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                   help="print the result as one JSON object (or write it to FILE)")
    p.set_defaults(func=_run)
