"""Stage 4, the causes: which unmodelled effect explains the gap, and how far it shrinks.

:mod:`.library` (the candidate effects, their parameters, searches, supports and plausible
ranges), :mod:`.fitting` (fits on training segments, scores on held-out ones), :mod:`.ceiling`
(the black box: how much is explainable at all), :mod:`.attribution` (the causes selected
forward, each judged by its increment, the verdict: :class:`~.attribution.Attribution`, the
stage's object), :mod:`.shrink` and :mod:`.naming` (held-out windows re-simulated: a cause is
named only if it brings the simulation closer where it acts), :mod:`.dictionary` (what the gap
no cause explains depends on), :mod:`.remainder` (a periodic remainder),
:mod:`.lookalikes` (what tells two candidates apart), :mod:`.judgement` (what keeps the verdict
from ``explained``), :mod:`.measured` (lags fitted to measured actuator signals). A new
candidate effect: its parameters in :mod:`model.effects` and its entry in :mod:`.library`.

May import :mod:`model`, :mod:`analysis.mission` (the simulator of the re-simulation),
:mod:`analysis.gap.errors`, :mod:`analysis.gap.plant` and the stages before it (log, checks,
evidence); reads the evidence only through :class:`~analysis.gap.evidence.evidence.Evidence`.
"""
