"""Where a fleet's work runs: in this process, or on a Dask cluster, each flight's calls on the
process that keeps it.

:class:`InProcess` runs every call here (``--workers 0``). :class:`OnDask` runs on a Dask
cluster (the embedded local one by default, :func:`analysis.cluster.connect`): each flight's
diagnosis as a task on any worker (the scheduler spreads them), and the pooled fit's calls on a
:class:`~.flight.Host` actor per worker (a call goes straight to its worker: ~3 ms where a task
takes ~20, and the pooled fit makes hundreds). :class:`Flights` is the pooled context's service
(:class:`~.pooled.PooledContext`): one call per worker for all its flights, gathered in flight
order. A call that fails on its worker (the worker died, the flight is no longer kept there) is
tried once more after the flight is loaded again on a live worker.
"""

from __future__ import annotations

import logging
import threading

from . import flight as F

__all__ = ["InProcess", "OnDask", "Flights"]

log = logging.getLogger(__name__)


class _Later:
    """A call made when its result is asked for (so that a fleet run in this process stores each
    flight as it is done, before the next one starts)."""

    def __init__(self, fn, args):
        self.fn, self.args, self.done, self.value = fn, args, False, None

    def result(self):
        if not self.done:
            self.value, self.done = self.fn(*self.args), True
        return self.value


class InProcess:
    """Every call made in this process, when its result is asked for."""

    workers = ["local"]
    #: no worker beside this process: the pooled fit's independent fits run one after another
    parallel = False

    def submit(self, fn, *args):
        return _Later(fn, args)

    def call(self, worker: str, name: str, *args):
        return _Later(getattr(F, name), args)

    def as_completed(self, futures):
        return iter(futures)

    def cancel(self, futures) -> None:
        return None


class OnDask:
    """Tasks on the cluster of ``client`` (impure: every call runs), and a host actor per worker."""

    parallel = True

    def __init__(self, client):
        self.client = client
        self.hosts: dict = {}
        self._lock = threading.Lock()  # the pooled fit calls from several threads

    @property
    def workers(self) -> list:
        return sorted(self.client.scheduler_info().get("workers", {}))

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def _host(self, worker: str):
        with self._lock:
            if worker not in self.hosts:
                fut = self.client.submit(F.Host, workers=[worker], allow_other_workers=False, actor=True)
                self.hosts[worker] = fut.result()
            return self.hosts[worker]

    def call(self, worker: str, name: str, *args):
        try:
            return self._host(worker).call(name, *args)
        except Exception:
            self.hosts.pop(worker, None)
            raise

    def forget(self, worker: str) -> None:
        self.hosts.pop(worker, None)

    def as_completed(self, futures):
        from distributed import as_completed

        return as_completed(list(futures))

    def cancel(self, futures) -> None:
        self.client.cancel(list(futures))


class Flights:
    """The flights of a pooled fit where they are kept.

    Parameters
    ----------
    runner : InProcess or OnDask
    jobs : list of FlightJob
        In flight order.
    delays : list of float
        Each flight's command delay, held in its nominal model.
    where : list of str
        The worker to keep each flight on.
    """

    def __init__(self, runner, jobs: list, delays: list, where: list):
        self.runner, self.jobs, self.delays, self.where = runner, jobs, delays, list(where)
        self.keys = [j.key for j in jobs]

    @property
    def parallel(self) -> bool:
        """Workers run beside this process: independent fits may call them at once."""
        return bool(getattr(self.runner, "parallel", False))

    def _groups(self, indices) -> dict:
        out: dict = {}
        for i in indices:
            out.setdefault(self.where[i], []).append(i)
        return out

    def _reload(self, indices) -> None:
        live = self.runner.workers
        for i in indices:
            if getattr(self.runner, "forget", None):
                self.runner.forget(self.where[i])
            if self.where[i] not in live:
                self.where[i] = live[i % len(live)]
            log.warning("reloading flight %s on %s", self.jobs[i].name, self.where[i])
            self.runner.call(self.where[i], "load_flight", self.jobs[i], self.delays[i]).result()

    def _grouped(self, indices, name: str, args_of) -> dict:
        """``name(*args_of(indices))`` on each worker for its flights; ``{i: answer}`` (each
        answer list in the order of the worker's indices). A failed group is tried once more."""
        indices = list(indices)
        out = {}
        for attempt in (0, 1):
            groups = self._groups(indices)
            futs = {}
            failed = []
            for w, idx in groups.items():
                try:
                    futs[w] = self.runner.call(w, name, *args_of(idx))
                except Exception:  # noqa: BLE001 - no host on that worker any more
                    if attempt:
                        raise
                    failed += idx
            for w, fut in futs.items():
                idx = groups[w]
                try:
                    answers = fut.result()
                except Exception:  # noqa: BLE001 - the worker died or lost the flight: load it again
                    if attempt:
                        raise
                    failed += idx
                    continue
                out.update(dict(zip(idx, answers)))
            if not failed:
                break
            self._reload(failed)
            indices = failed
        return out

    def load(self) -> None:
        """Keep every flight on its worker (made again where it is not kept yet)."""
        got = self._grouped(range(len(self.jobs)), "each",
                            lambda idx: ("load_flight", [(self.jobs[i], self.delays[i]) for i in idx]))
        self.where = [got[i] for i in range(len(self.jobs))]

    def each(self, name: str, args: list) -> list:
        """``flight.name(key, *args[i])`` on each flight's worker, in flight order."""
        got = self._grouped(range(len(self.jobs)), "each",
                            lambda idx: (name, [(self.keys[i], *args[i]) for i in idx]))
        return [got[i] for i in range(len(self.jobs))]

    def tables(self, cand, point, theta: dict) -> list:
        """Each flight's ``(A, b, c)`` of ``cand`` at ``(point, theta)``, in flight order
        (the candidate sent without its search functions)."""
        import dataclasses

        light = dataclasses.replace(cand, search=None, active=None)
        got = self._grouped(range(len(self.jobs)), "tables",
                            lambda idx: ([self.keys[i] for i in idx], light, point, theta))
        return [got[i] for i in range(len(self.jobs))]

    def rho(self, requests: dict) -> dict:
        """``{i: (P, segments)} -> {i: residuals}`` (:func:`.flight.residuals_of`)."""
        got = self._grouped(requests, "residuals_of",
                            lambda idx: ({self.keys[i]: requests[i] for i in idx}, [self.keys[i] for i in idx]))
        return got

    def release(self) -> None:
        """Forget the flights on their workers."""
        for w, idx in self._groups(range(len(self.jobs))).items():
            try:
                self.runner.call(w, "release", [self.keys[i] for i in idx]).result()
            except Exception:  # noqa: BLE001 - a worker gone has forgotten them already
                pass
