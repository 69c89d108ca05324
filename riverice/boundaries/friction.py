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


class StickSlipContacts:
    """Coulomb stick-slip at the walls, for a boundary treatment with bank friction (eq. 40).

    A treatment using this mixin sets ``stick_slip`` (bool) and
    ``friction_coefficient`` in its constructor and, in ``forces``, stores
    ``last_normal_force`` (n,) and ``last_contacts``: one tuple per wall
    ``(parcel, tangent, F_N tan(phi_B), explicit friction)`` for the parcels
    pressing on it. With ``stick_slip`` a simulator leaves the rest of those
    parcels to the friction (:meth:`friction_governed`) and an integrator that
    can solve the stick-slip takes the contacts (:meth:`wall_contacts`).
    """

    stick_slip: bool = False
    last_contacts: list | tuple = ()

    def friction_governed(self, parcels: Parcels) -> np.ndarray | None:
        """With ``stick_slip``: the parcels pressing on a wall with friction (last :meth:`forces`).

        Their rest is left to the static Coulomb friction instead of the
        stoppage hold; None without ``stick_slip`` or without friction.
        """
        if not self.stick_slip or self.friction_coefficient <= 0:
            return None
        f_n = self.last_normal_force
        if f_n.shape[0] != parcels.n:
            return None
        return f_n > 0

    def wall_contacts(self, parcels: Parcels) -> tuple | None:
        """With ``stick_slip``: the Coulomb contacts of the last :meth:`forces` call, or None.

        Returns ``(parcel, tangent, capacity, explicit)``: for each contact of
        a parcel pressing on a wall, the parcel index, the wall's unit tangent
        (shape (k, 2)), the friction capacity ``F_N tan(phi_B)`` (N) and the
        explicit friction :meth:`forces` added for it (N, shape (k, 2)). An
        integrator that solves the stick-slip itself
        (:class:`~riverice.integrators.LeapfrogImplicit`) takes the contacts
        and the simulator removes the explicit friction.
        """
        if not self.stick_slip or self.friction_coefficient <= 0 or not self.last_contacts:
            return None
        if self.last_normal_force.shape[0] != parcels.n:
            return None
        parts = list(zip(*self.last_contacts, strict=True))
        return (np.concatenate(parts[0]).astype(np.intp), np.concatenate(parts[1]),
                np.concatenate(parts[2]), np.concatenate(parts[3]))

