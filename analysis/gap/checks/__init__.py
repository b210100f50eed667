"""Stage 2, the checks: the refusals of a well-formed log that cannot be right, before any fit.

:mod:`.refusals` holds the checks (:data:`~.refusals.CHECKS`), their thresholds
(:class:`~.refusals.Refusals`), the outcome of each (:class:`~.refusals.CheckResult`, the stage's
object) and the one-line messages naming the likely mistake; :mod:`.consistency` computes their
statistics (kinematic relations, the vertical force balance) and the corrections of the common
mistakes (:data:`~.consistency.HYPOTHESES`). A new refusal: a statistic in :mod:`.consistency`, a
name in ``CHECKS`` and its outcome and message in :mod:`.refusals`.

May import :mod:`model`, :mod:`analysis.gap.errors`, :mod:`analysis.gap.plant` and
:mod:`analysis.gap.log`; no later stage.
"""
