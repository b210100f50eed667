"""Dask clusters for the analyses that run in parallel (``alioth sweep``, ``alioth fleet``): an
embedded local cluster, or a client of a running one.

:func:`connect` returns a client of the scheduler given (``--scheduler tcp://host:8786``), or of a
new quiet :class:`distributed.LocalCluster` of single-threaded worker processes (one per core by
default) started for the command and closed after it. An unreachable scheduler is a
:class:`SchedulerError` naming it.
"""

from __future__ import annotations

import logging
import os

__all__ = ["CONNECT_TIMEOUT", "SchedulerError", "worker_environ", "local_cluster", "connect", "n_workers"]

CONNECT_TIMEOUT = "20s"


class SchedulerError(ValueError):
    """The Dask scheduler given with ``--scheduler`` cannot be reached."""


def worker_environ() -> dict:
    """The environment Dask gives the worker processes it spawns, without its
    ``MALLOC_TRIM_THRESHOLD_``: a fixed trim threshold turns glibc's dynamic mmap threshold off, so
    that every large temporary array is mapped and unmapped again (the gap diagnosis of a flight
    ran 1.7 times slower in such a worker than in this process)."""
    import dask

    env = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}) or {})
    env.pop("MALLOC_TRIM_THRESHOLD_", None)
    return env


def local_cluster(n_workers: int, processes: bool = True):
    """A quiet ``distributed.LocalCluster`` of ``n_workers`` single-threaded workers: no
    dashboard, its HTTP server on a free port (no clash with a cluster already on 8787), the
    workers' environment :func:`worker_environ`."""
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.nanny.pre-spawn-environ": worker_environ()}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=processes, dashboard_address=":0",
                            scheduler_kwargs={"dashboard": False}, silence_logs=logging.ERROR)


def connect(scheduler, workers: int | None):
    """``(client, close)``: ``scheduler`` itself if it is a Client (``close`` None), a client of the
    scheduler at that address, or of a new LocalCluster of ``workers`` single-threaded worker
    processes (default: one per core); ``close()`` closes what was opened here."""
    from distributed import Client

    if scheduler is not None and not isinstance(scheduler, str):
        return scheduler, None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SchedulerError(f"cannot reach the Dask scheduler at {scheduler!r} within {CONNECT_TIMEOUT}: "
                                 f"{type(exc).__name__}: {exc}") from None
        return client, client.close
    cluster = local_cluster(workers or os.cpu_count() or 1)
    client = Client(cluster)

    def close():
        client.close()
        cluster.close()

    return client, close


def n_workers(client) -> int:
    """Worker threads of the cluster behind ``client``."""
    info = client.scheduler_info()
    return sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()) or 1
