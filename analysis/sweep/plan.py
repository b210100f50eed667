"""The plan of a sweep: every run's seed and values, drawn and checked before any run.

Run ``i`` draws from its own seed, ``SeedSequence(spec.seed, spawn_key=(i,))``, and each
variable from a stream of that seed keyed by the variable's name: a run is reproducible alone
(:func:`draw`), results do not depend on the number or order of workers, and adding a variable
to a spec or raising ``runs`` leaves the other draws unchanged. Grid axes are not drawn: run ``i``
takes grid point ``i mod G`` of their cartesian product (the last axis varies fastest).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Iterable, Mapping

import numpy as np
import pandas as pd

from model.parameters import NAMES as PARAM_NAMES, ParameterError, Parameters

from .distributions import Grid, uniform_draw
from .errors import SpecError
from .schedule import knots_of
from .spec import START_DEFAULTS, STATE_STARTS, SweepSpec

__all__ = ["RunConfig", "Plan", "run_seed", "draw", "make_plan", "run_config"]


@dataclass(frozen=True)
class RunConfig:
    """Everything a worker needs to simulate one run.

    Attributes
    ----------
    index, seed : int
    params : dict
        FMU parameters to set, by FMU name: every value of :class:`Parameters` (validated;
        the worker sets those the FMU has), the twelve ``x_start`` ... ``r_start``, the other
        start values and the solver settings the spec gives.
    knots : dict
        ``{fmu_input: ((t, value), ...)}``, the run's schedule.
    offset : tuple of 3 float
        Closed loop: the mission's setpoint offset (m).
    believed : dict or None
        Closed loop: the parameter overrides the controller believes (None: Table I).
    drawn : dict
        The run's value of every varied variable (columns of its summary row).
    """

    index: int
    seed: int
    params: dict
    knots: dict
    offset: tuple = (0.0, 0.0, 0.0)
    believed: dict | None = None
    drawn: dict = field(default_factory=dict)


def run_seed(spec_seed: int, index: int) -> int:
    """The seed of run ``index`` (63 bits), derived from the spec's seed and the index only."""
    state = np.random.SeedSequence(spec_seed, spawn_key=(index,)).generate_state(1, np.uint64)[0]
    return int(state >> np.uint64(1))


def _grid_point(spec: SweepSpec, index: int) -> dict[str, float]:
    axes = spec.grid()
    if not axes:
        return {}
    sizes = [len(g.values) for g in axes.values()]
    cell = np.unravel_index(index % int(np.prod(sizes)), sizes)
    return {name: g.values[int(c)] for (name, g), c in zip(axes.items(), cell)}


def draw(spec: SweepSpec, index: int) -> dict[str, float]:
    """The value of every spec variable in run ``index`` (fixed ones included)."""
    seed = run_seed(spec.seed, index)
    grid = _grid_point(spec, index)
    out = {}
    for name, d in spec.variables().items():
        if isinstance(d, Grid):
            out[name] = grid[name]
        elif not d.random:
            out[name] = d.value()
        else:
            rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(zlib.crc32(name.encode()),)))
            out[name] = float(d.value(uniform_draw(rng)))
    return out


def _config(spec: SweepSpec, index: int, values: Mapping[str, float]) -> RunConfig:
    table = {n: values[n] for n, _ in spec.parameters if n not in START_DEFAULTS}
    starts = {n: START_DEFAULTS[n] for n in STATE_STARTS}  # other starts: the FMU's, unless given
    offset = tuple(values.get(f"offset.{k}", 0.0) for k in "xyz")
    if spec.inputs.closed_loop:
        from analysis.mission import standard_mission

        starts = {n: float(v) for n, v in zip(STATE_STARTS, standard_mission().initial_state)}
        for k, name in enumerate(("x_start", "y_start", "z_start")):
            starts[name] += offset[k]
    starts.update({n: values[n] for n, _ in spec.parameters if n in START_DEFAULTS})
    try:
        full = Parameters(table)
    except ParameterError as exc:
        varied = spec.varied()
        if not any(n in varied for n in table):
            raise SpecError(f"parameters: {exc}") from None  # the same in every run
        drawn = ", ".join(f"{n} = {v:.6g}" for n, v in table.items())
        raise SpecError(f"run {index}: {exc} (its values: {drawn})") from None
    params = {n: full[n] for n in PARAM_NAMES}
    params.update(starts)
    params.update(dict(spec.solver))
    believed = table if (spec.inputs.closed_loop and spec.inputs.believed == "plant") else None
    drawn = {n: values[n] for n in spec.varied()}
    return RunConfig(index, run_seed(spec.seed, index), params, knots_of(spec.inputs.schedule, values), offset,
                     believed, drawn)


@dataclass(frozen=True)
class Plan:
    """The drawn, checked runs of a sweep.

    Attributes
    ----------
    spec : SweepSpec
    table : DataFrame
        One row per run: ``run``, ``seed`` and the value of every varied variable.
    """

    spec: SweepSpec
    table: pd.DataFrame

    def rows(self, indices: Iterable[int]) -> list[tuple[int, dict]]:
        """``(index, varied values)`` of runs: what a task carries (:func:`run_config` on the worker)."""
        indices = [int(i) for i in indices]
        varied = list(self.spec.varied())
        values = self.table.loc[indices, varied].to_numpy(dtype=float).tolist() if varied else [[]] * len(indices)
        return [(i, dict(zip(varied, v))) for i, v in zip(indices, values)]

    def config(self, index: int) -> RunConfig:
        """The :class:`RunConfig` of run ``index`` (from the table, without drawing again)."""
        (i, drawn), = self.rows([index])
        return run_config(self.spec, i, drawn)


def run_config(spec: SweepSpec, index: int, drawn: Mapping[str, float]) -> RunConfig:
    """The :class:`RunConfig` of run ``index`` from its varied values (the fixed ones from ``spec``)."""
    values = {n: d.value() for n, d in spec.variables().items() if not (d.random or isinstance(d, Grid))}
    values.update(drawn)
    return _config(spec, index, values)


def make_plan(spec: SweepSpec) -> Plan:
    """Draw every run of ``spec`` and check it (parameters through :class:`Parameters`).

    Raises
    ------
    SpecError
        Naming the first run whose values are impossible, and the parameter.
    """
    varied = list(spec.varied())
    rows = []
    for i in range(spec.runs):
        values = draw(spec, i)
        cfg = _config(spec, i, values)  # checks the run
        rows.append([i, cfg.seed] + [values[n] for n in varied])
    table = pd.DataFrame(rows, columns=["run", "seed", *varied]).set_index("run", drop=False)
    table.index.name = None
    return Plan(spec, table)
