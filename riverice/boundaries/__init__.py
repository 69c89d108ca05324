"""Boundary treatments (section 3.3): method of images, repulsive wall force, fixed particles."""

from riverice.boundaries import images  # noqa: F401  (fills the registry)
from riverice.boundaries.base import BOUNDARIES, BoundaryTreatment, Ghosts
from riverice.boundaries.images import ImageBoundary

get = BOUNDARIES.get
available = BOUNDARIES.available

__all__ = ["BOUNDARIES", "BoundaryTreatment", "Ghosts", "ImageBoundary", "available", "get"]
