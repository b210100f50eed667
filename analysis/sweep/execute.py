"""Execute a sweep's batches: in this process, or on Dask distributed, storing each as it ends.

:func:`execute` hands the batches to :func:`analysis.sweep.runner.run_batch`, either directly
(``client=None``) or as one Dask task each; every finished batch is stored at once
(:meth:`SweepStore.write_part`). The FMU's bytes go to each worker once
(``Client.scatter(broadcast=True)``). A task that fails as a whole (its worker died, or
``run_batch`` itself raised) is retried run by run, and a run whose task still fails is
recorded as ``failed`` with the error: no failure stops the sweep. An interruption
(``KeyboardInterrupt``) cancels the tasks in flight; the stored batches stay.
"""

from __future__ import annotations

import logging
import math
from typing import Sequence

from tqdm import tqdm

from analysis.cluster import CONNECT_TIMEOUT, connect, local_cluster, n_workers

from . import metrics as M
from .plan import run_seed
from .runner import BatchResult, SimSettings, batch_result, run_batch
from .spec import SweepSpec
from .store import SweepStore

__all__ = ["execute", "connect", "local_cluster", "n_workers", "CONNECT_TIMEOUT"]

log = logging.getLogger(__name__)


def _failed_rows(spec: SweepSpec, batch: Sequence[tuple[int, dict]], reason: str) -> BatchResult:
    rows = []
    for index, drawn in batch:
        row = {"run": index, "seed": run_seed(spec.seed, index), "status": "failed", "diverged": False,
               "message": reason}
        row.update(M.empty())
        row["wall_s"] = math.nan
        row["worker"] = ""
        row.update(drawn)
        rows.append(row)
    return batch_result(rows, [], 0.0)


class _Progress:
    def __init__(self, total: int, enabled: bool, name: str):
        self.bar = tqdm(total=total, unit="run", desc=f"sweep {name}", disable=not enabled, dynamic_ncols=True)
        self.counts = {"diverged": 0, "failed": 0}

    def update(self, res: BatchResult) -> None:
        for k in self.counts:
            self.counts[k] += res.counts.get(k, 0)
        self.bar.set_postfix(self.counts, refresh=False)
        self.bar.update(len(res.runs))

    def close(self) -> None:
        self.bar.close()


def _store(store: SweepStore, res: BatchResult) -> BatchResult:
    store.write_part(res.runs, res.summary, res.trajectories, res.seconds, res.started)
    return res


def _run_local(data, sha, st, spec, batches, store, bar) -> None:
    for rows in batches:
        bar.update(_store(store, run_batch(data, sha, st, spec, rows)))


def _run_dask(client, data, sha, st, spec, batches, store, bar) -> None:
    from distributed import as_completed

    fmu_future = client.scatter(data, broadcast=True)
    spec_future = client.scatter(spec, broadcast=True, hash=False)
    live = {}  # key -> (future, rows)

    def submit(rows):
        fut = client.submit(run_batch, fmu_future, sha, st, spec_future, rows, pure=False)
        live[fut.key] = (fut, rows)
        return fut

    ac = as_completed([submit(rows) for rows in batches])
    try:
        for fut in ac:
            _, rows = live.pop(fut.key)
            try:
                res = fut.result()
            except Exception as exc:  # noqa: BLE001 - the worker died or the task broke
                if len(rows) > 1:
                    log.warning("a batch of %d runs failed on its worker (%s); retrying them one by one",
                                len(rows), exc)
                    for r in rows:
                        ac.add(submit([r]))
                    continue
                res = _failed_rows(spec, rows, f"the task failed on its worker: {type(exc).__name__}: {exc}")
            bar.update(_store(store, res))
            fut.release()
    except BaseException:
        client.cancel([f for f, _ in live.values()])
        raise


def execute(client, data: bytes, sha: str, st: SimSettings, spec: SweepSpec,
            batches: Sequence[Sequence[tuple[int, dict]]], store: SweepStore, progress: bool) -> None:
    """Run ``batches`` (in this process if ``client`` is None, else on its cluster) and store each.

    Parameters
    ----------
    client : distributed.Client or None
    data, sha : bytes, str
        The FMU archive and its SHA-256.
    st : SimSettings
    spec : SweepSpec
    batches : sequence of sequence of (int, dict)
        Each batch's runs: index and varied values (:meth:`Plan.rows`).
    store : SweepStore
    progress : bool
        Show the tqdm bar.
    """
    bar = _Progress(sum(len(b) for b in batches), progress, spec.name)
    try:
        if client is None:
            _run_local(data, sha, st, spec, batches, store, bar)
        else:
            _run_dask(client, data, sha, st, spec, batches, store, bar)
    finally:
        bar.close()
