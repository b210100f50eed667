"""The report's section on the singular thrust tilt angles (STTAs) and the level motions.

:func:`compute` gathers what the section shows (the closed forms of :mod:`.stta` and their
numerical check, the level-motion grids and lines of :mod:`.level_map`); :data:`FIGURES` draws it;
:func:`section` writes the blocks (``h2 h3 p list table img``) :mod:`.report` renders.
"""

from __future__ import annotations

import math

import numpy as np

from model.parameters import Parameters

from .level_map import level_grid, level_line, near_stta
from .modes import TOL
from .stta import CHANNELS, MEDIA, check_numerically, stta
from .trim import omega_max

__all__ = ["compute", "section", "to_json", "FIGURES"]

FIG_DIR = "report_figures"
_COLORS = {"K": "tab:blue", "M": "tab:red", "N": "tab:green", "X": "tab:orange", "Z": "tab:purple"}
_LABELS = {"K": "roll K (e_phi)", "M": "pitch M (e_theta)", "N": "yaw N (e_psi)", "X": "surge X (e_x)",
           "Z": "heave Z (e_z)"}
#: (medium, motion, fixed tilt or None for the tilt solved free) of the lines in the table
LINES = (("water", "surge", None), ("water", "sway", None), ("water", "heave", -math.pi / 2),
         ("water", "heave", math.pi / 2), ("air", "surge", None), ("air", "heave", math.pi / 2))
SPEED_MAX = {"water": 7.0, "air": 10.0}
NEAR_SPEEDS = (0.1, 0.3, 1.0)


def compute(params: Parameters | None = None, n_beta: int = 61, n_speed: int = 41, n_line: int = 121) -> dict:
    """Everything the section shows: grids of ``n_beta x n_speed``, lines of ``n_line`` speeds."""
    params = params or Parameters()
    table = stta(params)
    check = check_numerically(table)
    grids = {(med, mo): level_grid(med, mo, np.linspace(-math.pi / 2, math.pi / 2, n_beta),
                                   np.linspace(-SPEED_MAX[med], SPEED_MAX[med], n_speed), params)
             for med in ("water", "air") for mo in ("surge", "sway", "heave")}
    lines = {(med, mo, b): level_line(med, mo, np.linspace(-SPEED_MAX[med], SPEED_MAX[med], n_line), params, beta=b)
             for med, mo, b in LINES}
    near = near_stta(NEAR_SPEEDS, params=params)
    return {"params": params, "table": table, "check": check, "grids": grids, "lines": lines, "near": near,
            "gramian": gramian_peaks(table, params)}


def gramian_peaks(table, params) -> dict:
    """``{(medium, channel): beta}``: where the reduced Gramian's conditioning of station keeping
    (water) or hover (air) peaks near the roll and pitch STTAs (bounded Brent, 1e-4 rad), to tell
    whether it follows the moment or the acceleration STTA."""
    from scipy.optimize import minimize_scalar

    from .controllability import _POINT_OF, gramian_conditioning
    from .linearise import linearise
    from .trim import Trimmer

    trimmer = Trimmer(params)
    out = {}
    for med in ("water", "air"):
        point = _POINT_OF[MEDIA[med][0]]
        for ch in ("roll", "pitch"):
            s = table[med][ch]
            lo = min(s.beta, s.beta_acceleration) - math.radians(1.5)
            hi = max(s.beta, s.beta_acceleration) + math.radians(1.5)

            def cond(b):
                t = trimmer.solve(point, b)
                c = gramian_conditioning(linearise(t, params)) if t.exists else math.nan
                return -c if math.isfinite(c) else 0.0

            out[(med, ch)] = float(minimize_scalar(cond, bounds=(lo, hi), method="bounded", options={"xatol": 1e-4}).x)
    return out


def to_json(data: dict) -> dict:
    """``{"stta": ..., "check": ..., "level": [line summaries]}`` for ``report_stta.json``."""
    d = data["stta"]
    return {"stta": d["table"].to_json(), "check": d["check"],
            "level": [dict(ln.to_json(), tilt="free" if b is None else "fixed")
                      for (_, _, b), ln in d["lines"].items()]}


# ------------------------------------------------------------------------------------------
# figures
# ------------------------------------------------------------------------------------------

