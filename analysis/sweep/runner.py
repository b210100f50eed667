"""Simulate runs through the FMU (fmpy, co-simulation): the worker side of a sweep.

:func:`run_batch` is the task a worker executes: it simulates a batch of runs on this process's
FMU instance (:mod:`analysis.sweep.fmu`) and returns their summary rows and, if asked, their
trajectories. A run that fails (an FMU error, a controller exception) or diverges (a non-finite
state, or a state beyond the spec's bounds) is stopped and recorded with its status and reason;
it never stops the batch.
"""

from __future__ import annotations

import io
import math
import os
import socket
import time
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
import pandas as pd
from fmpy.fmi2 import fmi2Integer, fmi2Real, fmi2ValueReference

from . import metrics as M
from .fmu import FmuSession, session
from .plan import RunConfig, run_config
from .schedule import OMEGA, build_input_plan
from .spec import Bounds, SweepSpec

__all__ = ["OUTPUTS", "SimSettings", "BatchResult", "simulate", "run_batch", "batch_result", "summary_frame", "STATUSES"]

OUTPUTS = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
#: ``ok``: reached the duration within bounds; ``diverged``: non-finite or beyond the bounds;
#: ``failed``: an error (FMU, controller) stopped it.
STATUSES = ("ok", "diverged", "failed")
#: The ``worker`` column (host and process): where a run ran; with ``wall_s`` the only
#: columns that depend on where and when a sweep runs.
_WORKER = f"{socket.gethostname()}:{os.getpid()}"


@dataclass(frozen=True)
class SimSettings:
    """What every run of a sweep shares."""

    duration: float
    step: float
    interp: str
    closed_loop: bool
    bounds: Bounds
    target: tuple[float, float, float] | None
    trajectories: bool


@dataclass
class BatchResult:
    """The result of :func:`run_batch`, serialised on the worker (the driver only writes bytes).

    Attributes
    ----------
    runs : list of int
    summary : bytes
        Parquet of one row per run: ``run, seed, status, diverged, message``, the metrics,
        ``wall_s``, ``worker``, and the run's value of every varied variable.
    trajectories : bytes or None
        Parquet of ``run, t, x ... r, medium`` at every communication point (if asked).
    counts : dict
        Runs per status.
    seconds : float
        Wall time of the batch on the worker.
    started : float
        When it started on the worker (Unix time), for a look at the workers' utilisation.
    """

    runs: list
    summary: bytes
    trajectories: bytes | None
    counts: dict
    seconds: float
    started: float = math.nan


def to_parquet(df: pd.DataFrame) -> bytes:
    """``df`` as Parquet bytes."""
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return buf.getvalue()


def summary_frame(rows: Sequence[dict]) -> pd.DataFrame:
    """Summary rows as a frame with fixed dtypes (integer metrics as int64)."""
    df = pd.DataFrame(list(rows))
    for k in ("n_switches", "final_medium"):
        df[k] = df[k].astype(np.int64)
    return df


def batch_result(rows: Sequence[dict], trajs: Sequence[pd.DataFrame], seconds: float,
                 started: float = math.nan) -> BatchResult:
    """Pack summary rows and trajectories into a :class:`BatchResult`."""
    df = summary_frame(rows)
    counts = {k: int((df["status"] == k).sum()) for k in STATUSES}
    traj = to_parquet(pd.concat(trajs, ignore_index=True)) if trajs else None
    return BatchResult([int(r) for r in df["run"]], to_parquet(df), traj, counts, seconds, started)


def _divergence(t: float, y: Sequence[float], b: Bounds) -> str | None:
    if not math.isfinite(sum(y)):
        bad = [n for n, v in zip(OUTPUTS, y) if not math.isfinite(v)]
        return f"non-finite state ({', '.join(bad)}) at t = {t:.4g} s"
    pos = math.hypot(y[0], y[1], y[2])
    if pos > b.position:
        return f"position |(x, y, z)| = {pos:.4g} m beyond the bound {b.position:g} m at t = {t:.4g} s"
    speed = math.hypot(y[6], y[7], y[8])
    if speed > b.speed:
        return f"speed |(u, v, w)| = {speed:.4g} m/s beyond the bound {b.speed:g} m/s at t = {t:.4g} s"
    rate = math.hypot(y[9], y[10], y[11])
    if rate > b.rate:
        return f"body rate |(p, q, r)| = {rate:.4g} rad/s beyond the bound {b.rate:g} rad/s at t = {t:.4g} s"
    return None


