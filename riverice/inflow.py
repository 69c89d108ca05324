"""Ice entering at the upstream section and leaving at the downstream one (section 3.3).

:class:`IceInflow` releases rows of parcels across an inflow section at a given
ice discharge (m^3/s of solid ice), concentration and thickness, moving at the
free-drift velocity (the paper's upstream boundary condition, section 3.3).
:class:`IceOutflow` removes parcels that cross the outflow section and keeps
account of the mass and volume that left. Units: m, s, kg.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from riverice.constants import RHO_ICE, RHO_WATER
from riverice.geometry.polyline import Polyline
from riverice.parcels import Parcels
from riverice.validation import check_positive, check_range


def free_drift_velocity(water_velocity: np.ndarray, other_force: np.ndarray,
                        concentration: float | np.ndarray, drag_coefficient: float | np.ndarray,
                        rho_water: float = RHO_WATER) -> np.ndarray:
    """Steady free-drift ice velocity: water drag (eqs. 31-32) balances the other forces.

    Solves ``N rho C_w |V_w - V| (V_w - V) + F = 0`` for V, which gives
    ``V = V_w + F_hat sqrt(|F| / (N rho C_w))``.

    Parameters
    ----------
    water_velocity : ndarray, shape (n, 2)
        Current V_w, m/s.
    other_force : ndarray, shape (n, 2)
        Wind drag plus gravity per unit area (eqs. 29-30, 33-34), N/m^2.
    concentration, drag_coefficient : float or ndarray
        N and C_w.

    Returns
    -------
    ndarray, shape (n, 2)
        V, m/s.
    """
    f = np.asarray(other_force, dtype=np.float64)
    mag = np.hypot(f[:, 0], f[:, 1])
    k = np.asarray(concentration) * rho_water * np.asarray(drag_coefficient)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(mag > 0, np.sqrt(mag / k) / np.where(mag > 0, mag, 1.0), 0.0)
    return np.asarray(water_velocity, dtype=np.float64) + scale[:, None] * f


class IceInflow:
    """Rows of parcels released across an inflow section.

    Parameters
    ----------
    discharge : float
        Ice discharge Q_i, m^3/s of solid ice (volume ``N t`` per unit area times
        the area crossing per second; the Missouri case has 11.3 m^3/s).
    concentration : float
        Area concentration N of the entering ice, in (0, 1].
    thickness : float
        Single-layer thickness t_io of the entering ice, m.
    parcel_size : float
        Linear size of a new parcel, m: the section is divided into
        ``round(length / parcel_size)`` slots (at least one), and ``l_0 = sqrt(dA)``.
    section : Polyline or array_like, optional
        The inflow line; the simulation sets it to the channel's inflow
        section if not given.
    rho_ice : float
        Ice density, kg/m^3.

    Notes
    -----
    A row of ``n_slots`` parcels holds the volume ``N t dA n_slots``; a row is
    released each time the accumulated discharge reaches it, at the section,
    moved downstream by the distance it would have drifted since its release
    time within the step. New parcels move at the free-drift velocity supplied
    by the simulation. Their along-flow spacing is ``V dt_row``; the discharge,
    not the spacing, is what is honoured.
    """

    def __init__(self, discharge: float, concentration: float, thickness: float,
                 parcel_size: float, section=None, rho_ice: float = RHO_ICE) -> None:
        self.discharge = check_positive("discharge", discharge, allow_zero=True)
        self.concentration = check_range("concentration", concentration, 0.0, 1.0,
                                         low_open=True)
        self.thickness = check_positive("thickness", thickness)
        self.parcel_size = check_positive("parcel_size", parcel_size)
        self.rho_ice = check_positive("rho_ice", rho_ice)
        self.section = None if section is None else (
            section if isinstance(section, Polyline) else Polyline(section))
        self.pending_volume = 0.0
        self.volume_in = 0.0
        self.mass_in = 0.0
        self.parcels_in = 0

    @property
    def n_slots(self) -> int:
        """Number of parcels in one released row."""
        if self.section is None:
            raise ValueError("IceInflow.section is not set")
        return max(1, int(round(self.section.length / self.parcel_size)))

    @property
    def slot_area(self) -> float:
        """Area dA of one new parcel, m^2 (slot width times parcel_size)."""
        return self.section.length / self.n_slots * self.parcel_size

    @property
    def row_volume(self) -> float:
        """Ice volume ``N t dA n_slots`` of one row, m^3."""
        return self.concentration * self.thickness * self.slot_area * self.n_slots

    def release(self, dt: float, velocity_at: Callable[[np.ndarray], np.ndarray],
                next_id: int) -> Parcels | None:
        """Parcels entering during a step of ``dt`` s (``None`` if none).

        Parameters
        ----------
        dt : float
            Step, s.
        velocity_at : callable
            ``velocity_at(points) -> (n, 2)`` free-drift velocity at points, m/s.
        next_id : int
            First parcel id to use.
        """
        self.pending_volume += self.discharge * dt
        rows = int(np.floor(self.pending_volume / self.row_volume + 1e-12))
        if rows == 0:
            return None
        ns = self.n_slots
        s = (np.arange(ns) + 0.5) / ns * self.section.length
        base = self.section.point_at(s)
        v0 = np.asarray(velocity_at(base), dtype=np.float64)
        # release times within the step (oldest first): parcels have drifted since then
        ages = []
        vol = self.pending_volume
        for _ in range(rows):
            vol -= self.row_volume
            ages.append(vol / self.discharge if self.discharge > 0 else 0.0)
        pos = np.vstack([base + age * v0 for age in ages])
        vel = np.vstack([v0] * rows)
        n = pos.shape[0]
        area = self.slot_area
        mass = np.full(n, self.rho_ice * self.concentration * self.thickness * area)
        self.pending_volume -= rows * self.row_volume
        self.volume_in += rows * self.row_volume
        self.mass_in += float(mass.sum())
        self.parcels_in += n
        p = Parcels.from_arrays(pos, mass, np.sqrt(area), self.thickness, self.concentration,
                                velocity=vel, ids=np.arange(next_id, next_id + n))
        p.density[:] = self.rho_ice * self.concentration * self.thickness
        p.initial_density[:] = p.density
        return p

    def __repr__(self) -> str:
        return (f"IceInflow(discharge={self.discharge!r}, concentration={self.concentration!r}, "
                f"thickness={self.thickness!r}, parcel_size={self.parcel_size!r})")


class IceOutflow:
    """Removes parcels that cross the outflow section (or leave the channel past it).

    Attributes
    ----------
    mass_out : float
        Total ice mass that left, kg.
    volume_out : float
        Total solid-ice volume that left, ``m / rho_i``, m^3.
    parcels_out : int
        Number of parcels removed.
    """

    def __init__(self, section=None, rho_ice: float = RHO_ICE) -> None:
        self.section = None if section is None else (
            section if isinstance(section, Polyline) else Polyline(section))
        self.rho_ice = check_positive("rho_ice", rho_ice)
        self.mass_out = 0.0
        self.volume_out = 0.0
        self.parcels_out = 0

    def leaving(self, old_position: np.ndarray, new_position: np.ndarray,
                inside: np.ndarray) -> np.ndarray:
        """Mask of parcels to remove: crossed the section, or outside the channel nearer to it.

        Parameters
        ----------
        old_position, new_position : ndarray, shape (n, 2)
            Positions before and after the move, m.
        inside : ndarray of bool, shape (n,)
            Whether each new position is inside the channel.
        """
        crossed = self.section.crosses(old_position, new_position)
        return crossed | ~inside

    def remove(self, parcels: Parcels, mask: np.ndarray) -> Parcels:
        """Account for and drop the parcels selected by ``mask``; return the rest."""
        if not mask.any():
            return parcels
        gone = float(parcels.mass[mask].sum())
        self.mass_out += gone
        self.volume_out += gone / self.rho_ice
        self.parcels_out += int(mask.sum())
        return parcels.select(~mask)

    def __repr__(self) -> str:
        return f"IceOutflow(section={self.section!r})"
