"""Repulsive wall force after Monaghan (1994) and Monaghan & Kocharyan (1995).

Each wall pushes a parcel at distance r < r0 along the wall normal with a
Lennard-Jones type force per unit mass (Monaghan 1994, J. Comput. Phys. 110,
399, his boundary force):

    f(r) = D / r * [(r0 / r)^p1 - (r0 / r)^p2],   r < r0;   f = 0 otherwise,

so the force on a parcel of mass m is ``m f(r) n`` (n the unit normal from the
wall to the parcel). Monaghan places boundary particles along the wall and
sums this force over them; here the force is taken from the distance to the
continuous wall (its nearest point), which is the limit of closely spaced
boundary particles and keeps curved banks, bends and narrowings free of the
ripple of discrete wall particles. No ghosts: the SPH sums near the wall see
a truncated neighbourhood.

Parameters (stated, constant, as the paper criticises): D = 10 m^2/s^2
(chosen for the Fig. 3/4 channel: it holds a parcel against an acceleration of
about 1 m/s^2, the boom load scale of a 0.6 m/s current on a 50 m parcel, at
r ~ 0.9 r0), r0 = half the parcel's initial linear size l0 (the distance of a
lattice row's centres from the wall), p1 = 12, p2 = 4 (Monaghan's values).

Bank friction (eq. 40) uses the repulsive force as the normal force F_N, for
the same Coulomb rule as the other treatments. The treatment has no crossing
guard: a move that jumps over the repulsive layer in one step crosses, and
beyond the wall the force points the wrong way. :meth:`constrain` only counts
crossings (:attr:`crossings`, :attr:`crossed_ids`).
"""

from __future__ import annotations

import numpy as np

from riverice.boundaries.base import BOUNDARIES, BoundaryTreatment, Ghosts
from riverice.boundaries.friction import StickSlipContacts, coulomb_friction
from riverice.boundaries.guard import CrossingCounter
from riverice.boundaries.walls import wall_frame
from riverice.geometry import Polyline
from riverice.geometry.checks import check_friction_coefficient
from riverice.parcels import Parcels
from riverice.validation import check_positive


def lennard_jones_acceleration(
    r: np.ndarray, r0: np.ndarray, strength: float, p1: float, p2: float
) -> np.ndarray:
    """Magnitude of Monaghan's (1994) wall force per unit mass, m/s^2.

    ``D / r [(r0/r)^p1 - (r0/r)^p2]`` for ``r < r0``, zero beyond; ``r`` is
    clipped below at ``1e-3 r0`` to keep the force finite.
    """
    rr = np.maximum(np.asarray(r, float), 1e-3 * r0)
    q = r0 / rr
    f = strength / rr * (q**p1 - q**p2)
    return np.where(rr < r0, f, 0.0)


