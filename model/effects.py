"""Unmodelled effects: the paper's model plus switchable physical terms (the "plant").

The paper leaves out nonlinear damping, motor dynamics, the hydrodynamics of the morphing
units, partial submersion across the surface and more. Each effect below is a physical term
with parameters in :data:`model.parameters.TABLE` (rows whose source is ``effect: NAME``);
their defaults switch the effects off, and the plant is then the paper's model exactly.

The plant has five states more than the paper's model: the actual motor speeds ``Omega_i``
(first-order lag) and the actual tilt ``beta_a`` (servo lag). They are frozen (zero
derivative) while their lag is off.

==========================  =================================================================
effect                      term
==========================  =================================================================
``quadratic_damping``       ``-k diag(X_uu..N_rr) |nu| nu`` in water
``air_drag``                ``-(1 - k) (diag(X_uu_air, Y_vv_air, Z_ww_air) |v| v + diag(X_u_air,
                            Y_v_air, Z_w_air) v)`` in air: drag, and the rotors' induced drag
                            (linear in the airspeed at a given thrust)
``beta_hydrodynamics``      each wet unit resists motion along its thrust axis:
                            ``f_i = -c_unit (t_i . v_i) t_i`` at ``r_i``, ``v_i = v + w x r_i``;
                            and the linear damping of each axis varies with the tilt,
                            ``-(a_j sin(beta) + b_j cos(2 beta)) nu_j`` (``X_u_s1``,
                            ``X_u_c2`` ... ``N_r_c2``)
``motor_lag``               ``Omega_dot = (sat(omega_cmd) - Omega) / tau_m`` per medium; in
                            water ``|omega| <= sqrt(Q_max_water / K_1M)`` (torque limit)
``servo_lag``               ``beta_a_dot = (beta_cmd - beta_a) / tau_servo``
``partial_submersion``      buoyancy, added mass and damping scale with the wetted fraction
                            ``s = clamp(1/2 + z / h_sub, 0, 1)`` of a hull of height
                            ``h_sub`` centred on the CoB; the buoyancy acts at the centroid of
                            the wetted part, ``(1 - s) h_sub / 2`` below the CoB
``surface_thrust_loss``     propulsion times ``1 - eta exp(-(d_p / w_surf)^2)``, ``d_p`` the
                            depth of the propeller plane, ``eta`` from ``eta_in`` (descending)
                            to ``eta_out`` (ascending)
``surface_switching``       where and how the propellers change medium: the switching depths
                            of (15) (``z_delta``, ``z_hyst``) differ, or (``w_switch > 0``)
                            each propeller's thrust and torque coefficients blend from air to
                            water as its own hub depth ``d_i = z + (R r_i)_z`` crosses
                            ``d_switch``, ``s_i = smoothstep((d_i - d_switch) / (2 w_switch)
                            + 1/2)``, whatever the medium of the body
``command_delay``           the commands reach the actuators ``delay_s`` later:
                            ``omega(t) = omega_cmd(t - delay_s)``, ``beta(t) = beta_cmd(t -
                            delay_s)``. A pure delay is not a term of an ODE: it acts on the
                            inputs (:func:`delayed_commands`; the co-simulation FMU buffers
                            its inputs), and ``plant_rhs`` does not see it
``parameter_error``         the plant's own parameter values differ from Table I
==========================  =================================================================

Neglected even here: the momentum of the added mass entering the water (``s_dot M_A nu``),
the attitude's effect on the wetted fraction, and a lag's state while it is switched off.

Where each form comes from (the diagnosis's candidates are these forms; none was taken from a
test world):

* ``quadratic_damping``: the quadratic (cross-flow, Morison-type) drag of a hull at the
  Reynolds numbers of a 0.3-m vehicle moving at tenths of m/s, diagonal in the body axes of a
  body with three planes of symmetry: Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
  Control* (Wiley, 2011), sec. 6.4 (``D_n(nu) = -diag(X_|u|u |u|, ...)``).
* ``air_drag``: the bluff-body drag ``1/2 rho C_d A |v| v`` per axis (Hoerner, *Fluid-Dynamic
  Drag*, 1965, ch. 3) and the rotors' induced ("rotor") drag, linear in the airspeed at a given
  thrust: Martin and Salaun, "The true role of accelerometer feedback in quadrotor control",
  ICRA 2010; Faessler, Franchi and Scaramuzza, "Differential flatness of quadrotor dynamics
  subject to rotor drag", IEEE RA-L 3 (2018).
* ``beta_hydrodynamics``: each propulsion unit an appendage with its own linear (viscous,
  low-speed) damping along its thrust axis, Fossen (2011) sec. 6.4 applied per body, its axis
  turning with the tilt (9)-(13); and the hull's linear damping of (36) depending on the tilt
  through the units' projected area, expanded in the two lowest harmonics a shape change of
  the tilt allows: the projected area of a plate at ``beta`` goes as ``cos^2 beta = (1 + cos
  2 beta) / 2`` (the even part), and an up-down asymmetry of the units as ``sin beta`` (the odd
  part).
* ``motor_lag``: the first-order speed response of a brushless motor and its ESC about an
  operating point, ``tau_m Omega_dot = omega_cmd - Omega`` (Bangura and Mahony, "Nonlinear
  dynamic modeling for high performance control of a quadrotor", ACRA 2012; Pounds, Mahony and
  Corke, "Modelling and control of a large quadrotor robot", Control Eng. Practice 18 (2010)),
  per medium (the load torque differs 580-fold); in water the motor's torque limit
  ``Q_max = K_t i_max`` caps the speed at ``sqrt(Q_max / K_1M)`` (the datasheet's torque
  constant and current limit).
* ``servo_lag``: the first-order small-signal response of a position servo (its position loop
  about the commanded angle).
* ``partial_submersion``: Archimedes for a hull crossing the surface: buoyancy, and with it the
  added mass and damping, in proportion to the wetted volume; for a box-like hull of height
  ``h_sub`` the wetted share is linear in the depth and the buoyancy acts at the wetted part's
  centroid (Fossen 2011, sec. 4.1, hydrostatics of a box-shaped vessel).
* ``surface_thrust_loss``: a propeller near the free surface loses thrust as it draws air
  (ventilation): the loss is largest at zero submergence and vanishes within about a radius
  (Minsaas, Thon and Kauczynski, "Estimation of required thruster capacity for operation of
  offshore vessels under severe weather conditions", PRADS 1987, thrust loss against ``h/R``),
  here a Gaussian of width ``w_surf``; the loss differs entering and leaving (a ventilated
  propeller re-wets later than it ventilates: Koushan, "Dynamics of ventilated propeller blade
  loading on thrusters", WMTC 2006).
* ``surface_switching``: the model's (15) is a simulator's device; a real propeller changes
  medium as its own disc crosses the surface, in proportion to the share of its disc area
  immersed. That share is the circular segment ``(theta - sin theta) / 2 pi``, which a cubic
  smoothstep of the hub depth over the disc's half-height approximates to 2.4 % RMS: the
  blend ``s_i``, with the width and the centre left to the data.
* ``command_delay``: a transport delay ``e^(-s delay_s)`` of the command path (an ESC's input
  filter and PWM frame, a servo bus's frame, a logger's timestamping offset).
* ``parameter_error``: the paper's model with other values of its own parameters (Table I is an
  identification, with its errors).
"""

