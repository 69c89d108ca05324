"""Constitutive laws of the ice cover, behind one :class:`ConstitutiveLaw` contract."""

from riverice.laws.base import LAWS, ConstitutiveLaw, StrainRates

get = LAWS.get
available = LAWS.available

__all__ = ["LAWS", "ConstitutiveLaw", "StrainRates", "available", "get"]
