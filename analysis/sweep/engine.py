"""Run a sweep: plan and check it, open its output folder, execute the runs still to do, report.

By default the sweep runs on an embedded :class:`distributed.LocalCluster` of one single-threaded
worker process per core, started for the sweep and closed after it: nothing needs to be running.
With ``scheduler="tcp://host:8786"`` the same batches go to an existing Dask cluster (its
workers need this project installed); with ``workers=0`` they run in this process, without Dask
(for debugging). The results are the same in all three cases: a run depends only on the spec,
its index and the FMU. Everything that can be wrong with a spec, the FMU or the output folder
is found before any run (:class:`SpecError`, :class:`FmuMissingError`,
:class:`StaleResultsError`).
"""

from __future__ import annotations

import io
import itertools
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import pandas as pd

from .errors import FmuMissingError, SpecError
from .execute import connect, execute, n_workers
from .fmu import fmu_identity
from .plan import Plan, make_plan
from .runner import OUTPUTS, SimSettings
from .schedule import INPUTS
from .spec import STATE_STARTS, SweepSpec
from .store import SweepStore

__all__ = ["DEFAULT_FMU", "SweepResult", "run_sweep", "batch_sizes", "resolve_fmu"]

DEFAULT_FMU = Path("build/MirsAlioth.fmu")


@dataclass
class SweepResult:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    out : Path
        The output folder.
    spec_hash : str
    runs : int
        Runs of the spec (or of ``only``).
    ran, skipped : int
        Runs simulated by this call, and runs found already stored (resumed).
    status : dict
        Count of each status over all stored runs of the spec.
    seconds : float
        Wall time of the call.
    run_seconds : float
        Wall time from the first batch submitted to the last stored (without planning,
        cluster start-up and report).
    workers : int
        Worker processes (threads) used; 0: in this process.
    batch : int
        Runs of the largest task.
    summary : DataFrame
        Every stored summary row of the spec's runs, sorted by run.
    report : Path or None
        The Markdown report.
    """

    out: Path
    spec_hash: str
    runs: int
    ran: int
    skipped: int
    status: dict
    seconds: float
    run_seconds: float
    workers: int
    batch: int
    summary: pd.DataFrame
    report: Path | None

    def to_json(self) -> dict:
        """The JSON object of ``alioth sweep --json``."""
        return {"out": str(self.out), "spec_hash": self.spec_hash, "runs": self.runs, "ran": self.ran,
                "skipped": self.skipped, "status": self.status, "seconds": round(self.seconds, 3),
                "run_seconds": round(self.run_seconds, 3), "workers": self.workers, "batch": self.batch,
                "summary": str(self.out / "summary.parquet"),
                "report": None if self.report is None else str(self.report)}


def resolve_fmu(spec: SweepSpec, fmu: str | Path | None) -> Path:
    """The FMU to simulate: ``fmu`` if given, else the spec's ``sweep.fmu``, else the default."""
    path = Path(fmu) if fmu is not None else spec.fmu if spec.fmu is not None else DEFAULT_FMU
    if not path.is_file():
        raise FmuMissingError(f"FMU not found: {path}; build it with `alioth build-fmu -o {path}` (or `make fmu`), "
                              f"or name another with --fmu or sweep.fmu")
    return path


def batch_sizes(n_runs: int, workers: int, batch: int | None = None) -> list[int]:
    """Runs per task, in submission order.

    With ``batch`` given, tasks of ``batch`` runs. Otherwise guided: each task takes half of
    the remaining runs' share of one worker (at most 250, at least 1/16 of a worker's share),
    so the first tasks are large (a task costs about 10 ms of Dask overhead) and the last ones
    small (the workers finish together).
    """
    if batch is not None:
        return [min(batch, n_runs - k) for k in range(0, n_runs, batch)]
    w = max(1, workers)
    smallest = max(1, math.ceil(n_runs / (16 * w)))
    sizes, left = [], n_runs
    while left > 0:
        size = min(left, max(smallest, min(250, math.ceil(left / (2 * w)))))
        if left - size < smallest:
            size = left  # no tiny last task
        sizes.append(size)
        left -= size
    return sizes


