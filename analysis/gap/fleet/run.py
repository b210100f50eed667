"""Run a fleet: every flight diagnosed in parallel, then the flights fitted together.

1. **the flights** (:func:`collect`): the logs given, a folder's ``*.csv`` and ``*.ulg`` in name
   order; each read once here (its bytes go to the worker, its SHA-256 names it in the store);
2. **each flight alone**, in parallel (:func:`.flight.diagnose_flight`): as ``alioth diagnose``;
   a refused flight is reported and skipped; each outcome stored as it comes
   (:class:`~.store.FleetStore`), those stored before not done again;
3. **the flights together**, once every flight is done (a fleet of at least two flights not
   refused): each flight kept on a worker (:meth:`~.cluster.Flights.load`), the fleet's residual
   map (:mod:`.pooledmap`), each flight's fit context opened there, the pooled context
   (:class:`~.pooled.PooledContext`), the fleet's causes (:func:`~.vehicle.diagnose_vehicle`), the
   flights' own fits and the change points (:mod:`.changes`); stored.

Local processes by default (an embedded Dask cluster of one worker per core), a Dask cluster with
``scheduler``, this process with ``workers = 0``: the same JSON on all three, but for the timings.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from tqdm import tqdm

from ..errors import LogNotFoundError
from . import flight as F
from .changes import by_flights, change_points, fleet_fits
from .cluster import Flights, InProcess, OnDask
from .options import FleetOptions
from .pooled import PooledContext
from .pooledmap import fleet_where, pooled_map
from .record import fleet_json, flight_entry, vehicle_json
from .store import FleetStore, fleet_digest
from .vehicle import PER_FLIGHT, diagnose_vehicle

__all__ = ["LOG_SUFFIXES", "FleetResult", "collect", "run_fleet"]

LOG_SUFFIXES = (".csv", ".ulg")


@dataclass
class FleetResult:
    """What :func:`run_fleet` did.

    Attributes
    ----------
    json : dict
        The fleet's JSON (CONTRACTS).
    jobs : list of FlightJob
    ran, stored : int
        Flights diagnosed by this call, and found stored.
    vehicle_stored : bool
        The fleet's own diagnosis was found stored.
    seconds : dict
        Wall time of each phase (s).
    """

    json: dict
    jobs: list
    ran: int
    stored: int
    vehicle_stored: bool
    seconds: dict


def collect(paths) -> list[Path]:
    """The logs of a fleet: files as given, a folder's ``*.csv`` and ``*.ulg`` in name order.

    Raises
    ------
    LogNotFoundError
        For a path that does not exist, a folder without logs, or two logs of the same name.
    """
    out = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(q for q in p.iterdir() if q.is_file() and q.suffix.lower() in LOG_SUFFIXES)
            if not found:
                raise LogNotFoundError(f"folder {str(p)!r} holds no flight log (*.csv, *.ulg)")
            out += found
        elif p.is_file():
            out.append(p)
        else:
            raise LogNotFoundError(f"flight log {str(p)!r} does not exist")
    names = [p.name for p in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise LogNotFoundError(f"two logs of a fleet share the name {dup[0]!r}: give each flight its own name")
    return out


def _jobs(paths: list, options: FleetOptions) -> list:
    jobs = []
    for p in paths:
        data = p.read_bytes()
        jobs.append(F.FlightJob(p.name, hashlib.sha256(data).hexdigest(), data, options))
    return jobs


def _diagnose_flights(runner, jobs, store: FleetStore, progress: bool) -> tuple[list, int]:
    """Every flight's outcome (stored, or diagnosed now and stored as it comes)."""
    outcomes: dict = {}
    todo = []
    for j in jobs:
        got = store.flight(j.key)
        if got is not None:
            outcomes[j.key] = {**got, "worker": None}
        else:
            todo.append(j)
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), unit="flight", desc="fleet: flights",
               disable=not progress, dynamic_ncols=True)
    refused = sum(1 for o in outcomes.values() if o["diagnosis"] is None)
    futs = [runner.submit(F.diagnose_flight, j) for j in todo]
    try:
        for fut in runner.as_completed(futs):
            o = asdict(fut.result())
            if not o["error"]:
                store.put_flight(o["key"], {k: v for k, v in o.items() if k != "worker"})
            outcomes[o["key"]] = o
            refused += o["diagnosis"] is None
            bar.set_postfix({"refused": refused}, refresh=False)
            bar.update(1)
    except BaseException:
        runner.cancel(futs)
        raise
    finally:
        bar.close()
    return [outcomes[j.key] for j in jobs], len(todo)


def _placement(runner, jobs, outcomes) -> list:
    """The worker to keep each flight on: where it was diagnosed (if kept there), else the worker
    with the fewest samples so far (by log size)."""
    workers = runner.workers
    load = dict.fromkeys(workers, 0)
    where = []
    for j, o in zip(jobs, outcomes):
        w = o.get("worker")
        if w not in load or o.get("delay_s", 0.0):
            w = min(workers, key=lambda x: (load[x], workers.index(x)))
        load[w] += len(j.data)
        where.append(w)
    return where


