"""The standard mission's controller as CasADi expressions: the source of the pilot FMU.

:class:`analysis.mission.controller.Controller` flies the mission in Python; this module writes
the same computation, step for step, as CasADi expressions, from which ``fmu_build`` generates
the C of ``MirsAliothPilot.fmu``. The two are one algorithm in two notations, held equal to
round-off by ``tests/unit/test_pilot.py`` (random inputs and memories, and the whole mission).

A sampled controller is a pure function of what it is given and what it remembers:

``step(t, y, medium, memory, q, p, w) -> (command, memory_next)``

* ``t`` (s), ``y`` the plant's outputs ``x y z phi theta psi u v w p q r``, ``medium`` (0 air,
  1 transition, 2 water);
* ``memory`` (:data:`MEMORY`): what the Python controller keeps between calls (its ``None``
  before the first call is ``started = 0``; the tilt's sign ``None`` is ``sign = 0``);
* ``q`` (:data:`PILOT_PARAMS`, then the mission table of :func:`mission_params`): the gains per
  medium, the entry logic's constants, the motor limits and the mission;
* ``p``: the model parameters the controller believes (:data:`model.parameters.TABLE`);
* ``w = prep(q, p)``: what depends on the parameters only (the reference coefficients of the
  allocation, :func:`Controller._reference_coefficients`), computed once per parameter change;
* ``command = [omega1..omega4, beta]``.

The mission is a table of :data:`MAX_WAYPOINTS` rows (``mission.t[k]``, ``mission.x[k]`` ...,
``mission.beta_end[k]``), of which the first ``mission.n`` are used; ``beta_end`` equal to
``beta`` is a waypoint without a tilt ramp. ``check(q) -> k``: 0 for a valid table, else the
1-based row whose time is not after the previous one's (or -1 for ``mission.n`` out of range).
"""

from __future__ import annotations

import math
from dataclasses import fields

import casadi as ca
import numpy as np

from model import functions, parameters
from model.dynamics import WATER
from model.parameters import LIMITS, Param

from . import controller as _c
from .standard import HALF_PI, Mission, Waypoint, standard_mission

__all__ = ["MAX_WAYPOINTS", "MEMORY", "MISSION_COLUMNS", "PILOT_PARAMS", "mission_params", "pilot_params",
           "pilot_functions", "MissionTableError"]

#: Rows of the mission table (the standard mission uses 16).
MAX_WAYPOINTS = 24
#: The controller's memory between samples.
MEMORY = ("started", "t_last", "wet_last", "beta_last", "sign", "mirror_since", "integral_x", "integral_y",
          "integral_z")
#: Columns of the mission table: (name, unit, description).
MISSION_COLUMNS = (
    ("t", "s", "time from which the vehicle heads for the next waypoint"),
    ("x", "m", "north position of the waypoint (NED)"),
    ("y", "m", "east position of the waypoint"),
    ("z", "m", "depth of the waypoint (z > 0 under water)"),
    ("psi", "rad", "yaw of the waypoint"),
    ("beta", "rad", "preferred tilt while wet, from this waypoint to the next"),
    ("beta_end", "rad", "preferred wet tilt at the next waypoint (a cosine ramp; equal to beta: no ramp)"),
)
_GAIN_TEXT = {
    "wn_pos": ("rad/s", "position loop natural frequency"),
    "zeta_pos": ("1", "position loop damping ratio"),
    "wn_att": ("rad/s", "attitude loop natural frequency"),
    "zeta_att": ("1", "attitude loop damping ratio"),
    "max_tilt": ("rad", "largest attitude tilt commanded"),
    "ki_pos": ("1/s3", "position integral gain"),
    "i_max": ("N", "bound of the force the integral may add"),
    "f_vertical_min": ("N", "floor of the vertical force used to choose the attitude tilt"),
    "horizontal": ("1", "share of the position gains applied horizontally"),
}


class MissionTableError(ValueError):
    """A mission that does not fit the pilot's table (too many waypoints, times not increasing)."""


def _gain_rows() -> list[Param]:
    rows = []
    for k, (medium, gains) in enumerate((("air", _c.AIR_GAINS), ("wet", _c.WET_GAINS))):
        for j, f in enumerate(fields(gains)):
            unit, text = _GAIN_TEXT[f.name]
            rows.append(Param(f"{medium}.{f.name}", float(getattr(gains, f.name)), unit,
                              f"{text} ({'in air' if medium == 'air' else 'body wet: transition and water'})",
                              "analysis.mission.controller", "nonnegative", 2001 + 100 * k + j))
    return rows


