"""Linear viscous law with constant viscosities, for comparison with Hibler's law."""

from __future__ import annotations

import numpy as np

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.laws.base import LAWS, ConstitutiveLaw, StrainRates, check_law_inputs
from riverice.laws.strength import Eq7Strength
from riverice.laws.viscous_plastic import viscous_stress
from riverice.parcels import Parcels
from riverice.validation import check_positive


@LAWS.register("linear-viscous")
class LinearViscousLaw(Eq7Strength, ConstitutiveLaw):
    """``sigma = 2 eta eps + (zeta - eta) D_I I - P/2 I`` with constant zeta, eta.

    This is eq. 5 with the viscosities of eq. 6 replaced by constants: the law
    the paper's section 4 warns about ("a large limiting value for zeta and
    upsilon ... changes the constitutive relationship to a linear viscous
    law"). At rest it gives ``-(P/2) I`` and no shear strength, so it cannot
    hold a jam at rest the way eq. 47 assumes.

    Parameters
    ----------
    zeta : float
        Bulk viscosity, Pa s (N s/m^2 per unit thickness), default 1e6.
    eta : float or None
        Shear viscosity, Pa s; None means ``zeta / e**2``.
    e : float
        Axis ratio used for the default eta, default 2.
    friction_angle_deg, max_concentration, exponent : float
        phi (deg), N_max and j of the ice strength, eq. 7.
    rho_water, rho_ice, gravity : float
        rho, rho_i (kg/m^3) and g (m/s^2) of eq. 7.
    """

    def __init__(
        self,
        zeta: float = 1e6,
        eta: float | None = None,
        e: float = 2.0,
        friction_angle_deg: float = 46.0,
        max_concentration: float = 0.6,
        exponent: float = 15.0,
        rho_water: float = RHO_WATER,
        rho_ice: float = RHO_ICE,
        gravity: float = GRAVITY,
    ) -> None:
        self.zeta = check_positive("zeta", zeta)
        self.e = check_positive("e", e)
        self.eta = self.zeta / self.e**2 if eta is None else check_positive("eta", eta)
        self._set_strength_parameters(
            friction_angle_deg, max_concentration, exponent, rho_water, rho_ice, gravity
        )


    def viscosities(
        self,
        rates: StrainRates,
        pressure: np.ndarray,
        parcels: Parcels | None = None,
        *,
        dt: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The constant ``(zeta, eta)``, Pa s, one value per parcel."""
        n = np.asarray(rates.divergence).shape[0]
        return np.full(n, self.zeta), np.full(n, self.eta)

    def stress(
        self,
        rates: StrainRates,
        pressure: np.ndarray,
        parcels: Parcels | None = None,
        *,
        dt: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eq. 5 with constant viscosities (component form of the corrected eqs. 22-24), Pa.

        ``parcels`` and ``dt`` are ignored (no memory, diagnostic stress).
        """
        check_law_inputs(rates, pressure, parcels)
        zeta = np.full_like(rates.divergence, self.zeta, dtype=np.float64)
        eta = np.full_like(zeta, self.eta)
        return viscous_stress(rates, pressure, zeta, eta)
