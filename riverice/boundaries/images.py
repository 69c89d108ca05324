"""The method of images with partial-slip bank friction (section 3.3, eq. 40): the paper's choice.

Rules (section 3.3), for every parcel within ``image_range * l`` (2l in the
paper) of a wall, one image per wall:

* position: the mirror of the parcel through its nearest wall point,
  ``r* = foot - max(d, min_image_depth * l) n`` (n the unit normal from the
  wall towards the parcel, d the distance). For d >= ``min_image_depth * l``
  this is the exact mirror image. Closer than that the image is kept at the
  depth ``min_image_depth * l`` behind the wall: the Gaussian gradient
  vanishes at r -> 0, so a parcel that reached the wall would otherwise sit
  on its own image, feel no push back and double its density (pitfall 4 of
  the reading notes). With the default 0.5 the first row of a lattice of
  spacing l (centres l/2 off the wall) is mirrored exactly.
* same mass, smoothing length, mass density, concentration, thickness and
  pressure P;
* velocity ``v* = R v`` with ``R = I - 2 n n^T``: tangential part kept
  (v_t* = v_t), normal part reversed (v_n* = -v_n);
* stress ``S* = R S R``: in the wall frame (n, t) the normal stresses are kept
  and the shear reversed, sigma_nt* = -sigma_nt; for a wall along x this is the
  paper's sigma_xx* = sigma_xx, sigma_yy* = sigma_yy, sigma_xy* = -sigma_xy.

The wall frame is taken at the nearest wall point (through a vertex, along the
line from the vertex to the parcel), so bends and narrowings need no special
case. Each wall (bank or boom) mirrors independently, and a parcel near two
walls (the corner between a bank and a boom) also gets the corner image, its
image across one wall mirrored across the other, with ``R = R_b R_a``: exact
for a right-angled corner, an approximation for others. A concave vertex
inside one polyline (a sharp bend of a single bank) gets only the image
through its nearest point.

Bank friction, eq. 40 with F_c = 0: for the parcels in contact with a wall
(distance < ``contact_range * l0``, l0 the parcel's initial linear size, i.e.
the first layer of parcels), F_N = max(0, -sigma_N) N t l_B with
sigma_N = n^T S n and l_B = sqrt(m / (rho_i N t)); F_f = F_N tan(phi_B) along
the wall, against the sliding (or its tendency), limited so it never reverses
the tangential motion within one step (:func:`~riverice.boundaries.friction.coulomb_friction`).

Crossing guard: after the move, a parcel whose move crossed a wall is put
back inside and its normal velocity into the wall removed
(:func:`~riverice.boundaries.guard.put_back`). The images alone should keep
parcels inside; the guard is a last resort and counts how often it acts
(:attr:`ImageBoundary.guard_actions`), so the comparison can show it.
"""

from __future__ import annotations

import numpy as np

from riverice.boundaries.base import BOUNDARIES, BoundaryTreatment, Ghosts
from riverice.boundaries.friction import (
    StickSlipContacts,
    contact_length,
    coulomb_friction,
    normal_bank_force,
)
from riverice.boundaries.guard import put_back
from riverice.boundaries.walls import normal_stress, reflection_matrices, wall_frame_near
from riverice.constants import RHO_ICE
from riverice.geometry import Polyline
from riverice.geometry.checks import check_friction_coefficient
from riverice.parcels import Parcels
from riverice.validation import check_positive


