"""Boundary treatments (section 3.3): method of images, repulsive wall force, fixed particles.

Importing this package fills the registry :data:`BOUNDARIES`:
``"images"`` (:class:`ImageBoundary`, the paper's choice), ``"repulsive"``
(:class:`RepulsiveBoundary`) and ``"fixed"`` (:class:`FixedParticleBoundary`).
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
