"""Bed and ice-underside friction for the lower water layer (Manning; SI units).

Composite friction under an ice cover (the formula this project uses)
----------------------------------------------------------------------
The lower layer of depth H' is split, after Sabaneev's assumption of equal mean
velocities, into a bed-influenced and an ice-influenced part whose hydraulic radii are
proportional to n^(3/2). With an ice concentration N the ice roughness acts on the
covered fraction only, which enters as an effective ice roughness n_ie^(3/2) = N n_i^(3/2).
Writing ``S = n_b^(3/2) + N n_i^(3/2)`` and U = q_l / H' the lower-layer velocity,
V the ice velocity, the shear stresses per unit water density are

    tau_b / rho = g n_b^(3/2) S^(1/3) |U| U / H'^(1/3)                (bed)
    tau_s / rho = g N n_i^(3/2) S^(1/3) |U - V| (U - V) / H'^(1/3)     (ice underside)

Limits (both tested): open water (N = 0) gives Manning's  g n_b^2 |U| U / H^(1/3);
a fixed full cover (N = 1, V = 0) gives the classical composite (Sabaneev/Belokon)
roughness n_c = ((n_b^(3/2) + n_i^(3/2)) / 2)^(2/3) acting on the hydraulic radius
R = H'/2:  (tau_b + tau_s)/rho = g n_c^2 U^2 H' / R^(4/3).  These enter eqs. 14-15 as
-(tau_b + tau_s)/rho (both oppose the motion of the water relative to the boundary;
the paper's sign convention (tau_b - tau_s) is absorbed in this statement).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from riverice.constants import GRAVITY


def roughness_sum(n_bed: np.ndarray, n_ice: np.ndarray, concentration: np.ndarray) -> np.ndarray:
    """S = n_b^(3/2) + N n_i^(3/2), s^(3/2)/m^(1/2) (see module docstring)."""
    return n_bed**1.5 + concentration * n_ice**1.5


def friction_coefficients(
    q_abs_u: np.ndarray,
    rel_speed: np.ndarray,
    depth: np.ndarray,
    n_bed: np.ndarray,
    n_ice: np.ndarray,
    concentration: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Linearised friction rates k_b, k_s (1/s) with tau_b/rho = k_b q, tau_s/rho = k_s (q - H'V).

    Parameters
    ----------
    q_abs_u : ndarray
        |U| = |q_l| / H', lower-layer speed, m/s.
    rel_speed : ndarray
        |U - V|, speed of the water relative to the ice, m/s.
    depth : ndarray
        Lower-layer depth H', m (> 0).
    n_bed, n_ice : ndarray or float
        Manning coefficients of the bed and of the ice underside, s/m^(1/3).
    concentration : ndarray
        Ice concentration N on the nodes.

    Notes
    -----
    Used semi-implicitly: q^(n+1) (1 + 2 dt (k_b + k_s)) = ..., which is stable for any
    friction strength (the friction source of eqs. 14-15).
    """
    s13 = np.cbrt(roughness_sum(n_bed, n_ice, concentration))
    base = GRAVITY * s13 / (depth * np.cbrt(depth))  # depth^(4/3)
    return base * n_bed**1.5 * q_abs_u, base * concentration * n_ice**1.5 * rel_speed


def unit_conveyance(depth: np.ndarray, n_bed: ArrayLike, n_ice: ArrayLike,
                    concentration: ArrayLike) -> np.ndarray:
    """Conveyance per unit width K = H'^(5/3) / S^(2/3), m^(5/3)/(s/m^(1/3)).

    Uniform flow gives q = K sqrt(S_f); with no ice S^(2/3) = n_b and this is Manning's
    q = H^(5/3) sqrt(S_f) / n_b. Used to distribute the upstream discharge across the
    inflow section.
    """
    s = np.maximum(roughness_sum(n_bed, n_ice, concentration), 1e-12)  # frictionless: K ~ H^(5/3)
    return depth ** (5.0 / 3.0) / s ** (2.0 / 3.0)


def friction_slope(q: np.ndarray, depth: np.ndarray, n_bed: ArrayLike, n_ice: ArrayLike = 0.0,
                   concentration: ArrayLike = 0.0) -> np.ndarray:
    """Friction slope S_f = (tau_b + tau_s) / (rho g H') for fixed ice (V = 0), dimensionless.

    ``S^(4/3) q^2 / H'^(10/3)``; Manning's ``n_b^2 q^2 / H^(10/3)`` without ice.
    """
    s = roughness_sum(
        np.asarray(n_bed, float), np.asarray(n_ice, float), np.asarray(concentration, float)
    )
    return s ** (4.0 / 3.0) * q * np.abs(q) / depth ** (10.0 / 3.0)
