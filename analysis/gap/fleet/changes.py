"""Parameters flight by flight: each flight's own fit of the fleet's causes, how the pooled values
tighten as flights are added, and the change points.

All three refit the fleet's joint model from the tables of the pooled fit
(:meth:`~analysis.gap.causes.fitting.CandidateResult.fits_on`: every profile point searched, the
linear parameters solved on a set of segments), so nothing is computed again on the flights.

**A flight's own fit** (:func:`flight_fits`): the joint model on that flight's cross-validation
segments alone. Its standard error is the larger of the jackknife over the flight's own folds
(the scatter of its fit from segment to segment) and the curvature of its chi-square: for a
linear parameter ``sqrt(kappa / A_jj)`` (``A`` the normal matrix on the flight's segments,
``kappa`` the noise's correlation length, the largest of the flight's: a change of one standard
error moves the chi-square by ``kappa``); for a profiled one, half the range of the values the
search tried whose chi-square on the flight is within ``kappa`` of its least. A parameter is
*identified* by a flight where its typical range moves the flight's chi-square by more than one
(linear, as the fit's own rule), or where the values within ``kappa`` of the least span less than
half of the values tried (profiled); the change test uses identified flights only.

**Against the number of flights** (:func:`by_flights`): the joint model on the first ``k``
flights (``k = 2 .. n``), its standard errors the jackknife leaving one of those flights out
(for ``k = n``: the fleet's ``params_se``).

**A change point** (:func:`change_points`), per parameter, in the flight order: for every split of
the identified flights into those before flight ``j`` and those from ``j`` on, the two groups'
inverse-variance means ``m_a, m_b`` and their standard errors (widened by the Birge ratio
``sqrt(chi2 / (n - 1))`` where the flights of a group scatter more than their errors say) give
``z_j = |m_b - m_a| / sqrt(se_a^2 + se_b^2)``; the change is at the split of the largest ``z``,
reported if ``z >= Z_CHANGE`` and the means differ by at least ``MIN_RELATIVE`` of the larger one
(a change smaller than the model's own form error between flights is not a change of the
vehicle).
"""

from __future__ import annotations

import math

import numpy as np

from model.parameters import NAMES

__all__ = ["Z_CHANGE", "MIN_RELATIVE", "flight_fits", "fleet_fits", "by_flights", "change_points"]

#: Least significance of a change point (standard deviations of the difference of the means).
Z_CHANGE = 5.0
#: Least relative difference of the two groups' means for a change.
MIN_RELATIVE = 0.05


def _jackknife(values: list, names) -> dict:
    k = len(values)
    out = {}
    for n in names:
        v = np.array([x[n] for x in values], dtype=float)
        out[n] = float(math.sqrt((k - 1) / k * np.sum((v - v.mean()) ** 2))) if k > 1 else float("nan")
    return out


def _best(joint, train) -> dict:
    return joint.fits_on(train)[0][2]


def flight_fits(result, ctx, names=None) -> dict:
    """``param -> [{"flight", "value", "se", "identified"}]`` in flight order of the fitted
    candidate ``result`` (a :class:`~analysis.gap.causes.fitting.CandidateResult` of the pooled
    context), for its parameters ``names`` (default all) (module docstring)."""
    joint = result
    cand = joint.candidate
    names = list(joint.params) if names is None else [n for n in names if n in joint.params]
    seg = ctx.seg
    out = {n: [] for n in names}
    for i, f in enumerate(ctx.flights):
        train = seg.of_fold(i)
        if len(train) == 0:
            for n in names:
                out[n].append({"flight": f.name, "value": None, "se": None, "identified": False})
            continue
        fits = joint.fits_on(train)
        chi_best, point, best = fits[0]
        own = sorted(set(seg.own_fold[train].tolist()))
        folds = [_best(joint, train[seg.own_fold[train] != k]) for k in own if np.any(seg.own_fold[train] != k)]
        jack = _jackknife(folds, names) if len(folds) > 1 else {n: 0.0 for n in names}
        kappa = float(np.max(f.kappa))
        A = joint.tables[point].A[train].sum(axis=0) if len(cand.linear) else None
        near = [v for c, _, v in fits if c <= chi_best + kappa]
        for n in names:
            se, ident = jack.get(n, 0.0), True
            if n in cand.linear:
                j = cand.linear.index(n)
                ajj = float(A[j, j])
                se = max(se, math.sqrt(kappa / ajj) if ajj > 0 else math.inf)
                ident = ajj * cand.scale(n) ** 2 >= 1.0
            elif n in dict(point):
                tried = sorted({v[n] for _, _, v in fits})
                close = [v[n] for v in near]
                se = max(se, 0.5 * (max(close) - min(close)))
                ident = len(tried) > 1 and (max(close) - min(close)) < 0.5 * (tried[-1] - tried[0])
            else:  # held fixed in the joint model, not fitted
                ident = False
            out[n].append({"flight": f.name, "value": float(best[n]), "se": float(se), "identified": bool(ident)})
    return out


