"""Stage 5, the output: what a diagnosis hands the user.

:mod:`.record` (the JSON of CONTRACTS and its extra keys), :mod:`.report` (the self-contained
HTML report), :mod:`.calibrated` (the calibrated FMU: the model with the causes' fitted
parameters as its defaults). Each reads the stage objects a
:class:`~analysis.gap.diagnose.Diagnosis` carries, and computes nothing of the diagnosis itself.

May import :mod:`model`, :mod:`fmu_build` (the calibrated FMU), :mod:`analysis.gap.errors`,
:mod:`analysis.gap.plant` and every stage before it; not :mod:`analysis.gap.diagnose` or
:mod:`analysis.gap.cli`.
"""
