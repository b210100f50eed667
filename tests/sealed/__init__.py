"""The sealed test world: a third plant of the Mirs-Alioth and a table of cases that measures the
diagnosis without being read by those who tune it (issue 21, item 2; ``BRIEF.md``).

=================  ===========================================================================
module             job
=================  ===========================================================================
``vehicle``        Table I typed from the paper; the dimensions it lacks (assumed, with reasons)
``rigid``          CoB, CoG, inertia, hubs and thrust axes at a tilt
``state``          the state vector and attitude conversions
``plant``          Newton-Euler about the CoB with the fluid's terms; RK4 with located events
``water``          hull drag, the tilting units' hydrodynamics, a hull that wets gradually
``air``            aerodynamic drag
``actuators``      motors on their ESCs, the tilt servo
``surface``        where the propellers change medium (the project's law and others)
``propellers``     thrust near the surface, with the inflow, after a damaged blade
``outside``        a current, the battery, water held in the frame
``config``         what one plant is made of
``excitation``     3-2-1-1 manoeuvre trains on the controller's commands
``world``          fly the mission with the project's controller, return the clean log
``faults``         sensor noise, drifts, wrong frames and references, timing faults
``catalogue``      the cases, their expected answers, ``make_log``
``judge``          right / partial / honest / wrong
``table``          ``python -m tests.sealed.table``: every case through ``alioth diagnose``
=================  ===========================================================================

Independence: nothing here imports ``model/`` or ``analysis/gap/``; the plant uses
``model.parameters`` only as the controller's belief and for its limits, and
``analysis.mission`` (the controller); the table calls the diagnosis through ``analysis.cli``.
The project's model is used only by ``tests/integration/test_sealed_world.py``, to validate this
plant against it with every effect off.
"""
