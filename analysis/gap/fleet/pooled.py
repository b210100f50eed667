"""The flights of a fleet as one set of segments: the pooled fit context.

:class:`PooledContext` presents the interface of :class:`~analysis.gap.causes.fitting.FitContext`
that the causes stage reads (``seg``, ``table``, ``rho``, ``rho0``, ``chi0``, ``excess``,
``null_variance``, ``prep``, ``res``, ``evidence``, ...) over many flights, each of which keeps its
own :class:`FitContext` (its noise floor, surface, medium sequence and command delay: a flight's
nominal model holds its own ``delay_s``) where it was prepared, in a worker process
(:mod:`.flight`). Here:

* the segments of every flight are one set (:class:`PooledSegments`, interval indices offset flight
  by flight), and **the folds are the flights**: fold ``i`` holds flight ``i``'s cross-validation
  segments, so every held-out score is leave one flight out; each flight's extrapolation segments
  stay the extrapolation hold-out;
* every per-segment array (the nominal model's residual ``rho0``, its chi-square, the excess in the
  significant bins, ...) is the flights' arrays concatenated in flight order;
* a candidate's per-segment normal equations (:meth:`PooledContext.table`) are computed by each
  flight's own context at the same parameters and stacked; the residuals of a plant
  (:meth:`PooledContext.rho`) likewise, each flight with its own nominal model;
* the samples the black-box ceiling and the plausible ranges read (:class:`PooledPrep`) are the
  flights' samples one after the other (times shifted so that they keep increasing).

The remote side is a :class:`Flights` service (local or on a Dask cluster, :mod:`.cluster`):
``tables(cand, point, theta)`` and ``rho(i, P, segments)``.
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass, field

import numpy as np

from model.parameters import Parameters

from ..causes.fitting import Table, correlated_variance
from ..evidence.segments import FoldQueries

__all__ = ["FlightData", "PooledSegments", "PooledPrep", "PooledRes", "PooledEvidence", "PooledWhere",
           "PooledContext", "flight_params"]


@dataclass
class FlightData:
    """What the driver holds of one flight's fit context (:func:`.flight.open_context`).

    Attributes
    ----------
    name : str
    start, stop : ndarray of int
        Interval range of each segment (the flight's own indices).
    fold : ndarray of int
        The flight's own fold of each segment (>= 0 cross-validation, -1 extrapolation, -2 unused).
    guard : int
    seg_medium : ndarray of int
        Dominant medium of each segment (it sets the noise's correlation).
    rho0, sig : list of ndarray
        Per segment: the nominal model's residual in floor units (rows x 6) and the significant
        bins (rows x 6 bool).
    chi0, noise, excess, n_sig : ndarray
        Per segment, as :class:`~analysis.gap.causes.fitting.FitContext`.
    corr, kappa, floor_se : ndarray
        The flight's noise correlation (3, 6, 2M + 1), ``kappa`` and ``floor_se`` (3, 6).
    usable : ndarray (N - 1,) of bool
    t, h, y_smooth, cmd, medium, zone : ndarray
        The samples (``h`` by interval).
    delay_s : float
        The command delay held in the flight's nominal model.
    energy : ndarray (6, 3)
        Excess in the significant bins by DOF and zone (the ``where`` of the fleet).
    """

    name: str
    start: np.ndarray
    stop: np.ndarray
    fold: np.ndarray
    guard: int
    seg_medium: np.ndarray
    rho0: list
    sig: list
    chi0: np.ndarray
    noise: np.ndarray
    excess: np.ndarray
    n_sig: np.ndarray
    corr: np.ndarray
    kappa: np.ndarray
    floor_se: np.ndarray
    usable: np.ndarray
    t: np.ndarray
    h: np.ndarray
    y_smooth: np.ndarray
    cmd: np.ndarray
    medium: np.ndarray
    zone: np.ndarray
    delay_s: float = 0.0
    energy: np.ndarray = field(default_factory=lambda: np.zeros((6, 3)))

    @property
    def n(self) -> int:
        """Samples."""
        return len(self.t)


def flight_params(P: Parameters, flight: FlightData) -> Parameters:
    """A pooled plant ``P`` as flight ``flight`` flies it: with the flight's own command delay
    (delays stay per flight; the pooled candidates never fit ``delay_s``)."""
    return P if P["delay_s"] == flight.delay_s else P.replace(delay_s=flight.delay_s)


class PooledSegments(FoldQueries):
    """The segments of every flight as one set, the folds being the flights (fold ``i``: flight
    ``i``'s cross-validation segments; the queries of :class:`~analysis.gap.evidence.segments.FoldQueries`).

    Parameters
    ----------
    flights : list of FlightData
    offsets : list of int
        Index of each flight's first sample (and interval) in the pooled arrays.
    """

    def __init__(self, flights: list, offsets: list):
        self.flight = np.concatenate([np.full(len(f.start), i, dtype=int) for i, f in enumerate(flights)])
        self.local = np.concatenate([np.arange(len(f.start)) for f in flights])
        self.start = np.concatenate([f.start + o for f, o in zip(flights, offsets)])
        self.stop = np.concatenate([f.stop + o for f, o in zip(flights, offsets)])
        self.guards = np.concatenate([np.full(len(f.start), f.guard, dtype=int) for f in flights])
        #: each segment's fold within its own flight
        self.own_fold = np.concatenate([f.fold for f in flights])
        own = self.own_fold
        self.fold = np.where(own >= 0, self.flight, own)
        self.n_folds = len(flights)

    def of_flights(self, flights) -> np.ndarray:
        """Cross-validation segments of the flights given (indices)."""
        return np.flatnonzero((self.fold >= 0) & np.isin(self.flight, list(flights)))

    def rows(self, seg: int, guarded: bool = True) -> np.ndarray:
        """Pooled interval indices of a segment (without its flight's guards by default)."""
        g = int(self.guards[seg]) if guarded else 0
        return np.arange(self.start[seg] + g, max(self.start[seg] + g, self.stop[seg] - g))


class PooledPrep:
    """The flights' samples one after the other, for what reads samples across segments (the
    black-box ceiling's features, the plausible ranges): ``t h y_smooth cmd medium zone``, ``n``,
    ``params`` (the fleet's nominal model). Each flight's times are shifted to follow the one
    before; the interval joining two flights is in no segment."""

    def __init__(self, flights: list, params: Parameters):
        t, h = [], []
        end = 0.0
        for i, f in enumerate(flights):
            dt = float(np.median(f.h)) if len(f.h) else 0.01
            t.append(f.t - f.t[0] + end)
            end = float(t[-1][-1]) + dt
            h.append(f.h if i == len(flights) - 1 else np.r_[f.h, dt])
        self.t = np.concatenate(t)
        self.h = np.concatenate(h)
        self.y_smooth = np.concatenate([f.y_smooth for f in flights])
        self.cmd = np.concatenate([f.cmd for f in flights])
        self.medium = np.concatenate([f.medium for f in flights])
        self.zone = np.concatenate([f.zone for f in flights])
        self.params = params

    @property
    def n(self) -> int:
        return len(self.t)


@dataclass
class PooledRes:
    """What the causes stage reads of the residuals across flights: ``usable`` by pooled interval
    (False on the joins), and the largest ``kappa`` and ``floor_se`` of any flight."""

    usable: np.ndarray
    kappa: np.ndarray
    floor_se: np.ndarray


@dataclass
class PooledWhere:
    """The fleet's residual map (:func:`.pooledmap.pooled_map`): ``where`` shares, whether any
    bin is significant, the largest significance."""

    where: list
    significant: bool
    max_z: float
    energy: np.ndarray


@dataclass
class PooledEvidence:
    """The evidence of a fleet as the causes stage reads it (``where``, ``prep``, ``res``)."""

    where: PooledWhere
    prep: PooledPrep
    res: PooledRes


#: Fits asking the workers at once (:meth:`PooledContext.map`: each table call keeps every worker
#: busy with its flights; several in flight fill the gaps: a worker done with its flights, this
#: process solving).
THREADS = 3


class PooledContext:
    """The fit context of a fleet (module docstring).

    Parameters
    ----------
    flights : list of FlightData
        In flight order.
    service : Flights
        Computes each flight's tables and residuals where its context lives.
    params : Parameters
        The fleet's nominal model (each flight's own holds its delay).
    where : PooledWhere
    """

    def __init__(self, flights: list, service, params: Parameters, where: PooledWhere):
        self.flights = flights
        self.service = service
        self.nominal = params
        offsets = np.cumsum([0] + [f.n for f in flights[:-1]]).astype(int).tolist()
        self.offsets = offsets
        self.seg = PooledSegments(flights, offsets)
        self.prep = PooledPrep(flights, params)
        usable = np.concatenate([np.r_[f.usable, False] for f in flights])[:-1]
        self.res = PooledRes(usable, np.max([f.kappa for f in flights], axis=0),
                             np.max([f.floor_se for f in flights], axis=0))
        self.evidence = PooledEvidence(where, self.prep, self.res)
        self.rho0 = [r for f in flights for r in f.rho0]
        self.sig = [s for f in flights for s in f.sig]
        self.chi0 = np.concatenate([f.chi0 for f in flights])
        self.noise = np.concatenate([f.noise for f in flights])
        self.excess = np.concatenate([f.excess for f in flights])
        self.n_sig = np.concatenate([f.n_sig for f in flights])
        self.medium = np.concatenate([f.seg_medium for f in flights])
        self.calls = {"tables": 0, "rho": 0}
        self._count = threading.Lock()  # fits made in several threads
        # the black box's forests grow in this process while the workers wait: on as many of its
        # cores as there are workers (the same forest, :func:`~analysis.gap.causes.ceiling.ceiling`)
        self.service_parallel = bool(getattr(service, "parallel", False))
        workers = getattr(getattr(service, "runner", None), "workers", ())
        self.ceiling_jobs = min(os.cpu_count() or 1, max(len(workers), 1)) if self.service_parallel else 1

    def map(self, fn, items) -> list:
        """``[fn(x) for x in items]``: with workers beside this process, :data:`THREADS` at a time
        (independent fits, each asking the flights: several in flight fill the workers' gaps),
        the results in the order of ``items``."""
        items = list(items)
        if not self.service_parallel or len(items) <= 1:
            return [fn(x) for x in items]
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=min(THREADS, len(items)), thread_name_prefix="fleet-fit") as pool:
            return list(pool.map(fn, items))

    def table(self, cand, point, theta: dict) -> Table:
        """Per-segment normal equations of ``cand`` at ``(point, theta)``: each flight's own,
        stacked in flight order."""
        with self._count:
            self.calls["tables"] += 1
        parts = self.service.tables(cand, point, theta)
        A = np.concatenate([p[0] for p in parts])
        b = np.concatenate([p[1] for p in parts])
        c = np.concatenate([p[2] for p in parts])
        return Table(point, dict(theta), A, b, c)

    def rho(self, P: Parameters, segments, support=("all",)) -> list:
        """Normalised residuals of plant ``P`` on the given pooled segments (each flight with its
        own command delay), in the order given. ``support`` (where the terms act, as
        :meth:`~analysis.gap.causes.fitting.FitContext.rho`) is not used: every interval is
        evaluated, which gives the same residuals."""
        with self._count:
            self.calls["rho"] += 1
        segments = [int(s) for s in segments]
        out: dict = {}
        by_flight: dict = {}
        for s in segments:
            by_flight.setdefault(int(self.seg.flight[s]), []).append(s)
        requests = {i: (flight_params(P, self.flights[i]), [int(self.seg.local[s]) for s in segs])
                    for i, segs in by_flight.items()}
        answers = self.service.rho(requests)
        for i, segs in by_flight.items():
            for s, r in zip(segs, answers[i]):
                out[s] = r
        return [out[s] for s in segments]

    def null_variance(self, seg: int, d: np.ndarray) -> float:
        """Variance under pure noise of ``sum rho0 . d`` for a change ``d`` of segment ``seg``:
        ``d' C d`` with its flight's noise correlation in the segment's medium (as
        :meth:`~analysis.gap.causes.fitting.FitContext.null_variance`)."""
        return correlated_variance(self.flights[int(self.seg.flight[seg])].corr[self.medium[seg]], d)
