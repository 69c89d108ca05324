"""Boundary treatments (section 3.3), behind one :class:`BoundaryTreatment` contract."""

from riverice.boundaries.base import BOUNDARIES, BoundaryTreatment, Ghosts

get = BOUNDARIES.get
available = BOUNDARIES.available

__all__ = ["BOUNDARIES", "BoundaryTreatment", "Ghosts", "available", "get"]
