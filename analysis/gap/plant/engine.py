"""Batched, compiled evaluation of the plant's accelerations over all samples of a log.

The diagnosis evaluates the model (the plant of :mod:`model.effects` with the nominal or a
candidate's parameters: with every effect parameter at its default the plant is the paper's
model exactly) at every logged state and input, often, and needs its Jacobian with respect to
the parameters for the fits. :class:`Engine` maps ``plant_rhs`` over chunks of samples with
CasADi's ``Function.map``, compiles the result to C once (:func:`model.compiled.compiled`, disk
cache) and calls it on numpy arrays: about 0.5 us per sample for the accelerations and 1.2 us
with the full parameter Jacobian, so a 1-hour log at 100 Hz takes under a second per pass.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from model import functions
from model.compiled import compiled
from model.parameters import NAMES

__all__ = ["Engine", "CHUNK", "plant_states", "euler_to_quat_np"]

#: Samples per call of the mapped Functions (the last chunk is padded).
CHUNK = 4096
NP = len(NAMES)


@lru_cache(maxsize=None)
def _mapped(kind: str):
    f = functions.get("plant_rhs")
    x = ca.SX.sym("x", 18)
    u = ca.SX.sym("u", 11)
    p = ca.SX.sym("p", NP)
    m = ca.SX.sym("m")
    acc = f(x, u, p, m)[7:13]
    if kind == "acc":
        g = ca.Function("gap_acc", [x, u, p, m], [acc])
    else:
        g = ca.Function("gap_acc_jac", [x, u, p, m], [acc, ca.densify(ca.jacobian(acc, p))])
    return compiled(g.map(CHUNK, "serial"))


def euler_to_quat_np(eul: np.ndarray) -> np.ndarray:
    """Unit quaternions ``[w x y z]`` (N, 4) of ZYX Euler angles (N, 3)."""
    h = 0.5 * eul
    cf, sf = np.cos(h[:, 0]), np.sin(h[:, 0])
    ct, st = np.cos(h[:, 1]), np.sin(h[:, 1])
    cp, sp = np.cos(h[:, 2]), np.sin(h[:, 2])
    return np.column_stack([
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    ])


def plant_states(y: np.ndarray, omega: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """Plant states (N, 18) from outputs ``y`` (N, 12) and the actual motor speeds and tilt."""
    n = len(y)
    x = np.empty((n, 18))
    x[:, 0:3] = y[:, 0:3]
    x[:, 3:7] = euler_to_quat_np(y[:, 3:6])
    x[:, 7:13] = y[:, 6:12]
    x[:, 13:17] = omega
    x[:, 17] = beta
    return x


class Engine:
    """Accelerations ``nu_dot`` (and their parameter Jacobian) of the plant at many samples.

    Notes
    -----
    Inputs are row-major arrays: ``x`` (N, 18) plant states, ``u`` (N, 5 or 11) inputs (the
    external wrench is zero if only 5 columns are given), ``p`` (57,) or (N, 57) parameter
    vectors, ``medium`` (N,) codes.
    """

    def __init__(self):
        self._acc = _mapped("acc")
        self._jac = None

    def _chunks(self, x, u, p, medium):
        n = len(x)
        u11 = np.zeros((n, 11))
        u11[:, : u.shape[1]] = u
        p = np.asarray(p, dtype=float)
        per_sample = p.ndim == 2
        pc = None if per_sample else np.tile(p[:, None], (1, CHUNK)).ravel("F")
        for s in range(0, n, CHUNK):
            e = min(n, s + CHUNK)
            k = e - s
            X = np.zeros((CHUNK, 18))
            X[:, 3] = 1.0
            U = np.zeros((CHUNK, 11))
            M = np.zeros(CHUNK)
            X[:k], U[:k], M[:k] = x[s:e], u11[s:e], medium[s:e]
            if per_sample:
                P = np.tile(p[0][None, :], (CHUNK, 1))
                P[:k] = p[s:e]
                P = P.ravel()
            else:
                P = pc
            yield s, e, k, X.ravel(), U.ravel(), P, M

    def acc(self, x, u, p, medium) -> np.ndarray:
        """Accelerations (N, 6) ``[u v w p q r]`` dot."""
        out = np.empty((len(x), 6))
        for s, e, k, X, U, P, M in self._chunks(x, u, p, medium):
            res = self._acc(X, U, P, M)
            out[s:e] = res.reshape(CHUNK, 6)[:k]
        return out

    def acc_jac(self, x, u, p, medium, columns) -> tuple[np.ndarray, np.ndarray]:
        """Accelerations (N, 6) and their derivatives (N, 6, len(columns)) with respect to the
        parameters at indices ``columns`` of :data:`model.parameters.NAMES`."""
        if self._jac is None:
            self._jac = _mapped("jac")
        columns = np.asarray(columns, dtype=int)
        out = np.empty((len(x), 6))
        jac = np.empty((len(x), 6, len(columns)))
        for s, e, k, X, U, P, M in self._chunks(x, u, p, medium):
            a, J = self._jac(X, U, P, M)
            out[s:e] = a.reshape(CHUNK, 6)[:k]
            # the mapped Jacobian is (6, NP*CHUNK) column-major: sample j holds columns j*NP..
            Jr = J.reshape(CHUNK, NP, 6)[:k]
            jac[s:e] = np.transpose(Jr[:, columns, :], (0, 2, 1))
        return out, jac