@BOUNDARIES.register("repulsive")
class RepulsiveBoundary(StickSlipContacts, CrossingCounter, BoundaryTreatment):
    """Monaghan-type Lennard-Jones wall force with Coulomb bank friction.

    Parameters
    ----------
    strength : float
        D, m^2/s^2 (default 10; see module docstring).
    cutoff : float, optional
        r0, m. Default: ``cutoff_factor * l0`` of each parcel.
    cutoff_factor : float
        r0 in units of the parcel's initial smoothing length l0 when
        ``cutoff`` is not given (default 0.5).
    p1, p2 : float
        Exponents, p1 > p2 > 0 (Monaghan: 12 and 4).
    friction_coefficient : float
        tan(phi_B) >= 0 of eq. 40 (paper: 1.04).
    courant : float
        Safety factor of :meth:`max_time_step`.
    stick_slip : bool
        Coulomb stick-slip at the walls (as for
        :class:`~riverice.boundaries.images.ImageBoundary`): default False.

    Attributes
    ----------
    crossings, crossed_ids
        See :class:`~riverice.boundaries.guard.CrossingCounter`.
    last_normal_force : ndarray, shape (n,)
        Repulsive (normal) force magnitude of the last :meth:`forces` call, N.
    last_friction : ndarray, shape (n, 2)
        Bank friction of the last call, N.
    last_wall_normal_force : list of ndarray
        Normal force per wall of the last call, N.
    """

    def __init__(
        self,
        strength: float = 10.0,
        cutoff: float | None = None,
        cutoff_factor: float = 0.5,
        p1: float = 12.0,
        p2: float = 4.0,
        friction_coefficient: float = 1.04,
        courant: float = 0.5,
        stick_slip: bool = False,
    ) -> None:
        self.strength = check_positive("strength", strength)
        self.courant = check_positive("courant", courant)
        self.cutoff = None if cutoff is None else check_positive("cutoff", cutoff)
        self.cutoff_factor = check_positive("cutoff_factor", cutoff_factor)
        self.p2 = check_positive("p2", p2)
        self.p1 = check_positive("p1", p1)
        if self.p1 <= self.p2:
            raise ValueError(f"p1 = {p1!r} must be larger than p2 = {p2!r}")
        self.friction_coefficient = check_friction_coefficient(friction_coefficient)
        self.stick_slip = bool(stick_slip)
        self.reset_counters()

    def reset_counters(self) -> None:
        """Zero the crossing counter and forget the last forces."""
        CrossingCounter.reset_counters(self)
        self.last_normal_force = np.zeros(0)
        self.last_friction = np.zeros((0, 2))
        self.last_wall_normal_force: list[np.ndarray] = []

    def ghosts(self, parcels: Parcels, walls: list[Polyline]) -> Ghosts:
        """No ghosts: the walls act through :meth:`forces` only."""
        return Ghosts.empty()

    def _r0(self, parcels: Parcels) -> np.ndarray:
        if self.cutoff is not None:
            return np.full(parcels.n, self.cutoff)
        return self.cutoff_factor * parcels.initial_smoothing_length

    def forces(
        self,
        parcels: Parcels,
        walls: list[Polyline],
        internal_force: np.ndarray,
        other_force: np.ndarray,
        dt: float | None = None,
    ) -> np.ndarray:
        """Repulsion ``m f(r) n`` from every wall plus eq.-40 friction, shape (n, 2), N."""
        n = parcels.n
        r0 = self._r0(parcels)
        total = np.zeros((n, 2))
        per_wall: list[np.ndarray] = []
        frames = []
        for wall in walls:
            frame = wall_frame(wall, parcels.position)
            f_n = parcels.mass * lennard_jones_acceleration(
                frame.distance, r0, self.strength, self.p1, self.p2
            )
            total += f_n[:, None] * frame.normal
            per_wall.append(f_n)
            frames.append(frame)
        friction_total = np.zeros((n, 2))
        contacts: list[tuple] = []
        if self.friction_coefficient > 0:
            driving = np.asarray(internal_force, float) + np.asarray(other_force, float) + total
            for frame, f_n in zip(frames, per_wall, strict=True):
                if np.any(f_n > 0):
                    friction = coulomb_friction(
                        f_n,
                        frame.tangent,
                        parcels.velocity,
                        driving + friction_total,
                        parcels.mass,
                        self.friction_coefficient,
                        dt,
                    )
                    friction_total += friction
                    k = np.flatnonzero(f_n > 0)
                    contacts.append((k, frame.tangent[k].copy(),
                                     self.friction_coefficient * f_n[k], friction[k].copy()))
        self.last_normal_force = np.sum(per_wall, axis=0) if per_wall else np.zeros(n)
        self.last_friction = friction_total
        self.last_wall_normal_force = per_wall
        self.last_contacts = contacts
        return total + friction_total

    def max_time_step(self, parcels: Parcels, walls: list[Polyline]) -> float:
        """Stable explicit step for the wall force, s.

        ``dt <= courant / sqrt(k)`` with k = |df/dr| the stiffness of the
        force per unit mass at each parcel within 1.2 r0 of a wall (evaluated
        at min(r, r0), so a parcel just arriving at r0 already sees
        k = (p1 - p2) D / r0^2), and ``dt <= 0.1 r0 / |v|`` so no parcel
        moves more than a tenth of the layer per step. ``courant`` is
        :attr:`courant` (0.5).
        """
        r0 = self._r0(parcels)
        dt = np.inf
        speed = np.hypot(parcels.velocity[:, 0], parcels.velocity[:, 1])
        for wall in walls:
            d = wall.project(parcels.position).distance
            near = d < 1.2 * r0
            if not near.any():
                continue
            r = np.maximum(np.minimum(d[near], r0[near]), 1e-3 * r0[near])
            q = r0[near] / r
            # f = D/r (q^p1 - q^p2); df/dr = -D/r^2 ((p1+1) q^p1 - (p2+1) q^p2)
            k = (
                self.strength
                / r**2
                * np.abs((self.p1 + 1) * q**self.p1 - (self.p2 + 1) * q**self.p2)
            )
            dt = min(dt, float(np.min(self.courant / np.sqrt(k))))
            v = speed[near]
            moving = v > 0
            if moving.any():
                dt = min(dt, float(np.min(0.1 * r0[near][moving] / v[moving])))
        return dt

    def constrain(self, parcels: Parcels, old_position: np.ndarray, walls: list[Polyline]) -> None:
        """No correction; count the moves that crossed a wall."""
        self.count_crossings(parcels.ids, old_position, parcels.position, walls)
