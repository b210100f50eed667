"""The self-contained HTML report of a diagnosis (plots embedded as PNG, no external files).

Sections: the log and its water surface, the verdict and causes (each with its increment, importance and
shrink), what the remainder depends on; the residual map (significant excess by DOF x medium, and
the joint beta x speed bins of the leading DOF and medium); the time series of the leading
DOFs' residual in units of the noise floor, with the significant intervals (the gap) marked
and the residual left by the fitted effect; the spectra; simulation windows before and after
the fitted effect and the shrink by DOF and medium; the candidates and the acceptance tests;
the noise floor, the thresholds and, for a PX4 ULog, the mapping of its topics.
"""

from __future__ import annotations

import base64
import html
import io
import math

import numpy as np

from ..evidence.residuals import DOFS
from ..evidence.where import BETA_EDGES, SPEED_EDGES, ZONES

__all__ = ["write_report", "render"]

UNITS = {"u": "m/s", "v": "m/s", "w": "m/s", "p": "rad/s", "q": "rad/s", "r": "rad/s"}


def _png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return f'<img src="data:image/png;base64,{base64.b64encode(buf.getvalue()).decode()}">'


def _map_figure(d):
    import matplotlib.pyplot as plt

    wm = d.evidence.where
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8), constrained_layout=True)
    share = wm.energy / wm.total_excess if wm.total_excess > 0 else wm.energy * 0
    im = axes[0].imshow(share.T, cmap="magma_r", vmin=0, vmax=max(share.max(), 1e-9), aspect="auto")
    axes[0].set_xticks(range(6), DOFS)
    axes[0].set_yticks(range(3), ZONES)
    for i in range(6):
        for j in range(3):
            if share[i, j] > 0.005:
                axes[0].text(i, j, f"{share[i, j]:.0%}", ha="center", va="center",
                             color="white" if share[i, j] > 0.5 * share.max() else "black", fontsize=8)
    axes[0].set_title("share of the residual above the noise floor")
    fig.colorbar(im, ax=axes[0])
    if wm.where:
        top = wm.where[0]
        grid = np.full((4, 4), np.nan)
        for c in wm.cells:
            if c["dof"] == top["dof"] and c["medium"] == top["medium"]:
                b = BETA_EDGES.index(c["beta"][0]) if c["beta"][0] in BETA_EDGES else 0
                s = SPEED_EDGES.index(c["speed"][0]) if c["speed"][0] in SPEED_EDGES else 0
                grid[b, s] = c["z"]
        im2 = axes[1].imshow(grid, cmap="viridis", aspect="auto", origin="lower")
        axes[1].set_yticks(range(4), [f"{BETA_EDGES[i]:+.2f}..{BETA_EDGES[i + 1]:+.2f}" for i in range(4)])
        axes[1].set_xticks(range(4), [f"{SPEED_EDGES[i]:g}-{SPEED_EDGES[i + 1]:g}" for i in range(4)])
        axes[1].set_ylabel("beta (rad)")
        axes[1].set_xlabel("speed (m/s)")
        axes[1].set_title(f"significance (sigma) of {top['dof']} in {top['medium']}, joint bins")
        fig.colorbar(im2, ax=axes[1])
    else:
        axes[1].axis("off")
    return _png(fig)


def _series_figure(d):
    import matplotlib.pyplot as plt

    prep, res, wm = d.evidence.prep, d.evidence.res, d.evidence.where
    dofs = [w["dof"] for w in wm.where[:3]] or ["w"]
    dofs = list(dict.fromkeys(dofs))
    after = d.attribution.residual_after()
    t = prep.t_mid
    fig, axes = plt.subplots(len(dofs) + 1, 1, figsize=(11, 2.1 * (len(dofs) + 1)), sharex=True)
    for ax, dof in zip(axes, dofs):
        k = DOFS.index(dof)
        z = np.where(res.usable, res.r[:, k] / res.floor[:, k], np.nan)
        ax.plot(t, z, lw=0.6, color="C3", label="nominal model")
        if after is not None:
            ax.plot(t, np.where(res.usable, after[:, k] / res.floor[:, k], np.nan), lw=0.6, color="C0",
                    label="with the fitted effect")
        if wm.mask is not None:
            gap = wm.mask[:, k]
            lo, hi = np.nanmin(z) if np.isfinite(z).any() else -1, np.nanmax(z) if np.isfinite(z).any() else 1
            ax.fill_between(t, lo, hi, where=gap, color="C1", alpha=0.15, lw=0, label="gap (significant bins)")
        ax.axhline(2, color="k", lw=0.4, ls=":")
        ax.axhline(-2, color="k", lw=0.4, ls=":")
        ax.set_ylabel(f"{dof} residual\n(noise floors)")
        ax.legend(loc="upper right", fontsize=7)
    axes[-1].plot(prep.t, prep.y_smooth[:, 2], color="k", lw=0.8)
    axes[-1].axhline(0, color="C0", lw=0.5)
    axes[-1].axhline(prep.params["z_delta"], color="C0", lw=0.5, ls="--")
    axes[-1].invert_yaxis()
    axes[-1].set_ylabel("depth z (m)")
    axes[-1].set_xlabel("t (s)")
    return _png(fig)


