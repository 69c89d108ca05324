"""Add a smoothing kernel to riverice: a parabolic (Epanechnikov-type) kernel."""

import numpy as np

from riverice.kernels.base import KERNELS, Kernel


@KERNELS.register("parabolic")
class ParabolicKernel(Kernel):
    """W(r, l) = 2 / (pi h^2) (1 - r^2 / h^2) for r < h = 2 l, else 0 (1/m^2)."""

    support = 2.0  # zero beyond 2 l

    def w(self, r, l):
        """Kernel value, 1/m^2."""
        h = self.support * np.asarray(l, dtype=float)
        q2 = (np.asarray(r, dtype=float) / h) ** 2
        return np.where(q2 < 1.0, 2.0 / (np.pi * h**2) * (1.0 - q2), 0.0)

    def dw_dr(self, r, l):
        """Radial derivative dW/dr, 1/m^3."""
        h = self.support * np.asarray(l, dtype=float)
        r = np.asarray(r, dtype=float)
        return np.where(r < h, -4.0 * r / (np.pi * h**4), 0.0)
