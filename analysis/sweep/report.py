"""The summary report of a sweep: Markdown and HTML with PNG distribution plots.

``OUT/report.md`` and ``OUT/report.html`` hold the status counts, the varied inputs, statistics
of every metric over the runs that finished (``ok``), the inputs each metric depends on most
(Spearman rank correlation), the runs that diverged or failed with their reasons, and a
histogram per metric (``OUT/plots/<metric>.png``).
"""

from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np
import pandas as pd

from .distributions import describe
from .metrics import METRICS
from .spec import SweepSpec

__all__ = ["metric_statistics", "sensitivity", "write_report"]

_STATS = ("n", "mean", "std", "min", "p5", "median", "p95", "max")


def metric_statistics(summary: pd.DataFrame) -> pd.DataFrame:
    """Statistics of each metric over the ``ok`` runs (NaN values left out)."""
    ok = summary[summary["status"] == "ok"]
    rows = []
    for name in METRICS:
        v = ok[name].to_numpy(dtype=float)
        v = v[np.isfinite(v)]
        if name in ("n_switches", "final_medium"):
            v = v[v >= 0]
        if len(v) == 0:
            rows.append([name, 0] + [math.nan] * 7)
            continue
        rows.append([name, len(v), v.mean(), v.std(ddof=1) if len(v) > 1 else 0.0, v.min(),
                     *np.percentile(v, [5, 50, 95]), v.max()])
    return pd.DataFrame(rows, columns=["metric", *_STATS]).set_index("metric")


def sensitivity(summary: pd.DataFrame, inputs: list[str], top: int = 3) -> dict[str, list[tuple[str, float]]]:
    """The ``top`` inputs most rank-correlated (Spearman) with each metric, over the ``ok`` runs."""
    ok = summary[summary["status"] == "ok"]
    out = {}
    cols = [c for c in inputs if c in ok and ok[c].nunique() > 1]
    if len(ok) < 5 or not cols:
        return out
    ranks_in = ok[cols].rank()
    for name in METRICS:
        m = ok[name].astype(float)
        if m.notna().sum() < 5 or m.nunique() < 2:
            continue
        rho = ranks_in.corrwith(m.rank(), method="pearson").dropna()
        best = rho.reindex(rho.abs().sort_values(ascending=False).index)[:top]
        out[name] = [(k, float(v)) for k, v in best.items()]
    return out


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return f"{v:.4g}"


def _md_table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_fmt(c).replace("|", "\\|") for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _html_table(header, rows) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _plots(summary: pd.DataFrame, folder: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    ok = summary[summary["status"] == "ok"]
    made = []
    for name, (unit, _) in METRICS.items():
        v = ok[name].to_numpy(dtype=float)
        v = v[np.isfinite(v)]
        if len(v) < 2 or np.ptp(v) == 0.0:
            continue
        fig, ax = plt.subplots(figsize=(4.2, 2.8), dpi=90)
        ax.hist(v, bins=min(40, max(5, int(np.sqrt(len(v))))), color="#3b6ea8", edgecolor="white", linewidth=0.4)
        ax.set_xlabel(f"{name} ({unit})")
        ax.set_ylabel("runs")
        ax.set_title(f"{name}: {len(v)} runs", fontsize=9)
        fig.tight_layout()
        fig.savefig(folder / f"{name}.png")
        plt.close(fig)
        made.append(name)
    return made


def write_report(out: str | Path, spec: SweepSpec, summary: pd.DataFrame, spec_hash: str, guid: str) -> Path:
    """Write ``report.md``, ``report.html`` and ``plots/`` into ``out``; return the Markdown path."""
    out = Path(out)
    counts = {k: int((summary["status"] == k).sum()) for k in ("ok", "diverged", "failed")}
    varied = spec.varied()
    stats = metric_statistics(summary)
    sens = sensitivity(summary, list(varied))
    bad = summary[summary["status"] != "ok"].head(20)
    plots = _plots(summary, out / "plots")

    intro = (f"{len(summary)} of {spec.runs} runs stored: {counts['ok']} ok, {counts['diverged']} diverged, "
             f"{counts['failed']} failed. {spec.duration:g} s simulated per run, communication step "
             f"{spec.step:g} s, inputs {spec.inputs.mode.replace('_', ' ')}"
             f"{'' if spec.inputs.closed_loop else f' ({spec.inputs.interp})'}, seed {spec.seed}. "
             f"Spec hash `{spec_hash[:16]}`, FMU GUID `{guid}`.")
    sections = [
        ("Varied inputs", ["variable", "distribution"], [[k, describe(d)] for k, d in varied.items()]),
        ("Metrics over the runs that finished (status ok)", ["metric", "unit", *_STATS],
         [[k, METRICS[k][0], *stats.loc[k].tolist()] for k in METRICS]),
        ("What each metric depends on most (Spearman rank correlation)", ["metric", "inputs (rho)"],
         [[k, ", ".join(f"{n} ({r:+.2f})" for n, r in v)] for k, v in sens.items()]),
        ("Diverged and failed runs (first 20)", ["run", "status", "message"],
         [[int(r.run), r.status, r.message] for r in bad.itertuples()]),
        ("Metric definitions", ["metric", "unit", "definition"], [[k, u, d] for k, (u, d) in METRICS.items()]),
    ]
    md = [f"# Sweep `{spec.name}`", "", intro, ""]
    page = [f"<h1>Sweep <code>{html.escape(spec.name)}</code></h1>", f"<p>{html.escape(intro)}</p>"]
    for title, header, rows in sections:
        md += [f"## {title}", "", _md_table(header, rows) if rows else "None.", ""]
        page += [f"<h2>{html.escape(title)}</h2>", _html_table(header, rows) if rows else "<p>None.</p>"]
    md += ["## Distributions", ""] + [f"![{p}](plots/{p}.png)" for p in plots] + [""]
    page += ["<h2>Distributions</h2>"] + [f'<img src="plots/{p}.png" alt="{p}">' for p in plots]
    (out / "report.md").write_text("\n".join(md))
    style = ("body{font-family:sans-serif;max-width:72em;margin:2em auto}table{border-collapse:collapse;margin:1em 0}"
             "td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%}img{margin:4px}")
    (out / "report.html").write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>Sweep {html.escape(spec.name)}"
                                     f"</title><style>{style}</style></head><body>{''.join(page)}</body></html>\n")
    return out / "report.md"
