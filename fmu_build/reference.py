"""A tight reference integration of a spec's CasADi model, to check the FMU against.

The right-hand side and the event indicators are compiled from the spec's CasADi Functions
(generated C, gcc, ctypes: a few microseconds a call) and integrated with scipy's
``solve_ivp`` (DOP853, rtol 1e-10 by default) over each communication interval with the
inputs held, as the FMU holds them. A depth crossing that changes the medium is located by
bisection on the dense output to 1e-13 s and the integration restarts there in the new medium,
with the same switching Function as the FMU. Nothing of the FMU's C code is used.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from .spec import ModelSpec

__all__ = ["CompiledModel", "ReferenceResult", "simulate_reference"]


class CompiledModel:
    """The spec's rhs and event indicators as compiled C, called through ctypes.

    Parameters
    ----------
    spec : ModelSpec
    p : array_like
        Parameter vector (held fixed).
    """

    def __init__(self, spec: ModelSpec, p):
        n = spec.sizes
        self.nx, self.nu, self.nz = n["nx"], n["nu"], n["nz"]
        self.p = np.ascontiguousarray(p, dtype=float)
        self.spec = spec
        x = ca.SX.sym("x", self.nx)
        u = ca.SX.sym("u", self.nu)
        pp = ca.SX.sym("p", n["np"])
        m = ca.SX.sym("medium")
        funcs = [
            ca.Function("ref_rhs", [x, u, pp, m], [spec.rhs(x, u, pp, m)]),
            ca.Function("ref_ind", [x, pp], [spec.indicators(x, pp)]),
        ]
        self._dir = tempfile.mkdtemp(prefix="fmu-ref-")
        gen = ca.CodeGenerator("ref.c")
        for f in funcs:
            gen.add(f)
        gen.generate(self._dir + "/")
        so = Path(self._dir) / "ref.so"
        cc = shutil.which("gcc") or shutil.which("cc")
        subprocess.run([cc, "-O2", "-fPIC", "-shared", "-o", str(so), str(Path(self._dir) / "ref.c"), "-lm"],
                       check=True, capture_output=True)
        self._lib = ctypes.CDLL(str(so))
        shutil.rmtree(self._dir, ignore_errors=True)
        sz_w = max(int(f.sz_w()) for f in funcs)
        sz_iw = max(int(f.sz_iw()) for f in funcs)
        self._w = np.zeros(max(1, sz_w))
        self._iw = np.zeros(max(1, sz_iw), dtype=np.int64)
        self._out = np.zeros(max(self.nx, self.nz))
        self._u = np.zeros(self.nu)
        self._m = np.zeros(1)
        for name in ("ref_rhs", "ref_ind"):
            fn = getattr(self._lib, name)
            fn.restype = ctypes.c_int
            fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int]
        self.calls = 0

    def _call(self, fn, args, n_out):
        arg = (ctypes.c_void_p * len(args))(*(a.ctypes.data for a in args))
        res = (ctypes.c_void_p * 1)(self._out.ctypes.data)
        fn(arg, res, self._iw.ctypes.data, self._w.ctypes.data, 0)
        return self._out[:n_out].copy()

    def set_inputs(self, u, medium: int) -> None:
        """Hold inputs ``u`` and the medium for the following calls."""
        self._u[:] = u
        self._m[0] = medium

    def rhs(self, t, x):
        """``xdot`` at ``x`` (signature of solve_ivp's ``fun``)."""
        self.calls += 1
        return self._call(self._lib.ref_rhs, [np.ascontiguousarray(x, dtype=float), self._u, self.p, self._m], self.nx)

    def indicators(self, x):
        """Event indicators at ``x``."""
        return self._call(self._lib.ref_ind, [np.ascontiguousarray(x, dtype=float), self.p], self.nz)

    def next_medium(self, medium: int, x) -> int:
        """The switching Function of the spec."""
        return int(round(float(self.spec.next_medium(medium, x, self.p))))


@dataclass
class ReferenceResult:
    """A reference trajectory at the communication points.

    Attributes
    ----------
    t : ndarray (N + 1,)
    x : ndarray (N + 1, nx)
    y : ndarray (N + 1, ny)
        Outputs of the spec at the states.
    medium : ndarray (N + 1,) of int
    switch_times : list of float
    rhs_calls : int
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    medium: np.ndarray
    switch_times: list
    rhs_calls: int


def _side(g):
    return np.asarray(g) >= 0.0


def simulate_reference(spec: ModelSpec, p, start, inputs, dt: float, t0: float = 0.0, rtol: float = 1e-10,
                       atol: float = 1e-12, event_tol: float = 1e-13, n_steps: int | None = None) -> ReferenceResult:
    """Integrate the spec's model with inputs held over each interval.

    Parameters
    ----------
    spec : ModelSpec
    p : array_like
        Parameters (in the order of the spec's ``p``).
    start : array_like
        The start vector ``s`` (``x_start`` ...), or its first elements (the others at their
        defaults in the spec's table, e.g. the 12 Euler-form starts of a plant spec).
    inputs : array_like (N, nu) or callable
        Inputs of each communication interval, or ``inputs(t, y, medium) -> u`` evaluated at
        the start of each interval on the reference's own outputs (a controller in the loop;
        a shorter ``u`` fills the first inputs, the rest are 0). The first interval's inputs
        are also those of the initial state (``initial_state(s, p, u)``), as in an FMU whose
        master sets them during initialisation.
    dt : float
        Communication step (s).
    n_steps : int, optional
        Number of intervals (required with a callable ``inputs``).
    t0 : float
    rtol, atol : float
        Tolerances of DOP853.
    event_tol : float
        Time bracket of a located crossing (s).

    Returns
    -------
    ReferenceResult
    """
    model = CompiledModel(spec, p)
    s_default = np.array([v.start for v in spec.table.of_kind("start")], dtype=float)
    given = np.asarray(start, dtype=float).ravel()
    if len(given) > len(s_default):
        raise ValueError(f"simulate_reference: expected at most {len(s_default)} start values but got {len(given)}")
    start = np.concatenate([given, s_default[len(given):]])
    if callable(inputs):
        if n_steps is None:
            raise ValueError("simulate_reference: n_steps is required with a callable inputs")
        controller, table = inputs, None
    else:
        table = np.atleast_2d(np.asarray(inputs, dtype=float))
        n_steps = len(table) if n_steps is None else n_steps

    def initial(u):
        x0 = np.asarray(spec.initial_state(start, model.p, u), dtype=float).ravel()
        return x0, model.next_medium(0, x0)

    def command(k, t, x, medium):
        if table is not None:
            return table[k]
        y = np.asarray(spec.outputs(x, np.zeros(model.nu), model.p), dtype=float).ravel()
        u = np.zeros(model.nu)
        cmd = np.asarray(controller(t, y, medium), dtype=float).ravel()
        u[: len(cmd)] = cmd
        return u

    # the first inputs are given during initialisation (as fmpy and fly_fmu do): states that
    # start at the inputs start at these (the outputs there do not depend on such states)
    x, medium = initial(np.zeros(model.nu))
    u_first = command(0, t0, x, medium) if n_steps > 0 else np.zeros(model.nu)
    x, medium = initial(u_first)
    ts, xs, media, switches = [t0], [x.copy()], [medium], []
    for k in range(n_steps):
        a, t1 = t0 + k * dt, t0 + (k + 1) * dt
        u = u_first if k == 0 else command(k, a, x, medium)
        while True:
            model.set_inputs(u, medium)
            sol = solve_ivp(model.rhs, (a, t1), x, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
            if not sol.success:
                raise RuntimeError(f"reference integration failed at t = {a}: {sol.message}")
            x_end = sol.y[:, -1]
            s0, s1 = _side(model.indicators(x)), _side(model.indicators(x_end))
            brackets = []
            for i in np.flatnonzero(s0 != s1):
                lo, hi = a, t1
                while hi - lo > event_tol:
                    mid = 0.5 * (lo + hi)
                    if _side(model.indicators(sol.sol(mid))[i]) == s0[i]:
                        lo = mid
                    else:
                        hi = mid
                brackets.append((hi, lo))
            brackets.sort()
            event = None
            for j, (hi, lo) in enumerate(brackets):
                # the first segment between crossings where the switching logic changes the medium,
                # then the change located on the switching logic itself
                right = max(hi, 0.5 * (hi + brackets[j + 1][1])) if j + 1 < len(brackets) else t1
                if model.next_medium(medium, sol.sol(right)) == medium:
                    continue
                while right - lo > event_tol:
                    mid = 0.5 * (lo + right)
                    if model.next_medium(medium, sol.sol(mid)) == medium:
                        lo = mid
                    else:
                        right = mid
                xc = sol.sol(right)
                event = (right, xc, model.next_medium(medium, xc))
                break
            if event is None:
                x = x_end
                break
            a, x, medium = event[0], np.asarray(event[1], dtype=float), event[2]
            switches.append(a)
        ts.append(t1)
        xs.append(x.copy())
        media.append(medium)
    X = np.array(xs)
    y = np.array([np.asarray(spec.outputs(xi, np.zeros(model.nu), model.p), dtype=float).ravel() for xi in X])
    return ReferenceResult(np.array(ts), X, y, np.array(media), switches, model.calls)
