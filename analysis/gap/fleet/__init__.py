"""A fleet: many flights of one vehicle diagnosed together (``alioth fleet``).

Every flight is diagnosed alone, in parallel (:mod:`.flight`: as ``alioth diagnose``, a refused
flight reported and skipped); then the flights are fitted together, the vehicle's parameters shared
across flights, each flight's noise floor, surface and command delay its own: the flights'
segments as one set whose folds are the flights (:mod:`.pooled`, :mod:`.pooledmap`), the causes
stage run on it (:mod:`.vehicle`), the flights' own fits, the standard errors against the number of
flights and the change points (:mod:`.changes`). :mod:`.run` runs it (locally or on a Dask
cluster, :mod:`.cluster`; resumed from :mod:`.store`), :mod:`.record` writes its JSON,
:mod:`.report` its HTML report, :mod:`.calibrated` its calibrated FMU; :mod:`.options` holds the
options of every flight. See docs/fleet.md.

May import :mod:`model`, :mod:`fmu_build` (the calibrated FMU), :mod:`analysis.cluster` (the Dask
clusters), :mod:`analysis.gap.errors`, :mod:`analysis.gap.plant`, every stage and
:mod:`analysis.gap.diagnose`; not :mod:`analysis.gap.cli`.
"""

from .options import FleetOptions
from .run import FleetResult, collect, run_fleet

__all__ = ["FleetOptions", "FleetResult", "collect", "run_fleet"]
