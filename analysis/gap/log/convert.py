"""``alioth convert``: a PX4 ULog as the flight-log CSV of CONTRACTS, ``z = 0`` at the surface.

:func:`convert` validates the log the ULog mapping made (:mod:`.px4`), shifts its ``z`` to the
water surface (:func:`~.surface.resolve_surface`: given, else estimated) and writes the CSV; a log
that would not diagnose as it is is still written, with a warning naming the problem, so that the
user can check the mapping and edit the CSV. :func:`mapping_lines` and :func:`surface_line` are
the lines ``alioth convert`` and ``alioth diagnose`` print.
"""

from __future__ import annotations

from ..errors import LogError
from .csvlog import write_csv
from .flightlog import FlightLog
from .surface import Surface, resolve_surface
from .validate import validate

__all__ = ["mapping_lines", "surface_line", "convert"]


def mapping_lines(log: FlightLog) -> list[str]:
    """The mapping a ULog was read with (``log.meta["mapping"]``), one line per group of columns."""
    return ["  " + f"{m['columns']:<16} <- {m['source']}: {m['conversion']}" for m in log.meta.get("mapping", [])]


def surface_line(surface: Surface) -> str:
    """The surface used, in one line."""
    j = surface.to_json()
    if j["z"] is None:
        return f"surface: none ({surface.source.replace('_', ' ')}); z shifted by {-surface.shift:+.4f} m"
    se = f" +- {j['se']:.4f}" if j["se"] is not None else ""
    return f"surface: z = {j['z']:.4f}{se} m in the log's frame ({surface.source}); z -> z - ({surface.shift:.4f} m)"


def convert(log: FlightLog, out, params, surface_z=None) -> list[str]:
    """Write a ULog's log (read, not validated) as the CSV ``out``, ``z = 0`` at the surface.

    Parameters
    ----------
    log : FlightLog
        The log as :func:`~.ulog.read_ulog` maps it.
    out : path
        The CSV to write.
    params : Parameters
        The nominal model (the surface estimate's).
    surface_z : float, ``"auto"`` or None
        ``--surface-z``; None or ``auto``: estimated from the dynamics.

    Returns
    -------
    list of str
        What to tell the user: the warnings, the surface, its notes, what was written.
    """
    lines = []
    try:
        validate(log)
        problem = None
    except LogError as exc:
        problem = str(exc)
    if problem is None:
        surface = resolve_surface(log, params, surface_z, "ulog")
    elif isinstance(surface_z, float):
        surface = Surface(surface_z, surface_z, "given")
    else:
        surface = Surface(0.0, 0.0, "log")
        lines.append(f"warning: the surface was not estimated ({problem}); z stays the estimator's, z = 0 at its "
                     f"origin: give --surface-z Z")
    if problem is not None:
        lines.append(f"warning: the CSV will not diagnose as it is: {problem}")
    shifted = surface.apply(log)
    if surface.estimate is not None or surface.source == "given":
        lines.append(surface_line(surface))
    lines += [f"note: {n}" for n in surface.notes]
    write_csv(shifted, out)
    lines.append(f"alioth convert: wrote {out} ({len(shifted)} rows, {shifted.duration:.1f} s, "
                 f"{len(shifted.extra)} extra column(s): {' '.join(shifted.extra) or '-'})")
    return lines
