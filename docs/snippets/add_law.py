"""A new constitutive law: eq. 5 with a bulk viscosity proportional to the strength P."""

from __future__ import annotations

import numpy as np

from riverice.laws import LAWS
from riverice.laws.base import ConstitutiveLaw, StrainRates
from riverice.laws.strength import Eq7Strength
from riverice.laws.viscous_plastic import viscous_stress
from riverice.parcels import Parcels


@LAWS.register("pressure-viscous")
class PressureViscousLaw(Eq7Strength, ConstitutiveLaw):
    """``sigma = 2 eta eps + (zeta - eta) D_I I - P/2 I`` with ``zeta = P tau``, ``eta = zeta/4``.

    ``tau`` (s) is a relaxation time. The ice strength P (Pa) is eq. 7, from
    :class:`~riverice.laws.strength.Eq7Strength` (which also gives the law the
    ``max_concentration``, ``rho_ice`` and ``exponent`` the simulator asks for).
    """

    def __init__(self, tau: float = 1e3, max_concentration: float = 0.6,
                 rho_ice: float = 917.0) -> None:
        self.tau = float(tau)
        self._set_strength_parameters(46.0, max_concentration, 15.0, 1000.0, rho_ice, 9.81)

    def viscosities(self, rates: StrainRates, pressure: np.ndarray,
                    parcels: Parcels | None = None, *,
                    dt: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(zeta, eta)`` in Pa s: the implicit step and the explicit limit need them."""
        zeta = np.maximum(np.asarray(pressure, dtype=np.float64), 1.0) * self.tau
        return zeta, zeta / 4.0

    def stress(self, rates: StrainRates, pressure: np.ndarray,
               parcels: Parcels | None = None, *,
               dt: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(sxx, syy, sxy)`` in Pa (eq. 5 with the viscosities above)."""
        zeta, eta = self.viscosities(rates, pressure, parcels)
        return viscous_stress(rates, pressure, zeta, eta)


if __name__ == "__main__":
    from riverice.geometry.channel import Channel
    from riverice.hydro.prescribed import UniformCurrent
    from riverice.simulation import Simulation, lattice_parcels

    channel = Channel.straight(600.0, 60.0, booms_at=(500.0,))
    sim = Simulation(lattice_parcels(100.0, 400.0, 0.0, 60.0, 15.0, 0.2, 0.6), channel,
                     law="pressure-viscous", hydrodynamics=UniformCurrent((0.6, 0.0)))
    sim.run(900.0)
    speed = np.hypot(*sim.parcels.velocity.T)
    print(f"{sim.step_count} steps, {sim.parcels.n} parcels, max speed {speed.max():.3f} m/s")