from __future__ import annotations

from types import MappingProxyType

import casadi as ca
import numpy as np

from . import actuation
from .dynamics import medium_flags, nu_dot
from .frames import quat_rate, quat_to_rot
from .parameters import TABLE
from .system import STATES_QUAT, outputs_quat, split_inputs

__all__ = [
    "EFFECTS",
    "EFFECT_PARAMS",
    "TRUTH",
    "PLANT_STATES",
    "NX_PLANT",
    "plant_rhs",
    "plant_outputs",
    "plant_state",
    "wetted_fraction",
    "propeller_depths",
    "propeller_wetness",
    "delayed_commands",
]

#: The effect names of CONTRACTS, in the order of the diagnosis library.
EFFECTS = (
    "quadratic_damping",
    "air_drag",
    "beta_hydrodynamics",
    "motor_lag",
    "servo_lag",
    "partial_submersion",
    "surface_thrust_loss",
    "surface_switching",
    "command_delay",
    "parameter_error",
)

#: Parameters of each effect (``parameter_error`` changes the paper's own parameters,
#: ``surface_switching`` also the switching depths of (15)).
EFFECT_PARAMS = MappingProxyType(
    {
        name: tuple(p.name for p in TABLE if p.source == f"effect: {name}")
        for name in EFFECTS
        if name != "parameter_error"
    }
    | {"parameter_error": ("m", "I_xxf", "I_yyf", "I_zzf", "z_gf", "K_0T", "K_1T"),
       "surface_switching": ("z_delta", "z_hyst", "w_switch", "d_switch")}
)

