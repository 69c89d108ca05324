"""Immobile (fixed) boundary particles (section 3.3; Monaghan 1992 review, ref. 24).

Stationary particles of fixed size are placed along every wall and take part
in the SPH sums as ghosts (``source == -1``) with zero velocity, which they
keep for ever ("their velocities are set to zero after each time step").

Placement: along each wall at arclength spacing ``spacing`` (m), one row on
the wall line and ``layers - 1`` further rows behind it, ``spacing`` apart, on
the side away from the ice (the ice side of a wall is the side most of the
nearby parcels are on, so banks and booms may be given in either direction).
Particles with no real parcel within ``2 l`` are left out of the sums (they
could not be anyone's neighbour).

State of a fixed particle (the paper leaves it open; this is the choice):
smoothing length = ``spacing`` (fixed size); the mass density M of the
nearest real parcel when the particles are made (start of the step), and
mass = M * spacing^2 (a particle of area spacing^2 at the local density);
velocity zero (a no-slip wall in the strain-rate sums); and the
concentration N, thickness t, stress and pressure P of the nearest real
parcel *now* (``Ghosts.stress_source``: refreshed after the density and
stress passes, as an image's are), so the wall carries the local ice
pressure like an image but without mirroring the shear. Because the copy is
of the current stress, the implicit step's Jacobian carries it (stress map
``R = I``, velocity map 0): the stress of the parcel next to the wall acts on
its neighbours through the fixed particle at the new velocity, not one step
late. A copy made when the particles were placed, i.e. the previous step's
stress, was tried first and is unstable wherever that stress depends
steeply on the strain rate: with the ``"pariset-hausser"`` rest state (shear
viscosity eta_c = P / (2 e^2 Delta_min), about 2e9 Pa s at Delta_min =
1e-7 1/s) the quick Fig. 4 jam blew up at step 241 (a fixed particle at the
boom carried sxy = 4.8e4 Pa = 30 P of its parcel's stale rest shear).

Bank friction (eq. 40) is applied as for the images, from the normal stress of
the contact parcels. There is no crossing guard: parcels pushed through the
wall by unbalanced ice forces cross, and :meth:`constrain` counts them
(:attr:`crossings`, :attr:`crossed_ids`).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from riverice.boundaries.base import BOUNDARIES, BoundaryTreatment, Ghosts
from riverice.boundaries.friction import (
    StickSlipContacts,
    contact_length,
    coulomb_friction,
    normal_bank_force,
)
from riverice.boundaries.guard import CrossingCounter
from riverice.boundaries.walls import normal_stress, wall_frame
from riverice.constants import RHO_ICE
from riverice.geometry import Polyline
from riverice.geometry.checks import check_friction_coefficient
from riverice.parcels import Parcels
from riverice.validation import check_positive


def wall_particle_positions(wall: Polyline, spacing: float, layers: int, side: float) -> np.ndarray:
    """Positions of fixed particles along ``wall``, shape (k, 2), m.

    Row 0 lies on the wall at arclengths ``spacing/2, 3 spacing/2, ...``
    (ends included at half a spacing); rows 1 ... layers-1 are offset by
    ``j * spacing`` along ``side * n`` (n the left normal of the nearest
    segment, ``side`` = -1 or +1: the side away from the ice).
    """
    count = max(1, int(np.ceil(wall.length / spacing)))
    s = (np.arange(count) + 0.5) * (wall.length / count)
    base = wall.point_at(s)
    pr = wall.project(base)
    rows = [base + (j * spacing * side) * pr.normal for j in range(layers)]
    return np.concatenate(rows)


@BOUNDARIES.register("fixed")
class FixedParticleBoundary(StickSlipContacts, CrossingCounter, BoundaryTreatment):
    """Immobile boundary particles in the SPH sums, velocity zero.

    Parameters
    ----------
    spacing : float, optional
        Spacing of the fixed particles along and behind the wall, m. Default:
        half the median initial smoothing length of the parcels at the first
        call (then kept).
    layers : int
        Rows of fixed particles (>= 1; default 2, so a parcel at the wall sees
        particles up to one spacing behind it).
    friction_coefficient : float
        tan(phi_B) >= 0 of eq. 40 (paper: 1.04).
    contact_range : float
        Contact parcels for the friction: distance < ``contact_range * l0``.
    rho_ice : float
        Ice density for l_B, kg/m^3.
    stick_slip : bool
        Coulomb stick-slip at the walls (as for
        :class:`~riverice.boundaries.images.ImageBoundary`): default False.

    Attributes
    ----------
    crossings, crossed_ids
        See :class:`~riverice.boundaries.guard.CrossingCounter`.
    last_normal_force, last_friction, last_wall_normal_force
        As for :class:`~riverice.boundaries.images.ImageBoundary`.
    """

    def __init__(
        self,
        spacing: float | None = None,
        layers: int = 2,
        friction_coefficient: float = 1.04,
        contact_range: float = 1.0,
        rho_ice: float = RHO_ICE,
        stick_slip: bool = False,
    ) -> None:
        self.spacing = None if spacing is None else check_positive("spacing", spacing)
        if int(layers) != layers or layers < 1:
            raise ValueError(f"layers = {layers!r} must be an integer >= 1")
        self.layers = int(layers)
        self.friction_coefficient = check_friction_coefficient(friction_coefficient)
        self.contact_range = check_positive("contact_range", contact_range)
        self.rho_ice = check_positive("rho_ice", rho_ice)
        self.stick_slip = bool(stick_slip)
        self._placed: dict[tuple[bytes, float], np.ndarray] = {}
        self.reset_counters()

    def reset_counters(self) -> None:
        """Zero the crossing counter and forget the last forces."""
        CrossingCounter.reset_counters(self)
        self.last_normal_force = np.zeros(0)
        self.last_friction = np.zeros((0, 2))
        self.last_wall_normal_force: list[np.ndarray] = []

    def _spacing(self, parcels: Parcels) -> float:
        if self.spacing is None:
            self.spacing = float(0.5 * np.median(parcels.initial_smoothing_length))
        return self.spacing

    def particle_positions(self, parcels: Parcels, walls: list[Polyline]) -> np.ndarray:
        """All fixed-particle positions for the current ice side of each wall, shape (k, 2), m."""
        spacing = self._spacing(parcels)
        out = []
        for wall in walls:
            pr = wall.project(parcels.position)
            near = pr.distance < 4.0 * parcels.smoothing_length
            sd = pr.signed_distance[near] if near.any() else pr.signed_distance
            ice_side = 1.0 if np.sum(np.sign(sd)) >= 0 else -1.0
            key = (wall.vertices.tobytes(), -ice_side)
            if key not in self._placed:
                self._placed[key] = wall_particle_positions(wall, spacing, self.layers, -ice_side)
            out.append(self._placed[key])
        return np.concatenate(out) if out else np.zeros((0, 2))

    def ghosts(self, parcels: Parcels, walls: list[Polyline]) -> Ghosts:
        """The fixed particles near the ice, with the state of their nearest parcel."""
        pos = self.particle_positions(parcels, walls)
        if pos.shape[0] == 0 or parcels.n == 0:
            return Ghosts.empty()
        dist, idx = cKDTree(parcels.position).query(pos)
        keep = dist < 2.0 * np.maximum(parcels.smoothing_length[idx], self.spacing)
        pos, idx = pos[keep], idx[keep]
        k = pos.shape[0]
        if k == 0:
            return Ghosts.empty()
        dens = parcels.density[idx].copy()
        return Ghosts(
            position=pos,
            velocity=np.zeros((k, 2)),
            mass=dens * self.spacing**2,
            smoothing_length=np.full(k, self.spacing),
            density=dens,
            concentration=parcels.concentration[idx].copy(),
            thickness=parcels.thickness[idx].copy(),
            sxx=parcels.sxx[idx].copy(),
            syy=parcels.syy[idx].copy(),
            sxy=parcels.sxy[idx].copy(),
            pressure=parcels.pressure[idx].copy(),
            source=np.full(k, -1, dtype=np.int64),
            reflection=np.zeros((k, 2, 2)),
            stress_source=idx.astype(np.int64),
        )

    def forces(
        self,
        parcels: Parcels,
        walls: list[Polyline],
        internal_force: np.ndarray,
        other_force: np.ndarray,
        dt: float | None = None,
    ) -> np.ndarray:
        """Bank friction of eq. 40 on contact parcels (as for the images), shape (n, 2), N."""
        n = parcels.n
        total = np.zeros((n, 2))
        normal_total = np.zeros(n)
        per_wall: list[np.ndarray] = []
        driving = np.asarray(internal_force, float) + np.asarray(other_force, float)
        l_b = contact_length(parcels, self.rho_ice)
        contacts: list[tuple] = []
        for wall in walls:
            frame = wall_frame(wall, parcels.position)
            contact = frame.distance < self.contact_range * parcels.initial_smoothing_length
            sig_n = normal_stress(parcels.sxx, parcels.syy, parcels.sxy, frame.normal)
            f_n = np.where(
                contact,
                normal_bank_force(sig_n, parcels.concentration, parcels.thickness, l_b),
                0.0,
            )
            if self.friction_coefficient > 0 and np.any(f_n > 0):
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
                k = np.flatnonzero(f_n > 0)
                contacts.append((k, frame.tangent[k].copy(),
                                 self.friction_coefficient * f_n[k], friction[k].copy()))
            per_wall.append(f_n)
            normal_total += f_n
        self.last_normal_force = normal_total
        self.last_friction = total.copy()
        self.last_wall_normal_force = per_wall
        self.last_contacts = contacts
        return total

    def constrain(self, parcels: Parcels, old_position: np.ndarray, walls: list[Polyline]) -> None:
        """No correction; count the moves that crossed a wall."""
        self.count_crossings(parcels.ids, old_position, parcels.position, walls)
