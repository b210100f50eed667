"""What the gap no cause explains depends on: a dictionary of physical dependences.

(The ``remainder`` of the JSON; :mod:`.remainder` finds a periodic one.)

Where no library cause explains the gap, or the causes leave a remainder, the remainder (the
weak-form residual the causes leave, in units of its noise floor) is fitted against each entry
of a dictionary of physical dependences, each a small linear model of the missing acceleration
(:data:`DICTIONARY`):

==============================  =============================================================
dependence                      forms (per DOF unless said)
==============================  =============================================================
height above the surface        ``1/h``, ``1/h^2`` of the propeller plane's height in air
                                (within 0.5 m): a ground effect, spray, suction
depth                           ``z`` under water: a depth-dependent buoyancy or density
body-frame velocity             linear ``nu``, quadratic ``|nu| nu``, per medium
world-frame velocity            linear ``R^T v_earth`` components, per medium: a current
                                couples to the motion over ground
constant world-frame force      one vector in earth axes, per medium: a current at rest, a
                                tether, a buoyancy error
constant body-frame force       one vector per DOF in body axes, per medium
commanded thrust                ``sum omega|omega|`` and its rate, per medium
tilt                            ``sin beta, cos beta, sin 2 beta, cos 2 beta``, per medium
time                            a constant, ``t / T`` and ``(t / T)^2``: a drift over the
                                flight
==============================  =============================================================

Each entry is fitted like a candidate (:mod:`analysis.gap.fitting`): weighted least squares on
the training segments of each fold, scored on its held-out segments; ``share`` is the held-out
excess chi-square removed, as a share of the nominal model's held-out excess (the denominator of
every candidate's share), and its ``dof`` and ``medium`` are where it removes most. These are not
causes: they say what the gap depends on, in the form that fits (``remainder`` in the JSON).

The dictionary also works the other way (:func:`dictionary_beats`): a library cause is not named
where a dictionary dependence explains clearly more of the same held-out bins than the cause
does (the cause is then a look-alike of a dependence outside the library: a constant thrust
error fitted to a thrust that grows near the water).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..plant.frames import attitude_maps

__all__ = ["Dependence", "DICTIONARY", "RemainderFit", "fit_remainder", "dictionary_beats", "frame_of"]

#: The DOF names (u v w p q r) and the media of the map.
_DOFS = ("u", "v", "w", "p", "q", "r")
_ZONES = ("air", "transition", "water")
#: Within this height (m) above the water the height dependences act.
HEIGHT_RANGE = 0.5
#: Least height (m) of the propeller plane counted (the hull's own).
HEIGHT_MIN = 0.03


@dataclass(frozen=True)
class Dependence:
    """One entry of the dictionary.

    Attributes
    ----------
    dependence : str
        What the remainder depends on, in words (the JSON's ``dependence``).
    form : str
        The fitted form (the JSON's ``form``).
    design : callable
        ``design(frame) -> ndarray (N, 6, k)``: the contribution of each of the ``k``
        coefficients to each DOF's acceleration at every interval (zero where it does not act).
    outside : bool
        No library effect has this dependence (a library effect has the velocity squared, the
        linear air drag, the thrust, the tilt): only these keep a library cause from being
        named (:func:`dictionary_beats`).
    """

    dependence: str
    form: str
    design: Callable
    outside: bool = True


def _per_dof(phi: np.ndarray, dofs=(0, 1, 2, 3, 4, 5)) -> np.ndarray:
    """(N, 6, len(dofs) * m): basis ``phi`` (N, m) acting on each DOF of ``dofs`` on its own."""
    n, m = phi.shape
    out = np.zeros((n, 6, len(dofs) * m))
    for i, j in enumerate(dofs):
        out[:, j, i * m:(i + 1) * m] = phi
    return out


def _zone(frame, zones) -> np.ndarray:
    return np.isin(frame["zone"], zones).astype(float)


def _height(frame) -> tuple[np.ndarray, np.ndarray]:
    """Height (m) of the propeller plane above the water, and where it counts (in air, within
    :data:`HEIGHT_RANGE`)."""
    h = -(frame["z"] - frame["z_t"])
    near = (h > 0) & (h < HEIGHT_RANGE) & (frame["zone"] < 2)
    return np.maximum(h, HEIGHT_MIN), near.astype(float)


def _height_design(power):
    def design(frame):
        h, near = _height(frame)
        return _per_dof((near * (HEIGHT_MIN / h) ** power)[:, None])
    return design


def _depth_design(frame):
    wet = (frame["zone"] == 2).astype(float)
    return _per_dof((wet * frame["z"])[:, None])


def _velocity_design(kind, zone):
    def design(frame):
        nu = frame["nu"]
        phi = nu if kind == "linear" else np.abs(nu) * nu
        w = _zone(frame, zone)[:, None]
        out = np.zeros((len(nu), 6, 6))
        for j in range(6):
            out[:, j, j] = w[:, 0] * phi[:, j]
        return out
    return design


def _earth_velocity_design(zone):
    def design(frame):
        R = frame["R"]  # (N, 3, 3) body to earth
        v_e = np.einsum("nij,nj->ni", R, frame["nu"][:, :3])
        w = _zone(frame, zone)
        out = np.zeros((len(w), 6, 3))
        # a drag on the velocity relative to a moving medium: linear in each earth component,
        # acting along the body axes as R^T e_k
        for k in range(3):
            out[:, :3, k] = w[:, None] * R[:, k, :] * v_e[:, k:k + 1]
        return out
    return design


def _earth_force_design(zone):
    def design(frame):
        R = frame["R"]
        w = _zone(frame, zone)
        out = np.zeros((len(w), 6, 3))
        for k in range(3):
            out[:, :3, k] = w[:, None] * R[:, k, :]  # R^T e_k: an earth-fixed direction in body axes
        return out
    return design


def _body_force_design(zone):
    def design(frame):
        w = _zone(frame, zone)
        out = np.zeros((len(w), 6, 6))
        for j in range(6):
            out[:, j, j] = w
        return out
    return design


def _thrust_design(zone):
    def design(frame):
        w = _zone(frame, zone)
        T = frame["thrust"]
        scale = max(float(np.abs(T).max()), 1e-12)
        rate = np.gradient(T, frame["t"]) / scale
        return _per_dof(np.column_stack([w * T / scale, w * rate * 0.1]))
    return design


def _tilt_design(zone):
    def design(frame):
        w = _zone(frame, zone)[:, None]
        b = frame["beta"]
        return _per_dof(w * np.column_stack([np.sin(b), np.cos(b), np.sin(2 * b), np.cos(2 * b)]))
    return design


def _time_design(frame):
    t = frame["t"]
    s = (t - t[0]) / max(t[-1] - t[0], 1e-9)
    return _per_dof(np.column_stack([np.ones_like(s), s - 0.5, (s - 0.5) ** 2 - 1.0 / 12.0]))


_WET, _DRY = (1, 2), (0,)

#: The dictionary (module docstring), in the order it is reported on ties.
DICTIONARY: tuple[Dependence, ...] = (
    Dependence("height above the surface", "1/h", _height_design(1)),
    Dependence("height above the surface", "1/h^2", _height_design(2)),
    Dependence("depth", "z", _depth_design),
    Dependence("body-frame velocity", "linear, in water", _velocity_design("linear", _WET)),
    Dependence("body-frame velocity", "linear, in air", _velocity_design("linear", _DRY), outside=False),
    Dependence("body-frame velocity squared", "|nu| nu, in water", _velocity_design("quadratic", _WET), outside=False),
    Dependence("body-frame velocity squared", "|nu| nu, in air", _velocity_design("quadratic", _DRY), outside=False),
    Dependence("world-frame velocity", "linear, in water", _earth_velocity_design(_WET)),
    Dependence("world-frame velocity", "linear, in air", _earth_velocity_design(_DRY)),
    Dependence("constant world-frame force", "in water", _earth_force_design(_WET)),
    Dependence("constant world-frame force", "in air", _earth_force_design(_DRY)),
    Dependence("constant body-frame force", "in water", _body_force_design(_WET)),
    Dependence("constant body-frame force", "in air", _body_force_design(_DRY)),
    Dependence("commanded thrust", "sum omega|omega| and its rate, in water", _thrust_design(_WET), outside=False),
    Dependence("commanded thrust", "sum omega|omega| and its rate, in air", _thrust_design(_DRY), outside=False),
    Dependence("tilt", "sin beta, cos beta, sin 2 beta, cos 2 beta, in water", _tilt_design(_WET), outside=False),
    Dependence("time", "a constant, t and t^2 over the flight", _time_design),
)


@dataclass
class RemainderFit:
    """One dependence fitted to the remainder.

    Attributes
    ----------
    entry : Dependence
    share : float
        Held-out excess removed, as a share of the nominal model's held-out excess.
    gain_cell : ndarray (6, 3)
        Held-out chi-square removed by DOF and zone.
    theta : ndarray
        The all-training fit's coefficients (accelerations, SI units).
    """

    entry: Dependence
    share: float
    gain_cell: np.ndarray
    theta: np.ndarray
    extra: dict = field(default_factory=dict)

    @property
    def dof(self) -> str:
        return _DOFS[int(np.unravel_index(np.argmax(self.gain_cell), self.gain_cell.shape)[0])]

    @property
    def medium(self) -> str:
        return _ZONES[int(np.unravel_index(np.argmax(self.gain_cell), self.gain_cell.shape)[1])]

    def to_json(self) -> dict:
        return {"dependence": self.entry.dependence, "form": self.describe(), "dof": self.dof,
                "medium": self.medium, "share": float(self.share)}

    def describe(self) -> str:
        """The fitted form in words (with the fitted vector for the force entries)."""
        dep = self.entry.dependence
        if dep == "constant world-frame force":
            m = self.extra.get("mass", 1.0)
            f = m * self.theta[:3]
            return f"({f[0]:.2g}, {f[1]:.2g}, {f[2]:.2g}) N north-east-down, {self.entry.form}"
        if dep == "height above the surface":
            return f"{self.dof} acceleration ~ {self.entry.form} within {HEIGHT_RANGE:.1f} m above the water"
        return self.entry.form


def frame_of(ctx) -> dict:
    """The signals the designs read, at the evaluated intervals of a fit context."""
    prep = ctx.prep
    k = ctx.rows
    y = prep.y_smooth[k]
    R, _ = attitude_maps(y[:, 3:6])
    cmd = prep.cmd[k]
    return {"t": prep.t[k], "z": y[:, 2], "zone": prep.zone[k], "nu": y[:, 6:12], "R": R,
            "beta": cmd[:, 4], "thrust": np.sum(cmd[:, :4] * np.abs(cmd[:, :4]), axis=1),
            "z_t": float(prep.params["z_t"])}


def _normal(ctx, SX: np.ndarray, rho: list, segments) -> tuple:
    """The normal equations ``(A, b)`` of ``rho ~ SX theta / floor`` summed over ``segments``."""
    p = SX.shape[2]
    A, b = np.zeros((p, p)), np.zeros(p)
    for s in segments:
        idx = ctx.idx[s]
        if len(idx) == 0:
            continue
        D = SX[idx] * ctx.invf[s][:, :, None]
        A += np.einsum("kdi,kdj->ij", D, D)
        b += np.einsum("kdi,kd->i", D, rho[s])
    return A, b


def _solve(A, b) -> np.ndarray:
    p = A.shape[0]
    scale = 1.0 / np.sqrt(np.maximum(np.diag(A), 1e-300))
    As = A * scale[:, None] * scale[None, :] + 1e-9 * np.eye(p)
    return np.linalg.solve(As, b * scale) * scale


def fit_remainder(ctx, rho=None, top: int = 3, mass: dict | None = None, outside_only: bool = False,
                  frame: dict | None = None) -> list[RemainderFit]:
    """Fit every dependence of :data:`DICTIONARY` to a remainder on each fold's training
    segments, score it on the fold's held-out segments, and return the fits, largest held-out
    share first (``top`` of them, one per dependence, those removing anything).

    Parameters
    ----------
    ctx : FitContext
    rho : list of ndarray, or callable, optional
        Per-segment residuals in floor units (default the nominal ones), or ``fold -> list``:
        the residuals a model fitted without that fold leaves (the fold's training and held-out
        segments both), so that nothing fitted has seen the segments scored; ``None`` (the
        fold) for the all-training fit.
    top : int
    mass : dict, optional
        ``zone -> kg``: the mass that turns a fitted acceleration into a force (default 1).
    outside_only : bool
        Only the dependences no library effect has (``Dependence.outside``).
    frame : dict, optional
        The signals of the evaluated intervals (:func:`frame_of`), if already made.
    """
    by_fold = rho if callable(rho) else (lambda f, r=(ctx.rho0 if rho is None else rho): r)
    seg = ctx.seg
    frame = frame_of(ctx) if frame is None else frame
    excess = float(sum(ctx.excess[seg.of_fold(f)].sum() for f in range(seg.n_folds)))
    zone_of = [ctx.prep.zone[ctx.rows[ctx.idx[s]]] for s in range(len(seg))]
    folds = {f: by_fold(f) for f in [*range(seg.n_folds), None]}
    out = []
    for entry in DICTIONARY:
        if outside_only and not entry.outside:
            continue
        X = entry.design(frame)
        if not np.any(X):
            continue
        SX = ctx.smooth(X * ctx.h[:, None, None])  # the weak-form average of the design
        gain_cell = np.zeros((6, 3))
        total = 0.0
        for f in range(seg.n_folds):
            held, train = seg.of_fold(f), seg.training(f)
            if len(held) == 0 or len(train) == 0:
                continue
            rho_f = folds[f]
            A, b = _normal(ctx, SX, rho_f, train)
            theta = _solve(A, b)
            for s in held:
                idx = ctx.idx[s]
                if len(idx) == 0:
                    continue
                d = (SX[idx] @ theta) * ctx.invf[s]
                g = rho_f[s] ** 2 - (rho_f[s] - d) ** 2
                total += float(g.sum())
                for zn in range(3):
                    m = zone_of[s] == zn
                    if m.any():
                        gain_cell[:, zn] += g[m].sum(axis=0)
        share = total / excess if excess > 0 else 0.0
        if share <= 0:
            continue
        theta = _solve(*_normal(ctx, SX, folds[None], seg.training()))
        fit = RemainderFit(entry, share, gain_cell, theta)
        if mass is not None:
            fit.extra["mass"] = float(mass.get(int(np.unravel_index(np.argmax(gain_cell), gain_cell.shape)[1]), 1.0))
        out.append(fit)
    out.sort(key=lambda r: -r.share)
    # one entry per dependence (its best form)
    seen, kept = set(), []
    for r in out:
        if r.entry.dependence not in seen:
            seen.add(r.entry.dependence)
            kept.append(r)
    return kept[:top]


def dictionary_beats(cause_share: float, fits: list[RemainderFit], margin: float) -> RemainderFit | None:
    """The fit of a dependence outside the library that explains clearly more (``margin`` more
    held-out share) of the same remainder than a cause's ``cause_share``, or None."""
    best = max((r for r in fits if r.entry.outside), key=lambda r: r.share, default=None)
    if best is not None and best.share >= cause_share + margin:
        return best
    return None
