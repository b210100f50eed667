"""One flight of a fleet where it is worked on: in this process or in a Dask worker.

:func:`diagnose_flight` diagnoses one log as ``alioth diagnose`` does (read, the surface, the
checks, the evidence, the causes) and keeps its evidence here, in this process's registry, for
the fleet's pooled fit; a log the diagnosis refuses comes back refused with its one line, never
raised. The pooled fit then calls the functions below on the process that holds each flight
(:mod:`.cluster` pins the calls there): :func:`load_flight` (the evidence made again, for a flight
diagnosed in an earlier run or whose nominal model holds a command delay), :func:`flight_bins`,
:func:`open_context` (the flight's :class:`~analysis.gap.causes.fitting.FitContext` with the fleet's
significant bins), :func:`tables`, :func:`residuals_of`, :func:`resimulate`, :func:`remainder`,
:func:`release`.

Every flight's tables are kept (:class:`Resident`): those its own diagnosis computed are the
pooled fit's at the same parameters (a table does not depend on the significant bins), so the
pooled fit computes again only what the fleet's search asks beyond them.
"""

from __future__ import annotations

import dataclasses
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..causes.fitting import FitContext
from ..causes.remainder import periodic_remainder
from ..causes.shrink import FOCUS_SHARE, _focus, shrink, window_weights
from ..diagnose import diagnose
from ..evidence.evidence import Evidence
from ..evidence.prepare import prepare
from ..evidence.residuals import residuals
from ..evidence.segments import make_segments
from ..evidence.switching import check_switching
from ..evidence.where import where_map
from ..log.read import read_any
from ..log.surface import resolve_surface
from ..plant.engine import Engine
from .options import FleetOptions
from .pooled import FlightData
from .pooledmap import bin_stats, flight_energy, flight_mask

__all__ = ["FlightJob", "FlightOutcome", "Resident", "diagnose_flight", "load_flight", "flight_bins",
           "open_context", "tables", "residuals_of", "resimulate", "remainder", "release", "worker_id",
           "resident_keys", "Host", "CALLS"]


@dataclass(frozen=True)
class FlightJob:
    """A flight to diagnose: its file's name and bytes, their SHA-256, the options.

    Attributes
    ----------
    name : str
        The file's name (unique in the fleet).
    sha256 : str
    data : bytes
    options : FleetOptions
    """

    name: str
    sha256: str
    data: bytes = field(repr=False)
    options: FleetOptions = field(default_factory=FleetOptions)

    @property
    def key(self) -> str:
        """The flight and the options it is diagnosed with."""
        return f"{self.sha256[:16]}-{self.options.digest()[:12]}"


@dataclass
class FlightOutcome:
    """What :func:`diagnose_flight` found.

    Attributes
    ----------
    name, sha256, key : str
    diagnosis : dict or None
        The JSON of ``alioth diagnose`` (None if refused).
    refused : str or None
        The one line of a refusal, or of an error (``error`` true: not kept, tried again next run).
    error : bool
    delay_s : float
        The command delay the flight's own diagnosis named (0 without ``command_delay``).
    worker : str
        Where it ran (and where its evidence is kept).
    seconds : float
    """

    name: str
    sha256: str
    key: str
    diagnosis: dict | None
    refused: str | None
    error: bool = False
    delay_s: float = 0.0
    worker: str = "local"
    seconds: float = 0.0


@dataclass
class Resident:
    """A flight kept in this process for the pooled fit: its evidence (the nominal model with
    its own command delay), the tables computed on it, and its fit context once opened."""

    key: str
    evidence: Evidence
    delay_s: float
    cache: dict = field(default_factory=dict)
    ctx: FitContext | None = None
    #: the held-out re-simulations made (:func:`resimulate`), by their models
    resims: dict = field(default_factory=dict)
    mask: np.ndarray | None = None


_RESIDENT: dict[str, Resident] = {}
#: one flight's work at a time in a process: the compiled plant is not thread-safe (a worker of a
#: cluster may run several tasks at once)
_LOCK = threading.RLock()


def worker_id() -> str:
    """The Dask worker's address, or ``local`` outside a worker."""
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def resident_keys() -> list:
    """The flights kept in this process."""
    return sorted(_RESIDENT)


def _read(job: FlightJob):
    """The job's log, read from its bytes under its own name; returns ``(log, kind)``."""
    o = job.options
    with tempfile.TemporaryDirectory(prefix="alioth-fleet-") as tmp:
        path = Path(tmp) / Path(job.name).name
        path.write_bytes(job.data)
        try:
            log, kind = read_any(path, o.checks(), o.omega_scale, o.beta, o.tilt_channel)
        except ValueError as exc:
            raise type(exc)(str(exc).replace(str(path), job.name)) from None
    return dataclasses.replace(log, source=job.name), kind


