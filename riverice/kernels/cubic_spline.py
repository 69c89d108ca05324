"""The cubic B-spline kernel in 2-D (Monaghan & Lattanzio 1985).

With ``q = r / l`` and ``sigma = 10 / (7 pi)``::

    W = sigma / l^2 * (1 - 1.5 q^2 + 0.75 q^3)   for 0 <= q < 1
    W = sigma / l^2 * 0.25 (2 - q)^3             for 1 <= q < 2
    W = 0                                        for q >= 2

Support: 2 l. Normalised exactly: the integral of W over the plane is 1.
"""

from __future__ import annotations

import math

import numpy as np

from riverice.kernels.base import KERNELS, Kernel

#: 2-D normalisation constant of the cubic B-spline (times 1/l^2).
SIGMA_2D = 10.0 / (7.0 * math.pi)


@KERNELS.register("cubic_spline")
class CubicSpline(Kernel):
    """Cubic B-spline, 2-D, support ``2 l``, normalisation ``10 / (7 pi l^2)``."""

    support = 2.0

    def w(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Kernel value, 1/m^2."""
        l = np.asarray(l, dtype=np.float64)
        q = np.asarray(r, dtype=np.float64) / l
        a = np.clip(1.0 - q, 0.0, None)
        b = np.clip(2.0 - q, 0.0, None)
        return SIGMA_2D / (l * l) * (0.25 * b**3 - a**3)

    def dw_dr(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Radial derivative, 1/m^3."""
        l = np.asarray(l, dtype=np.float64)
        q = np.asarray(r, dtype=np.float64) / l
        a = np.clip(1.0 - q, 0.0, None)
        b = np.clip(2.0 - q, 0.0, None)
        return SIGMA_2D / (l * l * l) * (-0.75 * b**2 + 3.0 * a**2)
