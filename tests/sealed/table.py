"""``python -m tests.sealed.table``: every sealed case through ``alioth diagnose``, judged.

Usage::

    python -m tests.sealed.table [--seed S | --seed fresh] [--case NAME ...] [--out DIR]
                                 [--json FILE] [--markdown FILE]

For each case: fly it and write its log (CSV of CONTRACTS) under ``--out`` (default: a
temporary directory), diagnose it in process (``analysis.cli.main(["diagnose", LOG, "--json",
OUT])``; exit code 2: refused), judge the answer (:mod:`tests.sealed.judge`) and print one
row. Then a summary line per category: right / partial / honest / wrong. ``--seed fresh``
draws the seed from ``os.urandom`` and prints it; the default seed is 1.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from .catalogue import CASES, CATEGORIES, Case, case, make_log
from .judge import JUDGEMENTS, Outcome, judge

__all__ = ["Row", "run_case", "main", "summary", "markdown"]

DEFAULT_SEED = 1


@dataclass
class Row:
    """One case's line of the table."""

    case: str
    category: str
    expected: str
    media: str
    verdict: str
    causes: str
    shrink: float | None
    dependence: str
    where: str
    judgement: str
    seconds: float
    message: str = ""


def diagnose(log: Path, out: Path) -> Outcome:
    """Run ``alioth diagnose`` in process on ``log``; the outcome (its output kept quiet)."""
    from analysis.cli import main as alioth

    buf_out, buf_err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(buf_out), contextlib.redirect_stderr(buf_err):
            code = alioth(["diagnose", str(log), "--json", str(out)])
    except Exception as exc:  # a crash is an answer too: recorded, judged wrong
        return Outcome(failed=True, message=f"{type(exc).__name__}: {exc}")
    text = (buf_err.getvalue().strip().splitlines() or [""])[-1]
    if code == 2:
        return Outcome(refused=True, message=text)
    if code != 0 or not out.exists():
        return Outcome(failed=True, message=f"exit code {code}: {text}")
    return Outcome.from_json(json.loads(out.read_text(encoding="utf-8")))


def run_case(c: Case, seed: int, directory: Path) -> Row:
    """Make the case's log, diagnose it, judge it."""
    t0 = time.perf_counter()
    log = make_log(c, seed, directory)
    o = diagnose(log, directory / f"{c.name}.json")
    verdict = "refused" if o.refused else ("error" if o.failed else str(o.verdict))
    return Row(c.name, c.category, c.expected_text, ",".join(c.media) or "-", verdict,
               "+".join(o.causes) or "-", o.shrink, o.dependence or "-", o.where or "-",
               judge(c.expected, o), time.perf_counter() - t0, o.message)


_HEAD = ("case", "expected", "verdict", "causes", "shrink", "dependence", "judgement")


def _widths(cases) -> tuple[int, ...]:
    """Column widths for the cases to print."""
    return (max(len(c.name) for c in cases), max(len(c.expected_text) for c in cases), 16, 40, 6, 28, 9)


def _cells(r: Row) -> list[str]:
    shrink = "-" if r.shrink is None else f"{r.shrink:.2f}"
    return [r.case, r.expected, r.verdict, r.causes, shrink, r.dependence, r.judgement]


def format_row(r: Row, widths=(44, 30, 16, 40, 6, 28, 9)) -> str:
    """The row as fixed-width text."""
    return " ".join(f"{v:<{w}}" for v, w in zip(_cells(r), widths)).rstrip()


def summary(rows: list[Row]) -> dict:
    """``{category: {judgement: count}}`` and ``"all"``."""
    out = {}
    for cat in [*CATEGORIES, "all"]:
        sel = [r for r in rows if cat == "all" or r.category == cat]
        if sel:
            out[cat] = {j: sum(r.judgement == j for r in sel) for j in JUDGEMENTS}
    return out


def summary_line(rows: list[Row]) -> str:
    """One line: right / partial / honest / wrong per category."""
    parts = [f"{cat} {'/'.join(str(v[j]) for j in JUDGEMENTS)}" for cat, v in summary(rows).items()]
    return "right/partial/honest/wrong: " + "; ".join(parts)


def markdown(rows: list[Row], seed: int, seconds: float) -> str:
    """The table for the docs, with its seed."""
    head = ["case", "expected", "media", "verdict", "causes", "shrink", "remainder depends on", "judgement"]
    lines = [f"Sealed world, seed {seed}: {len(rows)} cases in {seconds / 60:.1f} min "
             f"(`python -m tests.sealed.table --seed {seed}`).", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        shrink = "-" if r.shrink is None else f"{r.shrink:.2f}"
        cells = [r.case, r.expected, r.media, r.verdict, r.causes, shrink, r.dependence, f"**{r.judgement}**"]
        lines.append("| " + " | ".join(c.replace("|", "/") for c in cells) + " |")
    lines += ["", "| category | right | partial | honest | wrong |", "|---|---|---|---|---|"]
    for cat, v in summary(rows).items():
        lines.append(f"| {CATEGORIES.get(cat, 'all cases')} | " + " | ".join(str(v[j]) for j in JUDGEMENTS) + " |")
    return "\n".join(lines) + "\n"


def _seed(text: str) -> int:
    if text == "fresh":
        return int.from_bytes(os.urandom(4), "little")
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seed must be an integer or 'fresh', not {text!r}") from None


def main(argv: list[str] | None = None) -> int:
    """Run the table; returns 0 (the table measures, it does not fail on wrong answers)."""
    ap = argparse.ArgumentParser(prog="python -m tests.sealed.table", description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=_seed, default=DEFAULT_SEED, help="an integer, or 'fresh' (default 1)")
    ap.add_argument("--case", nargs="+", metavar="NAME", help="only these cases")
    ap.add_argument("--out", type=Path, help="directory for the logs and diagnoses (default: temporary)")
    ap.add_argument("--json", type=Path, help="write the rows and the summary as JSON")
    ap.add_argument("--markdown", type=Path, help="write the table as Markdown")
    args = ap.parse_args(argv)
    try:
        cases = [case(n) for n in args.case] if args.case else list(CASES)
    except KeyError as exc:
        print(f"python -m tests.sealed.table: error: {exc.args[0]}", file=sys.stderr)
        return 2
    print(f"seed {args.seed}", flush=True)
    with contextlib.ExitStack() as stack:
        directory = args.out or Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="sealed-")))
        directory.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        widths = _widths(cases)
        print(" ".join(f"{n:<{w}}" for n, w in zip(_HEAD, widths)).rstrip(), flush=True)
        rows = []
        for c in cases:
            r = run_case(c, args.seed, directory)
            rows.append(r)
            print(format_row(r, widths), flush=True)
        seconds = time.perf_counter() - t0
    print(summary_line(rows))
    print(f"{len(rows)} cases in {seconds:.0f} s")
    if args.json:
        args.json.write_text(json.dumps({"seed": args.seed, "seconds": seconds, "rows": [asdict(r) for r in rows],
                                         "summary": summary(rows)}, indent=2) + "\n", encoding="utf-8")
    if args.markdown:
        args.markdown.write_text(markdown(rows, args.seed, seconds), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