def _evidence(log, P, settings, surface) -> Evidence:
    """The evidence stage of :func:`analysis.gap.diagnose.diagnose` (the same steps)."""
    log = surface.apply(log)
    engine = Engine()
    prep = prepare(log, P, settings.kernel_s)
    prep, switching = check_switching(prep, engine)
    res = residuals(prep, engine, settings.noise)
    wm = where_map(prep, res)
    seg = make_segments(prep, settings.segment_s, settings.n_folds, max_samples=settings.max_fit_samples)
    return Evidence(prep, res, switching, wm, seg, engine)


def table_key(cand, point, theta: dict) -> tuple:
    """The plant a table is computed at: its linear parameters and every value set."""
    values = {**dict(cand.fixed), **dict(point), **dict(theta)}
    return tuple(cand.linear), tuple(sorted((k, float(v)) for k, v in values.items()))


def _fill_cache(cache: dict, att) -> None:
    """Keep the tables of a flight's own fits (its singles and its joint models)."""
    results = list(att.singles) + list(att.stages) + ([att.joint] if att.joint is not None else [])
    for r in results:
        for point, t in r.tables.items():
            cache.setdefault(table_key(r.candidate, point, t.theta), (t.A, t.b, t.c))


def diagnose_flight(job: FlightJob) -> FlightOutcome:
    """Diagnose one flight (the JSON of ``alioth diagnose``) and keep its evidence here; a
    refusal (any ``ValueError`` of the log, the checks or the options) comes back as one line."""
    t0 = time.perf_counter()
    o = job.options
    with _LOCK:
        try:
            log, kind = _read(job)
            P = o.parameters()
            surface = resolve_surface(log, P, o.surface_z, kind)
            d = diagnose(log, P, o.settings, surface=surface)
            obj = d.to_json()
        except ValueError as exc:
            return FlightOutcome(job.name, job.sha256, job.key, None, str(exc).splitlines()[0] if str(exc) else
                                 type(exc).__name__, False, 0.0, worker_id(), time.perf_counter() - t0)
        except Exception as exc:  # noqa: BLE001 - a flight's failure never stops the fleet
            return FlightOutcome(job.name, job.sha256, job.key, None, f"error: {type(exc).__name__}: {exc}", True,
                                 0.0, worker_id(), time.perf_counter() - t0)
        delay = float(obj["model"]["params"].get("delay_s", 0.0)) if "command_delay" in obj["causes"] else 0.0
        if delay == 0.0:
            res = Resident(job.key, d.evidence, 0.0)
            _fill_cache(res.cache, d.attribution)
            _RESIDENT[job.key] = res
        return FlightOutcome(job.name, job.sha256, job.key, obj, None, False, delay, worker_id(),
                             time.perf_counter() - t0)


def load_flight(job: FlightJob, delay_s: float) -> str:
    """Keep the flight's evidence here with its command delay ``delay_s`` in its nominal model
    (made again from the log unless it is kept already); returns where."""
    with _LOCK:
        old = _RESIDENT.get(job.key)
        if old is None or old.delay_s != delay_s:
            o = job.options
            log, kind = _read(job)
            P = o.parameters()
            surface = resolve_surface(log, P, o.surface_z, kind)
            P_i = P if delay_s == 0.0 else P.replace(delay_s=delay_s)
            _RESIDENT[job.key] = Resident(job.key, _evidence(log, P_i, o.settings, surface), delay_s)
        return worker_id()


def _resident(key: str) -> Resident:
    try:
        return _RESIDENT[key]
    except KeyError:
        raise LookupError(f"flight {key} is not kept in this process (worker {worker_id()})") from None


def flight_bins(key: str):
    """The joint bins of the flight's residual map (:func:`.pooledmap.bin_stats`)."""
    with _LOCK:
        return bin_stats(_resident(key).evidence)


def open_context(key: str, name: str, sig: np.ndarray) -> FlightData:
    """Open the flight's fit context with the fleet's significant bins ``sig`` (6, 48) and
    return what the pooled context holds of it."""
    with _LOCK:
        r = _resident(key)
        ev = r.evidence
        r.mask = flight_mask(ev, sig)
        ctx = r.ctx = FitContext(ev, r.mask)
        prep, res, seg = ev.prep, ev.res, ev.seg
        return FlightData(name, seg.start.copy(), seg.stop.copy(), seg.fold.copy(), int(seg.guard),
                          ctx.medium.copy(), ctx.rho0, ctx.sig, ctx.chi0, ctx.noise, ctx.excess, ctx.n_sig,
                          res.corr, res.kappa, res.floor_se, res.usable, prep.t, prep.h, prep.y_smooth, prep.cmd,
                          prep.medium, prep.zone, r.delay_s, flight_energy(ev, r.mask))


