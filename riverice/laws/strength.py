"""Ice strength of the paper's eq. 7 (the isotropic compressive strength P)."""

from __future__ import annotations

import math

import numpy as np

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.validation import check_floating_ice, check_positive, check_range


def passive_coefficient(friction_angle_deg: float) -> float:
    """Passive Rankine coefficient K_p = tan^2(pi/4 + phi/2) of eqs. 7 and 47.

    Parameters
    ----------
    friction_angle_deg : float
        Internal friction angle phi of the ice accumulation, degrees.

    Returns
    -------
    float
        K_p, dimensionless (6.13 for phi = 46 deg).
    """
    phi = math.radians(check_range("friction_angle_deg", friction_angle_deg, 0.0, 90.0,
                                   high_open=True))
    return math.tan(math.pi / 4.0 + phi / 2.0) ** 2


def ice_strength_eq7(
    thickness: np.ndarray,
    concentration: np.ndarray,
    *,
    friction_angle_deg: float = 46.0,
    max_concentration: float = 0.6,
    exponent: float = 15.0,
    rho_water: float = RHO_WATER,
    rho_ice: float = RHO_ICE,
    gravity: float = GRAVITY,
) -> np.ndarray:
    """Ice strength P of eq. 7, Pa.

    ``P = tan^2(pi/4 + phi/2) (1 - rho_i/rho) rho_i g t / 2 (N/N_max)^j``.

    Parameters
    ----------
    thickness : ndarray
        Ice thickness t_i, m.
    concentration : ndarray
        Area concentration N, dimensionless. It is used as given (the caller
        caps it at N_max, section 3.1).
    friction_angle_deg, max_concentration, exponent : float
        phi (degrees), N_max and j of eq. 7.
    rho_water, rho_ice, gravity : float
        rho, rho_i (kg/m^3) and g (m/s^2).

    Returns
    -------
    ndarray
        P, Pa. With the factor 1/2 of eq. 7 and the -P/2 of eq. 5 this P is
        the isotropic compressive strength: Hibler's law gives sigma = -P I at
        yield under isotropic compression (see docs/errata.rst and docs/theory.rst,
        "The factor of P").
    """
    t = np.asarray(thickness, dtype=np.float64)
    n = np.asarray(concentration, dtype=np.float64)
    rho_water, rho_ice, gravity = check_floating_ice(rho_water, rho_ice, gravity)
    check_range("friction_angle_deg", friction_angle_deg, 0.0, 90.0, low_open=True,
                high_open=True)
    max_concentration = check_range("max_concentration", max_concentration, 0.0, 1.0,
                                    low_open=True)
    exponent = check_positive("exponent", exponent, allow_zero=True)
    for name, a in (("thickness", t), ("concentration", n)):
        bad = ~(a >= 0)
        if bad.any():
            raise ValueError(f"{name} has {np.atleast_1d(a)[np.atleast_1d(bad)][0].item()!r}; "
                             "allowed: values >= 0")
    if (n > 1.0).any():
        raise ValueError(f"concentration has {float(n.max())!r}; allowed: [0, 1]")
    kp = passive_coefficient(friction_angle_deg)
    buoyancy = 1.0 - rho_ice / rho_water
    return kp * buoyancy * rho_ice * gravity * t / 2.0 * (n / max_concentration) ** exponent


class Eq7Strength:
    """Mixin for laws whose strength is eq. 7, computed from the law's own parameters.

    The law sets ``friction_angle_deg``, ``max_concentration``, ``exponent``,
    ``rho_water``, ``rho_ice`` and ``gravity`` in its constructor.
    """

    friction_angle_deg: float
    max_concentration: float
    exponent: float
    rho_water: float
    rho_ice: float
    gravity: float

    def _set_strength_parameters(
        self,
        friction_angle_deg: float,
        max_concentration: float,
        exponent: float,
        rho_water: float,
        rho_ice: float,
        gravity: float,
    ) -> None:
        """Check and store the parameters of eq. 7 (errors name parameter, value, range)."""
        self.friction_angle_deg = check_range(
            "friction_angle_deg", friction_angle_deg, 0.0, 90.0, low_open=True, high_open=True
        )
        self.max_concentration = check_range(
            "max_concentration", max_concentration, 0.0, 1.0, low_open=True
        )
        self.exponent = check_positive("exponent", exponent, allow_zero=True)
        self.rho_water = check_positive("rho_water", rho_water)
        self.rho_ice = check_range("rho_ice", rho_ice, 0.0, self.rho_water, low_open=True)
        self.gravity = check_positive("gravity", gravity)

    def ice_strength(self, thickness: np.ndarray, concentration: np.ndarray) -> np.ndarray:
        """Ice strength P of eq. 7, Pa (see :func:`ice_strength_eq7`)."""
        return ice_strength_eq7(
            thickness,
            concentration,
            friction_angle_deg=self.friction_angle_deg,
            max_concentration=self.max_concentration,
            exponent=self.exponent,
            rho_water=self.rho_water,
            rho_ice=self.rho_ice,
            gravity=self.gravity,
        )
