"""The self-contained HTML report of a fleet (plots embedded as PNG), read off its JSON.

Sections: the flights (each one's verdict, causes, shrink, or why it was refused); the vehicle
(the fleet's verdict, causes and gap held out by flight, each flight's gap); **each fitted
parameter's interval against the number of flights** (the pooled value +- 2 standard errors on the
first ``k`` flights: it tightens as flights are added); each parameter flight by flight (each
flight's own fit +- 2 standard errors, the change points and the two groups' means); the
candidates, the acceptance tests and the notes.
"""

from __future__ import annotations

import base64
import html
import io
import math

__all__ = ["render", "write_report"]


def _png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return f'<img src="data:image/png;base64,{base64.b64encode(buf.getvalue()).decode()}">'


def _fmt(v, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return "-" if not math.isfinite(v) else f"{v:.{digits}g}"
    return html.escape(str(v))


def _table(rows, header) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_fmt(c) if not isinstance(c, str) else html.escape(c)}</td>" for c in r)
                   + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _fitted(v: dict, changes: list) -> list:
    """The parameters fitted flight by flight that some flight identifies, the changing ones first,
    then the fleet's causes', then the others."""
    fits = v.get("flight_fits") or {}
    order = [c["param"] for c in changes] + list((v.get("model") or {}).get("params", {})) + list(fits)
    return [n for n in dict.fromkeys(order) if any(e["identified"] for e in fits.get(n, []))][:12]


def _intervals_figure(v: dict, names: list) -> str:
    """Each parameter's pooled value +- 2 SE against the number of flights."""
    import matplotlib.pyplot as plt

    rows = v.get("by_flights") or []
    if not rows or not names:
        return "<p>(no fitted parameter)</p>"
    cols = min(3, len(names))
    n_rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(n_rows, cols, figsize=(4.2 * cols, 2.8 * n_rows), squeeze=False, constrained_layout=True)
    k = [r["n_flights"] for r in rows]
    for ax, name in zip(axes.ravel(), names):
        val = [r["params"].get(name, math.nan) for r in rows]
        se = [r["params_se"].get(name) or 0.0 for r in rows]
        ax.errorbar(k, val, yerr=[2 * s for s in se], fmt="o-", capsize=3)
        ax.set_title(name)
        ax.set_xlabel("flights fitted together")
        ax.set_xticks(k)
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    return _png(fig)


def _by_flight_figure(v: dict, names: list, changes: list) -> str:
    """Each parameter flight by flight: the flight's own fit +- 2 SE, the change points."""
    import matplotlib.pyplot as plt

    fits = v.get("flight_fits") or {}
    if not names:
        return ""
    cols = min(3, len(names))
    n_rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(n_rows, cols, figsize=(4.2 * cols, 2.8 * n_rows), squeeze=False, constrained_layout=True)
    by_param = {c["param"]: c for c in changes}
    for ax, name in zip(axes.ravel(), names):
        entries = fits.get(name, [])
        for i, e in enumerate(entries):
            if e["value"] is None:
                continue
            style = "o" if e["identified"] else "x"
            ax.errorbar([i], [e["value"]], yerr=[2 * (e["se"] or 0.0)], fmt=style, color="C0", capsize=3)
        pooled = (v.get("model") or {}).get("params", {}).get(name)
        if pooled is not None:
            ax.axhline(pooled, color="C2", lw=1, ls="--", label="fleet")
        c = by_param.get(name)
        if c is not None:
            ax.axvline(c["index"] - 0.5, color="C3", lw=1.5, label=f"change (z = {c['z']:.1f})")
            ax.hlines([c["before"]], -0.5, c["index"] - 0.5, color="C3", lw=1)
            ax.hlines([c["after"]], c["index"] - 0.5, len(entries) - 0.5, color="C3", lw=1)
        ax.set_title(name)
        ax.set_xticks(range(len(entries)), [str(i + 1) for i in range(len(entries))])
        ax.set_xlabel("flight")
        ax.legend(fontsize=7)
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    return _png(fig)


