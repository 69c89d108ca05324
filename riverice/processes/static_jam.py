"""Static jam theory for the load on a boom (the check of the simulated boom load).

A static accumulation of thickness t at rest against a boom pushes on it, per
unit width, with the depth-integrated longitudinal stress at its toe. With the
paper's internal resistance ``R_x = d(P N_max t)/dx`` (eq. 46) and the ice
strength of eq. 7 at N = N_max, ``P = K_p (1 - s) rho_i g t / 2``, that force is

    F = P N_max t = 1/2 K_p gamma_e N_max t^2,    gamma_e = (1 - s) rho_i g,

``s = rho_i / rho``, ``K_p = tan^2(pi/4 + phi/2)`` (the passive Rankine
coefficient). This is the "1/2 K gamma_e t^2 at the toe" of classical static
jam theory (Pariset, Hausser & Gagnon 1966; Beltaos 1995, "River Ice Jams",
ch. 4), with the jam's porosity carried by the factor N_max as in eq. 46.
Bank friction enters through the toe thickness t (eqs. 48-49): it limits how
thick the jam gets, so the static load with bank friction is this F at the
eq. 48 toe thickness.
"""

from __future__ import annotations

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.laws.strength import passive_coefficient
from riverice.validation import check_floating_ice, check_positive, check_range


def static_boom_load(
    toe_thickness: float,
    *,
    friction_angle_deg: float = 46.0,
    max_concentration: float = 0.6,
    rho_water: float = RHO_WATER,
    rho_ice: float = RHO_ICE,
    gravity: float = GRAVITY,
) -> float:
    """Load per unit width on a boom holding a static jam, N/m (module docstring).

    ``F = 1/2 K_p (1 - rho_i/rho) rho_i g N_max t^2`` (eqs. 7 and 46 at rest).

    Parameters
    ----------
    toe_thickness : float
        Jam thickness at the boom, m.
    friction_angle_deg : float
        phi, degrees (Table I: 46).
    max_concentration : float
        N_max (Table I: 0.6).
    rho_water, rho_ice, gravity : float
        kg/m^3, kg/m^3, m/s^2.

    Returns
    -------
    float
        N/m.
    """
    t = check_positive("toe_thickness", toe_thickness, allow_zero=True)
    kp = passive_coefficient(
        check_range("friction_angle_deg", friction_angle_deg, 0, 90, low_open=True,
                    high_open=True))
    n = check_range("max_concentration", max_concentration, 0.0, 1.0, low_open=True)
    rho_water, rho_ice, gravity = check_floating_ice(rho_water, rho_ice, gravity)
    gamma_e = (1.0 - rho_ice / rho_water) * rho_ice * gravity
    return 0.5 * kp * gamma_e * n * t * t
