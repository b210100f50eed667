"""The base of the diagnosis: the plant evaluated along a log's samples, used by every stage.

:mod:`.engine` (the model's accelerations and their parameter Jacobian at many samples,
compiled), :mod:`.inputs` (the actual motor speeds and tilt behind the logged commands, what a
speed sensor sees), :mod:`.media` (the medium sequence of (15) along a depth), :mod:`.frames`
(the kinematics (1) and (2) along a log). Plain functions of arrays and the nominal or a
candidate's parameters: no stage's objects.

May import :mod:`model` and :mod:`analysis.gap.errors` only; every stage may import it.
"""