#: Parameter values of the truth plant when an effect is switched on (``alioth synth``).
TRUTH = MappingProxyType(
    {
        "quadratic_damping": {"X_uu": 6.0, "Y_vv": 7.0, "Z_ww": 8.0, "K_pp": 0.004, "M_qq": 0.004, "N_rr": 0.006},
        "air_drag": {"X_uu_air": 0.25, "Y_vv_air": 0.25, "Z_ww_air": 0.35},
        "beta_hydrodynamics": {"c_unit": 2.0},
        "motor_lag": {"tau_m_air": 0.04, "tau_m_water": 0.12, "Q_max_water": 0.025},
        "servo_lag": {"tau_servo": 0.2},
        "partial_submersion": {"h_sub": 0.10},
        "surface_thrust_loss": {"eta_in": 0.4, "eta_out": 0.25, "w_surf": 0.03},
        # the propellers bite only once their hubs are 3 cm deep, each on its own, over +-1 cm
        "surface_switching": {"w_switch": 0.01, "d_switch": 0.03},
        "command_delay": {"delay_s": 0.03},
        "parameter_error": {"m": 0.742, "I_xxf": 0.140, "I_yyf": 0.120, "I_zzf": 0.083, "z_gf": 0.051,
                            "K_0T": 1.0220e-6, "K_1T": 0.6337e-3},
    }
)

PLANT_STATES = STATES_QUAT + ("Omega1", "Omega2", "Omega3", "Omega4", "beta_a")
NX_PLANT = len(PLANT_STATES)
_LAG_FLOOR = 1e-6  # s, keeps the unused branch of a switched-off lag finite


def wetted_fraction(z, P, k):
    """Share of the hull under water: ``clamp(1/2 + z / h_sub, 0, 1)``, or ``k`` if ``h_sub = 0``."""
    h = P["h_sub"]
    s = ca.fmin(1, ca.fmax(0, 0.5 + z / ca.fmax(h, _LAG_FLOOR)))
    return ca.if_else(h > 0, s, k)


def _motor(omega_cmd, Omega, P, k_prop):
    """Actual motor speeds and the motor states' derivative (``k_prop``: how wet each propeller is).

    In water with a torque limit, the speed cannot exceed ``sqrt(Q_max / K_1M)``: neither the
    command nor a motor still spinning from the air (the water's drag brakes it at once).
    """
    limit = ca.sqrt(P["Q_max_water"] / P["K_1M"])
    limited = k_prop * P["Q_max_water"] > 0

    def clamp(w):
        return ca.if_else(limited, ca.fmin(limit, ca.fmax(-limit, w)), w)

    sat = clamp(omega_cmd)
    tau = P["tau_m_air"] + k_prop * (P["tau_m_water"] - P["tau_m_air"])
    on = tau > 0
    return ca.if_else(on, clamp(Omega), sat), ca.if_else(on, (sat - Omega) / ca.fmax(tau, _LAG_FLOOR), 0)


def _servo(beta_cmd, beta_a, P):
    on = P["tau_servo"] > 0
    return (
        ca.if_else(on, beta_a, beta_cmd),
        ca.if_else(on, (beta_cmd - beta_a) / ca.fmax(P["tau_servo"], _LAG_FLOOR), 0),
    )


def propeller_depths(z, R, P):
    """Depths (4) of the propeller hubs: ``d_i = z + (R r_i)_z`` (:func:`model.actuation.motor_position`)."""
    return ca.vertcat(*(z + R[2, :] @ actuation.motor_position(P, motor) for motor in actuation.MOTORS))


def propeller_wetness(z, R, P, k_prop):
    """How wet each propeller is (4): the medium's ``k_prop``, or with ``w_switch > 0`` a
    smooth step of its own hub depth across ``d_switch`` (cubic, from 0 to 1 over
    ``d_switch +- w_switch``)."""
    w = P["w_switch"]
    s = ca.fmin(1, ca.fmax(0, (propeller_depths(z, R, P) - P["d_switch"]) / (2 * ca.fmax(w, _LAG_FLOOR)) + 0.5))
    own = s * s * (3 - 2 * s)
    return ca.if_else(w > 0, own, k_prop * ca.DM.ones(4))


def _thrust_gain(z, R, v, P):
    """Thrust factor of the propellers near the surface (surface_thrust_loss)."""
    depth = z - P["z_t"] * R[2, 2]  # depth of the propeller plane (m)
    climb = (R @ v)[2]  # earth vertical velocity, > 0 descending
    blend = 0.5 * (1 + ca.tanh(climb / 0.05))
    eta = P["eta_out"] + blend * (P["eta_in"] - P["eta_out"])
    return 1 - eta * ca.exp(-((depth / P["w_surf"]) ** 2))


def _unit_damping(beta, nu, P, k_prop):
    """Generalised force of the four units resisting motion along their thrust axes, in water."""
    v, w = nu[0:3], nu[3:6]
    total = ca.DM.zeros(6, 1)
    for motor in actuation.MOTORS:
        t = actuation.thrust_axis(beta, motor)
        r = actuation.motor_position(P, motor)
        f = -P["c_unit"] * ca.dot(t, v + ca.cross(w, r)) * t
        total = total + ca.vertcat(f, ca.cross(r, f))
    return k_prop * total


