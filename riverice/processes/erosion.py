"""Erosion of the accumulation's underside by a fast under-ice current.

Criterion
    Ice on the underside of an accumulation is torn off and carried away
    where the under-ice (lower-layer) velocity V_u exceeds a critical erosion
    velocity V_e. The paper (section 5) reports that "under-ice water velocities
    near booms were sufficiently high to cause ice erosion", without giving V_e.
    The threshold idea follows the deposition/erosion criterion for ice
    accumulations used in hanging-dam studies (e.g. H. T. Shen & D. S. Wang,
    "Under cover transport and accumulation of frazil granules", J. Hydraulic
    Eng. 121(2), 184-195, 1995), where values of roughly 1.0-1.5 m/s appear;
    the default V_e = 1.2 m/s is an assumption within that range, not a
    calibrated value.

Rate (a choice, documented)
    Above the threshold the thickness decreases linearly with the excess velocity,

        d t / d t_time = - k_e (V_u - V_e),        V_u > V_e,

    with the dimensionless erosion coefficient k_e (default 1e-4: 1 cm of ice
    per 100 s at 1 m/s excess). The thickness never drops below the parcel's
    single-layer thickness t_io: only the mechanically thickened part of an
    accumulation is eroded. The parcel's mass is reduced in proportion
    (t = M / (rho_i N_max) at fixed area), the eroded mass is added to
    ``sim.state.mass_out`` and counted as ice that passed the boom (transport
    under the cover is not modelled).

V_u is the water velocity the hydrodynamic model returns at the parcel: for
the finite-element model that is the lower-layer current q_l / H'.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from riverice.processes.base import PROCESSES, Process, single_layer_thickness
from riverice.validation import check_positive


def erosion_rate(under_ice_speed: ArrayLike, critical_velocity: float,
                 coefficient: float) -> np.ndarray:
    """Rate of thinning of the accumulation, m/s (module docstring).

    ``k_e max(V_u - V_e, 0)``; ``under_ice_speed`` and ``critical_velocity`` in
    m/s, ``coefficient`` k_e dimensionless.
    """
    v = np.asarray(under_ice_speed, dtype=np.float64)
    return coefficient * np.maximum(v - critical_velocity, 0.0)


@PROCESSES.register("erosion")
class UnderIceErosion(Process):
    """Thinning of thickened ice where the under-ice velocity exceeds V_e (module docstring).

    Parameters
    ----------
    enabled : bool
        Switch.
    critical_velocity : float
        V_e, m/s (default 1.2, an assumption; see module).
    coefficient : float
        k_e, dimensionless (default 1e-4).
    """

    name = "erosion"

    def __init__(self, enabled: bool = True, critical_velocity: float = 1.2,
                 coefficient: float = 1e-4) -> None:
        super().__init__(enabled)
        self.critical_velocity = check_positive("critical_velocity", critical_velocity)
        self.coefficient = check_positive("coefficient", coefficient)

    def parameters(self) -> dict[str, Any]:
        """Constructor parameters."""
        return {"enabled": self.enabled, "critical_velocity": self.critical_velocity,
                "coefficient": self.coefficient}

    def apply(self, sim: Any, dt: float) -> None:
        """Thin every thickened parcel under a fast current by ``rate * dt`` (module docstring)."""
        p = sim.parcels
        if p.n == 0:
            return
        water = sim.hydrodynamics.sample(p.position, sim.time)
        speed = np.hypot(np.asarray(water.u), np.asarray(water.v))
        rate = erosion_rate(speed, self.critical_velocity, self.coefficient)
        excess = np.maximum(p.thickness - single_layer_thickness(p), 0.0)
        loss = np.minimum(rate * dt, excess)
        hit = loss > 0
        if not hit.any():
            return
        fraction = loss[hit] / p.thickness[hit]
        gone = p.mass[hit] * fraction
        p.mass[hit] -= gone
        p.thickness[hit] -= loss[hit]
        p.density[hit] *= 1.0 - fraction
        mass = float(gone.sum())
        sim.state.mass_out += mass
        self.removed_mass += mass
        self.events.append({"time": float(sim.time), "what": "eroded",
                            "parcels": int(hit.sum()), "mass": mass})
