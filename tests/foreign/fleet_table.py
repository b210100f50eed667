"""The foreign fleets' table: ``python -m tests.foreign.fleet_table --seed S|fresh [--markdown OUT]``.

Flies every fleet of :mod:`tests.foreign.fleets` at the seed, runs ``alioth fleet`` on each (in
this process), and prints one row per fleet: the vehicle's verdict and causes against the
answer from physics, the fitted physical equivalents against their truth, the change points
against the one placed, and each flight's own verdict. It only measures: nothing here feeds the
diagnosis.
"""

from __future__ import annotations

import argparse
import json
import secrets
import sys
import tempfile
from pathlib import Path

from analysis.cli import main as alioth

from .fleets import FLEETS, make_fleet


def row(case, d: dict) -> dict:
    """The measured row of one fleet against its answer."""
    v = d["vehicle"] or {}
    fitted = v.get("model", {}).get("params", {})
    params = [(n, fitted.get(n), value, tol) for n, value, tol in case.params]
    names = [f["name"] for f in d["flights"]]
    change_ok = True
    if case.change is not None:
        param, index = case.change
        found = {c["param"]: c for c in d["changes"]}
        change_ok = param in found and found[param]["index"] == index
    else:
        change_ok = d["changes"] == []
    causes_ok = set(v.get("causes", [])) == set(case.causes)
    verdict_ok = (v.get("verdict") == "no_gap") if not case.causes else v.get("verdict") in ("explained",
                                                                                              "partly_explained")
    params_ok = all(f is not None and abs(f - t) <= tol * abs(t) for _, f, t, tol in params)
    return {"fleet": case.name, "note": case.note, "verdict": v.get("verdict"), "causes": v.get("causes", []),
            "expected": sorted(case.causes), "params": params, "changes": d["changes"], "flights": names,
            "flight_verdicts": [(f["verdict"] or "refused", f["causes"]) for f in d["flights"]],
            "right": causes_ok and verdict_ok and params_ok and change_ok}


def markdown(seed: int, rows: list) -> str:
    out = [f"Foreign fleets at seed {seed} (`python -m tests.foreign.fleet_table --seed {seed}`):", "",
           "| fleet | vehicle: verdict, causes | expected | fitted (truth) | changes | each flight alone | right? |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        fitted = "; ".join(f"{n} {f:.3g} ({t:.3g})" if f is not None else f"{n} - ({t:.3g})"
                           for n, f, t, _ in r["params"]) or "-"
        changes = "; ".join(f"{c['param']} at {c['flight']} ({c['after'] / c['before']:.3f}x)"
                            for c in r["changes"]) or "none"
        alone = "; ".join(f"{v}" + (f" {'+'.join(c)}" if c else "") for v, c in r["flight_verdicts"])
        out.append(f"| {r['fleet']} ({r['note']}) | {r['verdict']}, {'+'.join(r['causes']) or '-'} | "
                   f"{'+'.join(r['expected']) or 'no gap'} | {fitted} | {changes} | {alone} | "
                   f"{'yes' if r['right'] else 'no'} |")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.foreign.fleet_table")
    ap.add_argument("--seed", default="fresh", help="an integer, or 'fresh' (drawn now and printed)")
    ap.add_argument("--markdown", metavar="OUT")
    ap.add_argument("--json", metavar="OUT")
    args = ap.parse_args(argv)
    seed = secrets.randbelow(2**31) if args.seed == "fresh" else int(args.seed)
    print(f"seed {seed}", file=sys.stderr)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for case in FLEETS:
            folder = make_fleet(case, seed, tmp)
            out = Path(tmp) / f"{case.name}.json"
            code = alioth(["fleet", str(folder), "--json", str(out), "--workers", "0", "--no-progress",
                           "--store", str(Path(tmp) / f"{case.name}.parts")])
            if code != 0:
                raise SystemExit(f"alioth fleet exited {code} on {case.name}")
            rows.append(row(case, json.loads(out.read_text())))
    text = markdown(seed, rows)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps({"seed": seed, "rows": rows}, indent=1, default=str) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
