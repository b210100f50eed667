"""The FMI 3.0 view of the one variable table (:mod:`model.variables`).

FMI 3.0 FMUs declare what FMI 2.0 ones do not, and the view adds it, from data kept here:

* arrays: the scalars of :data:`model.variables.SIGNALS` marked ``array="omega"`` (or
  ``"tau_ext"``) become one array variable of that name, in row order, with the value
  reference of its first element, the elements' start values and the metadata of
  :data:`ARRAYS` (FMI 2.0 keeps the scalars ``omega[1]`` .. ``omega[4]``);
* the independent variable ``time`` (value reference 0), which FMI 3.0 requires;
* the event indicators as variables (``<EventIndicator>`` elements of ModelStructure refer to
  variables in FMI 3.0): ``event_indicator[k]``, value references from
  :data:`INDICATOR_VR0` on, described by :data:`INDICATOR_DESCRIPTIONS` where known.

Every other row is the FMI 2.0 row itself: same name, value reference, unit and start value.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Mapping, Sequence

from .variables import Variable, VariableTable, VariableTableError

__all__ = ["Array", "ARRAYS", "INDICATOR_VR0", "INDICATOR_DESCRIPTIONS", "TIME", "fmi3_variables", "array_elements"]


@dataclass(frozen=True)
class Array:
    """An FMI 3.0 array variable gathered from scalar rows.

    Attributes
    ----------
    name : str
        The array's name (its elements are the FMI 2.0 scalars ``name[1]`` ...).
    description : str
    unit : str or None
        None: the unit the elements share (an error if they differ); ``""``: no unit, for
        elements of different units (an FMI 3.0 array has one unit).
    """

    name: str
    description: str
    unit: str | None = None


# fmt: off
#: The arrays of the FMI 3.0 FMU, by name (the ``array`` of a signal refers to them).
ARRAYS: Mapping[str, Array] = {
    "omega": Array("omega", "motor speeds, signed (thrust goes with omega|omega|): 1 front right, 2 rear left, "
                            "3 front left, 4 rear right (PX4 quad-X)"),
    "tau_ext": Array("tau_ext", "external wrench on the body origin, body frame (tau_Delta): elements 1-3 the force "
                                "(N), 4-6 the moment (N.m); no unit attribute, the elements' units differ", unit=""),
}

#: The independent variable (FMI 3.0 requires exactly one).
TIME = Variable("time", 0, "Real", "independent", "continuous", None, "s", None, None,
                "simulation time, the independent variable", "time", 0, source="FMI 3.0")

#: Value reference of the first event indicator variable (then one per indicator).
INDICATOR_VR0 = 1701

#: What each event indicator of the standard model is (``model.media.event_indicators``).
INDICATOR_DESCRIPTIONS: tuple[str, ...] = (
    "event indicator: z / z_delta, zero at the surface (air / transition boundary, going down)",
    "event indicator: (z - z_delta) / z_delta, zero where the propellers reach the surface (going down)",
    "event indicator: (z + z_hyst) / z_delta, zero z_hyst above the surface (back to air, going up)",
    "event indicator: (z - z_delta + z_hyst) / z_delta, zero z_hyst above z_delta (back to the transition)",
)
# fmt: on


def _merge(name: str, elements: Sequence[Variable]) -> Variable:
    """One array variable from its scalar elements (checked to be alike and contiguous)."""
    first = elements[0]
    meta = ARRAYS.get(name)
    if meta is None:
        raise VariableTableError(f"variable {first.name!r} is an element of array {name!r}, which model.variables3."
                                 f"ARRAYS does not declare")
    for k, v in enumerate(elements):
        if v.name != f"{name}[{k + 1}]":
            raise VariableTableError(f"array {name!r}: element {k + 1} is {v.name!r}; expected {name}[{k + 1}]")
        same = (v.type, v.causality, v.variability, v.kind, v.min, v.max, v.nominal, v.domain, v.initial, v.delay)
        if same != (first.type, first.causality, first.variability, first.kind, first.min, first.max, first.nominal,
                    first.domain, first.initial, first.delay):
            raise VariableTableError(f"array {name!r}: {v.name!r} differs from {first.name!r} in type, causality, "
                                     "variability, bounds, nominal or delay")
        if v.index != first.index + k or v.state is not None:
            raise VariableTableError(f"array {name!r}: its elements must be consecutive elements of one vector "
                                     "and not states")
        if meta.unit is None and v.unit != first.unit:
            raise VariableTableError(f"array {name!r}: {v.name!r} has unit {v.unit!r} but {first.name!r} has "
                                     f"{first.unit!r}; declare the array with unit=\"\" (no unit) in ARRAYS")
    unit = first.unit if meta.unit is None else meta.unit
    late = f"; co-simulation: the plant receives them {first.delay} later" if first.delay else ""
    return dataclasses.replace(first, name=name, description=meta.description + late, unit=unit, array=None,
                               shape=(len(elements),), start=tuple(v.start for v in elements))


def array_elements(table: VariableTable) -> dict[str, tuple[Variable, ...]]:
    """The FMI 2.0 rows of each FMI 3.0 array, by array name, in element order."""
    out: dict[str, list[Variable]] = {}
    for v in table.variables:
        if v.array is not None:
            out.setdefault(v.array, []).append(v)
    return {k: tuple(v) for k, v in out.items()}


def fmi3_variables(table: VariableTable, n_indicators: int) -> tuple[Variable, ...]:
    """The FMU's variables as FMI 3.0 declares them, in declaration order.

    Parameters
    ----------
    table : VariableTable
    n_indicators : int
        Number of event indicators of the model (the size of its ``indicators`` Function).

    Returns
    -------
    tuple of Variable
        ``time`` first, then the table's rows with each array's elements replaced, at its first
        element, by the array (``shape`` set), then the event indicators (kind ``indicator``).

    Raises
    ------
    VariableTableError
        Elements of an array that differ, are not contiguous, or an undeclared array.
    """
    groups = array_elements(table)
    rows: list[Variable] = [TIME]
    for v in table.variables:
        if v.array is None:
            rows.append(v)
        elif v is groups[v.array][0]:
            rows.append(_merge(v.array, groups[v.array]))
    for k in range(n_indicators):
        desc = INDICATOR_DESCRIPTIONS[k] if k < len(INDICATOR_DESCRIPTIONS) else f"event indicator {k + 1}"
        rows.append(Variable(f"event_indicator[{k + 1}]", INDICATOR_VR0 + k, "Real", "local", "continuous", None, "1",
                             None, None, desc, "indicator", k, source="model.media"))
    names = [v.name for v in rows]
    vrs = [(v.type, v.vr) for v in rows]
    if len(set(names)) != len(names) or len(set(vrs)) != len(vrs):
        raise VariableTableError("the FMI 3.0 variables (arrays, time, event indicators) clash with table rows in "
                                 "name or value reference")
    return tuple(rows)
