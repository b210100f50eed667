"""Benchmark: trim plus linearisation over 181 tilts of ``station``, ``dive`` and ``cruise``.

* ``trim_sweep_s``: the 543 trims (pitch scan, Newton polish with the exact Jacobian),
  linearisations (exact Jacobian, one mapped call per family) and eigen-analyses, with the
  CasADi Functions already built (best of 3). Target <= 1 s.
* ``trim_speedup_vs_scipy``: the same 543 trims and linearisations with
  ``scipy.optimize.root`` (``hybr``, finite-difference Jacobian) on the independent numpy rhs
  (:class:`model.numpy_rhs.NumpyModel`) and central finite differences for ``A`` and ``B``,
  measured in the same run. The baseline starts near each selected root (the CasADi solution
  with the pitch off by 2 deg and the thrusts by 5 %, about as far as the CasADi Newton starts
  from its scan) and is not charged for finding the roots (no scan), so the ratio understates
  the speed-up. The two must agree (``omega`` within 1e-6 relative) or the run fails.
* ``trim_functions_build_s``, ``trim_sweep_crossings_s``: the one-off build of the Functions,
  and the three sweeps with their crossings located (informational).
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.optimize import root

from analysis.linear import trim as trim_mod
from analysis.linear.stability import _build, sweep
from analysis.linear.trim import POINTS, Trimmer
from model.numpy_rhs import NumpyModel
from model.parameters import Parameters

FAMILIES = ("station", "dive", "cruise")
N_BETA = 181


def _ours(trimmer, params, betas):
    out = {}
    for pt in FAMILIES:
        out[pt] = _build(trimmer.solve_many(pt, betas), params, details=False)
    return out


class _NumpyTrim:
    """The trim equations of :mod:`analysis.linear.trim` on the numpy rhs."""

    def __init__(self, params: Parameters):
        self.model = NumpyModel(params.vector())
        self.params = params

    def residual(self, z, spec, beta, speed):
        x, u = self.point(z, spec, beta, speed)
        return self.model.rhs_euler(x, u, spec.medium)[6:12]

    def point(self, z, spec, beta, speed):
        K_T = trim_mod._thrust_coefficient(spec.medium, self.params)
        f, phi, theta = z[:4], z[4], z[5]
        u_sq = f / K_T
        omega = np.sign(u_sq) * np.sqrt(np.abs(u_sq))
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
        R = np.array([[ct, st * sf, cf * st], [0.0, cf, -sf], [-st, ct * sf, ct * cf]])  # psi = 0
        v_e = np.zeros(3) if spec.direction is None else speed * np.asarray(spec.direction)
        x = np.concatenate([[0.0, 0.0, spec.depth(self.params), phi, theta, 0.0], R.T @ v_e, np.zeros(3)])
        u = np.concatenate([omega, [beta], np.zeros(6)])
        return x, u

    def linearise(self, x, u, medium, h=1e-6):
        f = self.model.rhs_euler
        A = np.empty((12, 12))
        B = np.empty((12, 11))
        for j in range(12):
            d = np.zeros(12)
            d[j] = h * max(1.0, abs(x[j]))
            A[:, j] = (f(x + d, u, medium) - f(x - d, u, medium)) / (2 * d[j])
        for j in range(11):
            d = np.zeros(11)
            d[j] = h * max(1.0, abs(u[j]))
            B[:, j] = (f(x, u + d, medium) - f(x, u - d, medium)) / (2 * d[j])
        return A, B


def _baseline(params, betas, guesses):
    nt = _NumpyTrim(params)
    out = {}
    for pt in FAMILIES:
        spec = POINTS[pt]
        res = []
        for beta, z0 in zip(betas, guesses[pt]):
            if z0 is None:
                res.append(None)
                continue
            sol = root(nt.residual, z0, args=(spec, beta, spec.default_speed), method="hybr",
                       options={"xtol": 1e-13})
            x, u = nt.point(sol.x, spec, beta, spec.default_speed)
            A, B = nt.linearise(x, u, spec.medium)
            lam = np.linalg.eigvals(A)
            res.append((u[:4], lam))
        out[pt] = res
    return out


def _guesses(trimmer, betas):
    """The Newton starting points of the CasADi solve, for the selected root of each beta."""
    out = {}
    for pt in FAMILIES:
        rs = trimmer.solve_many(pt, betas)
        g = []
        for r in rs:
            if not r.exists:
                g.append(None)
                continue
            z = r.unknowns.copy()
            # perturb the solution into a start: pitch off by 2 deg, thrusts by 5 %
            z[5] += math.radians(2.0)
            z[:4] *= 1.05
            g.append(z)
        out[pt] = g
    return out


def run() -> list[dict]:
    params = Parameters()
    betas = np.linspace(-math.pi / 2, math.pi / 2, N_BETA)
    t0 = time.perf_counter()
    trimmer = Trimmer(params)
    trim_mod._functions()
    _ours(trimmer, params, betas[:2])  # builds the mapped Functions of the sizes used
    _ours(trimmer, params, betas)
    build = time.perf_counter() - t0
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        ours = _ours(trimmer, params, betas)
        times.append(time.perf_counter() - t0)
    ours_s = min(times)
    guesses = _guesses(trimmer, betas)
    t0 = time.perf_counter()
    base = _baseline(params, betas, guesses)
    base_s = time.perf_counter() - t0
    # agreement of the two
    worst = 0.0
    for pt in FAMILIES:
        for op, b in zip(ours[pt], base[pt]):
            if op.trim.exists and b is not None:
                worst = max(worst, float(np.max(np.abs(op.trim.omega - b[0]) / (1.0 + np.abs(op.trim.omega)))))
    if worst > 1e-6:
        raise AssertionError(f"CasADi and scipy trims disagree: max relative omega difference {worst:.3g}")
    t0 = time.perf_counter()
    for pt in FAMILIES:
        sweep(pt, n=N_BETA, params=params, crossings=True)
    full_s = time.perf_counter() - t0
    n_pts = N_BETA * len(FAMILIES)
    return [
        {"name": "trim_sweep_s", "value": ours_s, "unit": "s", "target": 1.0, "meets": ours_s <= 1.0,
         "baseline": base_s, "ratio": base_s / ours_s, "points": n_pts},
        {"name": "trim_speedup_vs_scipy", "value": base_s / ours_s, "unit": "x", "target": None, "meets": None,
         "baseline": base_s, "ratio": base_s / ours_s, "agreement_omega_rel": worst},
        {"name": "trim_functions_build_s", "value": build, "unit": "s", "target": None, "meets": None},
        {"name": "trim_sweep_crossings_s", "value": full_s, "unit": "s", "target": None, "meets": None},
    ]


if __name__ == "__main__":
    for row in run():
        print(row)