def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _fig_authority(data, path):
    from .stta import authority_curves

    plt = _plt()
    d = data["stta"]
    betas = np.linspace(-math.pi / 2, math.pi / 2, 721)
    curves = authority_curves(betas, d["params"])
    fig, axes = plt.subplots(2, 1, figsize=(9, 8), sharex=True)
    for ax, med in zip(axes, MEDIA):
        for row in ("K", "M", "N", "X", "Z"):
            ax.plot(np.degrees(betas), curves[med][row], color=_COLORS[row], lw=1.6, label=_LABELS[row])
        for ch in ("roll", "pitch", "yaw"):
            s = d["table"][med][ch]
            ax.axvline(math.degrees(s.beta), color=_COLORS[s.row], lw=0.9, ls="--")
            ax.annotate(f"{ch} {math.degrees(s.beta):+.2f}", (math.degrees(s.beta), 1.02), rotation=90, fontsize=7,
                        ha="right", va="top", color=_COLORS[s.row])
            if s.beta_acceleration is not None:
                ax.axvline(math.degrees(s.beta_acceleration), color=_COLORS[s.row], lw=0.8, ls=":")
            num = d["check"][med][ch].get("beta")
            if num is not None:
                ax.plot([math.degrees(num)], [0], "x", color="k", ms=7)
        ax.axhline(0, color="k", lw=0.6)
        ax.set_ylim(-1.1, 1.1)
        ax.set_ylabel("coefficient / max |coefficient|")
        ax.set_title(f"{med}: each channel's authority from its own motor pattern (B_k row coefficient); dashed: "
                     "STTAs, dotted: acceleration STTAs, x: found numerically", fontsize=8)
        z = d["check"][med]["Z"].get("beta")
        if z is not None:
            ax.plot([math.degrees(z)], [0], "x", color="k", ms=7)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3, loc="lower left")
    axes[-1].set_xlabel("beta (deg)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


_CAT_COLORS = ["#f2f2f2", "#c8c8c8", "#9ecae1", "#74c476"]
_CAT_NAMES = ["no level trim", "beyond the motor limits", "reversible motors only", "forward motors"]


def _fig_map(data, path):
    plt = _plt()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    d = data["stta"]
    fig, axes = plt.subplots(2, 3, figsize=(13, 8), sharex=True)
    cmap = ListedColormap(_CAT_COLORS)
    for i, med in enumerate(("water", "air")):
        for j, mo in enumerate(("surge", "sway", "heave")):
            ax = axes[i, j]
            g = d["grids"][(med, mo)]
            b = np.degrees(g.betas)
            ax.pcolormesh(b, g.speeds, g.category(), cmap=cmap, vmin=-0.5, vmax=3.5, shading="nearest")
            ls = np.where(g.exists, g.least_stable, np.nan)
            if np.any(ls > TOL):
                ax.contourf(b, g.speeds, np.where(np.isfinite(ls), ls, -1.0), levels=[TOL, np.inf], colors="none",
                            hatches=["///"])
            for (m2, mo2, beta), ln in d["lines"].items():
                if m2 != med or mo2 != mo or beta is not None:
                    continue
                if med == "water":  # isolated: the STTA
                    cat = np.where(ln.margin_forward >= 0, 3, np.where(ln.margin_reversible >= 0, 2, 1))
                    for c in (1, 2, 3):
                        ax.plot(np.where(cat == c, math.degrees(ln.beta), np.nan), ln.speeds, color=_darker(c),
                                lw=4, solid_capstyle="butt")
                    unst = ln.least_stable > TOL
                    ax.plot(np.where(unst, math.degrees(ln.beta), np.nan), ln.speeds, color="k", lw=1.2, ls="--")
                    ax.annotate(f"STTA {math.degrees(ln.beta):+.2f} deg", (math.degrees(ln.beta), ln.speeds[-1]),
                                fontsize=7, ha="left", va="top")
            ax.set_title(f"{med}: level {mo}" + (" (heave: down positive)" if mo == "heave" else ""), fontsize=9)
            if j == 0:
                ax.set_ylabel("speed (m/s)")
            if i == 1:
                ax.set_xlabel("beta (deg)")
    handles = [Patch(color=c, label=n) for c, n in zip(_CAT_COLORS, _CAT_NAMES)]
    handles.append(Patch(facecolor="white", hatch="///", edgecolor="k", label="unstable"))
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=8)
    fig.suptitle("Level motions (zero roll and pitch): where they exist, are feasible and are stable. Under water "
                 "surge and sway exist only on their STTA (thick line; dashed where unstable).", fontsize=9)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _darker(c):
    return {1: "0.45", 2: "tab:blue", 3: "tab:green"}[c]


