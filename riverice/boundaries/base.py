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

    ``reflection`` (optional, shape (n_ghost, 2, 2)) is the orthogonal map
    that takes a parcel's vectors to its image's: ``R = I - 2 n n^T`` for an
    image across a wall of unit normal n, ``R_b R_a`` for a corner image
    (mirrored across two walls); zero for fixed particles. The ghosts are made
    before the step's density and stress passes; a simulator refreshes the
    images from their parcels' new state with :meth:`refreshed` (velocity
    ``R v``, stress ``R S R^T``; M, N, t, P, m, l copied) and must keep the
    ghosts' own values for rows with ``source == -1`` (fixed particles are not
    images of anything), except that a fixed particle with a ``stress_source``
    carries that parcel's current state.

    ``stress_source`` (optional, shape (n_ghost,), int): for a fixed particle
    (``source == -1``), the real parcel whose stress, concentration, thickness
    and pressure it carries, refreshed after each pass like an image's (a copy:
    the stress map is ``R = I``, :meth:`stress_maps`), so that this state is
    that of the parcel now, at the same time level as the parcels' own, and
    an implicit integrator can take its dependence on the velocities into
    its Jacobian; -1 (the default for every row): the particle keeps its own
    values. Ignored for images.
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
    reflection: np.ndarray | None = None
    stress_source: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.stress_source is None:
            self.stress_source = np.full(np.shape(self.source)[0], -1, dtype=np.int64)
        else:
            self.stress_source = np.asarray(self.stress_source, dtype=np.int64)
        if self.stress_source.shape != np.shape(self.source):
            raise ValueError(
                f"stress_source has shape {self.stress_source.shape}; it must have one entry "
                f"per ghost, shape {np.shape(self.source)}"
            )

    @property
    def n(self) -> int:
        """Number of ghosts."""
        return int(self.position.shape[0])

    @classmethod
    def empty(cls) -> Ghosts:
        """No ghosts."""
        z = np.zeros(0)
        return cls(
            np.zeros((0, 2)),
            np.zeros((0, 2)),
            z,
            z,
            z,
            z,
            z,
            z,
            z,
            z,
            z,
            np.zeros(0, dtype=np.int64),
            np.zeros((0, 2, 2)),
            np.zeros(0, dtype=np.int64),
        )

    def reflections(self, positions: np.ndarray) -> np.ndarray:
        """The map R of each ghost, shape (n_ghost, 2, 2) (zero for ``source == -1``).

        Uses :attr:`reflection` when set; otherwise ``I - 2 n n^T`` with n along
        the line from the ghost to its parcel at ``positions`` (a single image
        lies on the wall normal through its parcel).
        """
        src = np.asarray(self.source, dtype=np.intp)
        image = src >= 0
        if self.reflection is not None:
            out = np.asarray(self.reflection, dtype=np.float64).copy()
            out[~image] = 0.0
            return out
        out = np.zeros((self.n, 2, 2))
        d = np.asarray(positions, dtype=np.float64)[src[image]] - self.position[image]
        r = np.hypot(d[:, 0], d[:, 1])
        n = d / np.where(r > 0, r, 1.0)[:, None]
        out[image] = np.eye(2)[None] - 2.0 * n[:, :, None] * n[:, None, :]
        return out

    def copies(self) -> np.ndarray:
        """Mask of the fixed particles that carry a parcel's state (``stress_source >= 0``)."""
        return (np.asarray(self.source) < 0) & (self.stress_source >= 0)

    def stress_maps(self, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Parcel and map ``(s, R)`` of each ghost's stress ``S* = R S_s R^T``.

        Images: their parcel and :meth:`reflections`; fixed particles with a
        ``stress_source``: that parcel and ``R = I`` (a copy); other fixed
        particles: parcel 0 and ``R = 0`` (their own, constant stress).
        Shapes (n_ghost,) and (n_ghost, 2, 2).
        """
        src = np.asarray(self.source, dtype=np.intp)
        r = self.reflections(positions)
        copy = self.copies()
        r[copy] = np.eye(2)
        s = np.where(src >= 0, src, np.where(copy, self.stress_source, 0))
        return s.astype(np.intp), r

    def refreshed(self, parcels: Parcels) -> Ghosts:
        """These ghosts with every image's state taken from its parcel now (section 3.3).

        Image rows (``source >= 0``): mass, smoothing length, mass density,
        concentration, thickness and pressure copied from the parcel; velocity
        ``R v`` and stress ``R S R^T`` with R of :meth:`reflections` (for a
        single image ``R = I - 2 n n^T``: normal velocity and wall-frame shear
        reversed). Fixed-particle rows (``source == -1``)
        keep their own values, except that those with a ``stress_source``
        take that parcel's current stress, concentration, thickness and
        pressure (velocity, mass, density and smoothing length stay their own).
        Positions are unchanged.
        """
        src = np.asarray(self.source, dtype=np.intp)
        image = src >= 0
        s = src[image]
        r = self.reflections(parcels.position)[image]

        def pick(own: np.ndarray, theirs: np.ndarray) -> np.ndarray:
            out = np.array(own, dtype=np.float64, copy=True)
            out[image] = theirs
            return out

        vel = pick(self.velocity, np.einsum("gab,gb->ga", r, parcels.velocity[s]))
        stress = np.empty((s.size, 2, 2))
        stress[:, 0, 0] = parcels.sxx[s]
        stress[:, 1, 1] = parcels.syy[s]
        stress[:, 0, 1] = stress[:, 1, 0] = parcels.sxy[s]
        mirrored = np.einsum("gab,gbc,gdc->gad", r, stress, r)
        gxx, gyy, gxy = mirrored[:, 0, 0], mirrored[:, 1, 1], mirrored[:, 0, 1]
        copy = self.copies()
        c = self.stress_source[copy]

        def carried(own: np.ndarray, theirs: np.ndarray, field: str) -> np.ndarray:
            out = pick(own, theirs)
            out[copy] = getattr(parcels, field)[c]
            return out

        return Ghosts(
            position=self.position.copy(),
            velocity=vel,
            mass=pick(self.mass, parcels.mass[s]),
            smoothing_length=pick(self.smoothing_length, parcels.smoothing_length[s]),
            density=pick(self.density, parcels.density[s]),
            concentration=carried(self.concentration, parcels.concentration[s], "concentration"),
            thickness=carried(self.thickness, parcels.thickness[s], "thickness"),
            sxx=carried(self.sxx, gxx, "sxx"),
            syy=carried(self.syy, gyy, "syy"),
            sxy=carried(self.sxy, gxy, "sxy"),
            pressure=carried(self.pressure, parcels.pressure[s], "pressure"),
            source=self.source.copy(),
            reflection=None if self.reflection is None else self.reflection.copy(),
            stress_source=self.stress_source.copy(),
        )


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

    def friction_governed(self, parcels: Parcels) -> np.ndarray | None:
        """Parcels whose rest the bank friction governs, not the stoppage hold (or None).

        A simulator holds stopped parcels (eq. 50) at V = 0 except these: they
        stay free, and the treatment's static Coulomb friction (eq. 40 read as
        stick-slip) decides whether they stick or slide. Default: None (every
        stopped parcel is held).
        """
        return None

    def wall_contacts(self, parcels: Parcels) -> tuple | None:
        """Coulomb contacts for an integrator that solves the stick-slip, or None.

        Default: None (no contacts: the friction, if any, is the explicit
        force of :meth:`forces`). See
        :meth:`riverice.boundaries.friction.StickSlipContacts.wall_contacts`.
        """
        return None

    def max_time_step(self, parcels: Parcels, walls: list[Polyline]) -> float:
        """Largest stable time step the treatment allows, s (default: no limit, ``inf``).

        A stiff wall force (the repulsive treatment) needs one; a simulator
        passes ``min(dt, max_time_step)`` to its integrator.
        """
        return float("inf")

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in vars(self).items() if not k.startswith("_"))
        return f"{type(self).__name__}({params})"


BOUNDARIES: Registry[BoundaryTreatment] = Registry("boundary treatment")
