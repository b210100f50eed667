"""Flying missions: the standard mission, its controller, and the flights it makes.

Modules:

- :mod:`.standard`: the standard 100-s mission (waypoints through air, the surface and water);
- :mod:`.controller`: the geometric controller with medium-aware allocation that flies it;
- :mod:`.pilot`: the same controller as CasADi expressions (the source of the pilot FMU);
- :mod:`.simulate`: the Python simulator (RK4 on the model's compiled CasADi Functions, with the
  medium switch located at the depth crossing);
- :mod:`.flight`: a closed-loop flight of a controller on that simulator;
- :mod:`.cli`: ``alioth mission``, the standard mission flown through the FMU with fmpy.

May import :mod:`model` (and, for ``alioth mission``, :mod:`fmu_build`'s FMU through fmpy and the
shared command-line helpers of :mod:`analysis`); never :mod:`analysis.gap`,
:mod:`analysis.sweep` or :mod:`analysis.linear`, which sit above or beside it.
"""

from .controller import Controller, Gains
from .standard import Mission, Waypoint, standard_mission

__all__ = ["Controller", "Gains", "Mission", "Waypoint", "standard_mission"]
