"""Physical constants (SI units) used as defaults throughout riverice.

The paper does not print densities; the usual values are taken (see
``docs/theory``).
"""

RHO_WATER: float = 1000.0
"""Density of water, kg/m^3."""

RHO_ICE: float = 917.0
"""Density of ice, kg/m^3."""

RHO_AIR: float = 1.29
"""Density of air, kg/m^3."""

GRAVITY: float = 9.81
"""Gravitational acceleration, m/s^2."""