#: The pilot's own parameters besides the mission table: gains per medium, entry logic, limits.
PILOT_PARAMS: tuple[Param, ...] = tuple(_gain_rows()) + (
    Param("beta_rate", _c.BETA_RATE, "rad/s", "fastest tilt command (a servo's speed)", "analysis.mission.controller",
          "positive", 2301),
    Param("mirror_force", _c.MIRROR_FORCE, "N", "opposing vertical force that mirrors the wet tilt",
          "analysis.mission.controller", "nonnegative", 2302),
    Param("mirror_dwell", _c.MIRROR_DWELL, "s", "shortest time between two mirrorings of the wet tilt",
          "analysis.mission.controller", "nonnegative", 2303),
    Param("transition_cap", _c.TRANSITION_CAP, "rad/s", "motor limit of dry propellers pushing the wet body down",
          "analysis.mission.controller", "nonnegative", 2304),
    Param("entry_idle", _c.ENTRY_IDLE, "rad/s", "motor speed at which the propellers touch the water",
          "analysis.mission.controller", "nonnegative", 2305),
    Param("plunge_speed", _c.PLUNGE_SPEED, "m/s", "sinking faster than this, the vehicle coasts into the water",
          "analysis.mission.controller", "nonnegative", 2306),
    Param("entry_margin", _c.ENTRY_MARGIN, "m", "least distance before z_delta at which the propellers idle",
          "analysis.mission.controller", "nonnegative", 2307),
    Param("omega_max_air", LIMITS["omega_max_air"], "rad/s", "motor speed limit, propellers in air",
          "model.parameters.LIMITS", "positive", 2308),
    Param("omega_max_water", LIMITS["omega_max_water"], "rad/s", "motor speed limit, propellers in water",
          "model.parameters.LIMITS", "positive", 2309),
)


def mission_params(mission: Mission | None = None) -> tuple[Param, ...]:
    """The mission table as parameter rows (``mission.n`` first), default the standard mission.

    Rows after the last waypoint repeat it one second apart (they are not used).

    Raises
    ------
    MissionTableError
        More than :data:`MAX_WAYPOINTS` waypoints, fewer than one, or times not increasing.
    """
    mission = mission or standard_mission()
    wps = list(mission.waypoints)
    if not 1 <= len(wps) <= MAX_WAYPOINTS:
        raise MissionTableError(f"the pilot's mission table holds 1 to {MAX_WAYPOINTS} waypoints but the mission "
                                f"has {len(wps)}")
    for k in range(1, len(wps)):
        if not wps[k].t > wps[k - 1].t:
            raise MissionTableError(f"waypoint {k + 1} at t = {wps[k].t} s is not after waypoint {k} "
                                    f"(t = {wps[k - 1].t} s)")
    last = wps[-1]
    wps += [Waypoint(last.t + i, last.pos, last.psi, last.beta) for i in range(1, MAX_WAYPOINTS - len(wps) + 1)]
    rows = [Param("mission.n", float(len(mission.waypoints)), "1", f"number of waypoints used (1 to {MAX_WAYPOINTS})",
                  "analysis.mission.standard", "positive", 3000)]
    for c, (name, unit, text) in enumerate(MISSION_COLUMNS):
        for k, w in enumerate(wps):
            value = {"t": w.t, "x": w.pos[0], "y": w.pos[1], "z": w.pos[2], "psi": w.psi, "beta": w.beta,
                     "beta_end": w.beta if w.beta_end is None else w.beta_end}[name]
            rows.append(Param(f"mission.{name}[{k + 1}]", float(value), unit, f"waypoint {k + 1}: {text}",
                              "analysis.mission.standard", "any", 3001 + 100 * c + k))
    return tuple(rows)


def pilot_params(mission: Mission | None = None) -> tuple[Param, ...]:
    """Every element of ``q``, in order: :data:`PILOT_PARAMS`, then the mission table."""
    return PILOT_PARAMS + mission_params(mission)


# --------------------------------------------------------------------------------------------
# the controller's steps, as CasADi expressions (same names and order as controller.py)