#: The linear damping axes whose coefficients may vary with the tilt (beta_hydrodynamics).
SERIES_AXES = ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r")


def _tilt_damping(beta, nu, P, wet):
    """Linear damping that varies with the tilt, by axis: ``-(a_j sin(beta) + b_j cos(2 beta))
    nu_j`` (a low-order series, the units' changing frontal area), in water."""
    coef = ca.vertcat(*(P[f"{n}_s1"] * ca.sin(beta) + P[f"{n}_c2"] * ca.cos(2 * beta) for n in SERIES_AXES))
    return -wet * coef * nu


def _quadratic(nu, P, wet):
    """Quadratic damping in water; in air, quadratic drag plus the rotors' linear (induced) drag."""
    water = ca.vertcat(*(P[n] for n in ("X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr"))) * ca.fabs(nu) * nu
    air = ca.vertcat(*(P[n] for n in ("X_uu_air", "Y_vv_air", "Z_ww_air")), 0, 0, 0) * ca.fabs(nu) * nu
    air = air + ca.vertcat(*(P[n] for n in ("X_u_air", "Y_v_air", "Z_w_air")), 0, 0, 0) * nu
    return -wet * water - (1 - wet) * air


def plant_rhs(x, u, P, medium):
    """``x_dot`` of the plant (18 states, :data:`PLANT_STATES`), inputs as the paper's model."""
    q, v, w = x[3:7], x[7:10], x[10:13]
    Omega, beta_a = x[13:17], x[17]
    omega_cmd, beta_cmd, tau_ext = split_inputs(u)
    k, k_prop = medium_flags(medium)
    R = quat_to_rot(q)
    nu = ca.vertcat(v, w)
    k_props = propeller_wetness(x[2], R, P, k_prop)
    omega, Omega_dot = _motor(omega_cmd, Omega, P, k_props)
    beta, beta_dot = _servo(beta_cmd, beta_a, P)
    wet = wetted_fraction(x[2], P, k)
    s_arm = ca.if_else(P["h_sub"] > 0, (1 - wet) * P["h_sub"] / 2, 0)
    extra = _quadratic(nu, P, wet) + _unit_damping(beta, nu, P, k_prop) + _tilt_damping(beta, nu, P, wet)
    acc = nu_dot(
        nu, R[2, :].T, beta, omega, tau_ext, P, medium,
        wet=wet, thrust_gain=_thrust_gain(x[2], R, v, P), r_b=ca.vertcat(0, 0, s_arm), extra=extra,
        prop_wet=k_props,
    )
    return ca.vertcat(R @ v, quat_rate(q, w), acc, Omega_dot, beta_dot)


def plant_outputs(x):
    """``[x y z phi theta psi u v w p q r]`` of a plant state."""
    return outputs_quat(x[0:13])


def plant_state(x13, omega=(0.0, 0.0, 0.0, 0.0), beta=0.0):
    """A plant state from a paper-model state and the initial motor speeds and tilt."""
    return ca.vertcat(x13, *omega, beta)


def delayed_commands(t, cmd, delay: float):
    """The commands as the actuators receive them: ``cmd(s - delay)`` with ``cmd`` held from
    each sample to the next, averaged over each sample interval ``[t_k, t_k+1)``.

    ``delay`` is split into whole intervals and a fraction: the interval-average of the
    shifted staircase blends the two commands it straddles by the fraction, so the result is
    continuous in ``delay`` (a fit can search it). Before the first sample the first command
    holds. Exact for uniform sampling; for uneven spacing the fraction is taken from the
    local spacing.

    Parameters
    ----------
    t : ndarray (N,)
    cmd : ndarray (N, k)
        Commands held from ``t[i]`` to ``t[i+1]``.
    delay : float
        Seconds (>= 0).

    Returns
    -------
    ndarray (N, k)
    """
    t = np.asarray(t, dtype=float)
    cmd = np.asarray(cmd, dtype=float)
    if delay <= 0.0:
        return cmd
    # the command in force at t_k - delay (before the first sample: the first); the interval
    # [t_k, t_k+1) sees it until the next one arrives, at its own time plus the delay
    j = np.searchsorted(t, t - delay, side="right") - 1
    jc = np.clip(j, 0, len(t) - 1)
    nxt = np.clip(jc + 1, 0, len(t) - 1)
    h = np.diff(t, append=t[-1] + (t[-1] - t[-2] if len(t) > 1 else 1.0))
    switch = t[nxt] + delay  # when the next delayed command arrives
    frac = np.where(nxt == jc, 1.0, np.clip((switch - t) / np.maximum(h, 1e-12), 0.0, 1.0))
    shape = (-1,) + (1,) * (cmd.ndim - 1)
    return frac.reshape(shape) * cmd[jc] + (1.0 - frac.reshape(shape)) * cmd[nxt]
