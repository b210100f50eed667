"""CasADi Functions of the model, one per concern, every parameter symbolic.

Each Function takes the parameter vector ``p`` in the order of :data:`model.parameters.NAMES`
(``Parameters.vector()``), so the FMU can change any parameter at run time. Functions are
built once per process and cached; exact Jacobians come from ``Function.jacobian()`` or
:func:`rhs_jacobian`.

=====================  =====================================  ===============================
name                   inputs -> outputs                      what
=====================  =====================================  ===============================
``rhs``                x(13), u(11), p, medium -> xdot(13)     quaternion form, medium given
``rhs_air`` etc.       x(13), u(11), p -> xdot(13)             one medium each
``rhs_hybrid``         x(13), u(11), p -> xdot(13)             medium of (15) from depth
``rhs_euler``          x(12), u(11), p, medium -> xdot(12)     Euler form
``outputs``            x(13) -> y(12)                          states with Euler angles
``mass_matrix``        beta, p, medium -> M(6x6)               (7)
``restoring``          eta(6), beta, p, medium -> g(6)         (14)
``control_eff``        beta, p -> B_air(6x4), B_water(6x4)     (10)
``next_medium``        medium, z, p -> medium                  (15) with hysteresis
``event_indicators``   x(13), p -> (4)                         depth residuals
``plant_rhs``          x(18), u(11), p, medium -> xdot(18)     with the effects of
                                                              :mod:`model.effects`
``plant_outputs``      x(18) -> y(12)                          outputs of a plant state
=====================  =====================================  ===============================

The event indicators only read ``x[2]`` (the depth), so they serve the plant's state too.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca

from . import actuation, dynamics, effects, media, morphing, system
from .frames import rot_zyx
from .parameters import NAMES

__all__ = ["symbols", "get", "rhs_jacobian", "FUNCTION_NAMES"]

FUNCTION_NAMES = (
    "rhs",
    "rhs_air",
    "rhs_transition",
    "rhs_water",
    "rhs_hybrid",
    "rhs_euler",
    "outputs",
    "mass_matrix",
    "restoring",
    "control_eff",
    "morphing",
    "next_medium",
    "event_indicators",
    "plant_rhs",
    "plant_outputs",
)


def symbols():
    """Fresh SX symbols ``(x13, x12, u, p, P, medium)``; ``P`` maps names to elements of ``p``."""
    x = ca.SX.sym("x", system.NX_QUAT)
    xe = ca.SX.sym("x", system.NX_EULER)
    u = ca.SX.sym("u", system.NU)
    p = ca.SX.sym("p", len(NAMES))
    P = {n: p[i] for i, n in enumerate(NAMES)}
    medium = ca.SX.sym("medium")
    return x, xe, u, p, P, medium


@lru_cache(maxsize=None)
def get(name: str) -> ca.Function:
    """The model Function called ``name`` (see the module table)."""
    if name not in FUNCTION_NAMES:
        raise KeyError(f"unknown model function {name!r}; known: {', '.join(FUNCTION_NAMES)}")
    return _BUILDERS[name]()


def rhs_jacobian(name: str = "rhs") -> ca.Function:
    """``(x, u, p[, medium]) -> (xdot, d xdot/dx, d xdot/du)`` for a rhs Function, exact."""
    f = get(name)
    args = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    xdot = f(*args)
    return ca.Function(
        f"{name}_jac",
        args,
        [xdot, ca.jacobian(xdot, args[0]), ca.jacobian(xdot, args[1])],
        [f.name_in(i) for i in range(f.n_in())],
        ["xdot", "A", "B"],
    )


def _rhs():
    x, _, u, p, P, medium = symbols()
    return ca.Function("rhs", [x, u, p, medium], [system.rhs_quat(x, u, P, medium)],
                       ["x", "u", "p", "medium"], ["xdot"])


def _rhs_fixed(medium, name):
    def build():
        x, _, u, p, P, _m = symbols()
        return ca.Function(name, [x, u, p], [system.rhs_quat(x, u, P, medium)], ["x", "u", "p"], ["xdot"])

    return build


def _rhs_hybrid():
    x, _, u, p, P, _m = symbols()
    medium = media.medium_of_depth(x[2], P)
    return ca.Function("rhs_hybrid", [x, u, p], [system.rhs_quat(x, u, P, medium)], ["x", "u", "p"], ["xdot"])


def _rhs_euler():
    _, xe, u, p, P, medium = symbols()
    return ca.Function("rhs_euler", [xe, u, p, medium], [system.rhs_euler(xe, u, P, medium)],
                       ["x", "u", "p", "medium"], ["xdot"])


def _outputs():
    x = ca.SX.sym("x", system.NX_QUAT)
    return ca.Function("outputs", [x], [system.outputs_quat(x)], ["x"], ["y"])


def _mass_matrix():
    _, _, _, p, P, medium = symbols()
    beta = ca.SX.sym("beta")
    k, _ = dynamics.medium_flags(medium)
    return ca.Function("mass_matrix", [beta, p, medium], [ca.densify(dynamics.mass_matrix(beta, P, k))],
                       ["beta", "p", "medium"], ["M"])


def _restoring():
    _, _, _, p, P, medium = symbols()
    beta = ca.SX.sym("beta")
    eta = ca.SX.sym("eta", 6)
    k, _ = dynamics.medium_flags(medium)
    down_b = rot_zyx(eta[3], eta[4], eta[5])[2, :].T
    return ca.Function("restoring", [eta, beta, p, medium], [dynamics.restoring(down_b, beta, P, k)],
                       ["eta", "beta", "p", "medium"], ["g"])


def _control_eff():
    _, _, _, p, P, _m = symbols()
    beta = ca.SX.sym("beta")
    B0 = actuation.control_effectiveness(beta, P["K_0T"], P["K_0M"], P)
    B1 = actuation.control_effectiveness(beta, P["K_1T"], P["K_1M"], P)
    return ca.Function("control_eff", [beta, p], [ca.densify(B0), ca.densify(B1)],
                       ["beta", "p"], ["B_air", "B_water"])


def _morphing():
    _, _, _, p, P, _m = symbols()
    beta = ca.SX.sym("beta")
    return ca.Function(
        "morphing",
        [beta, p],
        [morphing.z_b(beta, P), morphing.z_g(beta, P), morphing.dz(beta, P),
         morphing.inertia_closed_form(beta, P), ca.densify(morphing.inertia_rigid_sum(beta, P))],
        ["beta", "p"],
        ["z_b", "z_g", "dz", "inertia", "inertia_sum"],
    )


def _next_medium():
    _, _, _, p, P, medium = symbols()
    z = ca.SX.sym("z")
    return ca.Function("next_medium", [medium, z, p], [media.next_medium(medium, z, P)],
                       ["medium", "z", "p"], ["medium_next"])


def _event_indicators():
    x, _, _, p, P, _m = symbols()
    return ca.Function("event_indicators", [x, p], [media.event_indicators(x[2], P)], ["x", "p"], ["ind"])


def _plant_rhs():
    _, _, u, p, P, medium = symbols()
    x = ca.SX.sym("x", effects.NX_PLANT)
    return ca.Function("plant_rhs", [x, u, p, medium], [effects.plant_rhs(x, u, P, medium)],
                       ["x", "u", "p", "medium"], ["xdot"])


def _plant_outputs():
    x = ca.SX.sym("x", effects.NX_PLANT)
    return ca.Function("plant_outputs", [x], [effects.plant_outputs(x)], ["x"], ["y"])


_BUILDERS = {
    "rhs": _rhs,
    "rhs_air": _rhs_fixed(dynamics.AIR, "rhs_air"),
    "rhs_transition": _rhs_fixed(dynamics.TRANSITION, "rhs_transition"),
    "rhs_water": _rhs_fixed(dynamics.WATER, "rhs_water"),
    "rhs_hybrid": _rhs_hybrid,
    "rhs_euler": _rhs_euler,
    "outputs": _outputs,
    "mass_matrix": _mass_matrix,
    "restoring": _restoring,
    "control_eff": _control_eff,
    "morphing": _morphing,
    "next_medium": _next_medium,
    "event_indicators": _event_indicators,
    "plant_rhs": _plant_rhs,
    "plant_outputs": _plant_outputs,
}