def fleet_fits(att, ctx, effects) -> dict:
    """Each flight's own fit of the parameters of ``effects`` (the fleet's causes and those a
    flight names): from the fleet's joint model for its causes, else from the pooled single fit
    of the effect; ``{"params": {param: entries}, "effect": {param: effect}}``."""
    from model.effects import EFFECT_PARAMS

    params, effect_of = {}, {}
    by_name = {r.name: r for r in att.singles}
    for eff in effects:
        source = att.joint if att.joint is not None and eff in att.causes else by_name.get(eff)
        if source is None:
            continue
        names = [n for n in EFFECT_PARAMS.get(eff, ()) if n in source.params and n not in params]
        for n, entries in flight_fits(source, ctx, names).items():
            params[n] = entries
            effect_of[n] = eff
    return {"params": params, "effect": effect_of}


def by_flights(joint, ctx) -> list:
    """``[{"n_flights", "params", "params_se"}]`` for the first ``k = 2 .. n`` flights."""
    seg = ctx.seg
    names = list(joint.params)
    out = []
    for k in range(2, len(ctx.flights) + 1):
        train = seg.of_flights(range(k))
        if len(train) == 0:
            continue
        values = _best(joint, train)
        folds = [_best(joint, seg.of_flights([j for j in range(k) if j != i])) for i in range(k)
                 if len(seg.of_flights([j for j in range(k) if j != i]))]
        out.append({"n_flights": k, "params": {n: float(values[n]) for n in names},
                    "params_se": _jackknife(folds, names)})
    return out


def _group(entries: list) -> tuple[float, float]:
    """Inverse-variance mean and its standard error, widened by the Birge ratio."""
    v = np.array([e["value"] for e in entries], dtype=float)
    s = np.array([max(e["se"], 1e-12 * max(abs(e["value"]), 1e-300)) for e in entries], dtype=float)
    w = 1.0 / s**2
    m = float(np.sum(w * v) / np.sum(w))
    se = float(1.0 / math.sqrt(np.sum(w)))
    if len(v) > 1:
        birge = float(np.sum(w * (v - m) ** 2) / (len(v) - 1))
        se *= math.sqrt(max(birge, 1.0))
    return m, se


def change_points(fits: dict, effect_of: dict | None = None) -> list:
    """``[{"param", "flight", "before", "after", "before_se", "after_se", "z", "index"}]``: the
    change point of each parameter that passes the test (module docstring), largest ``z`` first;
    ``flight`` is the first flight of the new value, ``index`` its place in the fleet."""
    out = []
    for name, entries in fits.items():
        ok = [(i, e) for i, e in enumerate(entries) if e["identified"] and e["value"] is not None
              and e["se"] is not None and math.isfinite(e["se"])]
        if len(ok) < 2:
            continue
        best = None
        for j in range(1, len(ok)):
            a, b = [e for _, e in ok[:j]], [e for _, e in ok[j:]]
            ma, sa = _group(a)
            mb, sb = _group(b)
            z = abs(mb - ma) / math.sqrt(sa**2 + sb**2) if sa > 0 or sb > 0 else math.inf
            if best is None or z > best[0]:
                best = (z, j, ma, mb, sa, sb)
        z, j, ma, mb, sa, sb = best
        rel = abs(mb - ma) / max(abs(ma), abs(mb), 1e-300)
        if z >= Z_CHANGE and rel >= MIN_RELATIVE:
            i, e = ok[j]
            out.append({"param": name, "effect": (effect_of or {}).get(name), "flight": e["flight"], "index": int(i),
                        "before": ma, "after": mb,
                        "before_se": sa, "after_se": sb, "z": float(z), "relative": float(rel),
                        "default": float(_default(name))})
    out.sort(key=lambda c: -c["z"])
    return out


def _default(name: str) -> float:
    from model.parameters import Parameters

    return float(Parameters()[name]) if name in NAMES else float("nan")
