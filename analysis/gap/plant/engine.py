"""Batched, compiled evaluation of the plant's accelerations over all samples of a log.

The diagnosis evaluates the model (the plant of :mod:`model.effects` with the nominal or a
candidate's parameters: with every effect parameter at its default the plant is the paper's
model exactly) at every logged state and input, often, and needs its Jacobian with respect to
some parameters for the fits. :class:`Engine` maps ``plant_rhs`` over chunks of samples with
CasADi's ``Function.map``, compiles the result to C once (:func:`model.compiled.compiled`, disk
cache) and calls it on numpy arrays: about 0.5 us per sample for the accelerations.

The Jacobian is compiled per set of parameter columns a fit asks for (its entries selected from
the one full symbolic Jacobian, so every value is the full Jacobian's to the last bit): a
candidate's few columns cost about as much as the accelerations, the full 75 columns five times
more.
"""

from __future__ import annotations

import hashlib
import threading
from functools import lru_cache

import casadi as ca
import numpy as np

from model import functions
from model.compiled import FastFunction, compiled
from model.parameters import NAMES

__all__ = ["Engine", "CHUNK", "plant_states", "euler_to_quat_np"]

#: Samples per call of the mapped Functions (the last chunk is padded).
CHUNK = 4096
NP = len(NAMES)


@lru_cache(maxsize=None)
def _symbolic():
    """The plant's accelerations ``plant_rhs[7:13]`` in symbols ``(x, u, p, m)``, and their full
    dense Jacobian in ``p`` (built once: a column subset selects from it)."""
    f = functions.get("plant_rhs")
    x = ca.SX.sym("x", 18)
    u = ca.SX.sym("u", 11)
    p = ca.SX.sym("p", NP)
    m = ca.SX.sym("m")
    acc = f(x, u, p, m)[7:13]
    return (x, u, p, m), acc, ca.densify(ca.jacobian(acc, p))


@lru_cache(maxsize=None)
def _function(columns: tuple | None = None) -> ca.Function:
    """The compiled accelerations over :data:`CHUNK` samples, with the Jacobian's ``columns``
    (sorted parameter indices) if given: one per process."""
    args, acc, jac = _symbolic()
    if columns is None:
        g = ca.Function("gap_acc", list(args), [acc])
    else:
        # selecting the entries keeps only their own nodes of the full Jacobian's expression
        # graph: the same operations in the same order, fewer of them
        # transposed: each sample's block is (6, len(columns)) row-major, the layout of the result
        tag = hashlib.sha256(np.asarray(columns, dtype=np.int64).tobytes()).hexdigest()[:10]
        g = ca.Function(f"gap_acc_jac_{tag}", list(args), [acc, jac[:, list(columns)].T])
    return compiled(g.map(CHUNK, "serial")).function


#: Each thread's call buffers of the compiled Functions (:class:`_Buffered` is not thread-safe).
_LOCAL = threading.local()


def _mapped(columns: tuple | None = None) -> "_Buffered":
    """:func:`_function` on this thread's own buffers (a diagnosis in each of several threads
    never writes into another's inputs)."""
    cache = getattr(_LOCAL, "buffers", None)
    if cache is None:
        cache = _LOCAL.buffers = {}
    if columns not in cache:
        cache[columns] = _Buffered(_function(columns))
    return cache[columns]


class _Buffered(FastFunction):
    """A mapped Function (:class:`~model.compiled.FastFunction`'s buffers) called on its input
    buffers as the caller fills them in place, not on copied arguments.

    Notes
    -----
    The parameter vector, the same for every chunk of a call (and often for several calls), is
    tiled into its buffer only when it changes (:meth:`set_params`): 75 values a sample, the
    largest input by far. Not thread-safe: one instance per thread.
    """

    def __init__(self, function: ca.Function):
        super().__init__(function)
        self.x = self._in[0].reshape(CHUNK, 18)
        self.u = self._in[1].reshape(CHUNK, 11)
        self.p = self._in[2].reshape(CHUNK, NP)
        self.m = self._in[3]
        self._p_key = None  # bytes of the parameter vector tiled in ``p``, None if per sample

    def set_params(self, pv: np.ndarray) -> None:
        """The same parameters ``pv`` (NP,) at every sample of the chunk (exact bytes compared:
        a -0.0 is not a 0.0)."""
        key = pv.tobytes()
        if key != self._p_key:
            self.p[:] = pv
            self._p_key = key

    def set_sample_params(self, pk: np.ndarray) -> None:
        """Per-sample parameters ``pk`` (k, NP) for the first ``k`` samples (the rest padded with
        the first row)."""
        k = len(pk)
        self.p[:k] = pk
        self.p[k:] = pk[0]
        self._p_key = None

    def __call__(self):
        self._trigger()
        return self._out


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