def _spectra_figure(d):
    import matplotlib.pyplot as plt

    spectra = d.evidence.where.spectra
    if not spectra:
        return ""
    fig, ax = plt.subplots(figsize=(7, 3))
    for (dof, med), s in spectra.items():
        ax.semilogy(s["f"], s["psd"], lw=0.8, label=f"{dof} in {med} (peak {s['peak_hz']:.2f} Hz)")
    ax.set_xlim(0, 10)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("residual PSD")
    ax.legend(fontsize=7)
    return _png(fig)


def _shrink_figure(d):
    import matplotlib.pyplot as plt

    s = d.attribution.shrink
    traces = list(s.traces.items())[:4]
    figs = ""
    if traces:
        fig, axes = plt.subplots(len(traces), 3, figsize=(11, 2.2 * len(traces)), squeeze=False, constrained_layout=True)
        for row, (i, (t, ref, vb, va)) in zip(axes, traces):
            for ax, k in zip(row, (0, 2, 4)):
                ax.plot(t, ref[:, k], "k", lw=1, label="log")
                ax.plot(t, vb[:, k], "C3", lw=0.9, label="nominal")
                ax.plot(t, va[:, k], "C0--", lw=0.9, label="fitted")
                ax.set_ylabel(f"{DOFS[k]} ({UNITS[DOFS[k]]})", fontsize=8)
                ax.tick_params(labelsize=7)
            row[0].legend(fontsize=6)
            w = s.windows[i]
            row[1].set_title(f"window at t = {d.evidence.prep.t[w.start]:.1f} s ({ZONES[w.zone]}, fold {w.fold})", fontsize=8)
        figs += _png(fig)
    table = s.table()
    if table:
        fig, ax = plt.subplots(figsize=(11, 3))
        labels = [f"{r['dof']}\n{r['medium'][:5]}" for r in table]
        x = np.arange(len(table))
        ax.bar(x - 0.2, [r["before"] for r in table], 0.4, color="C3", label="nominal")
        ax.bar(x + 0.2, [r["after"] for r in table], 0.4, color="C0", label="fitted")
        ax.set_xticks(x, labels, fontsize=7)
        ax.set_yscale("log")
        ax.set_ylabel("RMS simulation error (SI)")
        ax.legend(fontsize=8)
        figs += _png(fig)
    return figs


def _table(rows, header) -> str:
    out = ["<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"]
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>")
    return "\n".join(out) + "</table>"


def _fmt(v, digits=4):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}g}" if math.isfinite(v) else "-"
    return str(v)


def _surface_text(sf: dict) -> str:
    """One line on the water surface used and the estimate."""
    e = sf.get("estimate")
    est = ""
    if e is not None:
        est = (f"; the dynamics put it at z = {e['z']:.4f} +- {e['se']:.4f} m" if e["z"] is not None
               else f"; the dynamics show no surface crossing (the flight stays in {e['medium']})")
    if sf["z"] is None:
        used = f"none: {sf['source'].replace('_', ' ')} (z shifted by {-sf['shift']:+.4f} m)"
    else:
        used = f"z = {sf['z']:.4f} m in the log's frame ({sf['source']}; {sf['method']})"
    return f"Water surface: {used}{est}."


