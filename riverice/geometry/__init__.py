"""Geometry of the river: polylines for banks, booms and sections."""

from riverice.geometry.polyline import Polyline, Projection

__all__ = ["Polyline", "Projection"]
