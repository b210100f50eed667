"""Naming the causes: a cause is named only if re-simulating the held-out windows with it
brings the simulation closer to the flight, where it acts.

:class:`Resimulator` re-simulates (:func:`~.shrink.shrink`) the held-out windows for the
selection of the causes (:mod:`.attribution`) and for CONTRACTS' ``gap``. Which windows count is
decided without the held-out residuals the windows are scored on:

* **where a cause acts** (:meth:`Resimulator.increment`, the gate of each cause on top of the
  causes before it): the windows that hold :data:`FOCUS` of the cause's predicted action, the
  energy of its change of the model's accelerations against theirs, in floor units (from the
  logged states and commands and the fitted parameters, no residual);
* **where the gap lies** (:meth:`Resimulator.gap`, CONTRACTS' ``gap``): each held-out window
  weighted by the excess density of its bins (zone x tilt x speed, by DOF) in the TRAINING data
  of its fold, counting the bins significant there (:meth:`~..evidence.evidence.Evidence.bin_excess`):
  the gap lies where the other folds say it lies; with a switching law in the model, where the
  causes act (the crossings' own intervals are not in the residuals).

Each fold's windows are simulated with the parameters fitted without that fold, the extrapolation
windows with the all-training fit.
"""

from __future__ import annotations

import numpy as np

from ..evidence.evidence import Evidence
from ..evidence.where import Z_CELL
from .shrink import FOCUS_SHARE, ShrinkResult, shrink

__all__ = ["Resimulator", "FOCUS"]

#: Share of the weights the focus windows hold (the one of :func:`~.shrink.shrink`).
FOCUS = FOCUS_SHARE


class Resimulator:
    """Held-out windows re-simulated with fitted causes (module docstring).

    Parameters
    ----------
    ev : Evidence
    window_s : float
        Simulation window (s).
    max_windows : int
        Most simulation windows.
    through_surface : bool
        The windows cross the surface (a switching law is in the model:
        :func:`~.shrink.windows_of`).
    """

    def __init__(self, ev: Evidence, window_s: float = 1.0, max_windows: int = 240, through_surface: bool = False):
        self.ev, self.window_s, self.max_windows = ev, window_s, max_windows
        self.through_surface = through_surface
        self._gap_weights = None
        self._increments: dict = {}  # (id(joint), id(base)) -> (joint, base, increment)
        self.runs = 0

    def _models(self, joint):
        P, seg = self.ev.params, self.ev.seg
        if joint is None:
            return None, None
        return ({f: P.replace(**joint.fold_params[f]) for f in range(seg.n_folds)}, P.replace(**joint.params))

    def _run(self, joint, base, weights, only_focus) -> ShrinkResult:
        ev = self.ev
        by_fold, fitted = self._models(joint)
        base_fold, base_all = self._models(base)
        self.runs += 1
        return shrink(ev.prep, ev.seg, by_fold or {}, fitted if fitted is not None else ev.params,
                      window=self.window_s, max_windows=self.max_windows,
                      significant=np.ones_like(weights, dtype=bool), excess=weights, focus_share=FOCUS,
                      noise=ev.res.noise, base_by_fold=base_fold, base_all=base_all, only_focus=only_focus,
                      through_surface=self.through_surface)

    def action(self, joint, base=None) -> np.ndarray:
        """Per interval and DOF, the energy of ``joint``'s change of the model's accelerations
        against ``base``'s (the nominal model if None), in floor units: where it acts."""
        dj = self.ev.change(joint.params)
        db = 0.0 if base is None else self.ev.change(base.params)
        return (dj - db) ** 2

    def increment(self, joint, base=None) -> float:
        """The share of the held-out simulation gap ``base`` leaves that ``joint`` removes, on
        the windows where ``joint`` acts beyond ``base`` (``1 - after / before`` above the floor).
        Asked again of the same fits (the switching law, chosen by its increment, then judged by
        it), it is not simulated again."""
        key = (id(joint), id(base))
        if key not in self._increments:  # the fits are kept beside it: their ids stay theirs
            g = self._run(joint, base, self.action(joint, base), only_focus=True).gap()
            self._increments[key] = (joint, base, 1.0 - g["after"] / g["before"] if g["before"] > 0 else 0.0)
        return self._increments[key][2]

    def gap_weights(self) -> np.ndarray:
        """Per interval and DOF, the excess density of its bin in its fold's training data,
        where significant there (zero outside held-out segments)."""
        if self._gap_weights is None:
            ev = self.ev
            seg, bins = ev.seg, ev.where.bins
            out = np.zeros((ev.prep.n - 1, 6))
            for f in list(range(seg.n_folds)) + [-1]:
                train = np.concatenate([seg.rows(s) for s in seg.training(None if f < 0 else f)] or
                                       [np.zeros(0, dtype=int)])
                held = [s for s in np.flatnonzero(seg.fold == f)]
                if not held or not len(train):
                    continue
                density, zscore = ev.bin_excess(train)
                dens = np.where(zscore > Z_CELL, np.maximum(density, 0.0), 0.0)
                for s in held:
                    r = seg.rows(s, guarded=False)
                    out[r] = dens[bins[r]]
            self._gap_weights = out
        return self._gap_weights

    def gap(self, joint) -> ShrinkResult:
        """The held-out windows with ``joint`` (None: the nominal model alone) against the nominal
        model, where the gap lies (CONTRACTS' ``gap``: every window simulated, the focus marked).
        With a switching law in the model (``through_surface``) the gap lies at the crossings,
        whose intervals the residuals leave out (a medium switch inside): the focus is then where
        the causes act."""
        weights = self.action(joint) if self.through_surface and joint is not None else self.gap_weights()
        return self._run(joint, None, weights, only_focus=False)
