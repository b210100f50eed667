"""The prepared evidence: the stage object the causes and the output read.

:class:`Evidence` carries what the evidence stage found, each part computed once and handed
forward: the prepared samples (:class:`~.prepare.Prepared`: the log, smoothed states, media,
the trusted intervals), the verdict on the switching band (:class:`~.switching.SwitchingCheck`),
the nominal model's residuals and their noise floor (:class:`~.residuals.Residuals`), the
residual map (:class:`~.where.WhereMap`) and the segments (:class:`~.segments.Segments`). A later
stage reads these parts and evaluates the plant on the log through the methods here
(:meth:`Evidence.increments`, :meth:`Evidence.change`, ...), never through the evidence modules'
functions.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..log.flightlog import FlightLog
from ..plant.engine import Engine
from .noise import log_sigmas
from .prepare import Prepared
from .residuals import Residuals
from .segments import Segments
from .switching import SwitchingCheck
from .where import WhereMap, run_spectrum, significance

__all__ = ["Evidence"]


@dataclass(frozen=True)
class Evidence:
    """What the diagnosis knows of a log before any candidate is fitted.

    Attributes
    ----------
    prep : Prepared
        The samples, the band at the surface trusted or not as ``switching`` decided.
    res : Residuals
        The nominal model's weak-form residuals, their noise floor and the noise model.
    switching : SwitchingCheck
        Does the model's switching law hold at the surface of this flight.
    where : WhereMap
        The residual map: where the gap lies, and its significant bins (``where.mask``).
    seg : Segments
        Training, held-out and extrapolation segments.
    engine : Engine
        The compiled plant, evaluated at many samples.
    meta : dict
        What later stages found about this evidence (the switching law tried on it).
    """

    prep: Prepared
    res: Residuals
    switching: SwitchingCheck
    where: WhereMap
    seg: Segments
    engine: Engine
    meta: dict = field(default_factory=dict, compare=False)

    @property
    def log(self) -> FlightLog:
        """The log as read (its ``z`` shifted to the surface)."""
        return self.prep.log

    @property
    def params(self):
        """The nominal model's parameters."""
        return self.prep.params

    @cached_property
    def log_sigmas(self) -> dict:
        """State column -> the estimator's own standard deviation, where the log has it
        (:func:`~.noise.log_sigmas`)."""
        return log_sigmas(self.prep.log.extra)

    def increments(self, P, rows=None, columns=None, commands: np.ndarray | None = None):
        """The velocity increments of plant ``P`` over the intervals ``rows`` (default all),
        and their Jacobian in the parameters ``columns`` if given (:meth:`Prepared.increments`),
        with the logged commands or other ``commands`` (N, 5)."""
        prep = self.prep if commands is None else self.prep.with_commands(commands)
        return prep.increments(P, self.engine, columns, rows)

    def actual_inputs(self, P) -> tuple[np.ndarray, np.ndarray]:
        """Actual motor speeds (N, 4) and tilt (N,) of plant ``P`` (:meth:`Prepared.actual_inputs`)."""
        return self.prep.actual_inputs(P)

    def commands_of(self, P) -> np.ndarray:
        """The commands as plant ``P``'s actuators receive them (:meth:`Prepared.commands_of`)."""
        return self.prep.commands_of(P)

    def medium_for(self, P) -> np.ndarray:
        """The medium sequence of plant ``P`` (:meth:`Prepared.medium_for`)."""
        return self.prep.medium_for(P)

    def smooth(self, e: np.ndarray) -> np.ndarray:
        """The weak-form average of per-interval values (:meth:`Prepared.smooth`)."""
        return self.prep.smooth(e)

    def change(self, params: dict) -> np.ndarray:
        """A fitted term's change of the model's weak-form accelerations, in floor units (zero
        where the residual is not usable): the nominal model with ``params`` against it."""
        inc = self.increments(self.params.replace(**params))
        z = self.smooth(inc - self.res.pred) / self.res.floor
        return np.where(self.res.usable[:, None], z, 0.0)  # as Residuals.z_used

    def bin_excess(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The nominal residual's excess density ``(z^2 - 1)`` per sample and its significance,
        by joint bin of the map (zone x tilt x speed, :meth:`~.where.WhereMap.cell`) and DOF,
        over the usable intervals of ``rows`` only: ``(density, z)``, each (48, 6). Held-out
        windows are weighted by the density of their bins in the training data
        (:class:`~analysis.gap.causes.naming.Resimulator`)."""
        rows = rows[self.res.usable[rows]]
        key = self.where.bins[rows]
        z2 = self.res.z_used[rows] ** 2 - 1.0
        n = np.bincount(key, minlength=48).astype(float)
        density, zscore = np.zeros((48, 6)), np.zeros((48, 6))
        for d in range(6):
            ex = np.bincount(key, weights=z2[:, d], minlength=48)
            for k in np.flatnonzero(n > 0):
                density[k, d] = ex[k] / n[k]
                zscore[k, d] = significance(ex[k], int(n[k]), float(self.res.kappa_eff(min(k // 16, 2), d, n[k])))
        return density, zscore

    def spectrum(self, x: np.ndarray, zone: int, min_run: float, max_segment: int):
        """Welch spectrum ``(f, psd)`` of ``x`` (by interval) over the runs of usable intervals
        in ``zone`` of at least ``min_run`` seconds (:func:`~.where.run_spectrum`), or None."""
        dt = float(np.median(self.prep.h))
        return run_spectrum(x, self.res.usable & (self.prep.zone[:-1] == zone), dt, min_run, max_segment)
