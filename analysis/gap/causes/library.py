"""The library of candidate effects: one parameterised term per physical effect.

Each candidate is an effect of :mod:`model.effects` with the parameters of
:data:`model.effects.EFFECT_PARAMS`: the diagnosis evaluates it through the plant itself
(``plant_rhs`` with the candidate's parameter values), so a fitted candidate is switched on in
the CasADi model and in the FMU by the very same parameter names. A candidate's parameters are
of two kinds:

* ``linear``: fitted by (bounded, Gauss-Newton) least squares. Exactly linear in the
  accelerations for the damping coefficients and the thrust losses; the parameter errors are
  iterated.
* ``profiled``: time constants, a torque limit, a hull height and a band width, on which the
  accelerations depend nonlinearly; fitted by a profile over a grid (``search``), the linear
  ones refitted at every grid point.

=======================  ==================================  =================================
candidate                linear                              profiled
=======================  ==================================  =================================
quadratic_damping        X_uu Y_vv Z_ww K_pp M_qq N_rr       -
air_drag                 X_uu_air Y_vv_air Z_ww_air,         -
                         X_u_air Y_v_air Z_w_air
beta_hydrodynamics       c_unit, X_u_s1 X_u_c2 .. N_r_c2     -
motor_lag                -                                   tau_m_air, tau_m_water, Q_max_water
servo_lag                -                                   tau_servo
partial_submersion       -                                   h_sub
surface_thrust_loss      eta_in eta_out                      w_surf
surface_switching        -                                   z_delta z_hyst (the switching
                                                             depths of (15)), or each
                                                             propeller on its own depth:
                                                             w_switch d_switch
command_delay            -                                   delay_s
parameter_error          m I_xxf I_yyf I_zzf z_gf K_0T K_1T  -
=======================  ==================================  =================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from model.effects import EFFECT_PARAMS, EFFECTS
from model.parameters import Parameters

__all__ = ["Candidate", "LIBRARY", "PLAUSIBLE", "SUPPORTS", "support_mask", "candidate", "combine", "Point", "plausible_ranges",
           "implausible"]

#: A profile point: values of the profiled parameters.
Point = tuple  # of (name, value) pairs, hashable


def _nominal(name: str) -> float:
    return float(Parameters()[name])


@dataclass(frozen=True)
class Candidate:
    """A candidate effect (or several fitted together).

    Attributes
    ----------
    name : str
        The effect name (``"a+b"`` for a combination).
    linear : tuple of str
        Parameters fitted by least squares.
    profiled : tuple of str
        Parameters fitted by the profile search.
    bounds : dict
        ``name -> (low, high)`` for the linear parameters.
    ties : tuple of (str, str, float)
        Weak priors ``weight (a - b)^2`` (in units of the noise floor's chi-square) that tie
        two parameters where the data cannot tell them apart.
    search : callable, optional
        ``search(evaluate) -> None``: calls ``evaluate(point)`` (which returns the training
        chi-square) on the points to try, in order, coarse to fine.
    iterations : int
        Gauss-Newton iterations of the linear part (1 where exactly linear).
    effects : tuple of str
        The library effects it is made of.
    fixed : Point
        Profiled values held fixed (for combinations).
    active : callable, optional
        ``values -> names``: the profiled parameters a joint fit refines at these values.
    support : tuple of str
        Where the term can act (:data:`SUPPORTS`): the fits evaluate the plant there only, the
        nominal model's increments standing elsewhere (exactly: the term is zero outside).
    """

    name: str
    linear: tuple = ()
    profiled: tuple = ()
    bounds: dict = field(default_factory=dict)
    ties: tuple = ()
    search: Callable | None = None
    iterations: int = 1
    effects: tuple = ()
    fixed: Point = ()
    start_values: Point = ()
    typical: dict = field(default_factory=dict)
    active: Callable | None = None
    support: tuple = ("all",)

    def refined(self, values: dict) -> tuple:
        """The profiled parameters that matter at ``values`` (all, unless ``active`` says:
        a switching law on the propellers' own depths ignores the CoB's switching depths)."""
        return tuple(self.active(values)) if self.active is not None else self.profiled

    @property
    def n_params(self) -> int:
        """Number of fitted parameters (the complexity of the term)."""
        return len(self.linear) + len(self.profiled)

    def scale(self, name: str) -> float:
        """Typical magnitude of a linear parameter: a change of this size that moves the
        chi-square by less than one is not identified by the data."""
        return float(self.typical.get(name, TYPICAL.get(name, abs(_nominal(name)) or 1.0)))

    def start(self) -> dict:
        """Starting values of the linear parameters: ``start_values`` where given, else the
        nominal (effects off) values."""
        given = dict(self.start_values)
        return {n: float(given.get(n, _nominal(n))) for n in self.linear}


#: Where a term can act (the key of ``Candidate.support``), as a rule on an interval's medium of
#: (15) and its smoothed CoB depth ``z``: ``all``; ``wet`` (medium transition or water: the
#: hull's terms, which scale with ``k``); ``dry`` (medium air: the terms times ``1 - k``);
#: ``surface`` (``|z| < SURFACE_SUPPORT``: every term of the hull's or the propellers' meeting
#: the water, for any plausible value of its parameters: the wetted fraction within
#: ``h_sub / 2 <= 0.2 m``, the switching laws within 0.35 m, the thrust loss's Gaussian below
#: 1e-16 beyond 8 of its widths ``w_surf <= 0.1 m``).
SUPPORTS = ("all", "wet", "dry", "surface")
SURFACE_SUPPORT = 0.9


def support_mask(keys, medium: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Intervals (their first sample's ``medium`` and ``z``) where a term of ``keys`` can act."""
    if "all" in keys:
        return np.ones(len(medium), dtype=bool)
    out = np.zeros(len(medium), dtype=bool)
    for key in keys:
        if key == "wet":
            out |= medium >= 1
        elif key == "dry":
            out |= medium == 0
        elif key == "surface":
            out |= np.abs(z) < SURFACE_SUPPORT
        else:
            raise ValueError(f"unknown support {key!r}; known: {', '.join(SUPPORTS)}")
    return out


#: Typical magnitudes of the linear parameters (physical orders of magnitude, not the truth):
#: drag coefficients rho C_d A / 2 of a 0.1 m^2 body in water and in air, a unit's normal
#: damping, a thrust loss, and a fifth of each nominal value for the parameter errors.
TYPICAL = {
    "X_uu": 5.0, "Y_vv": 5.0, "Z_ww": 5.0, "K_pp": 0.005, "M_qq": 0.005, "N_rr": 0.005,
    "X_uu_air": 0.2, "Y_vv_air": 0.2, "Z_ww_air": 0.2, "X_u_air": 0.3, "Y_v_air": 0.3, "Z_w_air": 0.3,
    "c_unit": 1.0, "eta_in": 0.5, "eta_out": 0.5,
    **{f"{n}_{k}": 0.3 * _nominal(n) for n in ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r") for k in ("s1", "c2")},
    **{n: 0.2 * abs(Parameters()[n]) for n in EFFECT_PARAMS["parameter_error"]},
}


#: Physically plausible ranges of the library's parameters (SI units): ``name -> (low, high,
#: why)``. A fitted value outside, or at an edge (within :data:`EDGE` of it), is flagged: the
#: fit has been pushed where no real vehicle is, and the verdict cannot be ``explained``. A value
#: equal to the parameter's default (the effect off) is never flagged. docs/diagnosis.md lists
#: them; ``Q_max_water``'s low end comes from the log (:func:`plausible_ranges`).
PLAUSIBLE = {
    **{n: (0.0, 50.0, "drag coefficient rho C_d A / 2 of a hull under 0.1 m^2 in water")
       for n in ("X_uu", "Y_vv", "Z_ww")},
    **{n: (0.0, 0.05, "rotational drag of a 0.3-m vehicle in water") for n in ("K_pp", "M_qq", "N_rr")},
    **{n: (0.0, 1.0, "drag coefficient rho C_d A / 2 of a body under 0.5 m^2 in air")
       for n in ("X_uu_air", "Y_vv_air", "Z_ww_air")},
    **{n: (0.0, 2.0, "rotor (induced) drag: at most 3 N per m/s for a 0.7-kg vehicle")
       for n in ("X_u_air", "Y_v_air", "Z_w_air")},
    "c_unit": (0.0, 10.0, "normal damping of a 5-cm propulsion unit in water"),
    # the tilt-dependent part of an axis's damping cannot exceed its Table I value either way
    **{f"{n}_{k}": (-_nominal(n), _nominal(n), f"at most the Table I damping {n} either way")
       for n in ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r") for k in ("s1", "c2")},
    "tau_m_air": (0.005, 0.3, "motor and ESC time constants: 5-300 ms"),
    "tau_m_water": (0.005, 0.3, "motor and ESC time constants: 5-300 ms"),
    "Q_max_water": (0.0, 0.5, "a torque limit that still holds the speeds the log commands at rest"),
    "tau_servo": (0.01, 1.0, "tilt servo time constants: 10 ms - 1 s"),
    "h_sub": (0.02, 0.3, "hull height across which it is partly submerged"),
    "eta_in": (0.0, 1.0, "a share of the thrust"),
    "eta_out": (0.0, 1.0, "a share of the thrust"),
    "w_surf": (0.01, 0.1, "half width of the propellers' surface band: a blade's radius"),
    "z_delta": (0.02, 0.12, "CoB depth of the propeller plane at the surface: z_t +- 7 cm"),
    "z_hyst": (0.0, 0.03, "hysteresis of the switching: at most 3 cm"),
    "w_switch": (0.001, 0.06, "half width of a propeller's blend: at most a blade's radius"),
    "d_switch": (-0.06, 0.06, "hub depth of the half-way point: within a blade's radius"),
    "delay_s": (0.0, 0.2, "ESC, bus and logging dead times: at most 200 ms"),
    **{n: (0.75 * _nominal(n), 1.25 * _nominal(n), "Table I within 25 %")
       for n in EFFECT_PARAMS["parameter_error"]},
}
#: Relative distance (of the range's width) within which a value is at an edge.
EDGE = 0.01


def plausible_ranges(prep) -> dict:
    """:data:`PLAUSIBLE` with the log's own bound: the water torque limit must hold the speeds
    the log commands at rest under water (median over the samples slower than 5 cm/s of the
    largest commanded speed), ``Q_max >= K_1M omega_rest^2``."""
    out = dict(PLAUSIBLE)
    rest = (prep.medium == 2) & (np.linalg.norm(prep.y_smooth[:, 6:9], axis=1) < 0.05)
    if rest.sum() > 20:
        w = float(np.median(np.abs(prep.cmd[rest, :4]).max(axis=1)))
        lo, hi, why = out["Q_max_water"]
        out["Q_max_water"] = (_nominal("K_1M") * w**2, hi, f"{why} ({w:.0f} rad/s)")
    return out


def implausible(params: dict, ranges: dict) -> list[dict]:
    """The fitted values outside their plausible range or at its edge: ``[{"name", "value",
    "range", "why"}]`` (a value at its default, the effect off, is never flagged, nor a
    non-negative coefficient at 0)."""
    out = []
    for name, value in params.items():
        if name not in ranges or value == _nominal(name):
            continue
        lo, hi, why = ranges[name]
        tol = EDGE * (hi - lo)
        low_ok = value >= lo if lo == 0.0 else value > lo + tol  # a coefficient's 0 is "off", not an edge
        if not (low_ok and value < hi - tol):
            out.append({"name": name, "value": float(value), "range": [lo, hi], "why": why})
    return out


def _polish(evaluate, make_point, best: float, factor: float = 1.4, xatol: float = 0.004) -> float:
    """Refine a profiled value by a bounded Brent search on its logarithm around ``best``
    (within ``best / factor .. best * factor``); returns the best value found."""
    from scipy.optimize import minimize_scalar

    if best <= 0:
        return best
    lb = math.log(best)
    res = minimize_scalar(lambda s: evaluate(make_point(math.exp(s))), bounds=(lb - math.log(factor), lb + math.log(factor)),
                          method="bounded", options={"xatol": xatol})
    return float(math.exp(res.x)) if res.fun <= evaluate(make_point(best)) else best


#: The profile grids are log-spaced over the plausible ranges and hold no value of a synthetic
#: truth (:data:`model.effects.TRUTH`; 8 % clear of each, ``tests/unit/test_gap_grids.py``): a
#: search that finds the truth finds it, not the grid.
TAU_GRID = tuple(np.geomspace(0.0099, 0.66, 14))
#: Torque limits expressed as speed limits sqrt(Q/K_1M) (rad/s); 0 = no limit.
LIMIT_GRID = (0.0, *np.geomspace(34.0, 130.0, 6))


def _motor_lag_search(evaluate):
    """Coordinate profile: tau_m_air (air samples), then tau_m_water, the water torque
    limit, and tau_m_water again, each on a grid, then refined around the best."""
    K1M = _nominal("K_1M")

    def pt(ta, tw, lim):
        return (("tau_m_air", float(ta)), ("tau_m_water", float(tw)), ("Q_max_water", float(K1M * lim**2)))

    best = {"ta": 0.0, "tw": 0.0, "lim": 0.0}

    def scan(key, values):
        scores = []
        for v in values:
            trial = dict(best, **{key: v})
            scores.append(evaluate(pt(trial["ta"], trial["tw"], trial["lim"])))
        best[key] = values[int(np.argmin(scores))]

    scan("ta", [0.0, *TAU_GRID])
    scan("tw", [0.0, *TAU_GRID])
    scan("lim", list(LIMIT_GRID))
    scan("tw", [0.0, *TAU_GRID])
    best["ta"] = _polish(evaluate, lambda v: pt(v, best["tw"], best["lim"]), best["ta"])
    best["tw"] = _polish(evaluate, lambda v: pt(best["ta"], v, best["lim"]), best["tw"])
    best["lim"] = _polish(evaluate, lambda v: pt(best["ta"], best["tw"], v), best["lim"], factor=1.2)


def _servo_search(evaluate):
    grid = (0.0,) + TAU_GRID
    scores = [evaluate((("tau_servo", float(v)),)) for v in grid]
    b = grid[int(np.argmin(scores))]
    _polish(evaluate, lambda v: (("tau_servo", float(v)),), b)


H_GRID = tuple(np.geomspace(0.008, 0.374, 14))


def _submersion_search(evaluate):
    grid = (0.0,) + H_GRID
    scores = [evaluate((("h_sub", float(v)),)) for v in grid]
    b = grid[int(np.argmin(scores))]
    _polish(evaluate, lambda v: (("h_sub", float(v)),), b)


W_GRID = tuple(np.geomspace(0.0115, 0.11, 7))


def _surface_search(evaluate):
    scores = [evaluate((("w_surf", float(v)),)) for v in W_GRID]
    _polish(evaluate, lambda v: (("w_surf", float(v)),), W_GRID[int(np.argmin(scores))], factor=1.25)


#: Switching laws tried by surface_switching: the depths of (15) (offsets of z_delta, m, and
#: hysteresis bands z_hyst, m), and each propeller on its own hub depth (blend half widths
#: w_switch and centres d_switch, m).
DELTA_GRID = (-0.03, -0.015, -0.005, 0.0, 0.005, 0.015, 0.03, 0.05)
HYST_GRID = (0.0, 0.01, 0.02)
WSW_GRID = tuple(np.geomspace(0.0015, 0.03, 3))
DSW_GRID = (-0.035, -0.015, 0.0, 0.015, 0.037, 0.055)


def _switching_search(evaluate):
    """Both kinds of law on their grids, then the best one's values polished in turn."""
    zd0, zh0 = _nominal("z_delta"), _nominal("z_hyst")

    def law(zd, zh, w=0.0, d=0.0):
        return (("z_delta", float(zd)), ("z_hyst", float(zh)), ("w_switch", float(w)), ("d_switch", float(d)))

    scores = {}
    for dz in DELTA_GRID:
        for zh in HYST_GRID:
            pt = law(zd0 + dz, zh)
            scores[pt] = evaluate(pt)
    for zh in (zh0, 0.0):  # the propellers on their own depths, the hull with or without the band
        for w in WSW_GRID:
            for d in DSW_GRID:
                pt = law(zd0, zh, w, d)
                scores[pt] = evaluate(pt)
    best = dict(min(scores, key=scores.get))
    if best["w_switch"] > 0:
        zh = best["z_hyst"]
        for _ in range(2):  # the blend's width and centre trade off: twice round
            best["w_switch"] = _polish(evaluate, lambda v: law(zd0, zh, v, best["d_switch"]), best["w_switch"])
            best["d_switch"] = _linear_polish(evaluate, lambda v: law(zd0, zh, best["w_switch"], v),
                                              best["d_switch"], 0.01)
    else:
        _linear_polish(evaluate, lambda v: law(v, best["z_hyst"]), best["z_delta"], 0.005)


def _switching_active(values: dict) -> tuple:
    """The switching law's parameters that act: the propellers' own (``w_switch``,
    ``d_switch``, and the hull's band ``z_hyst``) once ``w_switch > 0``, else the CoB's depths of (15)."""
    return ("w_switch", "d_switch", "z_hyst") if values.get("w_switch", 0.0) > 0 else ("z_delta", "z_hyst")


def _linear_polish(evaluate, make_point, best: float, half: float) -> float:
    """Refine a value that may be negative by a bounded Brent search within ``best +- half``."""
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda v: evaluate(make_point(v)), bounds=(best - half, best + half), method="bounded",
                          options={"xatol": 5e-4})
    return float(res.x) if res.fun <= evaluate(make_point(best)) else best


#: Command delays tried (s), log-spaced from a fraction of a 100-Hz sample to the plausible end.
DELAY_GRID = tuple(np.geomspace(0.00234, 0.17, 12))


def _delay_search(evaluate):
    grid = (0.0,) + DELAY_GRID
    scores = [evaluate((("delay_s", float(v)),)) for v in grid]
    _polish(evaluate, lambda v: (("delay_s", float(v)),), grid[int(np.argmin(scores))])


def _pe_bounds():
    out = {}
    for n in EFFECT_PARAMS["parameter_error"]:
        v = _nominal(n)
        out[n] = (0.6 * v, 1.4 * v) if v > 0 else (1.4 * v, 0.6 * v)
    return out


def _nonneg(names):
    return {n: (0.0, math.inf) for n in names}


LIBRARY: dict[str, Candidate] = {
    "quadratic_damping": Candidate(
        "quadratic_damping", linear=EFFECT_PARAMS["quadratic_damping"],
        bounds=_nonneg(EFFECT_PARAMS["quadratic_damping"]), effects=("quadratic_damping",), support=("wet",)),
    "air_drag": Candidate(
        "air_drag", linear=EFFECT_PARAMS["air_drag"], bounds=_nonneg(EFFECT_PARAMS["air_drag"]),
        effects=("air_drag",), support=("dry",)),
    "beta_hydrodynamics": Candidate(
        "beta_hydrodynamics", linear=EFFECT_PARAMS["beta_hydrodynamics"], bounds=_nonneg(("c_unit",)),
        effects=("beta_hydrodynamics",), support=("wet",)),
    "motor_lag": Candidate(
        "motor_lag", profiled=("tau_m_air", "tau_m_water", "Q_max_water"), search=_motor_lag_search,
        effects=("motor_lag",)),
    "servo_lag": Candidate("servo_lag", profiled=("tau_servo",), search=_servo_search, effects=("servo_lag",)),
    "partial_submersion": Candidate(
        "partial_submersion", profiled=("h_sub",), search=_submersion_search, effects=("partial_submersion",),
        support=("surface",)),
    "surface_thrust_loss": Candidate(
        "surface_thrust_loss", linear=("eta_in", "eta_out"), profiled=("w_surf",),
        bounds={"eta_in": (0.0, 1.0), "eta_out": (0.0, 1.0)}, ties=(("eta_in", "eta_out", 50.0),),
        search=_surface_search, effects=("surface_thrust_loss",), support=("surface",)),
    "surface_switching": Candidate(
        "surface_switching", profiled=EFFECT_PARAMS["surface_switching"], search=_switching_search,
        effects=("surface_switching",), active=_switching_active, support=("surface",)),
    "command_delay": Candidate(
        "command_delay", profiled=("delay_s",), search=_delay_search, effects=("command_delay",)),
    "parameter_error": Candidate(
        "parameter_error", linear=EFFECT_PARAMS["parameter_error"], bounds=_pe_bounds(), iterations=4,
        effects=("parameter_error",)),
}
assert tuple(LIBRARY) == EFFECTS


def candidate(name: str) -> Candidate:
    """The library candidate of an effect name."""
    return LIBRARY[name]


def _tracked(evaluate):
    """``evaluate`` wrapped to remember its best point."""
    best = {"value": math.inf, "point": ()}

    def ev(point):
        v = evaluate(point)
        if v < best["value"]:
            best["value"], best["point"] = v, point
        return v

    return ev, best


#: Local refinement range of a profiled value in a joint fit (factor either way).
REFINE_FACTOR = {"Q_max_water": 2.5}


def _polish_all(evaluate, names, start: dict) -> dict:
    """Polish each profiled value in turn around ``start`` (the others held); returns the best."""
    cur = dict(start)
    for name in names:
        if cur.get(name, 0.0) > 0:
            cur[name] = _polish(evaluate, lambda v, n=name: tuple({**cur, n: float(v)}.items()), cur[name],
                                factor=REFINE_FACTOR.get(name, 1.6))
    return cur


def combine(base: Candidate, base_point: Point, base_linear: dict, other: Candidate) -> Candidate:
    """``base`` fitted jointly with ``other``.

    The linear parameters of both are refitted together at every profile point. The profile
    search runs ``other``'s search with ``base``'s profiled values at ``base_point``, then
    polishes ``base``'s profiled values with ``other``'s best held, then ``other``'s: a term
    fitted alone may have absorbed part of the other effect (a torque limit mimicking quadratic
    damping), and is freed to move back. ``other``'s fixed values (a switching law chosen on the
    crossings) stay fixed.
    """
    linear = tuple(dict.fromkeys(base.linear + other.linear))
    bounds = {**base.bounds, **other.bounds}
    bp = dict(base.fixed + tuple(base_point))

    def search(evaluate):
        ev1, best1 = _tracked(lambda p: evaluate(tuple(bp.items()) + tuple(p)))
        if other.search is not None:
            other.search(ev1)
        else:
            ev1(())
        op = dict(best1["point"])
        ev2, _ = _tracked(lambda p: evaluate(tuple(p) + tuple(op.items())))
        new_bp = _polish_all(ev2, base.refined(bp), bp) if base.profiled else bp
        if base.profiled:
            ev2(tuple(new_bp.items()))
        ev3, _ = _tracked(lambda p: evaluate(tuple(new_bp.items()) + tuple(p)))
        if other.profiled:
            _polish_all(ev3, other.refined(op), op)
        ev3(tuple(op.items()))

    return Candidate(
        f"{base.name}+{other.name}", linear=linear, profiled=tuple(bp) + other.profiled, bounds=bounds,
        fixed=other.fixed,
        ties=base.ties + other.ties, search=search, iterations=max(base.iterations, other.iterations),
        effects=base.effects + other.effects, start_values=tuple(base_linear.items()),
        typical={**base.typical, **other.typical},
        active=lambda values: tuple(dict.fromkeys(base.refined(values) + other.refined(values))),
        support=("all",) if "all" in base.support + other.support else tuple(dict.fromkeys(base.support + other.support)),
    )
