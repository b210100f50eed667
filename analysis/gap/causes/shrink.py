"""How far the gap shrinks: re-simulate held-out windows with and without the fitted effect.

Multiple shooting on held-out data: each window of ``window`` seconds starts from the logged
(smoothed) state, with the lag states of the model under test taken from its filtered
commands (:mod:`analysis.gap.plant.inputs`), and is simulated open loop with the logged commands
(:class:`analysis.mission.simulate.Simulator`: RK4, the medium switched at the located depth
crossing). The simulation error is the RMS over the window of the velocity error of the hub
of a rotor, ``sqrt(|dv|^2 + l^2 |domega|^2)`` (m/s, ``l`` the half wheelbase): one SI number
that weighs linear and angular velocity errors by the rotor arm; the report also gives each
DOF alone. Windows of a fold are simulated with the parameters fitted without that fold;
those of the extrapolation hold-out with the all-training fit.

The floor of the simulation error, what sensor noise alone leaves, is estimated by
simulating the fitted model twice per window, from the smoothed state and from it perturbed
by the smoothed state's own noise, plus the noise of the smoothed log compared with. The same
perturbation shows where the open-loop hybrid model is chaotic (a propeller meeting the
surface at air speeds): a window is cut where the noise alone makes its simulation diverge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from analysis.mission.simulate import Simulator, rk4_step_function
from model.compiled import compiled
from model.parameters import Parameters

from ..evidence.prepare import Prepared
from ..evidence.residuals import DOFS
from ..evidence.segments import Segments
from ..evidence.where import ZONES
from ..plant.engine import plant_states

__all__ = ["Window", "ShrinkResult", "windows_of", "simulate_window", "simulate_windows", "shrink", "ILL_FACTOR",
           "FOCUS_SHARE", "window_weights", "focus_of"]

#: A window is cut where the noise alone moves its simulation by more than ILL_FACTOR times the
#: median window's RMS and more than ILL_FLOOR (m/s); left out if less than a fifth remains.
ILL_FACTOR = 10.0
ILL_FLOOR = 0.05
#: The gap is measured on the windows that hold this share of the weights, largest first.
FOCUS_SHARE = 0.9


@dataclass(frozen=True)
class Window:
    """A held-out simulation window: samples ``start .. start + n``, its fold and zone."""

    start: int
    n: int
    fold: int
    zone: int


@dataclass
class ShrinkResult:
    """Simulation errors on held-out windows before and after adding the fitted effect.

    Attributes
    ----------
    windows : list of Window
        The windows kept (cut where the simulation turns chaotic).
    before, after : ndarray (n_windows, 6)
        Mean square velocity error per DOF and window (SI units squared).
    floor : ndarray (n_windows, 6)
        Mean square error from the sensor noise alone.
    lever : float
        Arm ``l`` weighing angular errors (m).
    traces : dict
        A few windows' time series for the report: ``index -> (t, log, before, after)``.
    """

    windows: list
    before: np.ndarray
    after: np.ndarray
    floor: np.ndarray
    lever: float
    traces: dict = field(default_factory=dict)
    dropped: int = 0
    focus: np.ndarray | None = None
    window_s: float = 1.0

    def _combined(self, ms: np.ndarray, mask=None) -> float:
        if mask is not None and mask.any():
            ms = ms[mask]
        if len(ms) == 0:
            return float("nan")
        w = np.array([1, 1, 1, self.lever**2, self.lever**2, self.lever**2])
        return float(math.sqrt(np.mean(ms @ w)))

    @property
    def gap_before(self) -> float:
        """RMS hub velocity error of the nominal model over the gap's windows (m/s)."""
        return self._combined(self.before, self.focus)

    @property
    def gap_after(self) -> float:
        """RMS hub velocity error with the fitted effect over the gap's windows (m/s)."""
        return self._combined(self.after, self.focus)

    @property
    def gap_floor(self) -> float:
        return self._combined(self.floor, self.focus)

    def overall(self) -> dict:
        """Before, after and floor over every window (not only the gap's)."""
        return {"before": self._combined(self.before), "after": self._combined(self.after),
                "floor": self._combined(self.floor), "windows": len(self.windows)}

    @property
    def shrink(self) -> float:
        """``1 - after / before``."""
        b = self.gap_before
        return float(1.0 - self.gap_after / b) if b > 0 else 0.0

    def gap(self) -> dict:
        """CONTRACTS' ``gap``: the simulation error above the noise floor, before and after
        (``shrink = 1 - after / before``), with the raw errors, the floor and the windows."""
        fl = self.gap_floor
        before = math.sqrt(max(self.gap_before**2 - fl**2, 0.0))
        after = math.sqrt(max(self.gap_after**2 - fl**2, 0.0))
        shr = 1.0 - after / before if before > 0 else 0.0
        return {"before": before, "after": after, "shrink": shr, "raw_before": self.gap_before,
                "raw_after": self.gap_after, "floor": fl, "unit": "m/s (rotor hub velocity, RMS)",
                "window_s": self.window_s,
                "windows": int(self.focus.sum()) if self.focus is not None else len(self.windows),
                "windows_ill_conditioned": self.dropped, "all_windows": self.overall()}

    def table(self) -> list[dict]:
        """Per DOF and zone: ``dof, medium, before, after, shrink`` (RMS, SI units)."""
        zones = np.array([w.zone for w in self.windows])
        out = []
        for zn in range(3):
            m = zones == zn
            if not m.any():
                continue
            for d, dof in enumerate(DOFS):
                b = float(math.sqrt(self.before[m, d].mean()))
                a = float(math.sqrt(self.after[m, d].mean()))
                out.append({"dof": dof, "medium": ZONES[zn], "before": b, "after": a,
                            "shrink": float(1 - a / b) if b > 0 else 0.0, "windows": int(m.sum())})
        return out


