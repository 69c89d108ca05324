"""Time integrators behind one :class:`Integrator` contract (registry :data:`INTEGRATORS`).

Registered: ``"leapfrog-rk4"`` (the paper's explicit scheme, eqs. 35-36 with RK4
drag) and ``"leapfrog-implicit"`` (the same leapfrog with a linearly implicit
viscous + drag velocity step, for the stiff viscous-plastic jam).
"""

from riverice.integrators import implicit, leapfrog_rk4  # noqa: F401  (registers)
from riverice.integrators.base import (
    INTEGRATORS,
    Integrator,
    StepProblem,
    courant_time_step,
    leapfrog_positions,
    sound_speed,
)
from riverice.integrators.implicit import LeapfrogImplicit
from riverice.integrators.leapfrog_rk4 import LeapfrogRK4
from riverice.integrators.smoothing import update_smoothing_length

get = INTEGRATORS.get
available = INTEGRATORS.available

__all__ = [
    "INTEGRATORS",
    "Integrator",
    "LeapfrogImplicit",
    "LeapfrogRK4",
    "StepProblem",
    "available",
    "courant_time_step",
    "get",
    "leapfrog_positions",
    "sound_speed",
    "update_smoothing_length",
]