def render(obj: dict) -> str:
    """The report's HTML of a fleet's JSON."""
    v, changes = obj.get("vehicle"), obj.get("changes") or []
    parts = ["<h1>Fleet diagnosis</h1>",
             f"<p>{len(obj['flights'])} flights, {obj['fleet']['refused']} refused.</p>", "<h2>The flights</h2>",
             _table([[i + 1, e["name"], e["verdict"] or "refused", ", ".join(e["causes"]) or "-", e["shrink"],
                      e.get("delay_s"), e["refused"] or ""] for i, e in enumerate(obj["flights"])],
                    ["#", "log", "verdict", "causes", "shrink", "delay held (s)", "refused"])]
    if not v:
        parts.append("<p>No fleet diagnosis: " + html.escape("; ".join(obj["fleet"].get("notes", []))) + "</p>")
        return _page(parts)
    g = v["gap"]
    parts += ["<h2>The vehicle</h2>",
              f"<p><b>{html.escape(v['verdict'])}</b>; causes: {html.escape(', '.join(v['causes']) or 'none')}; "
              f"held-out share explained {_fmt(v['explained'], 3)}; the simulation gap held out by flight "
              f"{_fmt(g['before'])} -> {_fmt(g['after'])} m/s (shrink {_fmt(g['shrink'], 3)}).</p>",
              _table([[w["dof"], w["medium"], w["share"]] for w in v["where"][:8]], ["dof", "medium", "share"]),
              "<h3>Each flight predicted by the causes fitted on the others</h3>",
              _table([[f["flight"], f["before"], f["after"], f["shrink"]] for f in v.get("flight_gap", [])],
                     ["flight", "before (m/s)", "after (m/s)", "shrink"])]
    names = _fitted(v, changes)
    pooled_names = [n for n in names if n in v["model"]["params"]]
    se = v["model"].get("params_se", {})
    parts += ["<h3>The fitted parameters</h3>",
              _table([[n, v["model"]["params"][n], se.get(n)] for n in v["model"]["params"]],
                     ["parameter", "fleet", "standard error"]),
              "<h3>Each fitted parameter's interval against the number of flights (+- 2 standard errors)</h3>",
              _intervals_figure(v, pooled_names),
              "<h3>Flight by flight (each flight's own fit, +- 2 standard errors; x: not identified by it)</h3>",
              _by_flight_figure(v, names, changes), "<h3>Changes</h3>",
              _table([[c["param"], c["flight"], c["before"], c["before_se"], c["after"], c["after_se"], c["z"]]
                      for c in changes], ["parameter", "from flight", "before", "se", "after", "se", "z"])
              if changes else "<p>No parameter changes between flights by more than its uncertainty.</p>",
              "<h3>Candidates (pooled, held out by flight)</h3>",
              _table([[c["name"], c["held_out_explained"], c["extrapolation_explained"],
                       ", ".join(f"{k} = {_fmt(x)}" for k, x in c["params"].items())] for c in v["candidates"]],
                     ["candidate", "held-out share", "extrapolation share", "params"]),
              "<h3>Acceptance tests</h3>",
              _table([[t["name"], t["share"], t["z_gain"], t["worst_fold_z"], t["reason"]] for t in v["tests"]],
                     ["candidate", "share", "z gain", "worst flight z", "outcome"]),
              "<h3>Notes</h3><ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in v["notes"]) + "</ul>"]
    return _page(parts)


def _page(parts: list) -> str:
    style = ("body{font-family:sans-serif;max-width:1200px;margin:auto}table{border-collapse:collapse;margin:8px 0}"
             "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px}")
    return f"<!doctype html><html><head><meta charset='utf-8'><title>Fleet diagnosis</title><style>{style}</style>" \
           f"</head><body>{''.join(parts)}</body></html>"


def write_report(obj: dict, path) -> None:
    """Write the report of a fleet's JSON to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(render(obj))
