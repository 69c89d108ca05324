"""Elastic-viscous-plastic law of Hunke & Dukowicz (1997), beyond the paper.

Hunke, E. C. & Dukowicz, J. K. (1997), "An elastic-viscous-plastic model for sea
ice dynamics", J. Phys. Oceanogr. 27, 1849-1867, whose constitutive equation reads
(in their notation)

    (1/E) d(sigma_ij)/dt + sigma_ij / (2 eta) + (eta - zeta)/(4 eta zeta) sigma_kk delta_ij
        + P/(4 zeta) delta_ij = eps_ij,

with zeta, eta of Hibler's law (eq. 6 here) and the same sign convention as
eq. 5: its steady state is exactly eq. 5. Following Hunke (2001), "Viscous-
plastic sea ice dynamics with the EVP model: linearization issues",
J. Comput. Phys. 170, 18-38, the elastic modulus is ``E = zeta / T`` with an
elastic time scale T (s). Split into the trace ``s_I = sxx + syy``, the
difference ``s_D = sxx - syy`` and ``sxy``, the law reads

    T ds_I/dt + (s_I + P)/2 = zeta D_I
    T ds_D/dt + e^2 s_D / 2 = zeta (eps_xx - eps_yy)
    T dsxy/dt + e^2 sxy / 2 = zeta eps_xy,

i.e. each part relaxes to Hibler's stress with the time scale 2T (trace) or
2T/e^2 (deviator), whatever zeta is: that is what lets an explicit momentum
step use a time step independent of the viscosity cap (the explicit viscous limit
is milliseconds: docs/theory.rst, "Time stepping").
The relaxation terms are integrated backward-Euler over the step dt (the
semi-implicit treatment of Hunke & Dukowicz 1997), which is stable
for any dt / T and tends to Hibler's stress as dt / T grows.

The stress is prognostic: it is read from and written back to
``parcels.sxx, syy, sxy`` (the state at the start of the step on entry, at the
end on return).
"""

from __future__ import annotations

import numpy as np

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.laws.base import LAWS, ConstitutiveLaw, StrainRates, check_law_inputs
from riverice.laws.strength import Eq7Strength
from riverice.laws.viscous_plastic import hibler_viscosities
from riverice.parcels import Parcels
from riverice.validation import check_positive


@LAWS.register("elastic-viscous-plastic")
class ElasticViscousPlasticLaw(Eq7Strength, ConstitutiveLaw):
    """Hunke & Dukowicz (1997) EVP law: the stress relaxes to Hibler's VP stress.

    The stress is prognostic (:attr:`prognostic` is True): it needs the time
    step ``dt`` it is advanced over.

    Parameters
    ----------
    elastic_time_scale : float
        T of ``E = zeta / T``, s, default 30. A numerical parameter: the stress
        sub-steps must resolve it, and it must be short against the time scale
        of the ice motion for the answer to be the viscous-plastic one.
    e : float
        Yield-ellipse axis ratio (eq. 6), default 2.
    delta_min : float
        Floor on Delta in eq. 6, 1/s, default 1e-9 (the elastic term, not the
        cap, regularises the law, so it can be small).
    friction_angle_deg, max_concentration, exponent : float
        phi (deg), N_max and j of the ice strength, eq. 7.
    rho_water, rho_ice, gravity : float
        rho, rho_i (kg/m^3) and g (m/s^2) of eq. 7.
    """

    prognostic = True

    def __init__(
        self,
        elastic_time_scale: float = 30.0,
        e: float = 2.0,
        delta_min: float = 1e-9,
        friction_angle_deg: float = 46.0,
        max_concentration: float = 0.6,
        exponent: float = 15.0,
        rho_water: float = RHO_WATER,
        rho_ice: float = RHO_ICE,
        gravity: float = GRAVITY,
    ) -> None:
        self.elastic_time_scale = check_positive("elastic_time_scale", elastic_time_scale)
        self.e = check_positive("e", e)
        self.delta_min = check_positive("delta_min", delta_min)
        self._set_strength_parameters(
            friction_angle_deg, max_concentration, exponent, rho_water, rho_ice, gravity
        )

    @property
    def needs_time_step(self) -> bool:
        """True: :meth:`stress` advances the prognostic stress over ``dt``."""
        return True


    def viscosities(
        self,
        rates: StrainRates,
        pressure: np.ndarray,
        parcels: Parcels | None = None,
        *,
        dt: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Effective ``(zeta, eta)`` of one EVP step of length ``dt``, Pa s.

        The derivative of the new stress with respect to the strain rate, in
        the form of eq. 5: with ``a = dt / T``, ``zeta_eff = a zeta / (2 + a)``
        and ``eta_eff = a e^2 eta / (2 + a e^2)`` (zeta, eta of eq. 6). Without
        ``dt`` the limit ``dt / T -> inf``, Hibler's zeta and eta, is returned.
        """
        zeta, eta = hibler_viscosities(rates, pressure, self.e, self.delta_min)
        if dt is None:
            return zeta, eta
        a = check_positive("dt", dt) / self.elastic_time_scale
        return a * zeta / (2.0 + a), a * self.e**2 * eta / (2.0 + a * self.e**2)

    def advance(
        self,
        sxx: np.ndarray,
        syy: np.ndarray,
        sxy: np.ndarray,
        rates: StrainRates,
        pressure: np.ndarray,
        dt: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One backward-Euler step of the EVP equations (module docstring), Pa.

        Pure function: returns the stress at the end of ``dt`` (s) from the
        stress ``(sxx, syy, sxy)`` at its start.
        """
        dt = check_positive("dt", dt)
        zeta, _ = hibler_viscosities(rates, pressure, self.e, self.delta_min)
        p = np.asarray(pressure, dtype=np.float64)
        a = dt / self.elastic_time_scale
        s_i = np.asarray(sxx) + np.asarray(syy)
        s_d = np.asarray(sxx) - np.asarray(syy)
        s_i = (s_i + a * (zeta * rates.divergence - 0.5 * p)) / (1.0 + 0.5 * a)
        damp = 1.0 + 0.5 * a * self.e**2
        s_d = (s_d + a * zeta * (rates.exx - rates.eyy)) / damp
        s_xy = (np.asarray(sxy) + a * zeta * rates.exy) / damp
        return 0.5 * (s_i + s_d), 0.5 * (s_i - s_d), s_xy

    def stress(
        self,
        rates: StrainRates,
        pressure: np.ndarray,
        parcels: Parcels | None = None,
        *,
        dt: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance the prognostic stress held in ``parcels`` over ``dt`` and return it, Pa.

        Raises
        ------
        ValueError
            If ``parcels`` or ``dt`` is missing (this law has memory and needs a
            time step).
        """
        check_law_inputs(rates, pressure, parcels)
        if parcels is None:
            raise ValueError(
                "parcels = None: the elastic-viscous-plastic law keeps its stress in "
                "parcels.sxx/syy/sxy and needs the Parcels"
            )
        if dt is None:
            raise ValueError(
                "dt = None: the elastic-viscous-plastic law needs the time step dt > 0 (s)"
            )
        sxx, syy, sxy = self.advance(parcels.sxx, parcels.syy, parcels.sxy, rates, pressure, dt)
        parcels.sxx[:] = sxx
        parcels.syy[:] = syy
        parcels.sxy[:] = sxy
        return sxx.copy(), syy.copy(), sxy.copy()
