"""The JSON of a fleet (CONTRACTS' ``alioth fleet``): ``flights``, ``vehicle``, ``changes``.

* ``flights``: one entry per log, in the fleet's order: ``name``, ``verdict``, ``cause``,
  ``causes``, ``shrink`` (its own ``gap.shrink``), ``refused`` (the one line, or null), and
  ``sha256``, ``delay_s`` (the command delay held in its nominal model for the fleet's fit),
  ``diagnosis`` (where its whole JSON is stored), ``params`` (its own causes' fitted values);
* ``vehicle``: the keys of ``alioth diagnose`` (``verdict``, ``where``, ``cause``, ``causes``,
  ``candidates`` with ``params`` and ``params_se``, ``gap``, ``explained``, ``model``, ``tests``,
  ``notes``, ...), pooled over the flights, ``gap`` held out by flight; and ``flights_used``,
  ``folds`` (``"flights"``), ``flight_gap`` (each flight's gap before and after),
  ``flight_fits`` (each flight's own fit, with its standard error, of the parameters of the fleet's
  causes and of the effects any flight names; ``flight_fit_effects`` says whose),
  ``by_flights`` (the pooled values and standard errors on the first ``k`` flights);
* ``changes``: ``{"param", "flight", "before", "after"}`` (with ``before_se``, ``after_se``,
  ``z``, ``index``) for each parameter that changes between flights, or an empty list.
"""

from __future__ import annotations

from ..causes.attribution import THRESHOLDS
from ..output.record import clean
from .changes import MIN_RELATIVE, Z_CHANGE
from .vehicle import PER_FLIGHT, Vehicle

__all__ = ["flight_entry", "vehicle_json", "fleet_json"]


def flight_entry(outcome: dict, stored: str | None = None) -> dict:
    """One flight of ``flights`` from its stored outcome."""
    d = outcome.get("diagnosis")
    if d is None:
        return {"name": outcome["name"], "verdict": None, "cause": None, "causes": [], "shrink": None,
                "refused": outcome["refused"], "sha256": outcome["sha256"], "delay_s": None, "diagnosis": None,
                "params": {}}
    return {"name": outcome["name"], "verdict": d["verdict"], "cause": d["cause"], "causes": list(d["causes"]),
            "shrink": d["gap"]["shrink"], "refused": None, "sha256": outcome["sha256"],
            "delay_s": outcome["delay_s"], "diagnosis": stored, "params": d["model"]["params"],
            "explained": d.get("explained"), "where": d["where"][:3]}


def vehicle_json(v: Vehicle, fits: dict, by_k: list, timings: dict) -> dict:
    """The fleet's own diagnosis (module docstring)."""
    a, ctx = v.attribution, v.ctx
    cands = [{"name": r.name, "held_out_explained": r.held_out_explained,
              "extrapolation_explained": r.extrapolation_explained,
              "params": {k: float(x) for k, x in r.params.items()}, "params_se": r.standard_errors()}
             for r in a.singles]
    return clean({
        "verdict": a.verdict,
        "where": list(ctx.evidence.where.where),
        "cause": a.cause,
        "causes": list(a.causes),
        "candidates": cands,
        "gap": a.shrink.gap(),
        "explained": a.explained,
        "importance": dict(a.importance),
        "cause_shrink": dict(a.shrinks),
        "implausible": v.implausible,
        "periodic": v.periodic,
        "ceiling": None if a.ceiling is None else a.ceiling.explained,
        "remainder_ceiling": None if a.remainder is None else a.remainder.explained,
        "model": {"effects": list(a.causes), "params": a.fitted_parameters(),
                  "params_se": {} if a.joint is None else a.joint.standard_errors()},
        "tests": [{"name": t.name, "share": t.share, "z_gain": t.z_gain, "worst_fold_z": t.worst_fold_z,
                   "extrapolation": t.extrapolation, "accepted": t.accepted, "reason": t.reason} for t in a.tests],
        "shrink_table": a.shrink.table(),
        "notes": list(a.notes),
        "flights_used": [f.name for f in ctx.flights],
        "folds": "flights (leave one flight out)",
        "per_flight": {"effects": list(PER_FLIGHT), "delay_s": {f.name: f.delay_s for f in ctx.flights}},
        "significance": {"max_z": ctx.evidence.where.max_z},
        "flight_gap": v.flight_shrink,
        "flight_fits": fits["params"],
        "flight_fit_effects": fits["effect"],
        "by_flights": by_k,
        "thresholds": dict(THRESHOLDS, z_change=Z_CHANGE, min_relative_change=MIN_RELATIVE),
        "calls": dict(ctx.calls),
        "timings_s": {k: round(x, 3) for k, x in timings.items()},
    })


def fleet_json(flights: list, vehicle: dict | None, changes: list, extra: dict) -> dict:
    """The fleet's JSON object: CONTRACTS' keys first, then ``extra``."""
    return clean({"flights": flights, "vehicle": vehicle, "changes": changes, **extra})