class _ClosedLoop:
    """The standard mission's controller for a run (one per believed parameter set, reused)."""

    _cache: dict = {}

    def __init__(self, cfg: RunConfig):
        from analysis.mission import Controller, Mission, standard_mission
        from model.parameters import Parameters

        key = None if cfg.believed is None else tuple(sorted(cfg.believed.items()))
        ctrl = self._cache.get(key)
        if ctrl is None:
            if len(self._cache) > 8:
                self._cache.clear()
            ctrl = self._cache[key] = Controller(Parameters(cfg.believed) if cfg.believed else None)
        base = standard_mission()
        dx = np.asarray(cfg.offset, dtype=float)
        wps = tuple(replace(w, pos=tuple(float(v) for v in np.asarray(w.pos) + dx)) for w in base.waypoints)
        ctrl.mission = Mission(wps, base.duration, base.initial_state)
        ctrl.reset()
        self.controller = ctrl

    def reference(self, times: np.ndarray) -> np.ndarray:
        return np.array([self.controller.mission.reference(float(t))[0] for t in times])


class _Reader:
    """``fmi2GetReal``/``fmi2GetInteger`` of fixed value references into preallocated arrays
    (fmpy's ``getReal`` builds both ctypes arrays at every call)."""

    def __init__(self, slave, real_vr: Sequence[int], int_vr: Sequence[int]):
        self._s = slave
        self._rv = (fmi2ValueReference * len(real_vr))(*real_vr)
        self._r = (fmi2Real * len(real_vr))()
        self._iv = (fmi2ValueReference * len(int_vr))(*int_vr)
        self._i = (fmi2Integer * len(int_vr))()

    def reals(self) -> list:
        self._s.fmi2GetReal(self._s.component, self._rv, len(self._rv), self._r)
        return self._r[:]

    def ints(self) -> list:
        self._s.fmi2GetInteger(self._s.component, self._iv, len(self._iv), self._i)
        return self._i[:]