def _rot_zyx(phi, theta, psi):
    cf, sf, ct, st, cp, sp = ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta), ca.cos(psi), ca.sin(psi)
    return [[cp * ct, cp * st * sf - sp * cf, sp * sf + cp * cf * st],
            [sp * ct, sp * st * sf + cp * cf, -cp * sf + sp * cf * st],
            [-st, ct * sf, ct * cf]]


def _matvec(R, v):
    return [R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2] for i in range(3)]


def _matTvec(R, v):
    return [R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2] for i in range(3)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _clip(x, lo, hi):
    return ca.fmin(ca.fmax(x, lo), hi)


def _pick(cond, a, b):
    """Elementwise ``a if cond else b`` of lists."""
    return [ca.if_else(cond, ai, bi) for ai, bi in zip(a, b)]


def _q_dict(q):
    names = [r.name for r in PILOT_PARAMS]
    return {n: q[i] for i, n in enumerate(names)}


def _p_dict(p):
    return {row.name: p[i] for i, row in enumerate(parameters.TABLE)}


def _reference(t, q):
    """``(pos, vel, psi, beta_wet)`` of the mission table at ``t``: Mission.reference."""
    base = len(PILOT_PARAMS)
    n = q[base]
    col = {name: [q[base + 1 + c * MAX_WAYPOINTS + k] for k in range(MAX_WAYPOINTS)]
           for c, (name, _, _) in enumerate(MISSION_COLUMNS)}

    def hold(k):
        return [col["x"][k], col["y"][k], col["z"][k]], [ca.SX(0.0)] * 3, col["psi"][k], col["beta"][k]

    def flat(ref):
        pos, vel, psi, beta = ref
        return [*pos, *vel, psi, beta]

    used = [k + 0.5 < n for k in range(MAX_WAYPOINTS)]
    out = flat(hold(0))
    for k in range(1, MAX_WAYPOINTS):  # the last waypoint used
        out = _pick(ca.logic_and(used[k], ca.logic_not(used[k + 1]) if k + 1 < MAX_WAYPOINTS else 1),
                    flat(hold(k)), out)
    for j in range(MAX_WAYPOINTS - 2, -1, -1):  # the first segment (j, j + 1) with t <= t_{j+1}
        ta, tb = col["t"][j], col["t"][j + 1]
        span = ca.if_else(tb > ta, tb - ta, 1.0)  # a bad table is refused by check(); never 0 here
        s = (t - ta) / span
        blend = 0.5 - 0.5 * ca.cos(math.pi * s)
        dblend = 0.5 * math.pi * ca.sin(math.pi * s) / span
        pa = [col["x"][j], col["y"][j], col["z"][j]]
        pb = [col["x"][j + 1], col["y"][j + 1], col["z"][j + 1]]
        seg = [pa[i] + blend * (pb[i] - pa[i]) for i in range(3)] + [dblend * (pb[i] - pa[i]) for i in range(3)]
        seg += [col["psi"][j] + blend * (col["psi"][j + 1] - col["psi"][j]),
                col["beta"][j] + blend * (col["beta_end"][j] - col["beta"][j])]
        out = _pick(ca.logic_and(used[j + 1], t <= tb), seg, out)
    out = _pick(t <= col["t"][0], flat(hold(0)), out)
    return out[0:3], out[3:6], out[6], out[7]


def _row_coefficients(B):
    """Coefficients of rows Z, K, M, N of B times their pattern (controller._row_coefficients)."""
    return [sum((B[r, j] * float(_c.PATTERNS[i, j]) for j in range(1, 4)), B[r, 0] * float(_c.PATTERNS[i, 0])) / 4.0
            for i, r in enumerate((2, 3, 4, 5))]


def _plant_at(beta, medium, p):
    B_air, B_water = functions.get("control_eff")(beta, p)
    B = ca.if_else(medium > 1.5, B_water, B_air)
    M = functions.get("mass_matrix")(beta, p, medium)
    dz = functions.get("morphing")(beta, p)[2]
    return _row_coefficients(B), M, dz


def _reference_coefficients(p):
    """``w``: the 4 reference coefficients of each medium (air, transition, water)."""
    ce = functions.get("control_eff")
    air = [ca.fabs(c) for c in _row_coefficients(ce(HALF_PI, p)[0])]
    out = list(air)
    for medium in (1, 2):
        grid = np.linspace(-HALF_PI, HALF_PI, 61)
        rows = [[ca.fabs(c) for c in _row_coefficients(ce(float(b), p)[1 if medium == WATER else 0])] for b in grid]
        out += [ca.mmax(ca.vertcat(*[r[i] for r in rows])) for i in range(4)]
    return out


