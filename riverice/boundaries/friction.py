"""Bank friction: the dynamic Coulomb rule of eq. 40, limited so it never reverses motion."""

from __future__ import annotations

import numpy as np

from riverice.constants import RHO_ICE
from riverice.parcels import Parcels

#: Tangential speed below which a parcel counts as not sliding along the wall, m/s.
REST_SPEED = 1e-9


def contact_length(parcels: Parcels, rho_ice: float = RHO_ICE) -> np.ndarray:
    """Contact length l_B = sqrt(dA) = sqrt(m / (rho_i N t)) of each parcel, m (section 3.3)."""
    area = parcels.mass / (rho_ice * parcels.concentration * parcels.thickness)
    return np.sqrt(area)


def normal_bank_force(
    sigma_n: np.ndarray, concentration: np.ndarray, thickness: np.ndarray, length: np.ndarray
) -> np.ndarray:
    """Normal force of the ice on the wall, F_N = max(0, -sigma_N) N t l_B, N (section 3.3).

    ``sigma_N`` (Pa) is the parcel's normal stress in the wall frame, negative
    in compression; R_N = sigma_N N t_i l_B of the paper. A parcel in tension
    or at zero stress does not press on the wall and gets F_N = 0, so the
    friction "exists only when the ice presses on the boundary".
    """
    return np.maximum(0.0, -sigma_n) * concentration * thickness * length


def coulomb_friction(
    normal_force: np.ndarray,
    tangent: np.ndarray,
    velocity: np.ndarray,
    driving_force: np.ndarray,
    mass: np.ndarray,
    coefficient: float,
    dt: float | None = None,
) -> np.ndarray:
    """Bank friction force on each parcel, shape (n, 2), N (eq. 40 with F_c = 0).

    The magnitude available is F_f = F_N tan(phi_B). Its direction and size:

    * a parcel sliding along the wall (|v_t| > :data:`REST_SPEED`) gets a
      friction against v_t, limited to ``m |v_t| / dt + F_t sign(v_t)`` (the
      force that would just stop the tangential motion in one step of ``dt``
      given the driving force ``F_t``), never below zero: friction stops the
      motion it can stop but never reverses it (eq. 39 read with magnitudes,
      see the errata). Without ``dt`` no such limit is applied to sliding
      parcels;
    * a parcel at rest along the wall gets a friction against the tangential
      "tendency of the motion" F_t, at most |F_t| (static hold).

    Parameters
    ----------
    normal_force : ndarray, shape (n,)
        F_N >= 0, N.
    tangent : ndarray, shape (n, 2)
        Unit tangent of the wall at each parcel.
    velocity : ndarray, shape (n, 2)
        Parcel velocity, m/s.
    driving_force : ndarray, shape (n, 2)
        All other forces on the parcel (internal, drag, gravity), N.
    mass : ndarray, shape (n,)
        Parcel mass, kg.
    coefficient : float
        tan(phi_B) >= 0.
    dt : float, optional
        Time step, s.

    Returns
    -------
    ndarray, shape (n, 2)
        Friction force, N, along the wall tangent.
    """
    available = coefficient * np.maximum(normal_force, 0.0)
    v_t = np.sum(velocity * tangent, axis=1)
    f_t = np.sum(driving_force * tangent, axis=1)
    sliding = np.abs(v_t) > REST_SPEED
    direction = np.where(sliding, np.sign(v_t), np.sign(f_t))
    if dt is None:
        limit = np.where(sliding, np.inf, np.abs(f_t))
    else:
        stop = mass * np.abs(v_t) / dt + f_t * direction
        limit = np.where(sliding, np.maximum(stop, 0.0), np.abs(f_t))
    magnitude = np.minimum(available, limit)
    return -(direction * magnitude)[:, None] * tangent
