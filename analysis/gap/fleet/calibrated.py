"""``alioth fleet --fmu-out PATH``: the calibrated FMU of a fleet.

The standard FMU rebuilt (:func:`~analysis.gap.output.calibrated.build_calibrated`) with default
parameter values the nominal model (Table I with any ``--param``) plus the fleet's causes, fitted
on every flight together (the JSON's ``vehicle.model.params``). Its ``modelDescription.xml`` says
where they came from: the flights (names and SHA-256 of their logs), the date, the verdict and the
causes. A command delay stays per flight: it is not in the fleet's FMU.
"""

from __future__ import annotations

import datetime as _dt

from ..output.calibrated import CalibratedFMU, build_calibrated, values_of

__all__ = ["fleet_provenance", "write_fleet_fmu"]


def fleet_provenance(obj: dict, jobs: list, date: _dt.datetime | None = None) -> str:
    """One line: the flights fitted together (name, SHA-256), the date, the verdict, the causes."""
    v = obj["vehicle"] or {}
    used = set(v.get("flights_used", []))
    flights = "; ".join(f"{j.name} (sha256 {j.sha256})" for j in jobs if j.name in used)
    when = (date or _dt.datetime.now(_dt.timezone.utc)).strftime("%Y-%m-%dT%H:%M:%SZ")
    causes = ", ".join(v.get("causes", [])) or "none accepted"
    return (f"calibrated by alioth fleet on {len(used)} flights: {flights}; at {when}: verdict "
            f"{v.get('verdict')}, causes {causes}")


def write_fleet_fmu(obj: dict, jobs: list, params, out, date: _dt.datetime | None = None) -> CalibratedFMU:
    """Build the fleet's calibrated FMU (module docstring).

    Parameters
    ----------
    obj : dict
        The fleet's JSON.
    jobs : list of FlightJob
        The fleet's flights (names and hashes).
    params : Parameters
        The nominal model.
    out : path
    date : datetime, optional
    """
    v = obj["vehicle"]
    fitted = dict((v or {}).get("model", {}).get("params", {}))
    return build_calibrated(out, values_of(params.replace(**fitted)), fleet_provenance(obj, jobs, date))
