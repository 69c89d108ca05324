"""The kernel contract shared by every smoothing kernel (eq. 17 and others)."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from riverice.registry import Registry


class Kernel(ABC):
    """A two-dimensional radial smoothing kernel W(r, l).

    Subclasses state their ``support``: the kernel is zero for ``r >= support * l``
    (for the Gaussian, a truncation radius chosen by the user). All methods are
    vectorised over numpy arrays; ``r`` and ``l`` broadcast together. Units:
    r and l in m, W in 1/m^2, dW/dr in 1/m^3.
    """

    #: Radius beyond which the kernel is zero, in units of the smoothing length l.
    support: float

    @abstractmethod
    def w(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Kernel value W(r, l), 1/m^2."""

    @abstractmethod
    def dw_dr(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Radial derivative dW/dr, 1/m^3."""

    def gradient(
        self, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, l: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Gradient of W with respect to the first point, for separation (dx, dy) = r_k - r_j.

        Returns ``(dW/dx, dW/dy)`` in 1/m^3; zero where ``r == 0``.
        """
        dwdr = self.dw_dr(r, l)
        with np.errstate(invalid="ignore", divide="ignore"):
            f = np.where(r > 0, dwdr / np.where(r > 0, r, 1.0), 0.0)
        return f * dx, f * dy

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in vars(self).items() if not k.startswith("_"))
        return f"{type(self).__name__}({params})"


KERNELS: Registry[Kernel] = Registry("kernel")
