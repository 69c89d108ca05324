"""Hydrodynamic models behind one :class:`Hydrodynamics` contract."""

from riverice.hydro import prescribed  # noqa: F401  (registers "uniform", "function")
from riverice.hydro.base import HYDRODYNAMICS, Hydrodynamics, WaterSample
from riverice.hydro.prescribed import FunctionCurrent, UniformCurrent

get = HYDRODYNAMICS.get
available = HYDRODYNAMICS.available

__all__ = ["HYDRODYNAMICS", "FunctionCurrent", "Hydrodynamics", "UniformCurrent", "WaterSample",
           "available", "get"]