def simulate(sess: FmuSession, st: SimSettings, cfg: RunConfig) -> tuple[dict, pd.DataFrame | None]:
    """Simulate one run; return its summary row (and trajectory if ``st.trajectories``)."""
    t0 = time.perf_counter()
    vr = sess.vr
    ip = build_input_plan(cfg.knots, st.duration, st.step, st.interp, sess.starts)
    chan_vr = [vr[n] for n in ip.names]
    out_vr = [vr[n] for n in OUTPUTS] + [vr["t_switch"]]
    int_vr = [vr["medium"], vr["n_switch"]]
    ctl_vr = [vr[n] for n in OMEGA] + [vr["beta"]]
    times, changed = ip.times, ip.changed
    n = len(times)
    T, Y, MED = np.full(n, np.nan), np.full((n, 12), np.nan), np.full(n, -1, dtype=np.int64)
    switches: list = []
    status, message, done, n_switch = "ok", "", 0, 0
    loop = None
    t = 0.0
    try:
        if st.closed_loop:
            loop = _ClosedLoop(cfg)
        s = sess.slave()
        s.setupExperiment(startTime=0.0, stopTime=st.duration)
        names = [k for k in cfg.params if k in vr]  # Table I values the FMU has (not the effects')
        s.setReal([vr[k] for k in names], [cfg.params[k] for k in names])
        if chan_vr:
            s.setReal(chan_vr, list(ip.values[0]))
        s.enterInitializationMode()
        s.exitInitializationMode()
        read = _Reader(s, out_vr, int_vr)
        y = read.reals()
        med, n_switch = read.ints()
        T[0], Y[0], MED[0], done = 0.0, y[:12], med, 1
        message = _divergence(0.0, y, st.bounds) or ""
        if message:
            status = "diverged"
        for k in range(n - 1):
            if status != "ok":
                break
            t = float(times[k])
            if loop is not None:
                s.setReal(ctl_vr, [float(v) for v in loop.controller(t, Y[k], int(MED[k]))])
            cols = changed.get(k)
            if cols:
                s.setReal([chan_vr[j] for j in cols], [float(ip.values[k, j]) for j in cols])
            s.doStep(t, float(times[k + 1]) - t)
            y = read.reals()
            med2, n2 = read.ints()
            if n2 != n_switch:
                switches += M.expand_switches(y[12], int(MED[k]), med2, n2 - n_switch)
            n_switch = n2
            T[k + 1], Y[k + 1], MED[k + 1], done = times[k + 1], y[:12], med2, k + 2
            problem = _divergence(float(times[k + 1]), y, st.bounds)
            if problem:
                status, message = "diverged", problem
    except Exception as exc:  # noqa: BLE001 - a failed run is recorded, never fatal
        status = "failed"
        log = "; ".join(m for m in sess.messages if not m.startswith("[OK]"))
        message = f"{type(exc).__name__}: {exc} (in the step from t = {t:.4g} s)" + (f"; FMU log: {log}" if log else "")
        sess.discard()
    tr = M.Trajectory(T[:done], Y[:done], MED[:done], switches, n_switch if done else -1)
    row = _summary_row(cfg, status, message, tr, _reference(st, loop, tr.t))
    row["wall_s"] = time.perf_counter() - t0
    return row, (_trajectory_frame(cfg.index, tr) if st.trajectories else None)


def _reference(st: SimSettings, loop: _ClosedLoop | None, times: np.ndarray) -> np.ndarray | None:
    """The reference position at each sample: the spec's target, else the mission's (closed loop)."""
    if st.target is not None:
        return np.tile(np.asarray(st.target, dtype=float), (len(times), 1))
    if loop is not None and len(times):
        return loop.reference(times)
    return None


def _summary_row(cfg: RunConfig, status: str, message: str, tr: M.Trajectory, ref) -> dict:
    row = {"run": cfg.index, "seed": cfg.seed, "status": status, "diverged": status == "diverged",
           "message": message}
    row.update(M.compute(tr, ref) if len(tr.t) else M.empty())
    row["wall_s"] = math.nan
    row["worker"] = _WORKER
    row.update(cfg.drawn)
    return row


def _trajectory_frame(index: int, tr: M.Trajectory) -> pd.DataFrame:
    df = pd.DataFrame(tr.y, columns=list(OUTPUTS))
    df.insert(0, "t", tr.t)
    df.insert(0, "run", np.full(len(tr.t), index, dtype=np.int64))
    df["medium"] = tr.medium
    return df


def run_batch(fmu_data: bytes, fmu_sha: str, st: SimSettings, spec: SweepSpec,
              rows: Sequence[tuple[int, dict]]) -> BatchResult:
    """Simulate a batch of runs on this process's instance of the FMU (the task of a worker).

    Parameters
    ----------
    fmu_data : bytes
        The ``.fmu`` archive (unzipped once per process, keyed by ``fmu_sha``).
    fmu_sha : str
        Its SHA-256.
    st : SimSettings
    spec : SweepSpec
        The sweep (its fixed values; sent once to each worker).
    rows : sequence of (int, dict)
        Each run's index and varied values (:meth:`Plan.rows`).

    Returns
    -------
    BatchResult
    """
    t0, started = time.perf_counter(), time.time()
    sess = session(fmu_data, fmu_sha)
    out, trajs = [], []
    for index, drawn in rows:
        row, traj = simulate(sess, st, run_config(spec, index, drawn))
        out.append(row)
        if traj is not None:
            trajs.append(traj)
    return batch_result(out, trajs, time.perf_counter() - t0, started)
