"""The foreign test world: a second plant of the Mirs-Alioth, written without the diagnosis
library's formulas, and a log factory on top of it (issue 9, item 6).

=================  ===========================================================================
module             job
=================  ===========================================================================
``params``         Table I typed from the paper
``geometry``       CoB, CoG and inertia at a tilt, as a sum of five rigid bodies
``effects``        the unmodelled effects in their own forms, with documented magnitudes
``surface``        the switching laws (the project's; each propeller by its immersed blade loading)
``config``         what one plant is made of
``plant``          Newton-Euler with Kirchhoff's fluid terms, RK4, in plain floats
``excitation``     the dither added to the controller's commands
``world``          fly the mission with the project's controller, return the clean log
``faults``         sensor and log faults, wrong frames
``catalogue``      the named cases, their expected answers, ``make_log(case, seed, tmp_dir)``
``judge``          a diagnosis JSON graded against a case's whole expected answer
``table``          ``python -m tests.foreign.table``: every case through ``alioth diagnose``
=================  ===========================================================================

Independence: nothing here imports ``model/`` except the parameter table (to check Table I
against it, and as the controller's belief) and ``analysis.mission`` (the controller that flies
the mission). The project's model is used only in ``tests/integration/test_foreign_world.py``,
to validate this plant against it.
"""
