"""Make every catalogue log, diagnose each with ``alioth diagnose``, print one table.

    python -m tests.foreign.table [--seed S | --seed fresh] [--param NAME=VALUE ...] [--case NAME ...]
                                  [--smoke] [--out DIR] [--json FILE] [--markdown FILE] [--no-ceiling]

``--param`` is passed to ``alioth diagnose`` (e.g. ``--param z_hyst=0``: tell the diagnosis
the foreign plant has no hysteresis band). Columns: case, truth, verdict, cause, causes, the
cause's fitted parameters, shrink, ``where[0]`` (dof/medium share), wall time (flight and log,
then diagnosis, seconds). A refused log shows ``refused`` and its one-line message (in the
last column).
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
from pathlib import Path

from .catalogue import CASES, DEFAULT_SEED, SMOKE, case, make_log
from .judge import GRADES, judge

__all__ = ["run", "main", "format_rows"]


def _diagnose(log: Path, out: Path, params, no_ceiling: bool):
    from analysis.cli import main as alioth

    args = ["diagnose", str(log), "--json", str(out)]
    for p in params:
        args += ["--param", p]
    if no_ceiling:
        args.append("--no-ceiling")
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = alioth(args)
        except SystemExit as e:  # argparse or a refusal
            code = e.code if isinstance(e.code, int) else 1
    if code != 0 or not out.exists():
        lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
        return {"refused": True, "code": code, "message": lines[-1] if lines else ""}
    return json.loads(out.read_text())


def _suffix(params) -> str:
    return "".join("-" + p.replace("=", "_") for p in params)


def _params_of(result) -> str:
    cause = result.get("cause")
    for c in result.get("candidates", []):
        if c.get("name") == cause:
            return " ".join(f"{k}={v:.3g}" for k, v in c.get("params", {}).items())
    return ""


def run(seed: int = DEFAULT_SEED, params=(), names=None, out_dir=None, no_ceiling=False):
    """Rows (dicts) of the table, one per case."""
    out_dir = Path(out_dir or tempfile.mkdtemp(prefix="foreign-"))
    rows = []
    for c in CASES if not names else [case(n) for n in names]:
        t0 = time.perf_counter()
        try:
            log = make_log(c, seed, out_dir)
        except Exception as e:  # a flight that fails is a row, not the end of the table
            log, res = None, {"refused": True, "message": f"flight failed: {type(e).__name__}: {e}"}
        t1 = time.perf_counter()
        if log is not None:
            res = _diagnose(log, out_dir / f"{log.stem}{_suffix(params)}.json", list(params) + list(c.options),
                            no_ceiling)
        t2 = time.perf_counter()
        grade, problems = judge(c.expect, res) if log is not None else ("wrong", [res["message"]])
        row = {"case": c.name, "truth": c.truth, "log_s": t1 - t0, "diagnose_s": t2 - t1, "grade": grade,
               "problems": problems, "seed": seed}
        if res.get("refused"):
            row.update(verdict="refused" if log is not None else "error", cause=None, causes="",
                       params=res["message"], shrink=None, where="")
        else:
            w = (res.get("where") or [{}])[0]
            row.update(verdict=res.get("verdict"), cause=res.get("cause"),
                       causes=",".join(res.get("causes") or []), params=_params_of(res),
                       shrink=(res.get("gap") or {}).get("shrink"),
                       where=f"{w.get('dof', '')}/{w.get('medium', '')} {w.get('share', 0):.2f}" if w else "")
        rows.append(row)
        print(format_rows([row], header=not rows[:-1]), flush=True)
    print(summary(rows), flush=True)
    return rows


def summary(rows) -> str:
    """``right R, partial P, honest H, wrong W of N``."""
    counts = {g: sum(r["grade"] == g for r in rows) for g in GRADES}
    return ", ".join(f"{g} {n}" for g, n in counts.items()) + f" of {len(rows)}"


def format_rows(rows, header=True) -> str:
    """The rows as a fixed-width text table."""
    lines = []
    if header:
        lines.append(f"{'case':40} {'truth':40} {'verdict':16} {'causes':44} {'grade':8} {'shrink':>6} "
                     f"{'where[0]':18} {'log_s':>5} {'diag_s':>6}  off / params")
    for r in rows:
        shrink = "" if r["shrink"] is None else f"{r['shrink']:.2f}"
        lines.append(f"{r['case']:40} {r['truth']:40} {str(r['verdict']):16} {r['causes']:44} {r['grade']:8} "
                     f"{shrink:>6} {r['where']:18} {r['log_s']:5.1f} {r['diagnose_s']:6.1f}  "
                     f"{'; '.join(r['problems']) or r['params']}")
    return "\n".join(lines)


def markdown(rows) -> str:
    """The rows as the table of docs/diagnosis.md."""
    out = ["| flight | physics | verdict, causes | grade | shrink | what is off |", "|---|---|---|---|---|---|"]
    for r in rows:
        shrink = "" if r["shrink"] is None else f"{r['shrink']:.2f}"
        verdict = r["verdict"] + (f", {r['causes']}" if r["causes"] else "")
        out.append(f"| {r['case']} | {r['truth']} | {verdict} | {r['grade']} | {shrink} | "
                   f"{'; '.join(r['problems'])} |")
    out.append("")
    out.append(summary(rows) + f" (seed {rows[0]['seed'] if rows else ''})")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.foreign.table", description=__doc__.splitlines()[0])
    ap.add_argument("--seed", default=str(DEFAULT_SEED), help="an integer, or 'fresh' (drawn from os.urandom)")
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--case", action="append", default=[], metavar="NAME")
    ap.add_argument("--smoke", action="store_true", help="only the cases make test diagnoses")
    ap.add_argument("--out", default=None, help="folder for the logs and JSONs (default: a temporary one)")
    ap.add_argument("--json", default=None, help="also write the rows here")
    ap.add_argument("--markdown", default=None, help="also write the table for the docs here")
    ap.add_argument("--no-ceiling", action="store_true")
    a = ap.parse_args(argv)
    seed = int.from_bytes(os.urandom(4), "little") % 1_000_000 + 10_000 if a.seed == "fresh" else int(a.seed)
    print(f"seed {seed}", flush=True)
    names = a.case or (list(SMOKE) if a.smoke else None)
    rows = run(seed, a.param, names, a.out, a.no_ceiling)
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))
    if a.markdown:
        Path(a.markdown).write_text(markdown(rows) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