def _fig_speed(data, path):
    plt = _plt()
    d = data["stta"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    ax = axes[0]
    for (med, mo, beta), ln in d["lines"].items():
        if med != "water":
            continue
        lab = f"{mo} at beta = {math.degrees(ln.beta):+.2f} deg" + (" (STTA)" if beta is None else "")
        rev = ln.margin_reversible >= 0
        line, = ax.plot(ln.speeds, np.where(rev, ln.least_stable, np.nan), lw=1.0, label=lab)
        ax.plot(ln.speeds, np.where(ln.margin_forward >= 0, ln.least_stable, np.nan), lw=3, color=line.get_color())
        for v, _ in ln.critical:
            ax.axvline(v, color=line.get_color(), lw=0.8, ls="--")
    ax.axhline(0, color="k", lw=0.6)
    ax.axhspan(-TOL, TOL, color="0.85")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_xlabel("speed (m/s) along the motion")
    ax.set_ylabel("max Re, reduced system (1/s)")
    ax.set_title("Level motions in water: least-stable eigenvalue vs speed\n(thick: feasible with forward motors, "
                 "thin: reversible only; dashed: critical speeds)", fontsize=8)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax = axes[1]
    s = d["table"]["water"]["pitch"]
    for v, (bs, th, mr) in d["near"].items():
        line, = ax.plot(np.degrees(bs), np.where(mr >= 0, np.degrees(th), np.nan), lw=1.6, label=f"{v:g} m/s")
        ax.plot(np.degrees(bs), np.where(mr < 0, np.degrees(th), np.nan), lw=0.8, ls=":", color=line.get_color())
    ax.axvline(math.degrees(s.beta), color="tab:red", lw=0.9, ls="--")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("beta (deg)")
    ax.set_ylabel("trim pitch theta (deg)")
    ax.set_title("Near the pitch STTA (dashed): pitch of the surge trim (the cruise branch through\nthe level "
                 "trim); dotted: beyond omega_max even with reversible motors", fontsize=8)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


FIGURES = {
    "stta_authority.png": (_fig_authority, "Each channel's authority from its own motor pattern versus beta (the "
                           "coefficient of its row of B_k, normalised), air and water; the STTAs dashed, the "
                           "acceleration STTAs dotted, the numerically found roots as crosses."),
    "level_map.png": (_fig_map, "Level-motion feasibility map: for each medium and motion, where a level trim "
                      "exists, whether the motors allow it (forward only, or reversible) and where it is unstable."),
    "level_speed.png": (_fig_speed, "Left: stability of the level motions in water versus speed. Right: the pitch "
                        "of the surge trim near the pitch STTA."),
}


# ------------------------------------------------------------------------------------------
# document
# ------------------------------------------------------------------------------------------

def _ranges(iv, cap: float = math.inf) -> str:
    """Intervals as text; an end at the searched limit ``cap`` is open (``<= -cap``, ``>= cap``)."""
    if not iv:
        return "none"

    def end(x, lo):
        if abs(abs(x) - cap) < 1e-9:
            return f"<= {x:+.4g}" if lo else f">= {x:+.4g}"
        return f"{x:+.4g}"

    return "; ".join(f"[{end(a, True)}, {end(b, False)}]" for a, b in iv)


def _deg(b):
    return f"{b:+.6f} ({math.degrees(b):+.3f})"


def section(data: dict) -> list:
    """The blocks of the section."""
    d = data["stta"]
    t, chk = d["table"], d["check"]
    doc = [("h2", "Singular thrust tilt angles (STTAs) and level motions"),
           ("p", "Each row of B_k(beta) is one coefficient times one motor pattern (e_z heave; e_x surge and pitch; "
                 "e_y sway and roll; e_psi yaw). An STTA is a tilt where a moment row's coefficient vanishes: there "
                 "the "
                 "pattern that carries the channel gives only its force (roll, pitch) or nothing (yaw), and the "
                 "channel's control direction reverses across it. Closed forms with rho = K_M/K_T: roll tan(beta) = "
                 "(rho - z_t)/l, pitch tan(beta) = (rho + z_t)/l, yaw tan(beta) = -l/rho; the forces: X, Y at "
                 "beta = +-90 deg, Z at 0. The acceleration STTAs are where the pattern's acceleration M^-1 B_k loses "
                 "the channel (the CoG dz below the CoB and the added mass couple sway-roll and surge-pitch).")]
    rows = []
    for med in MEDIA:
        for ch in CHANNELS:
            s = t[med][ch]
            c = chk[med][ch]
            rows.append([med, ch, _deg(s.beta), s.closed_form, s.lost, "yes" if s.flips else "no",
                         f"{c['difference']:+.1e}" if "difference" in c else "- (range end)",
                         "-" if s.beta_acceleration is None else _deg(s.beta_acceleration),
                         f"{s.erratum}: printed {math.degrees(s.beta_printed):+.3f} deg" if s.erratum else "none",
                         str(s.rank_B)])
    doc.append(("table", ["medium", "channel", "beta rad (deg)", "closed form", "lost", "flips",
                          "numerical - closed form (rad)", "acceleration STTA rad (deg)", "depends on erratum",
                          "rank B_k"], rows))
    doc.append(("p", f"Numerical roots: sign changes of each channel's authority read off the linearisations of hover "
                     f"(air) and station (water) trims on 91 tilts, located by Brent's method; largest difference from "
                     f"the closed forms {chk['max_difference']:.1e} rad (`alioth stta --check`). The conditioning of "
                     "the "
                     "5-s Gramian (reduced system) peaks near these tilts: "
                     + "; ".join(f"{med} {ch} at {math.degrees(b):+.2f} deg (moment STTA "
                                 f"{math.degrees(t[med][ch].beta):+.2f}, acceleration STTA "
                                 f"{math.degrees(t[med][ch].beta_acceleration):+.2f})"
                                 for (med, ch), b in d["gramian"].items()) + "."))
    doc.append(("img", f"{FIG_DIR}/stta_authority.png", FIGURES["stta_authority.png"][1]))
    doc.append(("h3", "Level motions: steady translation with zero roll and pitch"))
    doc.append(("p", "A level trim holds phi = theta = 0 while translating along one body axis. Pure translation has "
                     "no Munk moment and the damping is diagonal, so the surge force must come without pitch moment: "
                     "only the e_x pattern at the pitch STTA gives it; level sway likewise needs the roll STTA; level "
                     "heave exists at every tilt but 0 (it is the dive trim at zero pitch). Feasibility is judged with "
                     f"forward-only motors (0 <= omega <= {omega_max(2):g} rad/s in water) and with reversible ones "
                     "(|omega| <= omega_max)."))
    rows = []
    for (med, mo, beta), ln in d["lines"].items():
        crit = "; ".join(f"{v:+.4f} m/s (unstable {w})" for v, w in ln.critical) or "none"
        tilt = (f"{math.degrees(ln.beta):+.3f} deg" + (" (STTA)" if beta is None and med == "water" else
                                                       " (fixed)" if beta is not None else " (solved)"))
        stab = "marginal (no air damping)" if med == "air" else (
            "stable in " + _ranges(ln.stable_ranges("reversible")) if ln.stable_ranges("reversible") else "unstable")
        cap = SPEED_MAX[med]
        rows.append([med, mo, tilt, _ranges(ln.ranges["forward"], cap), _ranges(ln.ranges["reversible"], cap), crit,
                     stab])
    doc.append(("table", ["medium", "motion", "tilt", "feasible speeds, forward motors (m/s)",
                          "feasible speeds, reversible motors (m/s)", "critical speeds", "stability"], rows))
    doc.append(("p", "Speeds were searched up to +-" + ", ".join(f"{v:g} m/s in {m}" for m, v in SPEED_MAX.items())
                + " ('<=', '>=' mark an end at that limit). In air the model has no aerodynamic drag: a level "
                "translation is a hover that drifts, at any speed and at every tilt where hover is feasible (with "
                "drag it would need the air pitch or roll STTA, as under water)."))
    w = d["lines"][("water", "surge", None)]
    p = t["water"]["pitch"]
    bs, th, _ = d["near"][0.3]
    k = int(np.argmin(np.abs(bs - p.beta)))
    slope = (th[min(k + 1, len(bs) - 1)] - th[max(k - 1, 0)]) / (bs[min(k + 1, len(bs) - 1)] - bs[max(k - 1, 0)])
    vmax = max((b for _, b in w.ranges["reversible"]), default=float("nan"))
    doc.append(("p", f"Level surge under water exists only at the pitch STTA, {math.degrees(p.beta):.3f} deg, at every "
                     f"speed the motors allow; but the vehicle is positively buoyant and the thrust of units tilted up "
                     f"points up, so the collective must push down with reversed motors: with forward-only motors no "
                     f"level surge exists at any speed, with reversible ones up to {vmax:.3f} m/s"
                     + (f", stable below {w.critical[-1][0]:.3f} m/s (above, the Munk moment of the added mass "
                        "destabilises yaw)" if w.critical else "") +
                     f". Near the STTA the surge trim pitches: at 0.3 m/s by {slope:.1f} deg per deg of tilt "
                     "error. This makes the finding 'no level cruise exists' (docs/analysis.md) precise: it holds "
                     "with the project's forward-only motors, and at every tilt but the pitch STTA."))
    doc.append(("img", f"{FIG_DIR}/level_map.png", FIGURES["level_map.png"][1]))
    doc.append(("img", f"{FIG_DIR}/level_speed.png", FIGURES["level_speed.png"][1]))
    return doc
