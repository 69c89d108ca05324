"""The quintic spline kernel in 2-D (Morris, Fox & Zhu 1997), support 3 l.

With ``q = r / l``, ``(x)_+ = max(x, 0)`` and ``sigma = 7 / (478 pi)``::

    W = sigma / l^2 * [(3 - q)_+^5 - 6 (2 - q)_+^5 + 15 (1 - q)_+^5]

Support: 3 l. Normalised exactly: the integral of W over the plane is 1.
"""

from __future__ import annotations

import math

import numpy as np

from riverice.kernels.base import KERNELS, Kernel

#: 2-D normalisation constant of the quintic spline (times 1/l^2).
SIGMA_2D = 7.0 / (478.0 * math.pi)


@KERNELS.register("quintic_spline")
class QuinticSpline(Kernel):
    """Quintic spline, 2-D, support ``3 l``, normalisation ``7 / (478 pi l^2)``."""

    support = 3.0

    def w(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Kernel value, 1/m^2."""
        l = np.asarray(l, dtype=np.float64)
        q = np.asarray(r, dtype=np.float64) / l
        q = np.where(np.asarray(r) >= self.support * l, self.support, q)  # exactly 0 there
        a = np.clip(3.0 - q, 0.0, None)
        b = np.clip(2.0 - q, 0.0, None)
        c = np.clip(1.0 - q, 0.0, None)
        return SIGMA_2D / (l * l) * (a**5 - 6.0 * b**5 + 15.0 * c**5)

    def dw_dr(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Radial derivative, 1/m^3."""
        l = np.asarray(l, dtype=np.float64)
        q = np.asarray(r, dtype=np.float64) / l
        q = np.where(np.asarray(r) >= self.support * l, self.support, q)  # exactly 0 there
        a = np.clip(3.0 - q, 0.0, None)
        b = np.clip(2.0 - q, 0.0, None)
        c = np.clip(1.0 - q, 0.0, None)
        return SIGMA_2D / (l * l * l) * (-5.0 * a**4 + 30.0 * b**4 - 75.0 * c**4)
