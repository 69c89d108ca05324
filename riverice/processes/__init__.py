"""Switchable processes named in the paper's conclusion, applied between simulation steps.

* :class:`Entrainment` -- floe under-turning at booms and the jam's leading edge
  (Ashton 1974 block Froude criterion);
* :class:`UnderIceErosion` -- thinning of the accumulation where the under-ice
  velocity exceeds a critical erosion velocity;
* :class:`BoomLimit` -- the boom submerges above a design load and lets ice pass;
* :func:`static_boom_load` -- static jam theory's load on a boom (the check of
  the simulated load).

Each is an observer of :class:`riverice.simulation.Simulation`:
``sim.run(until, observers=[Entrainment(), UnderIceErosion(), BoomLimit(20e3)])``.
Switched off (``enabled=False``) a process does nothing.
"""

from riverice.processes.base import PROCESSES, Process, single_layer_thickness, upstream_direction
from riverice.processes.boom_limit import BoomLimit
from riverice.processes.entrainment import (
    Entrainment,
    critical_entrainment_velocity,
    critical_froude_ashton,
)
from riverice.processes.erosion import UnderIceErosion, erosion_rate
from riverice.processes.static_jam import static_boom_load

__all__ = [
    "PROCESSES",
    "BoomLimit",
    "Entrainment",
    "Process",
    "UnderIceErosion",
    "critical_entrainment_velocity",
    "critical_froude_ashton",
    "erosion_rate",
    "single_layer_thickness",
    "static_boom_load",
    "upstream_direction",
]
