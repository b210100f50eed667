"""Model parameters: Table I of the paper, the values that follow from it, and overrides.

One declarative table, :data:`TABLE`, holds every parameter the equations use: its ASCII
symbol (the FMU variable name), value, unit, description, where the value comes from, the
physical domain it must lie in and its FMI value reference. Everything else (the symbolic
parameter vector of the CasADi Functions, the FMU's ``modelDescription.xml``, the docs) is
generated from it.

Values that Table I lacks are derived or assumed, and say so in their ``source``:

* ``g``: standard gravity. With it, ``B = rho g (4 V_p + V_f)`` implies rho = 1019.8 kg/m^3
  (see :func:`water_density` and ``docs/errata.md``).
* ``z_delta``: the depth of the centre of buoyancy at which the propeller plane, ``z_t`` above
  it, reaches the surface for a level vehicle: ``z_delta = z_t``. If ``z_t`` is overridden and
  ``z_delta`` is not, ``z_delta`` follows ``z_t``.
* ``z_hyst``: the hysteresis band of the medium switching (not in the paper), 1 cm.

The rows whose ``source`` starts with ``effect:`` parametrise the unmodelled effects of
:mod:`model.effects` (the truth plant, the diagnosis, the FMU's optional terms); their
defaults switch the effects off, so the nominal model is the paper's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Iterable, Mapping

__all__ = [
    "Param",
    "TABLE",
    "NAMES",
    "LIMITS",
    "check_beta",
    "ParameterError",
    "Parameters",
    "defaults",
    "water_density",
    "param",
    "effect_of",
    "by_source",
    "PAPER_NAMES",
    "EFFECT_NAMES",
]


class ParameterError(ValueError):
    """A parameter name is unknown or its value is not physical."""


@dataclass(frozen=True)
class Param:
    """One row of the parameter table.

    Attributes
    ----------
    name : str
        ASCII symbol, also the FMU variable name.
    value : float
        Default value, SI units.
    unit : str
        SI unit (FMI unit string).
    description : str
        One line, what it is.
    source : str
        ``"Table I"``, ``"derived: ..."`` or ``"assumed: ..."``.
    domain : str
        ``"positive"``, ``"nonnegative"``, ``"negative"``, ``"nonpositive"`` or ``"any"``.
    vr : int
        FMI value reference, given explicitly.
    latex : str
        The paper's symbol, for the docs.
    """

    name: str
    value: float
    unit: str
    description: str
    source: str
    domain: str
    vr: int
    latex: str = ""


_T = "Table I"
_E = "effect: "

# fmt: off
TABLE: tuple[Param, ...] = (
    # rigid body -------------------------------------------------------------------------
    Param("m",      0.7,       "kg",  "vehicle mass", _T, "positive", 1, "m"),
    Param("m_p",    0.019,     "kg",  "mass of one propulsion unit (motor and propeller)", _T, "positive", 2, "m_p"),
    Param("l",      0.125,     "m",   "half wheelbase: horizontal distance from the vertical axis to a unit's tilt axis", _T, "positive", 3, "l"),
    Param("d_0",    0.082,     "m",   "height of the units' tilt axes above the base plane O_base", _T, "nonnegative", 4, "d_0"),
    Param("z_bf",   0.0675,    "m",   "height of the fuselage's centroid above O_base", _T, "nonnegative", 5, "z_{bf}"),
    Param("z_bp",   0.0232,    "m",   "offset of a unit's centroid from its tilt axis, along its thrust axis", _T, "any", 6, "z_{bp}"),
    Param("z_gf",   0.0550,    "m",   "height of the fuselage's CoG above O_base", _T, "nonnegative", 7, "z_{gf}"),
    Param("z_gp",   0.0264,    "m",   "offset of a unit's CoG from its tilt axis, along its thrust axis", _T, "any", 8, "z_{gp}"),
    Param("z_t",    0.0525,    "m",   "height of the propeller (force) plane above the CoB", _T, "nonnegative", 9, "z_t"),
    Param("B",      7.03,      "N",   "buoyancy of the fully submerged vehicle", _T, "positive", 10, "B"),
    Param("V_p",    9.493e-6,  "m3",  "displaced volume of one propulsion unit", _T, "positive", 11, "V_p"),
    Param("V_f",    6.650e-4,  "m3",  "displaced volume of the fuselage", _T, "positive", 12, "V_f"),
    Param("I_xxf",  0.122,     "kg.m2", "fuselage moment of inertia about its CoG, x", _T, "positive", 13, "I_{xxf}"),
    Param("I_yyf",  0.104,     "kg.m2", "fuselage moment of inertia about its CoG, y", _T, "positive", 14, "I_{yyf}"),
    Param("I_zzf",  0.072,     "kg.m2", "fuselage moment of inertia about its CoG, z", _T, "positive", 15, "I_{zzf}"),
    Param("I_xxp",  2.15e-4,   "kg.m2", "propulsion unit inertia about its CoG in the p-frame, transverse (x_p, tilt axis)", _T, "positive", 16, "{}^pI_{xxp}"),
    Param("I_yyp",  2.15e-4,   "kg.m2", "propulsion unit inertia about its CoG in the p-frame, transverse (y_p)", _T, "positive", 17, "{}^pI_{yyp}"),
    Param("I_zzp",  2.68e-4,   "kg.m2", "propulsion unit inertia about its CoG in the p-frame, about the thrust axis (z_p)", _T, "positive", 18, "{}^pI_{zzp}"),
    # propulsion -------------------------------------------------------------------------
    Param("K_0T",   1.0989e-6, "N.s2",  "thrust coefficient in air: f = K_0T omega|omega|", _T, "positive", 19, "K_{0T}"),
    Param("K_0M",   1.5789e-9, "N.m.s2", "reaction torque coefficient in air", _T, "nonnegative", 20, "K_{0M}"),
    Param("K_1T",   0.7041e-3, "N.s2",  "thrust coefficient in water", _T, "positive", 21, "K_{1T}"),
    Param("K_1M",   0.9160e-5, "N.m.s2", "reaction torque coefficient in water", _T, "nonnegative", 22, "K_{1M}"),
    # linear damping (36): positive magnitudes, the damping force is -D nu ----------------
    Param("X_u",    7.3339,    "kg/s",  "linear damping, surge", _T, "nonnegative", 23, "X_u"),
    Param("Y_v",    9.7790,    "kg/s",  "linear damping, sway", _T, "nonnegative", 24, "Y_v"),
    Param("Z_w",    10.2610,   "kg/s",  "linear damping, heave", _T, "nonnegative", 25, "Z_w"),
    Param("K_p",    0.0037,    "kg.m2/s", "linear damping, roll", _T, "nonnegative", 26, "K_p"),
    Param("M_q",    0.0040,    "kg.m2/s", "linear damping, pitch", _T, "nonnegative", 27, "M_q"),
    Param("N_r",    0.0127,    "kg.m2/s", "linear damping, yaw", _T, "nonnegative", 28, "N_r"),
    # added mass (33): hydrodynamic derivatives in Fossen's sign convention (negative) ---
    Param("X_udot", -0.5495,   "kg",    "added mass derivative, surge", _T, "nonpositive", 29, r"X_{\dot u}"),
    Param("X_qdot", 3.76e-3,   "kg.m",  "added mass derivative, surge-pitch coupling", _T, "any", 30, r"X_{\dot q}"),
    Param("Y_pdot", -4.53e-3,  "kg.m",  "added mass derivative, sway-roll coupling", _T, "any", 31, r"Y_{\dot p}"),
    Param("Y_vdot", -0.6190,   "kg",    "added mass derivative, sway", _T, "nonpositive", 32, r"Y_{\dot v}"),
    Param("Z_wdot", -0.4608,   "kg",    "added mass derivative, heave", _T, "nonpositive", 33, r"Z_{\dot w}"),
    Param("K_pdot", -0.0043,   "kg.m2", "added mass derivative, roll", _T, "nonpositive", 34, r"K_{\dot p}"),
    Param("M_qdot", -0.0035,   "kg.m2", "added mass derivative, pitch", _T, "nonpositive", 35, r"M_{\dot q}"),
    Param("N_rdot", -0.0008,   "kg.m2", "added mass derivative, yaw", _T, "nonpositive", 36, r"N_{\dot r}"),
    # environment and switching ----------------------------------------------------------
    Param("g",      9.80665,   "m/s2",  "gravitational acceleration", "assumed: standard gravity", "nonnegative", 37, "g"),
    Param("z_delta", 0.0525,   "m",     "CoB depth at which the propeller plane reaches the surface (15b)", "derived: z_t (level vehicle)", "positive", 38, r"z_\Delta"),
    Param("z_hyst", 0.01,      "m",     "hysteresis band of the medium switching: a medium is left only z_hyst beyond its boundary", "assumed: 1 cm", "nonnegative", 39, r"z_{hyst}"),
    # unmodelled effects (model/effects.py): not in the paper; the defaults switch them off ---
    Param("X_uu",   0.0,       "kg/m",  "quadratic damping in water, surge: -X_uu |u| u", _E + "quadratic_damping", "nonnegative", 40, "X_{u|u|}"),
    Param("Y_vv",   0.0,       "kg/m",  "quadratic damping in water, sway", _E + "quadratic_damping", "nonnegative", 41, "Y_{v|v|}"),
    Param("Z_ww",   0.0,       "kg/m",  "quadratic damping in water, heave", _E + "quadratic_damping", "nonnegative", 42, "Z_{w|w|}"),
    Param("K_pp",   0.0,       "kg.m2", "quadratic damping in water, roll", _E + "quadratic_damping", "nonnegative", 43, "K_{p|p|}"),
    Param("M_qq",   0.0,       "kg.m2", "quadratic damping in water, pitch", _E + "quadratic_damping", "nonnegative", 44, "M_{q|q|}"),
    Param("N_rr",   0.0,       "kg.m2", "quadratic damping in water, yaw", _E + "quadratic_damping", "nonnegative", 45, "N_{r|r|}"),
    Param("X_uu_air", 0.0,     "kg/m",  "aerodynamic drag in air, surge: -X_uu_air |u| u", _E + "air_drag", "nonnegative", 46, "X^{air}_{u|u|}"),
    Param("Y_vv_air", 0.0,     "kg/m",  "aerodynamic drag in air, sway", _E + "air_drag", "nonnegative", 47, "Y^{air}_{v|v|}"),
    Param("Z_ww_air", 0.0,     "kg/m",  "aerodynamic drag in air, heave", _E + "air_drag", "nonnegative", 48, "Z^{air}_{w|w|}"),
    Param("X_u_air", 0.0,      "kg/s",  "linear drag in air, surge (the rotors' induced drag, proportional to their thrust): -X_u_air u", _E + "air_drag", "nonnegative", 72, "X^{air}_u"),
    Param("Y_v_air", 0.0,      "kg/s",  "linear drag in air, sway", _E + "air_drag", "nonnegative", 73, "Y^{air}_v"),
    Param("Z_w_air", 0.0,      "kg/s",  "linear drag in air, heave", _E + "air_drag", "nonnegative", 74, "Z^{air}_w"),
    Param("c_unit", 0.0,       "kg/s",  "normal damping of each tilted unit in water: f_i = -c_unit (t_i . v_i) t_i at the unit", _E + "beta_hydrodynamics", "nonnegative", 49, "c_{unit}"),
    Param("X_u_s1", 0.0,   "kg/s", "tilt-dependent linear damping in water, surge: -(X_u_s1 sin(beta) + X_u_c2 cos(2 beta)) nu", _E + "beta_hydrodynamics", "any", 60, r"X_u^{s1}"),
    Param("X_u_c2", 0.0,   "kg/s", "tilt-dependent linear damping in water, surge: the cos(2 beta) coefficient", _E + "beta_hydrodynamics", "any", 61, r"X_u^{c2}"),
    Param("Y_v_s1", 0.0,   "kg/s", "tilt-dependent linear damping in water, sway: -(Y_v_s1 sin(beta) + Y_v_c2 cos(2 beta)) nu", _E + "beta_hydrodynamics", "any", 62, r"Y_v^{s1}"),
    Param("Y_v_c2", 0.0,   "kg/s", "tilt-dependent linear damping in water, sway: the cos(2 beta) coefficient", _E + "beta_hydrodynamics", "any", 63, r"Y_v^{c2}"),
    Param("Z_w_s1", 0.0,   "kg/s", "tilt-dependent linear damping in water, heave: -(Z_w_s1 sin(beta) + Z_w_c2 cos(2 beta)) nu", _E + "beta_hydrodynamics", "any", 64, r"Z_w^{s1}"),
    Param("Z_w_c2", 0.0,   "kg/s", "tilt-dependent linear damping in water, heave: the cos(2 beta) coefficient", _E + "beta_hydrodynamics", "any", 65, r"Z_w^{c2}"),
    Param("K_p_s1", 0.0,   "kg.m2/s", "tilt-dependent linear damping in water, roll: -(K_p_s1 sin(beta) + K_p_c2 cos(2 beta)) nu", _E + "beta_hydrodynamics", "any", 66, r"K_p^{s1}"),
    Param("K_p_c2", 0.0,   "kg.m2/s", "tilt-dependent linear damping in water, roll: the cos(2 beta) coefficient", _E + "beta_hydrodynamics", "any", 67, r"K_p^{c2}"),
    Param("M_q_s1", 0.0,   "kg.m2/s", "tilt-dependent linear damping in water, pitch: -(M_q_s1 sin(beta) + M_q_c2 cos(2 beta)) nu", _E + "beta_hydrodynamics", "any", 68, r"M_q^{s1}"),
    Param("M_q_c2", 0.0,   "kg.m2/s", "tilt-dependent linear damping in water, pitch: the cos(2 beta) coefficient", _E + "beta_hydrodynamics", "any", 69, r"M_q^{c2}"),
    Param("N_r_s1", 0.0,   "kg.m2/s", "tilt-dependent linear damping in water, yaw: -(N_r_s1 sin(beta) + N_r_c2 cos(2 beta)) nu", _E + "beta_hydrodynamics", "any", 70, r"N_r^{s1}"),
    Param("N_r_c2", 0.0,   "kg.m2/s", "tilt-dependent linear damping in water, yaw: the cos(2 beta) coefficient", _E + "beta_hydrodynamics", "any", 71, r"N_r^{c2}"),
    Param("tau_m_air", 0.0,    "s",     "motor and ESC time constant in air (0: no lag)", _E + "motor_lag", "nonnegative", 50, r"\tau_{m,0}"),
    Param("tau_m_water", 0.0,  "s",     "motor and ESC time constant in water (0: no lag)", _E + "motor_lag", "nonnegative", 51, r"\tau_{m,1}"),
    Param("Q_max_water", 0.0,  "N.m",   "motor torque limit in water, |omega| <= sqrt(Q_max/K_1M) (0: no limit)", _E + "motor_lag", "nonnegative", 52, "Q_{max}"),
    Param("tau_servo", 0.0,    "s",     "tilt servo time constant (0: no lag)", _E + "servo_lag", "nonnegative", 53, r"\tau_\beta"),
    Param("h_sub",  0.0,       "m",     "hull height across which buoyancy, added mass and damping grow with the wetted fraction (0: step at z = 0)", _E + "partial_submersion", "nonnegative", 54, "h_{sub}"),
    Param("eta_in", 0.0,       "1",     "thrust loss of the propellers at the surface while entering (descending)", _E + "surface_thrust_loss", "nonnegative", 55, r"\eta_{in}"),
    Param("eta_out", 0.0,      "1",     "thrust loss of the propellers at the surface while leaving (ascending)", _E + "surface_thrust_loss", "nonnegative", 56, r"\eta_{out}"),
    Param("w_surf", 0.03,      "m",     "half width of the surface band of the thrust loss", _E + "surface_thrust_loss", "positive", 57, "w_{surf}"),
    Param("w_switch", 0.0,     "m",     "half width of the blend of each propeller's thrust and torque coefficients from air to water as its own hub depth crosses d_switch (0: the propellers switch with the medium of (15))", _E + "surface_switching", "nonnegative", 58, "w_{sw}"),
    Param("d_switch", 0.0,     "m",     "hub depth at which a propeller's coefficients are half-way between air and water (with w_switch > 0)", _E + "surface_switching", "any", 59, "d_{sw}"),
    Param("delay_s", 0.0,      "s",     "pure delay of the commands: the motor speeds and the tilt commanded at t reach the actuators at t + delay_s (ESC and bus dead time, a logger's offset); applied to the inputs, not a term of the rhs (0: none)", _E + "command_delay", "nonnegative", 75, r"\delta_u"),
)
# fmt: on

NAMES: tuple[str, ...] = tuple(p.name for p in TABLE)
#: The paper's parameters (Table I and the three additions) and the effects' parameters.
PAPER_NAMES: tuple[str, ...] = tuple(p.name for p in TABLE if not p.source.startswith(_E))
EFFECT_NAMES: tuple[str, ...] = tuple(p.name for p in TABLE if p.source.startswith(_E))
_BY_NAME: Mapping[str, Param] = MappingProxyType({p.name: p for p in TABLE})

#: Actuator limits used by the trim and the truth plant (not part of the rhs): assumed,
#: documented in docs/model.md. Air: thrust-to-weight about 4; water: below the 2000 rpm the
#: paper names as the underwater speed range.
LIMITS: Mapping[str, float] = MappingProxyType(
    {"omega_max_air": 2500.0, "omega_max_water": 150.0, "beta_min": -math.pi / 2, "beta_max": math.pi / 2}
)

def check_beta(beta: float, name: str = "beta") -> float:
    """Return ``beta`` if finite and within [-pi/2, pi/2] (a 1e-12 rad tolerance), else raise.

    Raises
    ------
    ValueError
        Naming ``name`` and the value.
    """
    beta = float(beta)
    lo, hi = LIMITS["beta_min"], LIMITS["beta_max"]
    if not math.isfinite(beta) or not (lo - 1e-12 <= beta <= hi + 1e-12):
        raise ValueError(f"{name} must be a finite angle in [-pi/2, pi/2] rad but was {beta}")
    return min(max(beta, lo), hi)


_DOMAINS = {
    "positive": (lambda v: v > 0.0, "> 0"),
    "nonnegative": (lambda v: v >= 0.0, ">= 0"),
    "negative": (lambda v: v < 0.0, "< 0"),
    "nonpositive": (lambda v: v <= 0.0, "<= 0"),
    "any": (lambda v: True, "finite"),
}


def _check_value(name: str, value: object) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"parameter {name!r}: expected a number but got {value!r}") from None
    if not math.isfinite(v):
        raise ParameterError(f"parameter {name!r}: expected a finite number but got {v}")
    ok, text = _DOMAINS[_BY_NAME[name].domain]
    if not ok(v):
        raise ParameterError(f"parameter {name!r}: expected {text} but got {v}")
    return v


class Parameters(Mapping[str, float]):
    """An immutable, validated set of parameter values.

    Parameters
    ----------
    overrides : mapping, optional
        Values replacing the defaults of :data:`TABLE`, by name.

    Raises
    ------
    ParameterError
        For an unknown name, a non-numeric or non-finite value, a value outside the
        parameter's physical domain, or a combination that is not physical (units heavier
        than the vehicle).

    Examples
    --------
    >>> p = Parameters({"m": 0.75})
    >>> p["m"], p.vector()[0]
    (0.75, 0.75)
    """

    def __init__(self, overrides: Mapping[str, object] | None = None):
        overrides = dict(overrides or {})
        unknown = sorted(set(overrides) - set(NAMES))
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {', '.join(map(repr, unknown))}; known: {', '.join(NAMES)}"
            )
        values = {p.name: p.value for p in TABLE}
        for name, value in overrides.items():
            values[name] = _check_value(name, value)
        if "z_t" in overrides and "z_delta" not in overrides:
            values["z_delta"] = values["z_t"]
        if 4.0 * values["m_p"] >= values["m"]:
            raise ParameterError(
                f"parameter 'm_p': four units ({4 * values['m_p']} kg) must weigh less than the vehicle "
                f"'m' ({values['m']} kg)"
            )
        self._overrides = MappingProxyType({k: values[k] for k in overrides})
        self._values = MappingProxyType(values)

    def __getitem__(self, name: str) -> float:
        try:
            return self._values[name]
        except KeyError:
            raise ParameterError(f"unknown parameter {name!r}") from None

    def __iter__(self):
        return iter(NAMES)

    def __len__(self) -> int:
        return len(NAMES)

    def __repr__(self) -> str:
        return f"Parameters({dict(self._overrides)})"

    @property
    def overrides(self) -> Mapping[str, float]:
        """The values given explicitly, by name."""
        return self._overrides

    def replace(self, **overrides: float) -> "Parameters":
        """Return a copy with some values replaced (validated like the constructor)."""
        return Parameters({**self._overrides, **overrides})

    def vector(self) -> list[float]:
        """Values in the order of :data:`NAMES`, the ``p`` argument of the model Functions."""
        return [self._values[n] for n in NAMES]

    @property
    def G(self) -> float:
        """Weight G = m g (N)."""
        return self._values["m"] * self._values["g"]

    @property
    def rho(self) -> float:
        """Water density implied by B = rho g (4 V_p + V_f) (kg/m^3)."""
        return water_density(self)


def water_density(p: Mapping[str, float]) -> float:
    """Density implied by Table I's buoyancy and volumes, rho = B / (g (4 V_p + V_f)).

    Parameters
    ----------
    p : mapping
        Parameter values (``B``, ``g``, ``V_p``, ``V_f``).

    Returns
    -------
    float
        Density in kg/m^3.
    """
    if p["g"] == 0.0:
        raise ParameterError("the water density B / (g (4 V_p + V_f)) is undefined for g = 0")
    return p["B"] / (p["g"] * (4.0 * p["V_p"] + p["V_f"]))


def defaults() -> Parameters:
    """The nominal parameters (Table I and the documented additions)."""
    return Parameters()


def param(name: str) -> Param:
    """The table row of a parameter, by name.

    Raises
    ------
    ParameterError
        If the name is unknown.
    """
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ParameterError(f"unknown parameter {name!r}; known: {', '.join(NAMES)}") from None


def effect_of(name: str) -> str | None:
    """The effect a parameter belongs to (``"motor_lag"``...), or None for the paper's own."""
    src = param(name).source
    return src[len(_E):] if src.startswith(_E) else None


def by_source(prefix: str) -> Iterable[Param]:
    """Rows whose ``source`` starts with ``prefix`` (e.g. ``"Table I"``)."""
    return (p for p in TABLE if p.source.startswith(prefix))
