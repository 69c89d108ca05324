"""Boundary treatments (section 3.3): method of images, repulsive wall force, fixed particles.

Importing this package fills the registry :data:`BOUNDARIES`:

``"images"`` (:class:`ImageBoundary`, the paper's choice)
    A mirror image per wall for every parcel within 2l (same m, l, M, N, t, P;
    velocity ``R v`` and stress ``R S R`` with ``R = I - 2 n n^T`` in the local
    wall frame), corner images for parcels near two walls, images kept at
    least 0.5 l behind the wall (pitfall 4), partial-slip Coulomb bank
    friction (eq. 40, F_N = max(0, -sigma_N) N t l_B, never reversing the
    tangential motion), and a crossing guard that counts its corrections.
``"repulsive"`` (:class:`RepulsiveBoundary`)
    Monaghan's (1994) Lennard-Jones wall force, D = 10 m^2/s^2, r0 = l0/2,
    p1 = 12, p2 = 4; eq.-40 friction from the repulsive force; a stiffness
    time-step limit (:meth:`RepulsiveBoundary.max_time_step`); no guard:
    crossings are counted.
``"fixed"`` (:class:`FixedParticleBoundary`)
    Immobile particles along the walls (spacing l0/2, two rows), velocity zero,
    with the state of their nearest parcel; eq.-40 friction as for the images;
    no guard: crossings are counted.

Every treatment works with any polyline bank or boom (wall frames are taken at
the nearest wall point, so bends and narrowings need no special case) and
either wall orientation. Supporting modules: :mod:`~riverice.boundaries.walls`
(frames, mirror maps), :mod:`~riverice.boundaries.friction` (eq. 40),
:mod:`~riverice.boundaries.guard` (crossing detection, put-back, counters),
:mod:`~riverice.boundaries.probe` (an active-wall test bench). Input checks of
banks, booms and parcel placement are in :mod:`riverice.geometry.checks`.

Simulator contract (see :class:`Ghosts`): ghosts are made before the density
and stress passes; refresh images from their parcels with
:meth:`Ghosts.refreshed` and keep the own state of fixed particles
(``source == -1``), except the stress, N, t and P of those with a
``stress_source``, which are their parcel's current ones (and the
integrator's stress map, :meth:`Ghosts.stress_maps`); honour
:meth:`BoundaryTreatment.max_time_step`; pass ``dt`` to
:meth:`BoundaryTreatment.forces`.
"""

from riverice.boundaries.base import BOUNDARIES, BoundaryTreatment, Ghosts
from riverice.boundaries.fixed import FixedParticleBoundary
from riverice.boundaries.images import ImageBoundary
from riverice.boundaries.repulsive import RepulsiveBoundary

get = BOUNDARIES.get
available = BOUNDARIES.available

__all__ = [
    "BOUNDARIES",
    "BoundaryTreatment",
    "FixedParticleBoundary",
    "Ghosts",
    "ImageBoundary",
    "RepulsiveBoundary",
    "available",
    "get",
]
