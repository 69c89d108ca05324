"""Constitutive laws of the ice cover, behind one :class:`ConstitutiveLaw` contract.

Registered laws: ``"viscous-plastic"`` (Hibler, eqs. 5-7 with the critical
stoppage of eq. 50), ``"linear-viscous"`` (constant viscosities, for
comparison) and ``"elastic-viscous-plastic"`` (Hunke & Dukowicz 1997).
"""

from riverice.laws import evp, linear_viscous, viscous_plastic  # noqa: F401  (registers)
from riverice.laws.base import LAWS, ConstitutiveLaw, StrainRates
from riverice.laws.evp import ElasticViscousPlasticLaw
from riverice.laws.linear_viscous import LinearViscousLaw
from riverice.laws.strength import ice_strength_eq7, passive_coefficient
from riverice.laws.tensors import principal_values, yield_ellipse_residual
from riverice.laws.viscous_plastic import (
    ViscousPlasticLaw,
    deformation_invariants,
    hibler_viscosities,
    plastic_stress,
    viscous_stress,
)

get = LAWS.get
available = LAWS.available

__all__ = [
    "LAWS",
    "ConstitutiveLaw",
    "ElasticViscousPlasticLaw",
    "LinearViscousLaw",
    "StrainRates",
    "ViscousPlasticLaw",
    "available",
    "deformation_invariants",
    "get",
    "hibler_viscosities",
    "ice_strength_eq7",
    "passive_coefficient",
    "plastic_stress",
    "principal_values",
    "viscous_stress",
    "yield_ellipse_residual",
]