def render(d) -> str:
    """The report of a :class:`~analysis.gap.diagnose.Diagnosis` as one HTML string (its JSON, and
    the evidence and the attribution it carries)."""
    import matplotlib

    matplotlib.use("Agg")
    j = d.to_json()
    g = j["gap"]
    head = f"""<h1>Sim-to-real gap diagnosis</h1>
<p><b>log</b> {html.escape(str(j['log']['source']))}: {j['log']['samples']} samples, {j['log']['duration_s']:.1f} s
(air {j['log']['media_s']['air']:.1f} s, transition {j['log']['media_s']['transition']:.1f} s,
water {j['log']['media_s']['water']:.1f} s)</p>
<p>{html.escape(_surface_text(j['surface']))}</p>
<p class="verdict">verdict: <b>{j['verdict']}</b>; cause: <b>{html.escape(str(j['cause']))}</b>;
causes: {html.escape(', '.join(j['causes']) or '-')}</p>
<p>Held-out share of the gap explained by the causes: {_fmt(j['explained'], 3)};
black-box ceiling (explainable from the logged signals at all): {_fmt(j['ceiling'], 3)}.</p>
<p>Simulation error on held-out windows where the gap lies ({g['windows']} windows of {_fmt(g['window_s'], 2)} s),
above the noise floor: before {_fmt(g['before'])} {g['unit']}, after {_fmt(g['after'])}; <b>shrink {_fmt(g['shrink'], 3)}</b>
(raw before {_fmt(g['raw_before'])}, after {_fmt(g['raw_after'])}, floor {_fmt(g['floor'])};
{g['windows_ill_conditioned']} ill-conditioned window(s) left out).</p>
<p>{html.escape(' '.join(j.get('notes') or []))}</p>"""
    fitted = j["model"]["params"]
    model = ("<p>Switch the fitted effect on in the model and the FMU with these parameters: <code>"
             + html.escape(", ".join(f"{k}={v:.6g}" for k, v in fitted.items())) + "</code></p>") if fitted else ""
    where = _table([(w["dof"], w["medium"], f"{w['share']:.1%}") for w in j["where"]], ["DOF", "medium", "share"])
    causes = _table([(c, _fmt(j["increments"].get(c), 3), _fmt(j["importance"].get(c), 3),
                      _fmt(j["cause_shrink"].get(c), 3)) for c in j["causes"]],
                    ["cause", "increment (held-out share over the causes before it)",
                     "importance (share lost when dropped, the rest refitted)",
                     "shrink where it acts"]) if j["causes"] else ""
    remainder = _table([(r["dependence"], r["form"], r["dof"], r["medium"], f"{r['share']:.1%}")
                        for r in j.get("remainder") or []],
                       ["what the remainder depends on", "fitted form", "DOF", "medium", "held-out share"]) \
        if j.get("remainder") else ""
    cand = _table([(c["name"], _fmt(c["held_out_explained"], 3), _fmt(c["extrapolation_explained"], 3),
                    ", ".join(f"{k}={v:.4g}" for k, v in c["params"].items())) for c in j["candidates"]],
                  ["candidate", "held-out explained", "extrapolation", "fitted parameters"])
    tests = _table([(t["name"], _fmt(t["share"], 3), _fmt(t["z_gain"], 3), _fmt(t["worst_fold_z"], 3),
                     _fmt(t["extrapolation"], 3), t["reason"]) for t in j["tests"]],
                   ["candidate", "share", "z gain", "worst fold z", "extrapolation", "outcome"])
    shrink = _table([(r["dof"], r["medium"], _fmt(r["before"]), _fmt(r["after"]), _fmt(r["shrink"], 3), r["windows"])
                     for r in j["shrink_table"]], ["DOF", "medium", "before (RMS)", "after (RMS)", "shrink", "windows"])
    meas = "".join(f"<p>measured {html.escape(k)}: " + html.escape(", ".join(f"{n}={v:.4g}" for n, v in m.items()))
                   + "</p>" for k, m in (j.get("measured") or {}).items())
    nm = j.get("noise_model") or {}
    comp = j.get("noise_compare") or {}
    noise = _table([(k, f"{v:.3g}", f"{nm.get(k, {}).get('coloured', 0.0):.3g}",
                     f"{nm.get(k, {}).get('tau_s', 0.0):.3g}",
                     f"{comp[k]['log']:.3g}" if k in comp else "-") for k, v in j["noise"].items()],
                   ["column", "noise std (SI)", "of which coloured", "tau (s)", "estimator's own std"])
    reasons = j.get("threshold_reasons") or {}
    thr = _table([(k, v, reasons.get(k, "")) for k, v in j["thresholds"].items()], ["threshold", "value", "why"])
    spectra = _table([(s["dof"], s["medium"], f"{s['peak_hz']:.2f}", f"{s['peak_ratio']:.3g}") for s in j["spectra"]],
                     ["DOF", "medium", "peak (Hz)", "peak / median"])
    mapping = _table([(m["columns"], m["source"], m["conversion"]) for m in j.get("mapping") or []],
                     ["columns", "ULog topic.field", "conversion"]) if j.get("mapping") else ""
    body = "\n".join([
        head, model,
        "<h2>The causes, each by what it adds</h2>" if causes else "", causes,
        "<h2>What the gap no cause explains depends on (not causes)</h2>" if remainder else "", remainder,
        "<h2>Where: the residual map</h2>", where, _map_figure(d),
        "<h2>Time series, the gap marked</h2>", _series_figure(d),
        "<h2>Spectra of the residual</h2>", spectra, _spectra_figure(d),
        "<h2>Before and after: held-out simulation windows</h2>", _shrink_figure(d), shrink,
        "<h2>Which: candidates (held-out whole segments)</h2>", cand,
        "<h3>Acceptance tests</h3>", tests,
        "<h2>Measured actuator signals (command to measurement)</h2>" if meas else "", meas,
        "<h2>Noise floor (estimated from the data; the estimator's own where the log has it)</h2>", noise,
        "<h2>The log's mapping (PX4 ULog)</h2>" if mapping else "", mapping,
        "<h2>Thresholds</h2>", thr,
    ])
    style = ("body{font-family:sans-serif;max-width:1150px;margin:1em auto;color:#222}"
             "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px 6px;"
             "font-size:12px}th{background:#eee}.verdict{font-size:1.3em}img{max-width:100%}")
    return f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>gap diagnosis</title><style>{style}</style></head><body>{body}</body></html>"


def write_report(d, path) -> None:
    """Write :func:`render` of a diagnosis to ``path``."""
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(render(d))