def _allocate(coef, ref, wrench, u_max, yaw_first):
    """controller._allocate."""
    floor, full = _c.AUTHORITY_FLOOR, _c.AUTHORITY_FULL
    gain = []
    for j in range(4):
        share = ca.fabs(coef[j]) / ref[j]
        weight = _clip((share - float(floor[j])) / float(full[j] - floor[j]), 0.0, 1.0)
        gain.append(ca.if_else(weight > 0, weight / ca.if_else(weight > 0, coef[j], 1.0), 0.0))
    parts = [[float(_c.PATTERNS[j, i]) * (gain[j] * wrench[j]) / 4.0 for i in range(4)] for j in range(4)]
    c = parts[0]
    rp = [parts[1][i] + parts[2][i] for i in range(4)]
    yaw = parts[3]
    rp = _pick(yaw_first, [rp[i] + yaw[i] for i in range(4)], rp)
    yaw = _pick(yaw_first, [ca.SX(0.0)] * 4, yaw)
    low = ca.mmin(ca.vertcat(*[c[i] + rp[i] for i in range(4)]))
    lift = ca.fmax(0.0, -low)
    base = [c[i] + lift + rp[i] for i in range(4)]
    s = ca.SX(1.0)
    for i in range(4):
        neg = yaw[i] < 0
        s = ca.fmin(s, ca.if_else(neg, base[i] / ca.if_else(neg, -yaw[i], 1.0), 1.0))
    u = [base[i] + ca.fmax(0.0, s) * yaw[i] for i in range(4)]
    top = ca.mmax(ca.vertcat(*u))
    u = _pick(top > u_max, [u[i] * (u_max / ca.if_else(top > u_max, top, 1.0)) for i in range(4)], u)
    return [_clip(ui, 0.0, u_max) for ui in u]


