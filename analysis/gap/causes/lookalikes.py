"""Look-alikes: candidates that explain the same share of the gap as a cause, and what would
tell them apart.

Two physical terms can fit one flight equally well (quadratic damping and a tilt-dependent
damping, when the vehicle always flew fast at the same tilt). The diagnosis then names the
better one but reports the other beside it, with where their predictions part:

* **in the flight**: the joint bin (DOF x zone x tilt x speed) where the two fitted terms'
  changes of the model differ most, in units of the noise floor (more data there decides);
* **at other tilts**: both fitted terms evaluated at the logged states with the tilt set to
  each of :data:`TILTS` (their instantaneous accelerations, not a re-flown flight): the tilt
  at which they differ most, if it separates them better than the flight did;
* a physical hint for the pairs whose difference is known (:data:`HINTS`).
"""

from __future__ import annotations

import math

import numpy as np

from ..evidence.evidence import Evidence
from ..evidence.residuals import DOFS
from .attribution import Attribution

__all__ = ["MARGIN", "TILTS", "HINTS", "lookalikes"]

#: A candidate is a look-alike of a cause if its held-out share is within MARGIN of the cause's.
MARGIN = 0.1
#: Tilts (rad) at which the two fitted terms are compared.
TILTS = tuple(np.linspace(-math.pi / 2, math.pi / 2, 7))
#: What tells known pairs apart (order-free keys).
HINTS = {
    frozenset({"quadratic_damping", "beta_hydrodynamics"}):
        "fly the same speeds at other tilts: a tilt-dependent damping changes with beta, quadratic "
        "damping with the speed squared",
    frozenset({"quadratic_damping", "parameter_error"}):
        "fly at several speeds: quadratic damping grows with the speed squared, a parameter error does not",
    frozenset({"beta_hydrodynamics", "parameter_error"}):
        "hold station at several tilts, then move at one: a tilt-dependent damping needs motion",
    frozenset({"motor_lag", "servo_lag"}):
        "step the motor speeds at a fixed tilt, then the tilt at fixed motor speeds",
    frozenset({"motor_lag", "parameter_error"}):
        "step the motor speeds: a lag shows in the transient, a wrong thrust coefficient in the steady state",
    frozenset({"partial_submersion", "surface_thrust_loss"}):
        "cross the surface with the motors idle (only partial submersion acts) and with them running",
    frozenset({"surface_switching", "surface_thrust_loss"}):
        "cross the surface slowly at several motor speeds: a switching law moves where the thrust "
        "changes, a thrust loss only how much",
    frozenset({"surface_switching", "partial_submersion"}):
        "cross the surface with the motors idle: the hull's buoyancy acts, the propellers' switching does not",
}


def _where_they_differ(ev: Evidence, diff: np.ndarray) -> dict:
    rows = np.flatnonzero(np.any(diff != 0, axis=1))
    if len(rows) == 0:
        return {}
    key = ev.where.bins[rows]
    energy = np.stack([np.bincount(key, weights=diff[rows, d] ** 2, minlength=48) for d in range(6)])
    d, k = np.unravel_index(int(np.argmax(energy)), energy.shape)
    n = max(int(np.sum(key == k)), 1)
    return {"dof": DOFS[d], **ev.where.cell(int(k)), "z_rms": float(math.sqrt(energy[d, k] / n)), "samples": n}


def _within_reach(mask: np.ndarray, reach: int) -> np.ndarray:
    """The indices within ``reach`` of a true element of ``mask``."""
    near = np.convolve(mask.astype(np.int64), np.ones(2 * reach + 1, dtype=np.int64), mode="same") > 0
    return np.flatnonzero(near)


def _at_tilts(ev: Evidence, a: dict, b: dict):
    """RMS difference (floor units) of the two terms with the tilt set to each of TILTS."""
    prep, res = ev.prep, ev.res
    wet = res.usable & (prep.medium[:-1] > 0)
    if not wet.any():
        return [0.0] * len(TILTS)
    # the weak form at the wet intervals reads the increments within the test function's half
    # length of them only: the plant is evaluated there, nowhere else (zero elsewhere is never read)
    rows = _within_reach(wet, len(prep.kernel) // 2 + 1)
    out = []
    for beta in TILTS:
        cmd = prep.cmd.copy()
        cmd[:, 4] = beta
        ia = ev.increments(prep.params.replace(**a), rows=rows, commands=cmd)
        ib = ev.increments(prep.params.replace(**b), rows=rows, commands=cmd)
        diff = np.zeros((prep.n - 1, 6))
        diff[rows] = ia - ib
        d = ev.smooth(diff) / res.floor
        out.append(float(np.sqrt(np.mean(d[wet] ** 2))))
    return out


def lookalikes(ev: Evidence, att: Attribution, margin: float = MARGIN) -> list:
    """Look-alikes of every cause (module docstring): ``[{"name", "of", "held_out_explained",
    "cause_held_out_explained", "differ_most", "tilts", "best_tilt", "advice"}]``."""
    by_name = {r.name: r for r in att.singles}
    out = []
    for cause in att.causes:
        c = by_name.get(cause)
        if c is None:
            continue
        dc = None
        for r in att.singles:
            if r.name == cause or r.name in att.causes:
                continue
            if r.held_out_explained < max(c.held_out_explained - margin, 0.25):
                continue
            if dc is None:
                dc = ev.change(c.params)
            diff = dc - ev.change(r.params)
            flown = float(np.sqrt(np.mean(diff[ev.res.usable] ** 2)))
            tilts = _at_tilts(ev, c.params, r.params)
            i = int(np.argmax(tilts))
            entry = {"name": r.name, "of": cause, "held_out_explained": float(r.held_out_explained),
                     "cause_held_out_explained": float(c.held_out_explained),
                     "differ_most": _where_they_differ(ev, diff), "flown_z_rms": flown,
                     "tilts": [{"beta": float(b), "z_rms": float(z)} for b, z in zip(TILTS, tilts)],
                     "best_tilt": float(TILTS[i]) if tilts[i] > 2 * flown else None}
            advice = HINTS.get(frozenset({cause, r.name}))
            where = entry["differ_most"]
            if where:
                data = (f"their predictions differ most in {where['dof']} in {where['medium']} at beta "
                        f"{where['beta'][0]:+.2f}..{where['beta'][1]:+.2f} rad and {where['speed'][0]:g}-"
                        f"{where['speed'][1]:g} m/s: more flight there tells them apart")
                advice = f"{advice}; {data}" if advice else data
            if entry["best_tilt"] is not None:
                advice += f"; at beta = {entry['best_tilt']:+.2f} rad they differ {tilts[i] / max(flown, 1e-12):.1f} times more"
            entry["advice"] = advice or "no data of this flight tells them apart"
            out.append(entry)
    return out