def tables(keys: list, cand, point, theta: dict) -> list:
    """Per-segment normal equations ``(A, b, c)`` of ``cand`` at ``(point, theta)`` on each flight
    of ``keys`` (kept, or computed by its own context)."""
    out = []
    with _LOCK:
        for key in keys:
            r = _resident(key)
            k = table_key(cand, point, theta)
            if k not in r.cache:
                t = r.ctx.table(cand, point, theta)
                r.cache[k] = (t.A, t.b, t.c)
            out.append(r.cache[k])
    return out


def residuals_of(requests: dict, order: list) -> list:
    """``key -> (P, segments)``: each flight's normalised residuals of plant ``P`` on its own
    segments (:meth:`~analysis.gap.causes.fitting.FitContext.rho`), for the keys of ``order``."""
    with _LOCK:
        return [_resident(key).ctx.rho(*requests[key]) for key in order]


def resimulate(key: str, after: dict, before: dict | None, acts: tuple | None, window_s: float,
               max_windows: int):
    """The flight's windows re-simulated with the parameters ``after`` against ``before``
    (default its nominal model), each fitted without this flight; every used segment of the flight
    is held out (:func:`~analysis.gap.causes.shrink.shrink`, one fold). ``acts = (joint, base)``,
    the all-flight fits: measured where ``joint`` removes most of the residual ``base`` leaves
    (as :func:`~analysis.gap.causes.naming.name_causes`), else where the gap lies."""
    with _LOCK:
        r = _resident(key)
        ev = r.evidence
        P, res = ev.params, ev.res
        one = dataclasses.replace(ev.seg, fold=np.where(ev.seg.fold >= -1, 0, -2))
        if acts is None:
            weights = np.where(res.usable[:, None], res.z_used ** 2 - 1.0, 0.0)
        else:
            z0 = res.z_used
            zb = z0 if acts[1] is None else z0 - ev.change(acts[1])
            zj = z0 - ev.change(acts[0])
            weights = np.maximum(zb ** 2 - zj ** 2, 0.0)
        # each window's significant excess, as shrink weighs it: the fleet picks the windows that
        # hold most of the fleet's excess (not each flight's own)
        e = np.where(r.mask, weights, 0.0).sum(axis=1)
        # the windows and their simulations depend on the models only, not on the weights (which
        # choose the focus): a pair of models re-simulated before (the cause's increment, then
        # the gap of the same joint model) is not simulated again
        key = (_items(after), None if before is None else _items(before), float(window_s), int(max_windows))
        done = r.resims.get(key)
        if done is None:
            fitted = P.replace(**after)
            base = None if before is None else P.replace(**before)
            out = shrink(ev.prep, one, {0: fitted}, fitted, window=window_s, max_windows=max_windows,
                         significant=r.mask, excess=weights, noise=res.noise,
                         base_by_fold=None if base is None else {0: base}, base_all=base)
            r.resims[key] = out
        else:
            out = dataclasses.replace(done, focus=_focus(done.windows, e, FOCUS_SHARE) if done.windows else None)
        out.window_excess = window_weights(out.windows, e)
        return out


def _items(values: dict) -> tuple:
    return tuple(sorted((k, float(v)) for k, v in values.items()))


def remainder(key: str, params: dict) -> list:
    """Periodic remainders (:func:`~analysis.gap.causes.remainder.periodic_remainder`) of what the
    fitted parameters leave in the flight, in its leading DOF x medium pairs."""
    with _LOCK:
        ev = _resident(key).evidence
        z_after = ev.res.z_used - ev.change(params)
        return periodic_remainder(ev, z_after, [(w["dof"], w["medium"]) for w in ev.where.where[:4]])


def release(keys: list | None = None) -> int:
    """Forget the flights ``keys`` (all if None); returns how many were kept."""
    with _LOCK:
        drop = list(_RESIDENT) if keys is None else [k for k in keys if k in _RESIDENT]
        for k in drop:
            del _RESIDENT[k]
        return len(drop)


#: The functions a :class:`Host` runs.
CALLS = ("load_flight", "flight_bins", "open_context", "tables", "residuals_of", "resimulate", "remainder",
         "release", "worker_id", "each")


def each(name: str, calls: list) -> list:
    """Function ``name`` of this module on each argument tuple of ``calls`` (one call for a
    worker's flights)."""
    fn = globals()[name]
    return [fn(*c) for c in calls]


class Host:
    """This module's functions called on the process that keeps the flights: a Dask actor on a
    worker (its calls go straight to the worker, a few milliseconds each)."""

    def call(self, name: str, *args):
        if name not in CALLS:
            raise ValueError(f"a fleet's host runs {', '.join(CALLS)}, not {name!r}")
        return globals()[name](*args)
