"""Hydrodynamic models behind one :class:`Hydrodynamics` contract.

``"uniform"`` and ``"function"``: prescribed currents (:mod:`riverice.hydro.prescribed`).
``"finite-element"``: :class:`~riverice.hydro.fem.FiniteElementShallowWater`, the lumped-mass
leapfrog P1 shallow-water model with an ice layer (paper §2.2, §3).
"""

from riverice.hydro import (
    fem,  # noqa: F401  (registers "finite-element")
    prescribed,  # noqa: F401  (registers "uniform", "function")
)
from riverice.hydro.base import HYDRODYNAMICS, Hydrodynamics, WaterSample
from riverice.hydro.coupling import PointSampler, ice_cover_from_parcels
from riverice.hydro.fem import FiniteElementShallowWater, NegativeDepthError
from riverice.hydro.generators import bathymetry_mesh, channel_mesh, rectangle_mesh
from riverice.hydro.ice_layer import IceCover
from riverice.hydro.mesh import TriangleMesh, refine_uniform
from riverice.hydro.mesh_io import read_mesh, write_mesh
from riverice.hydro.prescribed import FunctionCurrent, UniformCurrent
from riverice.hydro.steady import SteadyResult, run_to_steady

get = HYDRODYNAMICS.get
available = HYDRODYNAMICS.available

__all__ = [
    "HYDRODYNAMICS",
    "FiniteElementShallowWater",
    "FunctionCurrent",
    "Hydrodynamics",
    "IceCover",
    "NegativeDepthError",
    "PointSampler",
    "SteadyResult",
    "TriangleMesh",
    "UniformCurrent",
    "WaterSample",
    "available",
    "bathymetry_mesh",
    "channel_mesh",
    "get",
    "ice_cover_from_parcels",
    "read_mesh",
    "rectangle_mesh",
    "refine_uniform",
    "run_to_steady",
    "write_mesh",
]