def _pooled(runner, jobs, outcomes, options: FleetOptions, progress: bool) -> tuple[dict, list, dict]:
    """The fleet's own diagnosis of the accepted flights: ``(vehicle JSON, changes, seconds)``."""
    t0 = time.perf_counter()
    bar = tqdm(total=4, unit="step", desc="fleet: together", disable=not progress, dynamic_ncols=True)
    delays = [float(o["delay_s"]) for o in outcomes]
    service = Flights(runner, jobs, delays, _placement(runner, jobs, outcomes))
    try:
        service.load()
        bar.update(1)
        stats = service.each("flight_bins", [()] * len(jobs))
        sig, max_z = pooled_map(stats)
        data = service.each("open_context", [(j.name, sig) for j in jobs])
        any_flight = any(s.max_z > 4.0 for s in stats)
        where = fleet_where([d.energy for d in data], max_z, any_flight)
        ctx = PooledContext(data, service, options.parameters(), where)
        t1 = time.perf_counter()
        bar.update(1)
        v = diagnose_vehicle(ctx, with_ceiling=options.settings.ceiling, window_s=options.window_s,
                             max_windows=options.max_windows)
        t2 = time.perf_counter()
        bar.update(1)
        att = v.attribution
        named = list(att.causes) + [c for o in outcomes for c in o["diagnosis"]["causes"]]
        fits = fleet_fits(att, ctx, [e for e in dict.fromkeys(named) if e not in PER_FLIGHT])
        by_k = by_flights(att.joint, ctx) if att.joint is not None else []
        changes = change_points(fits["params"], fits["effect"])
        if changes:
            c = changes[0]
            att.notes.append(f"{c['param']} ({c['effect']}) changes from flight {c['flight']} on ({c['before']:.4g} -> "
                             f"{c['after']:.4g}, {c['z']:.1f} standard errors): the flights before and after are not "
                             f"one vehicle; diagnose them apart")
        bar.update(1)
        timings = {"evidence": t1 - t0, "causes": t2 - t1, "changes": time.perf_counter() - t2}
        return vehicle_json(v, fits, by_k, timings), changes, timings
    finally:
        bar.close()
        service.release()


def run_fleet(paths, options: FleetOptions | None = None, *, store=None, scheduler=None,
              workers: int | None = None, progress: bool = True, restart: bool = False) -> FleetResult:
    """Diagnose a fleet (module docstring) and return its JSON.

    Parameters
    ----------
    paths : sequence of path
        Logs (CSV or ULog) and folders of logs, in the fleet's order.
    options : FleetOptions, optional
    store : path, optional
        The store folder (:mod:`.store`); default ``fleet.parts`` in the working folder.
    scheduler : str or distributed.Client, optional
        A Dask scheduler's address, or a client; default an embedded local cluster.
    workers : int, optional
        Workers of the embedded cluster (default one per core); ``0``: this process, no Dask.
    progress : bool
        tqdm bars on stderr.
    restart : bool
        Forget what the store holds.

    Raises
    ------
    LogNotFoundError
        A log missing, a folder without logs, two logs of one name.
    ValueError
        Fewer than two logs.
    """
    from analysis.cluster import connect

    t0 = time.perf_counter()
    options = options or FleetOptions()
    logs = collect(paths)
    if len(logs) < 2:
        raise ValueError(f"a fleet needs at least two flight logs but got {len(logs)}")
    if workers is not None and workers < 0:
        raise ValueError(f"--workers must be >= 0 but was {workers}")
    jobs = _jobs(logs, options)
    st = FleetStore(store or "fleet.parts", restart)
    seconds: dict = {}
    client, close = (None, None) if workers == 0 else connect(scheduler, workers)
    runner = InProcess() if client is None else OnDask(client)
    try:
        t1 = time.perf_counter()
        outcomes, ran = _diagnose_flights(runner, jobs, st, progress)
        seconds["flights"] = time.perf_counter() - t1
        ok = [(j, o) for j, o in zip(jobs, outcomes) if o["diagnosis"] is not None]
        digest = fleet_digest([j.key for j, _ in ok], options.fleet_digest())
        stored = st.fleet(digest)
        vehicle, changes, notes = None, [], []
        if len(ok) < 2:
            notes.append(f"{len(ok)} flight(s) not refused: the fleet's own diagnosis needs two or more")
        elif stored is not None:
            vehicle, changes = stored["vehicle"], stored["changes"]
        else:
            t2 = time.perf_counter()
            vehicle, changes, _ = _pooled(runner, [j for j, _ in ok], [o for _, o in ok], options, progress)
            seconds["together"] = time.perf_counter() - t2
            st.put_fleet(digest, {"vehicle": vehicle, "changes": changes})
    finally:
        if close is not None:
            close()
    entries = [flight_entry(o, str(st.root / "flights" / f"{j.key}.json") if o["diagnosis"] is not None else None)
               for j, o in zip(jobs, outcomes)]
    seconds["total"] = time.perf_counter() - t0
    extra = {"fleet": {"flights": len(jobs), "refused": sum(e["refused"] is not None for e in entries),
                       "store": str(st.root), "digest": digest, "notes": notes},
             "timings_s": {k: round(v, 3) for k, v in seconds.items()}}
    return FleetResult(fleet_json(entries, vehicle, changes, extra), jobs, ran, len(jobs) - ran,
                       stored is not None, seconds)
