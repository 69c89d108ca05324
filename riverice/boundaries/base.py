"""The boundary-treatment contract (section 3.3): ghosts in the sums, forces, constraints."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from riverice.geometry import Polyline
from riverice.parcels import Parcels
from riverice.registry import Registry


@dataclass
class Ghosts:
    """Extra particles that take part in the SPH sums but are not advanced.

    For the method of images these are mirror images of real parcels
    (``source[g]`` is the real parcel mirrored); for fixed boundary particles
    they are the immobile particles (``source[g] == -1``). All arrays have one
    row per ghost; units as in :class:`~riverice.parcels.Parcels`.
    """

    position: np.ndarray
    velocity: np.ndarray
    mass: np.ndarray
    smoothing_length: np.ndarray
    density: np.ndarray
    concentration: np.ndarray
    thickness: np.ndarray
    sxx: np.ndarray
    syy: np.ndarray
    sxy: np.ndarray
    pressure: np.ndarray
    source: np.ndarray

    @property
    def n(self) -> int:
        """Number of ghosts."""
        return int(self.position.shape[0])

    @classmethod
    def empty(cls) -> Ghosts:
        """No ghosts."""
        z = np.zeros(0)
        return cls(np.zeros((0, 2)), np.zeros((0, 2)), z, z, z, z, z, z, z, z, z,
                   np.zeros(0, dtype=np.int64))


class BoundaryTreatment(ABC):
    """How solid walls (banks, booms) act on the ice.

    The simulator calls, each step: :meth:`ghosts` before the SPH sums (ghosts
    join the neighbour search and the density, strain-rate and internal-force
    sums, as neighbours only); :meth:`forces` after the internal force is known
    (repulsion, bank friction of eq. 40); :meth:`constrain` after the move (a
    last guard against crossing, if the method has one).
    """

    @abstractmethod
    def ghosts(self, parcels: Parcels, walls: list[Polyline]) -> Ghosts:
        """Ghost particles for the current state (may be :meth:`Ghosts.empty`)."""

    def forces(
        self,
        parcels: Parcels,
        walls: list[Polyline],
        internal_force: np.ndarray,
        other_force: np.ndarray,
        dt: float | None = None,
    ) -> np.ndarray:
        """Extra force on each parcel, shape (n, 2), N.

        ``internal_force`` is R of eqs. 20-21 (times parcel area, N) and
        ``other_force`` the sum of drag and gravity on each parcel, N. ``dt``
        (s, optional, keyword) is the coming time step: a treatment with bank
        friction uses it to keep the friction from reversing the tangential
        motion within one step (eq. 40 with the rule of eq. 39).
        """
        return np.zeros((parcels.n, 2))

    def constrain(self, parcels: Parcels, old_position: np.ndarray, walls: list[Polyline]) -> None:
        """Correct positions/velocities in place after a move (default: nothing)."""
        return None

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in vars(self).items() if not k.startswith("_"))
        return f"{type(self).__name__}({params})"


BOUNDARIES: Registry[BoundaryTreatment] = Registry("boundary treatment")