@BOUNDARIES.register("images")
class ImageBoundary(StickSlipContacts, BoundaryTreatment):
    """Method of images with partial-slip Coulomb bank friction (section 3.3, eq. 40).

    Parameters
    ----------
    friction_coefficient : float
        Dynamic bank friction coefficient tan(phi_B) >= 0 (paper: 1.04);
        0 gives a free-slip wall.
    image_range : float
        Parcels closer than ``image_range * l`` to a wall get an image (paper: 2).
    min_image_depth : float
        Smallest depth of an image behind the wall, in units of l (see module
        docstring; 0 gives the plain mirror everywhere).
    contact_range : float
        Parcels closer than ``contact_range * l0`` to a wall are in contact and
        take bank friction (l0 = initial smoothing length = initial linear
        parcel size; 1 selects the first layer of a lattice of spacing l0).
    guard_inset : float
        Distance off the wall, in units of l, of a parcel put back by the
        crossing guard.
    corner_images : bool
        Add the double image of parcels near two walls (see :meth:`ghosts`).
    rho_ice : float
        Ice density rho_i for l_B, kg/m^3.
    stick_slip : bool
        Coulomb stick-slip at the walls: a stopped parcel (eq. 50) pressing on
        a wall with friction is not held at rest by the stoppage; the static
        friction (up to F_N tan(phi_B), against the tangential force) holds it
        or lets it slide (:meth:`friction_governed`). Default False: every
        stopped parcel is held, the friction acts only while ice moves.

    Attributes
    ----------
    guard_actions : int
        Number of parcel moves the crossing guard has corrected so far.
    guarded_ids : set of int
        ``Parcels.ids`` of the parcels ever corrected by the guard.
    last_normal_force : ndarray, shape (n,)
        F_N of the last :meth:`forces` call, summed over walls, N.
    last_friction : ndarray, shape (n, 2)
        Bank friction of the last :meth:`forces` call, N.
    last_wall_normal_force : list of ndarray
        F_N per wall (one (n,) array per wall) of the last :meth:`forces` call, N.
    """

    def __init__(
        self,
        friction_coefficient: float = 1.04,
        image_range: float = 2.0,
        min_image_depth: float = 0.5,
        contact_range: float = 1.0,
        guard_inset: float = 0.01,
        corner_images: bool = True,
        rho_ice: float = RHO_ICE,
        stick_slip: bool = False,
    ) -> None:
        self.friction_coefficient = check_friction_coefficient(friction_coefficient)
        self.image_range = check_positive("image_range", image_range)
        self.min_image_depth = check_positive("min_image_depth", min_image_depth, allow_zero=True)
        self.contact_range = check_positive("contact_range", contact_range)
        self.guard_inset = check_positive("guard_inset", guard_inset)
        self.corner_images = bool(corner_images)
        self.rho_ice = check_positive("rho_ice", rho_ice)
        self.stick_slip = bool(stick_slip)
        self.reset_counters()

    def reset_counters(self) -> None:
        """Zero the crossing-guard counter and forget the last forces."""
        self.guard_actions = 0
        self.guarded_ids: set[int] = set()
        self.last_normal_force = np.zeros(0)
        self.last_friction = np.zeros((0, 2))
        self.last_wall_normal_force: list[np.ndarray] = []
        self.last_contacts: list[tuple] = []
        self._frame_cache: tuple | None = None

    def _frames(self, parcels: Parcels, walls: list[Polyline]) -> list:
        """Wall frames of every wall at the parcels, for the images and the contact test.

        Only parcels within ``max(image_range * l, contact_range * l0)`` of a
        wall's bounding box are projected (the others get distance inf, see
        :func:`~riverice.boundaries.walls.wall_frame_near`). :meth:`ghosts` and
        :meth:`forces` of one step see the same positions, so the frames are
        kept and reused while the walls (the same objects), positions and
        smoothing lengths are unchanged (compared by value: cheap next to the
        projections).
        """
        pos = parcels.position
        l = parcels.smoothing_length
        l0 = parcels.initial_smoothing_length
        c = self._frame_cache
        if (c is not None and len(c[0]) == len(walls)
                and all(a is b for a, b in zip(c[0], walls, strict=True))
                and np.array_equal(c[1], pos) and np.array_equal(c[2], l)
                and np.array_equal(c[3], l0)):
            return c[4]
        reach = np.maximum(self.image_range * l, self.contact_range * l0)
        frames = [wall_frame_near(wall, pos, reach) for wall in walls]
        self._frame_cache = (list(walls), pos.copy(), l.copy(), l0.copy(), frames)
        return frames

    # -- ghosts ---------------------------------------------------------------
    def ghosts(self, parcels: Parcels, walls: list[Polyline]) -> Ghosts:
        """Mirror images of the parcels within ``image_range * l`` of each wall (section 3.3).

        ``source[g]`` is the index of the real parcel that ``g`` mirrors. A
        parcel near two walls (a bank and a boom at the toe of a jam, the two
        banks of a narrow reach) also gets the corner image: its image across
        the first wall mirrored across the second (``R = R_b R_a``). Without
        it a parcel in a corner sees images on two sides only and is pressed
        diagonally into the corner (measured with the wall-push probe).
        """
        parts: list[Ghosts] = []
        frames = []
        masks = []
        for frame in self._frames(parcels, walls):
            sel = frame.distance < self.image_range * parcels.smoothing_length
            frames.append(frame)
            masks.append(sel)
            idx = np.flatnonzero(sel)
            if idx.size:
                parts.append(self._single(parcels, idx, frame))
        if self.corner_images:
            for a in range(len(walls)):
                for b in range(a + 1, len(walls)):
                    idx = np.flatnonzero(masks[a] & masks[b])
                    if idx.size:
                        parts.append(self._corner(parcels, idx, frames[a], frames[b]))
        if not parts:
            return Ghosts.empty()
        return _concatenate(parts)

    def _image_points(self, parcels: Parcels, idx: np.ndarray, frame) -> np.ndarray:
        l = parcels.smoothing_length[idx]
        d = frame.distance[idx]
        depth = np.maximum(d, self.min_image_depth * l)
        return frame.foot[idx] - depth[:, None] * frame.normal[idx]

    def _single(self, parcels: Parcels, idx: np.ndarray, frame) -> Ghosts:
        n = frame.normal[idx]
        r = reflection_matrices(n)
        return self._ghosts_of(parcels, idx, self._image_points(parcels, idx, frame), r)

    def _corner(self, parcels: Parcels, idx: np.ndarray, fa, fb) -> Ghosts:
        # the image across a, mirrored across the line of b (through b's foot, normal n_b)
        q = self._image_points(parcels, idx, fa)
        nb = fb.normal[idx]
        depth_b = np.sum((q - fb.foot[idx]) * nb, axis=1)
        # keep the corner image at least min_image_depth * l behind b as well
        l = parcels.smoothing_length[idx]
        depth_b = np.where(
            depth_b >= 0,
            np.maximum(depth_b, self.min_image_depth * l),
            np.minimum(depth_b, -self.min_image_depth * l),
        )
        q2 = q - 2.0 * depth_b[:, None] * nb
        r = np.einsum("gab,gbc->gac", reflection_matrices(nb), reflection_matrices(fa.normal[idx]))
        return self._ghosts_of(parcels, idx, q2, r)

    def _ghosts_of(
        self, parcels: Parcels, sel: np.ndarray, position: np.ndarray, r: np.ndarray
    ) -> Ghosts:
        velocity = np.einsum("gab,gb->ga", r, parcels.velocity[sel])
        stress = np.empty((sel.size, 2, 2))
        stress[:, 0, 0] = parcels.sxx[sel]
        stress[:, 1, 1] = parcels.syy[sel]
        stress[:, 0, 1] = stress[:, 1, 0] = parcels.sxy[sel]
        m = np.einsum("gab,gbc,gdc->gad", r, stress, r)
        return Ghosts(
            position=position,
            velocity=velocity,
            mass=parcels.mass[sel].copy(),
            smoothing_length=parcels.smoothing_length[sel].copy(),
            density=parcels.density[sel].copy(),
            concentration=parcels.concentration[sel].copy(),
            thickness=parcels.thickness[sel].copy(),
            sxx=m[:, 0, 0].copy(),
            syy=m[:, 1, 1].copy(),
            sxy=m[:, 0, 1].copy(),
            pressure=parcels.pressure[sel].copy(),
            source=sel.astype(np.int64),
            reflection=r,
        )

    # -- forces ---------------------------------------------------------------
    def forces(
        self,
        parcels: Parcels,
        walls: list[Polyline],
        internal_force: np.ndarray,
        other_force: np.ndarray,
        dt: float | None = None,
    ) -> np.ndarray:
        """Bank friction of eq. 40 on the parcels in contact with a wall, shape (n, 2), N.

        The normal push of the wall comes from the images through the internal
        force; this adds only the tangential friction. ``dt`` (s), when given,
        limits the friction so it cannot reverse the tangential motion in one
        step (see :func:`~riverice.boundaries.friction.coulomb_friction`).
        """
        n = parcels.n
        total = np.zeros((n, 2))
        normal_total = np.zeros(n)
        per_wall: list[np.ndarray] = []
        driving = None
        l_b = None
        contacts: list[tuple] = []
        for frame in self._frames(parcels, walls):
            f_n = np.zeros(n)
            contact = np.flatnonzero(
                frame.distance < self.contact_range * parcels.initial_smoothing_length)
            if contact.size:  # F_N only where in contact: elementwise, same numbers
                if l_b is None:
                    l_b = contact_length(parcels, self.rho_ice)
                sig_n = normal_stress(parcels.sxx[contact], parcels.syy[contact],
                                      parcels.sxy[contact], frame.normal[contact])
                f_n[contact] = normal_bank_force(sig_n, parcels.concentration[contact],
                                                 parcels.thickness[contact], l_b[contact])
                if self.friction_coefficient > 0 and np.any(f_n > 0):
                    if driving is None:
                        driving = (np.asarray(internal_force, float)
                                   + np.asarray(other_force, float))
                    friction = coulomb_friction(
                        f_n,
                        frame.tangent,
                        parcels.velocity,
                        driving + total,
                        parcels.mass,
                        self.friction_coefficient,
                        dt,
                    )
                    total += friction
                    pressing = contact[f_n[contact] > 0]
                    contacts.append((pressing, frame.tangent[pressing].copy(),
                                     self.friction_coefficient * f_n[pressing],
                                     friction[pressing].copy()))
            per_wall.append(f_n)
            normal_total += f_n
        self.last_normal_force = normal_total
        self.last_friction = total.copy()
        self.last_wall_normal_force = per_wall
        self.last_contacts = contacts
        return total

    # -- constrain ------------------------------------------------------------
    def constrain(self, parcels: Parcels, old_position: np.ndarray, walls: list[Polyline]) -> None:
        """Crossing guard: put back inside any parcel whose move crossed a wall.

        Counts the corrections in :attr:`guard_actions` and :attr:`guarded_ids`.
        """
        fixed = put_back(
            np.asarray(old_position, float),
            parcels.position,
            parcels.velocity,
            parcels.smoothing_length,
            walls,
            self.guard_inset,
        )
        self.guard_actions += int(fixed.size)
        self.guarded_ids.update(parcels.ids[fixed].tolist())


def _concatenate(parts: list[Ghosts]) -> Ghosts:
    if len(parts) == 1:
        return parts[0]
    names = list(Ghosts.__dataclass_fields__)
    return Ghosts(**{k: np.concatenate([getattr(g, k) for g in parts]) for k in names})