def _step(t, y, medium, mem, q, p, w):
    """``(command, memory_next)``: controller.Controller.__call__ as expressions."""
    Q, P = _q_dict(q), _p_dict(p)
    started, t_last, wet_last, beta_last, sign, mirror_since = mem[0], mem[1], mem[2], mem[3], mem[4], mem[5]
    integral = [mem[6], mem[7], mem[8]]
    pos, eul, v_b, w_b = [y[i] for i in range(3)], [y[i] for i in range(3, 6)], [y[i] for i in range(6, 9)], \
        [y[i] for i in range(9, 12)]
    R = _rot_zyx(*eul)
    v_e = _matvec(R, v_b)
    p_ref, v_ref, psi_ref, beta_pref = _reference(t, q)
    wet = medium > 0.5
    gain = {f.name: ca.if_else(wet, Q[f"wet.{f.name}"], Q[f"air.{f.name}"]) for f in fields(_c.Gains)}

    # desired force (earth frame)
    mass = ca.if_else(wet, P["m"] - P["Z_wdot"], P["m"])
    kp = gain["wn_pos"] * gain["wn_pos"]
    kd = 2 * gain["zeta_pos"] * gain["wn_pos"]
    is_started = started > 0.5
    dt = ca.if_else(is_started, ca.fmin(ca.fmax(t - t_last, 0.0), 0.1), 0.0)
    reset = ca.logic_and(is_started, ca.fabs(wet_last - ca.if_else(wet, 1.0, 0.0)) > 0.5)
    integral = _pick(reset, [ca.SX(0.0)] * 3, integral)
    bound = gain["i_max"] / mass
    integral = [_clip(integral[i] + gain["ki_pos"] * (p_ref[i] - pos[i]) * dt, -bound, bound) for i in range(3)]
    a_cmd = [kp * (p_ref[i] - pos[i]) + kd * (v_ref[i] - v_e[i]) + integral[i] for i in range(3)]
    a_cmd[0] = a_cmd[0] * gain["horizontal"]
    a_cmd[1] = a_cmd[1] * gain["horizontal"]
    G = P["m"] * P["g"]
    net_weight = ca.if_else(wet, G - P["B"], G)
    F = [mass * a_cmd[0] - net_weight * 0.0, mass * a_cmd[1] - net_weight * 0.0, mass * a_cmd[2] - net_weight * 1.0]
    drag = _matvec(R, [d * v for d, v in zip((P["X_u"], P["Y_v"], P["Z_w"]), _matTvec(R, v_ref))])
    F = _pick(wet, [F[i] + drag[i] for i in range(3)], F)

    # the wet tilt's sign (controller._wet_tilt), then the slew (controller._slew)
    want = ca.if_else(beta_pref >= 0, 1.0, -1.0)
    needed = ca.if_else(ca.fabs(F[2]) < Q["mirror_force"], 0.0, ca.if_else(F[2] > 0, -1.0, 1.0))
    no_sign = ca.fabs(sign) < 0.5
    target = ca.if_else(needed != 0.0, needed, ca.if_else(no_sign, want, sign))
    switch = ca.logic_or(no_sign, ca.logic_and(target != sign, t - mirror_since >= Q["mirror_dwell"]))
    sign_next = ca.if_else(ca.logic_and(wet, switch), target, sign)
    mirror_next = ca.if_else(ca.logic_and(wet, switch), t, mirror_since)
    beta = ca.if_else(wet, sign_next * ca.fabs(beta_pref), HALF_PI)
    step = Q["beta_rate"] * dt
    beta = ca.if_else(is_started, ca.fmin(ca.fmax(beta, beta_last - step), beta_last + step), beta)
    coef, M, dz = _plant_at(beta, medium, p)

    # attitude: b3 towards the horizontal part of the force
    sgn = ca.if_else(beta < 0, 1.0, -1.0)
    collective_ok = ca.fabs(ca.sin(beta)) > 0.2
    d = [sgn * F[i] for i in range(3)]
    h = ca.hypot(d[0], d[1])
    level = ca.logic_or(ca.logic_not(collective_ok), h < 1e-12)
    h_safe = ca.if_else(level, 1.0, h)
    tilt = ca.fmin(ca.atan2(h, ca.fmax(d[2], gain["f_vertical_min"])), gain["max_tilt"])
    b3_d = _pick(level, [ca.SX(0.0), ca.SX(0.0), ca.SX(1.0)],
                 [ca.sin(tilt) * d[0] / h_safe, ca.sin(tilt) * d[1] / h_safe, ca.cos(tilt)])
    b1c = [ca.cos(psi_ref), ca.sin(psi_ref), ca.SX(0.0)]
    b2_d = _cross(b3_d, b1c)
    norm = ca.fmax(ca.sqrt(b2_d[0] * b2_d[0] + b2_d[1] * b2_d[1] + b2_d[2] * b2_d[2]), 1e-12)
    b2_d = [b / norm for b in b2_d]
    b1_d = _cross(b2_d, b3_d)
    R_d = [[b1_d[i], b2_d[i], b3_d[i]] for i in range(3)]
    r22 = R[2][2]
    z_force = ca.if_else(r22 > 0.2, F[2] / ca.if_else(r22 > 0.2, r22, 1.0),
                         F[0] * R[0][2] + F[1] * R[1][2] + F[2] * R[2][2])
    z_force = ca.if_else(ca.logic_or(ca.logic_not(collective_ok), sgn * z_force < 0), 0.0, z_force)

    # SO(3) attitude error and moment
    def entry(A, Bm, i, j):  # (A^T B)[i, j]
        return A[0][i] * Bm[0][j] + A[1][i] * Bm[1][j] + A[2][i] * Bm[2][j]

    S = [[entry(R_d, R, i, j) - entry(R, R_d, i, j) for j in range(3)] for i in range(3)]
    e_R = [0.5 * S[2][1], 0.5 * S[0][2], 0.5 * S[1][0]]
    I_eff = [M[3, 3], M[4, 4], M[5, 5]]
    wn2 = gain["wn_att"] * gain["wn_att"]
    damp = 2 * gain["zeta_att"] * gain["wn_att"]
    moment = [-I_eff[i] * (wn2 * e_R[i] + damp * w_b[i]) for i in range(3)]
    restore = [-R[2][1], R[2][0], ca.SX(0.0)]
    moment = _pick(wet, [moment[i] - G * dz * restore[i] for i in range(3)], moment)

    # motor limit (controller._omega_cap) and allocation
    w_down = v_e[2]
    coast = (P["m"] - P["Z_wdot"]) * ca.fmax(w_down, 0.0) / P["Z_w"]
    near = pos[2] > P["z_delta"] - ca.fmax(Q["entry_margin"], 0.5 * coast)
    entry_cap = ca.if_else(ca.logic_or(near, w_down > Q["plunge_speed"]), Q["entry_idle"], Q["transition_cap"])
    cap = ca.if_else(medium > 1.5, Q["omega_max_water"],
                     ca.if_else(ca.logic_and(medium > 0.5, p_ref[2] > 0.0), entry_cap, Q["omega_max_air"]))
    ref = [ca.if_else(medium > 1.5, w[8 + i], ca.if_else(medium > 0.5, w[4 + i], w[i])) for i in range(4)]
    u = _allocate(coef, ref, [z_force, *moment], cap * cap, wet)
    command = [ca.sqrt(ui) for ui in u] + [beta]
    memory = [ca.SX(1.0), t, ca.if_else(wet, 1.0, 0.0), beta, sign_next, mirror_next, *integral]
    return command, memory