def _check_fmu(data: bytes, plan: Plan) -> None:
    from fmpy import read_model_description

    md = read_model_description(io.BytesIO(data))
    names = {v.name for v in md.modelVariables}
    spec = plan.spec
    given = sorted({n for n, _ in spec.parameters} - names)
    if given:
        raise FmuMissingError(f"parameters: the FMU has no parameter(s) {', '.join(map(repr, given))} "
                              f"(the effects' parameters exist only in an FMU built with those effects)")
    needed = ({n for n, _ in spec.solver} | set(STATE_STARTS) | set(INPUTS) | set(OUTPUTS)
              | {"medium", "n_switch", "t_switch"})
    missing = sorted(needed - names)
    if missing:
        raise FmuMissingError(f"the FMU lacks variable(s) {', '.join(missing)} that the sweep sets or reads; "
                              f"rebuild it (`alioth build-fmu`)")
    if md.coSimulation is None:
        raise FmuMissingError("the FMU has no co-simulation interface")


def run_sweep(spec: SweepSpec, out: str | Path, *, fmu: str | Path | None = None, scheduler=None,
              workers: int | None = None, batch: int | None = None, progress: bool = True,
              restart: bool = False, only: Iterable[int] | None = None, report: bool = True) -> SweepResult:
    """Run (or resume) a sweep and write its results to ``out``.

    Parameters
    ----------
    spec : SweepSpec
        From :func:`analysis.sweep.spec.load_spec`.
    out : path
        The output folder (:mod:`analysis.sweep.store`).
    fmu : path, optional
        The FMU (default: the spec's ``sweep.fmu``, else ``build/MirsAlioth.fmu``).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``"tcp://host:8786"``), or a connected Client. Default: an
        embedded LocalCluster.
    workers : int, optional
        Workers of the embedded LocalCluster (default: one per core); ``0``: run in this
        process without Dask.
    batch : int, optional
        Runs per task (default: guided sizes, :func:`batch_sizes`).
    progress : bool
        Show a progress bar (tqdm, on stderr).
    restart : bool
        Discard stored results of another spec instead of refusing.
    only : iterable of int, optional
        Run only these run indices (the rest of the spec is left for later).
    report : bool
        Write the report (Markdown, HTML, plots).

    Returns
    -------
    SweepResult

    Raises
    ------
    SpecError
        If a planned run has impossible values (before any run).
    FmuMissingError, StaleResultsError
        Before any run.
    """
    t0 = time.perf_counter()
    if batch is not None and batch < 1 or workers is not None and workers < 0:
        raise ValueError(f"batch must be >= 1 and workers >= 0 but got batch = {batch}, workers = {workers}")
    plan = make_plan(spec)
    wanted = sorted(set(range(spec.runs)) if only is None else set(int(i) for i in only))
    bad = [i for i in wanted if not 0 <= i < spec.runs]
    if bad:
        raise SpecError(f"--only: run index {bad[0]} is outside the spec's runs 0..{spec.runs - 1}")
    path = resolve_fmu(spec, fmu)
    data = path.read_bytes()
    guid, sha = fmu_identity(data)
    _check_fmu(data, plan)
    spec_hash = spec.hash(guid)
    store = SweepStore(out, spec_hash, {"name": spec.name, "fmu_guid": guid, "spec": spec.canonical()}, restart)
    store.write_plan(plan.table)
    done = store.done()
    todo = [i for i in wanted if i not in done]
    st = SimSettings(spec.duration, spec.step, spec.inputs.interp, spec.inputs.closed_loop, spec.bounds,
                     spec.target, spec.trajectories)
    workers_used, size, run_seconds = 0, batch or 1, 0.0
    if todo:
        client, close = (None, None) if workers == 0 else connect(scheduler, workers)
        try:
            workers_used = 0 if client is None else n_workers(client)
            sizes = batch_sizes(len(todo), workers_used, batch)
            edges = [0, *itertools.accumulate(sizes)]
            batches = [plan.rows(todo[a:b]) for a, b in zip(edges[:-1], edges[1:])]
            size = max(sizes)
            t1 = time.perf_counter()
            execute(client, data, sha, st, spec, batches, store, progress)
            run_seconds = time.perf_counter() - t1
        finally:
            if close is not None:
                close()
    summary = store.summary(spec.runs)
    store.write_summary(summary)
    status = {k: int((summary["status"] == k).sum()) for k in ("ok", "diverged", "failed")} if len(summary) else {}
    report_path = None
    if report and len(summary):
        from .report import write_report

        report_path = write_report(store.out, spec, summary, spec_hash, guid)
    return SweepResult(Path(out), spec_hash, len(wanted), len(todo), len(wanted) - len(todo), status,
                       time.perf_counter() - t0, run_seconds, workers_used, size, summary, report_path)