def plant_states(y: np.ndarray, omega: np.ndarray, beta: np.ndarray, quat: np.ndarray | None = None) -> np.ndarray:
    """Plant states (N, 18) from outputs ``y`` (N, 12) and the actual motor speeds and tilt
    (``quat``: the attitude quaternions of ``y`` if known, :func:`euler_to_quat_np`)."""
    n = len(y)
    x = np.empty((n, 18))
    x[:, 0:3] = y[:, 0:3]
    x[:, 3:7] = euler_to_quat_np(y[:, 3:6]) if quat is None else quat
    x[:, 7:13] = y[:, 6:12]
    x[:, 13:17] = omega
    x[:, 17] = beta
    return x


class Engine:
    """Accelerations ``nu_dot`` (and their parameter Jacobian) of the plant at many samples.

    Notes
    -----
    Inputs are row-major arrays: ``x`` (N, 18) plant states, ``u`` (N, 5 or 11) inputs (the
    external wrench is zero if only 5 columns are given), ``p`` (NP,) or (N, NP) parameter
    vectors, ``medium`` (N,) codes. The compiled Functions are shared by the Engines of a
    process, their call buffers are each thread's own.
    """

    def __init__(self):
        _mapped()  # compiled once, here rather than at the first call

    @staticmethod
    def _chunks(f: _Buffered, x, u, p, medium):
        """Fill ``f``'s buffers chunk by chunk; yields ``(s, e, k)`` (rows ``s:e``, ``k`` of them)."""
        n = len(x)
        p = np.asarray(p, dtype=float)
        per_sample = p.ndim == 2
        if not per_sample:
            f.set_params(np.ascontiguousarray(p))
        nu = u.shape[1]
        for s in range(0, n, CHUNK):
            e = min(n, s + CHUNK)
            k = e - s
            f.x[:k], f.u[:k, :nu], f.m[:k] = x[s:e], u[s:e], medium[s:e]
            f.u[:k, nu:] = 0.0
            if k < CHUNK:  # the padding: a level vehicle at rest in air
                f.x[k:] = 0.0
                f.x[k:, 3] = 1.0
                f.u[k:] = 0.0
                f.m[k:] = 0.0
            if per_sample:
                f.set_sample_params(p[s:e])
            yield s, e, k

    def acc(self, x, u, p, medium) -> np.ndarray:
        """Accelerations (N, 6) ``[u v w p q r]`` dot."""
        out = np.empty((len(x), 6))
        f = _mapped()
        for s, e, k in self._chunks(f, x, u, p, medium):
            out[s:e] = f()[0].reshape(CHUNK, 6)[:k]
        return out

    def acc_jac(self, x, u, p, medium, columns) -> tuple[np.ndarray, np.ndarray]:
        """Accelerations (N, 6) and their derivatives (N, 6, len(columns)) with respect to the
        parameters at indices ``columns`` of :data:`model.parameters.NAMES`."""
        columns = np.asarray(columns, dtype=int)
        compiled_cols, where = np.unique(columns, return_inverse=True)
        f = _mapped(tuple(int(c) for c in compiled_cols))
        nc = len(compiled_cols)
        same = np.array_equal(where, np.arange(nc))  # the columns asked for, in order, no repeat
        out = np.empty((len(x), 6))
        jac = np.empty((len(x), 6, len(columns)))
        for s, e, k in self._chunks(f, x, u, p, medium):
            a, J = f()
            out[s:e] = a.reshape(CHUNK, 6)[:k]
            # the mapped (transposed) Jacobian: sample j's (6, nc) block row-major at j*6*nc
            Jr = J.reshape(CHUNK, 6, nc)[:k]
            jac[s:e] = Jr if same else Jr[:, :, where]
        return out, jac