def _check(q):
    """0 for a valid mission table, -1 for ``mission.n`` outside 1..MAX_WAYPOINTS, else the first
    used row (1-based) whose time is not after the previous row's."""
    base = len(PILOT_PARAMS)
    n = q[base]
    times = [q[base + 1 + k] for k in range(MAX_WAYPOINTS)]
    bad = ca.SX(0.0)
    for k in range(MAX_WAYPOINTS - 1, 0, -1):
        bad = ca.if_else(ca.logic_and(k + 0.5 < n, times[k] <= times[k - 1]), k + 1, bad)
    n_ok = ca.logic_and(n > 0.5, n < MAX_WAYPOINTS + 0.5)
    n_int = ca.fabs(n - ca.floor(n + 0.5)) < 1e-9
    return ca.if_else(ca.logic_and(n_ok, n_int), bad, -1.0)


def pilot_functions() -> dict[str, ca.Function]:
    """The pilot's Functions (module docstring): ``prep``, ``step``, ``check``."""
    nq, npar = len(pilot_params()), len(parameters.TABLE)
    t, medium = ca.SX.sym("t"), ca.SX.sym("medium")
    y, mem = ca.SX.sym("y", 12), ca.SX.sym("memory", len(MEMORY))
    q, p, w = ca.SX.sym("q", nq), ca.SX.sym("p", npar), ca.SX.sym("w", 12)
    command, memory = _step(t, y, medium, mem, q, p, w)
    return {
        "prep": ca.Function("pilot_prep", [q, p], [ca.vertcat(*_reference_coefficients(p))], ["q", "p"], ["w"]),
        "step": ca.Function("pilot_step", [t, y, medium, mem, q, p, w], [ca.vertcat(*command), ca.vertcat(*memory)],
                            ["t", "y", "medium", "memory", "q", "p", "w"], ["command", "memory_next"]),
        "check": ca.Function("pilot_check", [q], [_check(q)], ["q"], ["bad_row"]),
    }


class PilotTwin:
    """The CasADi pilot evaluated in Python, with the call of :class:`Controller`.

    Parameters
    ----------
    params : Parameters, optional
        The parameters the pilot believes (default Table I).
    mission : Mission, optional
        Default the standard mission.

    Notes
    -----
    ``__call__(t, y, medium)`` returns ``[omega1..4, beta]`` and keeps the memory, as a
    controller does; :meth:`peek` returns the command without keeping it (what an FMU's output
    shows between two steps).
    """

    def __init__(self, params=None, mission: Mission | None = None):
        from model.parameters import Parameters

        self.mission = mission or standard_mission()
        self._f = pilot_functions()
        self.q = np.array([r.value for r in pilot_params(self.mission)])
        self.p = np.array((params or Parameters()).vector(), dtype=float)
        self.w = np.asarray(self._f["prep"](self.q, self.p), dtype=float).ravel()
        self.reset()

    def reset(self) -> None:
        """Forget everything (the memory of a new run)."""
        self.memory = np.zeros(len(MEMORY))

    def peek(self, t: float, y, medium: int) -> np.ndarray:
        """The command at ``(t, y, medium)``, the memory unchanged."""
        return np.asarray(self._f["step"](t, y, medium, self.memory, self.q, self.p, self.w)[0], dtype=float).ravel()

    def __call__(self, t: float, y, medium: int) -> np.ndarray:
        command, memory = self._f["step"](t, y, medium, self.memory, self.q, self.p, self.w)
        self.memory = np.asarray(memory, dtype=float).ravel()
        return np.asarray(command, dtype=float).ravel()
