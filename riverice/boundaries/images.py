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
case. Each wall (bank or boom) mirrors independently; a parcel in the corner
between a bank and a boom gets one image per wall, not the double-reflected
corner image (the corner's own image is left out: documented limitation).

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
from riverice.boundaries.friction import contact_length, coulomb_friction, normal_bank_force
from riverice.boundaries.guard import put_back
from riverice.boundaries.walls import mirror_stress, normal_stress, wall_frame
from riverice.constants import RHO_ICE
from riverice.geometry import Polyline
from riverice.parcels import Parcels
from riverice.validation import check_positive


@BOUNDARIES.register("images")
class ImageBoundary(BoundaryTreatment):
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
    rho_ice : float
        Ice density rho_i for l_B, kg/m^3.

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
        rho_ice: float = RHO_ICE,
    ) -> None:
        self.friction_coefficient = check_positive(
            "friction_coefficient", friction_coefficient, allow_zero=True
        )
        self.image_range = check_positive("image_range", image_range)
        self.min_image_depth = check_positive("min_image_depth", min_image_depth, allow_zero=True)
        self.contact_range = check_positive("contact_range", contact_range)
        self.guard_inset = check_positive("guard_inset", guard_inset)
        self.rho_ice = check_positive("rho_ice", rho_ice)
        self.reset_counters()

    def reset_counters(self) -> None:
        """Zero the crossing-guard counter and forget the last forces."""
        self.guard_actions = 0
        self.guarded_ids: set[int] = set()
        self.last_normal_force = np.zeros(0)
        self.last_friction = np.zeros((0, 2))
        self.last_wall_normal_force: list[np.ndarray] = []

    # -- ghosts ---------------------------------------------------------------
    def ghosts(self, parcels: Parcels, walls: list[Polyline]) -> Ghosts:
        """Mirror images of the parcels within ``image_range * l`` of each wall (section 3.3).

        ``source[g]`` is the index of the real parcel that ``g`` mirrors.
        """
        parts: list[Ghosts] = []
        for wall in walls:
            frame = wall_frame(wall, parcels.position)
            sel = np.flatnonzero(frame.distance < self.image_range * parcels.smoothing_length)
            if sel.size == 0:
                continue
            parts.append(self._images(parcels, sel, frame.foot[sel], frame.normal[sel],
                                      frame.distance[sel]))
        if not parts:
            return Ghosts.empty()
        return _concatenate(parts)

    def _images(
        self, parcels: Parcels, sel: np.ndarray, foot: np.ndarray, n: np.ndarray, d: np.ndarray
    ) -> Ghosts:
        l = parcels.smoothing_length[sel]
        depth = np.maximum(d, self.min_image_depth * l)
        position = foot - depth[:, None] * n
        v = parcels.velocity[sel]
        vn = np.sum(v * n, axis=1)
        velocity = v - 2.0 * vn[:, None] * n
        sxx, syy, sxy = mirror_stress(parcels.sxx[sel], parcels.syy[sel], parcels.sxy[sel], n)
        return Ghosts(
            position=position,
            velocity=velocity,
            mass=parcels.mass[sel].copy(),
            smoothing_length=l.copy(),
            density=parcels.density[sel].copy(),
            concentration=parcels.concentration[sel].copy(),
            thickness=parcels.thickness[sel].copy(),
            sxx=sxx,
            syy=syy,
            sxy=sxy,
            pressure=parcels.pressure[sel].copy(),
            source=sel.astype(np.int64),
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
        driving = np.asarray(internal_force, float) + np.asarray(other_force, float)
        l_b = contact_length(parcels, self.rho_ice)
        for wall in walls:
            frame = wall_frame(wall, parcels.position)
            contact = frame.distance < self.contact_range * parcels.initial_smoothing_length
            f_n = np.zeros(n)
            if contact.any():
                sig_n = normal_stress(parcels.sxx, parcels.syy, parcels.sxy, frame.normal)
                f_n = np.where(
                    contact,
                    normal_bank_force(sig_n, parcels.concentration, parcels.thickness, l_b),
                    0.0,
                )
                if self.friction_coefficient > 0 and np.any(f_n > 0):
                    friction = coulomb_friction(
                        f_n, frame.tangent, parcels.velocity, driving + total,
                        parcels.mass, self.friction_coefficient, dt,
                    )
                    total += friction
            per_wall.append(f_n)
            normal_total += f_n
        self.last_normal_force = normal_total
        self.last_friction = total.copy()
        self.last_wall_normal_force = per_wall
        return total

    # -- constrain ------------------------------------------------------------
    def constrain(self, parcels: Parcels, old_position: np.ndarray, walls: list[Polyline]) -> None:
        """Crossing guard: put back inside any parcel whose move crossed a wall.

        Counts the corrections in :attr:`guard_actions` and :attr:`guarded_ids`.
        """
        fixed = put_back(
            np.asarray(old_position, float), parcels.position, parcels.velocity,
            parcels.smoothing_length, walls, self.guard_inset,
        )
        self.guard_actions += int(fixed.size)
        self.guarded_ids.update(parcels.ids[fixed].tolist())


def _concatenate(parts: list[Ghosts]) -> Ghosts:
    if len(parts) == 1:
        return parts[0]
    names = list(Ghosts.__dataclass_fields__)
    return Ghosts(**{k: np.concatenate([getattr(g, k) for g in parts]) for k in names})
