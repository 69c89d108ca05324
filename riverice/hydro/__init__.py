"""Hydrodynamic models behind one :class:`Hydrodynamics` contract."""

from riverice.hydro.base import HYDRODYNAMICS, Hydrodynamics, WaterSample

get = HYDRODYNAMICS.get
available = HYDRODYNAMICS.available

__all__ = ["HYDRODYNAMICS", "Hydrodynamics", "WaterSample", "available", "get"]
