"""Stage 3, the evidence: the nominal model against the log, before any candidate is fitted.

:mod:`.prepare` (the log smoothed, the media, the intervals to trust), :mod:`.switching` (does the
model's switching law hold at the surface), :mod:`.noise` (the noise model of the logged states,
white and coloured, from the data; :mod:`.kinematics` its model-free kinematic residuals),
:mod:`.residuals` (the weak-form residuals and their noise floor), :mod:`.where` (the residual
map and spectra), :mod:`.segments` (folds, hold-outs). The stage's object,
:class:`~.evidence.Evidence`, carries them forward and evaluates the plant on the log for the
later stages. A new noise model: :mod:`.noise` (its :class:`~.noise.NoiseModel` is what the floor,
the map and the re-simulation read).

May import :mod:`model`, :mod:`analysis.gap.errors`, :mod:`analysis.gap.plant`,
:mod:`analysis.gap.log` and :mod:`analysis.gap.checks`; no later stage.
"""
