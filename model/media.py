"""Medium switching (15) by depth, with hysteresis.

The depth ``z`` of the body origin (the CoB) selects the medium:

* air (0): ``z < 0``;
* transition (1): ``0 <= z < z_delta``, the body wet (k = 1) and the propellers in air (K_0);
* water (2): ``z >= z_delta``.

The printed (15a) reads ``z >= 0`` for the aquatic mode, overlapping (15b); it must read
``z >= z_delta`` (docs/errata.md, E8).

Hysteresis: a deeper medium is entered as soon as its boundary is reached; a medium is left
upwards only ``z_hyst`` above its boundary. With ``z_hyst = 0`` this is the memoryless (15).
The boundaries are ``b_1 = 0`` and ``b_2 = z_delta``.
"""

from __future__ import annotations

import casadi as ca

__all__ = ["medium_of_depth", "next_medium", "event_indicators", "N_EVENT_INDICATORS"]

N_EVENT_INDICATORS = 4


def _count(z, b1, b2):
    return ca.if_else(z >= b1, 1, 0) + ca.if_else(z >= b2, 1, 0)


def medium_of_depth(z, P):
    """The memoryless medium of (15) at depth ``z``: 0 air, 1 transition, 2 water."""
    return _count(z, 0, P["z_delta"])


def next_medium(medium, z, P):
    """The medium after a depth ``z`` is reached from ``medium``, with hysteresis.

    Going down, the medium is the one ``z`` lies in; going up, a boundary counts as crossed only
    ``z_hyst`` above it. The result is the medium nearest ``medium`` between those two.
    """
    deeper = _count(z, 0, P["z_delta"])
    shallower = _count(z, -P["z_hyst"], P["z_delta"] - P["z_hyst"])
    return ca.fmin(ca.fmax(medium, deeper), shallower)


def event_indicators(z, P):
    """The four depth residuals whose sign changes can change the medium, scaled by ``z_delta``.

    ``[z, z - z_delta, z + z_hyst, z - z_delta + z_hyst] / z_delta``: continuous in the state,
    independent of the medium (so they do not jump at events), of order 1 a few centimetres from
    a boundary.
    """
    zd, zh = P["z_delta"], P["z_hyst"]
    return ca.vertcat(z, z - zd, z + zh, z - zd + zh) / zd