def windows_of(prep: Prepared, seg: Segments, window: float = 1.5, max_windows: int = 240,
               through_surface: bool = False) -> list[Window]:
    """Non-overlapping windows inside the held-out segments (every CV segment is held out by
    its fold; the extrapolation segments by fold -1), at most ``max_windows``, evenly spread;
    each ends before the first untrusted sample (:attr:`Prepared.untrusted`; with
    ``through_surface``, before the first sample after a plunge only: the windows cross the
    surface, to measure a switching law), and is left out if less than a fifth remains."""
    dt = float(np.median(prep.h))
    n = max(10, int(round(window / dt)))
    stop = prep.plunge if through_surface else prep.untrusted
    untrusted = stop if stop is not None else np.zeros(prep.n, dtype=bool)
    out = []
    for s in np.flatnonzero(seg.used):
        a, b = int(seg.start[s]), int(seg.stop[s])
        for k in range(a, b - n, n):
            # a window ends where the data cannot check a model (the medium unknown): from a
            # plausible switching law to another the simulation would part for no fault of it
            bad = np.flatnonzero(untrusted[k:k + n + 1])
            m = int(bad[0]) - 1 if len(bad) else n
            if m < max(2, n // 5):
                continue
            zone = int(np.bincount(prep.zone[k:k + m], minlength=3).argmax())
            out.append(Window(k, m, int(seg.fold[s]), zone))
    if len(out) > max_windows:
        pick = np.unique(np.linspace(0, len(out) - 1, max_windows).round().astype(int))
        out = [out[i] for i in pick]
    return out


def simulate_window(prep: Prepared, sim: Simulator, P: Parameters, win: Window, inputs=None,
                    perturb: np.ndarray | None = None) -> np.ndarray:
    """Body velocities (n, 6) simulated open loop over a window (after each interval)."""
    omega, beta, cmd = inputs if inputs is not None else (*prep.actual_inputs(P), prep.commands_of(P))
    k0 = win.start
    y0 = prep.y_smooth[k0].copy()
    if perturb is not None:
        y0 = y0 + perturb
    x = plant_states(y0[None, :], omega[k0][None, :], np.array([beta[k0]]))[0]
    medium = int(prep.medium_for(P)[k0])
    out = np.empty((win.n, 6))
    u = np.zeros(11)
    for j in range(win.n):
        k = k0 + j
        u[:5] = cmd[k]
        x, medium, _ = sim.advance(x, medium, u, float(prep.h[k]))
        if not np.all(np.isfinite(x)):
            out[j:] = np.nan
            break
        out[j] = x[7:13]
    return out


#: Windows advanced together by one call of the compiled RK4 step (the last call padded).
BATCH = 128


@lru_cache(maxsize=None)
def _batched_step(rhs_name: str):
    """The simulator's RK4 step (:func:`~analysis.mission.simulate.rk4_step_function`) mapped
    over :data:`BATCH` states and compiled: per state the same operations as the scalar step."""
    return compiled(rk4_step_function(rhs_name, 1).map(BATCH, "serial"))


def _window_start(prep: Prepared, P: Parameters, win: Window, inputs, perturb):
    """Initial plant state and medium of a window (as :func:`simulate_window`)."""
    omega, beta, _ = inputs
    y0 = prep.y_smooth[win.start].copy()
    if perturb is not None:
        y0 = y0 + perturb
    x = plant_states(y0[None, :], omega[win.start][None, :], np.array([beta[win.start]]))[0]
    return x, int(prep.medium_for(P)[win.start])


def _step_all(step, x, u, p, medium, dt) -> tuple[np.ndarray, np.ndarray]:
    """One RK4 step of every row (states ``x`` (J, 18), inputs ``u`` (J, 11), parameters ``p``
    (J, NP), media and step lengths (J,)), :data:`BATCH` rows a call."""
    xn, mn = np.empty_like(x), np.empty(len(x))
    for s in range(0, len(x), BATCH):
        e = min(len(x), s + BATCH)
        k = e - s
        X, U, Pm = (np.zeros((BATCH, a.shape[1])) for a in (x, u, p))
        X[:, 3] = 1.0  # the padding: a level vehicle at rest
        Pm[:] = p[s]
        M, H = np.zeros(BATCH), np.full(BATCH, dt[s])
        X[:k], U[:k], Pm[:k], M[:k], H[:k] = x[s:e], u[s:e], p[s:e], medium[s:e], dt[s:e]
        xo, mo = step(X.ravel(), U.ravel(), Pm.ravel(), M, H)
        xn[s:e] = xo.reshape(BATCH, -1)[:k]
        mn[s:e] = mo[:k]
    return xn, mn


def simulate_windows(prep: Prepared, jobs: list) -> list[np.ndarray]:
    """:func:`simulate_window` of many windows at once, to the last bit the same.

    Parameters
    ----------
    prep : Prepared
    jobs : list of tuple
        ``(sim, P, win, inputs, perturb)``, the arguments of :func:`simulate_window` (``inputs``
        given), every ``sim`` a :class:`~analysis.mission.simulate.Simulator` of the same model
        Function and step.

    Notes
    -----
    The windows advance together interval by interval, each interval in the simulator's
    substeps (:meth:`Simulator.advance`), every substep of all windows one batched call of the
    compiled RK4 step. An interval in which a window's medium changes is integrated again from
    its start by the window's own simulator, which locates the crossing: the scalar path,
    exactly. The Python loop of a scalar simulation per substep is what this saves.
    """
    if not jobs:
        return []
    sims = [j[0] for j in jobs]
    assert len({(s.rhs_name, s.max_step) for s in sims}) == 1, "one model Function and step"
    step = _batched_step(sims[0].rhs_name)
    max_step = sims[0].max_step
    starts = [_window_start(prep, P, w, inp, pert) for _, P, w, inp, pert in jobs]
    x = np.array([s[0] for s in starts])
    medium = np.array([s[1] for s in starts], dtype=int)
    p = np.array([np.asarray(s.params.vector(), dtype=float) for s in sims])  # what each sim steps with
    begin = np.array([w.start for _, _, w, _, _ in jobs])
    length = np.array([w.n for _, _, w, _, _ in jobs])
    n_max = int(length.max())
    cmd = np.zeros((len(jobs), n_max, 5))  # each window's commands, as its plant receives them
    for i, (_, _, w, inputs, _) in enumerate(jobs):
        cmd[i, :w.n] = inputs[2][w.start:w.start + w.n]
    out = np.full((len(jobs), n_max, 6), np.nan)  # NaN from where a simulation fails
    alive = np.ones(len(jobs), dtype=bool)
    u = np.zeros((len(jobs), 11))
    for j in range(n_max):
        act = np.flatnonzero(alive & (j < length))
        if not len(act):
            break
        u[act, :5] = cmd[act, j]
        _advance_interval(step, sims, x, medium, u, p, act, prep.h[begin[act] + j], max_step)
        ok = np.isfinite(x[act]).all(axis=1)
        alive[act[~ok]] = False
        out[act[ok], j] = x[act[ok], 7:13]
    return [out[i, :n] for i, n in enumerate(length)]


def _advance_interval(step, sims, x, medium, u, p, act, h, max_step) -> None:
    """Advance the rows ``act`` of ``x`` and ``medium`` (in place) over their intervals ``h``
    with ``u`` held, as :meth:`Simulator.advance` does (its substeps, its crossings)."""
    h = np.asarray(h, dtype=float)
    nsub = np.maximum(1, np.ceil(h / max_step - 1e-9).astype(int))
    dt = h / nsub
    x0, m0 = x[act].copy(), medium[act].copy()
    xs, ms = x0.copy(), m0.copy()
    crossed = np.zeros(len(act), dtype=bool)
    for i in range(int(nsub.max())):
        go = np.flatnonzero((i < nsub) & ~crossed)
        if not len(go):
            break
        rows = act[go]
        xn, mn = _step_all(step, xs[go], u[rows], p[rows], ms[go].astype(float), dt[go])
        changed = mn.astype(int) != ms[go]
        crossed[go[changed]] = True
        keep = go[~changed]
        xs[keep] = xn[~changed]
    for c in np.flatnonzero(crossed):  # the crossing located by the window's own simulator
        a = act[c]
        xc, mc, _ = sims[a].advance(x0[c], int(m0[c]), u[a].copy(), float(h[c]))
        xs[c], ms[c] = xc, mc
    x[act], medium[act] = xs, ms


def shrink(prep: Prepared, seg: Segments, fitted_by_fold: dict, fitted_all: Parameters,
           window: float = 1.0, max_windows: int = 240, n_traces: int = 4, seed: int = 0,
           significant: np.ndarray | None = None, excess: np.ndarray | None = None,
           focus_share: float = FOCUS_SHARE, noise=None, base_by_fold: dict | None = None,
           base_all: Parameters | None = None, only_focus: bool = False,
           through_surface: bool = False) -> ShrinkResult:
    """Simulation errors of the nominal (or a base) and the fitted model on the held-out windows.

    Parameters
    ----------
    prep : Prepared
    seg : Segments
    fitted_by_fold : dict
        Fold -> the plant's Parameters fitted without that fold.
    fitted_all : Parameters
        The all-training fit (for the extrapolation hold-out).
    window : float
        Window length (s).
    max_windows : int
    n_traces : int
        Windows kept as time series for the report.
    seed : int
        Seed of the floor's perturbations.
    significant : ndarray (N - 1, 6) of bool, optional
        The residual map's significant bins by interval and DOF.
    excess : ndarray (N - 1, 6), optional
        The residual's energy above the floor, ``z^2 - 1``. With ``significant``, the gap is
        measured on the windows that hold ``focus_share`` of the significant excess, largest
        first: where the gap lies (all windows if there is none).
    noise : NoiseModel, optional
        The logged states' noise (:mod:`analysis.gap.evidence.noise`); default: white, of
        ``prep.sigma``.
    base_by_fold, base_all : optional
        The model "before" (as ``fitted_by_fold``, ``fitted_all``); default the nominal one:
        a further cause is measured against the causes before it.
    only_focus : bool
        Simulate only the windows that hold ``focus_share`` of the weights as planned (before
        any is cut where it turns chaotic): the gate of a cause, which reads the focus only.
    through_surface : bool
        Windows cross the surface (:func:`windows_of`): a switching law is in the model.
    """
    nominal = prep.params
    wins = windows_of(prep, seg, window, max_windows, through_surface)
    if only_focus and significant is not None and excess is not None and wins:
        keep = _focus(wins, np.where(significant, excess, 0.0).sum(axis=1), focus_share)
        if keep is not None:
            wins = [w for w, k in zip(wins, keep) if k]
    sims: dict = {}
    inputs: dict = {}

    def sim_of(P):
        key = tuple(P.vector())
        if key not in sims:
            sims[key] = Simulator(P, "plant_rhs")
            inputs[key] = (*prep.actual_inputs(P), prep.commands_of(P))
        return sims[key], inputs[key]

    rng = np.random.default_rng(seed)
    from scipy.signal import savgol_filter

    sg = max(5, int(round(0.21 / float(np.median(prep.h))))) | 1
    c0 = savgol_filter(np.eye(sg)[:, sg // 2], sg, 2)
    if noise is None:
        sigma_s = prep.sigma * math.sqrt(float(np.sum(c0**2)))  # noise of the smoothed state
    else:  # coloured noise is not averaged away by the smoothing
        sigma_s = np.array([noise.filtered_sigma(j, c0) for j in range(12)])
    lever = np.array([1, 1, 1, nominal["l"] ** 2, nominal["l"] ** 2, nominal["l"] ** 2])

    def model_of(w, by_fold, every):
        return every if w.fold < 0 else by_fold.get(w.fold, every)

    # every window's simulations (before and after, from the smoothed state and perturbed by
    # the noise drawn window by window) planned first, then run together (simulate_windows)
    jobs, plans = [], []
    for w in wins:
        P = model_of(w, fitted_by_fold, fitted_all)
        Pb = nominal if base_all is None else model_of(w, base_by_fold or {}, base_all)
        same = tuple(P.vector()) == tuple(Pb.vector())
        s0, i0 = sim_of(Pb)
        s1, i1 = sim_of(P)
        noise = rng.standard_normal(12) * sigma_s
        first = len(jobs)
        jobs += [(s0, Pb, w, i0, None), (s0, Pb, w, i0, noise)]
        if not same:
            jobs += [(s1, P, w, i1, None), (s1, P, w, i1, noise)]
        plans.append((w, first, same))
    sims_out = simulate_windows(prep, jobs)
    runs = []
    for w, first, same in plans:
        ref = prep.y_smooth[w.start + 1:w.start + 1 + w.n, 6:12]
        vb, vb_noisy = sims_out[first], sims_out[first + 1]
        va, va_noisy = (vb, vb_noisy) if same else (sims_out[first + 2], sims_out[first + 3])
        pb = (vb_noisy - vb) ** 2
        pa = pb if same else (va_noisy - va) ** 2
        div = np.sqrt(np.maximum(pb @ lever, pa @ lever))  # hub-velocity divergence from the noise
        runs.append((w, ref, vb, va, pa, np.where(np.isfinite(div), div, np.inf)))
    # where the sensor noise alone changes a simulation by far more than usual (the hybrid
    # model's surface switching makes some open-loop windows chaotic) the window cannot measure
    # a model error from there on: it is cut at that sample, and left out if less than a fifth
    # of it remains (counted)
    typical = np.array([float(np.sqrt(np.mean(r[5][np.isfinite(r[5])] ** 2))) if np.isfinite(r[5]).any() else np.inf
                        for r in runs])
    med = float(np.median(typical[np.isfinite(typical)])) if np.isfinite(typical).any() else 0.0
    limit = max(ILL_FACTOR * med, ILL_FLOOR)
    kept, before, after, floor, traces = [], [], [], [], {}
    for w, ref, vb, va, pa, div in runs:
        bad = np.flatnonzero(~(div <= limit) | ~np.isfinite(vb).all(axis=1) | ~np.isfinite(va).all(axis=1))
        n = int(bad[0]) if len(bad) else w.n
        if n < max(2, w.n // 5):
            continue
        kept.append(Window(w.start, n, w.fold, w.zone))
        before.append(np.mean((vb[:n] - ref[:n]) ** 2, axis=0))
        after.append(np.mean((va[:n] - ref[:n]) ** 2, axis=0))
        floor.append(np.mean(pa[:n], axis=0) + sigma_s[6:12] ** 2)
        traces[len(kept) - 1] = (prep.t[w.start + 1:w.start + 1 + n], ref[:n], vb[:n], va[:n])
    before, after, floor = (np.array(x).reshape(-1, 6) for x in (before, after, floor))
    idx = np.arange(len(kept))
    # a few windows for the report: the worst before, the worst after, and spread ones
    if len(idx):
        eb, ea = before @ lever, after @ lever
        chosen = {int(np.argmax(eb)), int(np.argmax(ea))}
        chosen |= set(np.linspace(0, len(idx) - 1, max(n_traces - 2, 0)).round().astype(int).tolist())
    else:
        chosen = set()
    out = ShrinkResult(kept, before, after, floor, float(nominal["l"]), {k: v for k, v in traces.items() if k in chosen})
    out.dropped = int(len(wins) - len(kept))
    out.window_s = float(window)
    if significant is not None and excess is not None and len(idx):
        out.focus = _focus(out.windows, np.where(significant, excess, 0.0).sum(axis=1), focus_share)
    return out


def window_weights(windows, weights: np.ndarray) -> np.ndarray:
    """Each window's share of the (non-negative) ``weights`` by interval."""
    return np.array([max(float(weights[w.start:w.start + w.n].sum()), 0.0) for w in windows])


def focus_of(ew: np.ndarray, share: float) -> np.ndarray | None:
    """The windows of weights ``ew`` that hold ``share`` of them, largest first (ties in the
    windows' order); None where they hold none."""
    if not ew.sum() > 0:
        return None
    order = np.argsort(-ew, kind="stable")
    cum = np.cumsum(ew[order]) / ew.sum()
    out = np.zeros(len(ew), dtype=bool)
    out[order[:int(np.searchsorted(cum, share) + 1)]] = True
    return out


def _focus(windows, weights: np.ndarray, share: float) -> np.ndarray | None:
    """The windows that hold ``share`` of the (non-negative) ``weights`` by interval, largest
    first; None where the windows hold none."""
    return focus_of(window_weights(windows, weights), share)
