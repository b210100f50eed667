"""Stage 1, the log: a flight log read into one immutable
:class:`~.flightlog.FlightLog`, whatever its format, and the water surface in its frame.

:mod:`.read` dispatches by format to :mod:`.csvlog` (the CSV of CONTRACTS) or :mod:`.ulog` (a PX4
ULog: :mod:`.px4` maps its topics to the columns, :mod:`.px4var` the estimator's variances to
``sigma_*`` columns, :mod:`.quat` its quaternions; :mod:`.ulogwrite` writes one);
:mod:`.validate` refuses a log that is not well formed (NaN, time order, degrees, gaps, too
short); :mod:`.surface` finds the water surface from the dynamics (or takes it given) and shifts
``z`` to it; :mod:`.convert` is ``alioth convert`` (ULog to CSV). :mod:`.synth` makes synthetic
logs (the standard mission flown by the truth plant) that the tests and ``alioth synth`` use:
they are logs like any other, so they live with the readers and writers. A new log format: a
reader here that returns a FlightLog, and a branch of :func:`.read.read_log`.

May import :mod:`model`, :mod:`analysis.mission` (the flights of :mod:`.synth`),
:mod:`analysis.gap.errors` and :mod:`analysis.gap.plant`; no later stage.
"""
