"""Sim-to-real gap diagnosis: where the model and a flight log differ, which unmodelled effect
causes it, and how far the gap shrinks once it is added.

>>> from analysis.gap.log.synth import synth                      # doctest: +SKIP
>>> from analysis.gap.diagnose import diagnose                    # doctest: +SKIP
>>> d = diagnose(synth(["motor_lag"], seed=1).log)                # doctest: +SKIP
>>> d.verdict, d.cause, round(d.gap()["shrink"], 2)               # doctest: +SKIP
('explained', 'motor_lag', 0.97)

The room by stage, one sub-package each, in the order a log goes through them; each hands one
object forward and imports only from the stages before it (``tests/unit/test_layout.py``):

1. :mod:`~analysis.gap.log`: reading the CSV and the ULog (the PX4 mapping and variances), the
   validation, the water surface, ``alioth convert``, the synthetic logs. Object: the log as
   read, an immutable :class:`~analysis.gap.log.flightlog.FlightLog`;
2. :mod:`~analysis.gap.checks`: the refusals of logs that cannot be right (frames, kinematics,
   gravity). Object: the checks' outcomes;
3. :mod:`~analysis.gap.evidence`: the log prepared, the switching band, the noise model, the
   residuals and their floor, the residual map and spectra, the segments. Object: the
   :class:`~analysis.gap.evidence.evidence.Evidence`;
4. :mod:`~analysis.gap.causes`: the library of candidates, the fits, the ceiling, the
   attribution, the re-simulation (shrink, naming), the dictionary and the remainder, the look-alikes,
   the judgement. Object: the :class:`~analysis.gap.causes.attribution.Attribution`;
5. :mod:`~analysis.gap.output`: the JSON, the HTML report, the calibrated FMU.

Beside the stages: :mod:`~analysis.gap.plant` (the plant evaluated along a log's samples, the
base every stage uses) and :mod:`~analysis.gap.errors` (every error of the room, one line each);
at the top, :mod:`~analysis.gap.diagnose` (the pipeline, the stages in order) and
:mod:`~analysis.gap.cli` (``alioth synth``, ``alioth diagnose``, ``alioth convert``). Where to
look: a new log format, :mod:`~analysis.gap.log`; a new refusal, :mod:`~analysis.gap.checks`; a
new noise model, :mod:`~analysis.gap.evidence` (:mod:`~analysis.gap.evidence.noise`); a new
candidate effect, :mod:`~analysis.gap.causes` (:mod:`~analysis.gap.causes.library`). See
docs/diagnosis.md.

May import :mod:`model` and :mod:`analysis.mission` (the simulator, the controller that flies
the synthetic flights), and :mod:`fmu_build` for the calibrated FMU; never
:mod:`analysis.linear` or :mod:`analysis.sweep`.
"""
