"""The Wendland C2 kernel in 2-D (Wendland 1995), support 2 l.

With ``q = r / l`` and ``sigma = 7 / (4 pi)``::

    W = sigma / l^2 * (1 - q/2)^4 (1 + 2 q)   for 0 <= q < 2,   0 otherwise.

Support: 2 l. Normalised exactly: the integral of W over the plane is 1.
"""

from __future__ import annotations

import math

import numpy as np

from riverice.kernels.base import KERNELS, Kernel

#: 2-D normalisation constant of Wendland C2 with support 2 l (times 1/l^2).
SIGMA_2D = 7.0 / (4.0 * math.pi)


@KERNELS.register("wendland_c2")
class WendlandC2(Kernel):
    """Wendland C2, 2-D, support ``2 l``, normalisation ``7 / (4 pi l^2)``."""

    support = 2.0

    def w(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Kernel value, 1/m^2."""
        l = np.asarray(l, dtype=np.float64)
        q = np.asarray(r, dtype=np.float64) / l
        a = np.clip(1.0 - 0.5 * q, 0.0, None)
        return SIGMA_2D / (l * l) * a**4 * (1.0 + 2.0 * q)

    def dw_dr(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Radial derivative ``-5 q (1 - q/2)^3 sigma / l^3``, 1/m^3."""
        l = np.asarray(l, dtype=np.float64)
        q = np.asarray(r, dtype=np.float64) / l
        a = np.clip(1.0 - 0.5 * q, 0.0, None)
        return SIGMA_2D / (l * l * l) * (-5.0 * q * a**3)
