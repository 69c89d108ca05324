"""The kernel contract shared by every smoothing kernel (eq. 17 and others).

A kernel is radial, ``W(r, l)``, with one exception the paper needs: its
square 4l x 4l search window (section 3.4, eq. 45), which truncates the
Gaussian along x and y rather than along r. To let such a window exist without
breaking the radial contract, a kernel carries three extra, backward-compatible
pieces of information:

``window``
    ``"circle"`` (the default: W is zero for ``r >= support * l``) or
    ``"square"`` (W is zero outside ``|dx|, |dy| <= half-width * l``). Pass it as
    the ``window`` argument of :meth:`riverice.neighbours.NeighbourSearch.pairs`.
``search_radius_factor``
    The search radius, in units of l, to pass to the neighbour search together
    with ``window``, so that every pair with a non-zero kernel value is found.
    For a circular kernel it equals ``support``; for a square window it is the
    half-width (the search's square test then reaches the corners at
    ``sqrt(2)`` times that radius). A circular search of radius
    ``support * l`` also finds every needed pair (a superset, since ``support``
    reaches the square's corners); the kernel's own mask discards the rest.
:meth:`Kernel.value`
    ``W`` evaluated from the separation components ``(dx, dy)``; identical to
    :meth:`Kernel.w` for circular kernels, and applying the square mask for a
    square window. SPH sums should call ``value`` and ``gradient`` (both take
    ``dx, dy``), never ``w`` alone.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from riverice.registry import Registry


class Kernel(ABC):
    """A two-dimensional smoothing kernel W(r, l).

    Subclasses state their ``support``: the kernel is zero for ``r >= support * l``
    (for the Gaussian, a truncation radius chosen by the user). All methods are
    vectorised over numpy arrays; ``r`` and ``l`` broadcast together. Units:
    r and l in m, W in 1/m^2, dW/dr in 1/m^3.
    """

    #: Radius beyond which the kernel is zero, in units of the smoothing length l.
    support: float

    #: Shape of the truncation: "circle" (zero for r >= support*l) or "square".
    window: str = "circle"

    @property
    def search_radius_factor(self) -> float:
        """Search radius in units of l to pass to the neighbour search with :attr:`window`."""
        return float(self.support)

    def search_radius(self, l: np.ndarray | float) -> np.ndarray | float:
        """Search radius ``search_radius_factor * l`` of each parcel, m."""
        return self.search_radius_factor * np.asarray(l, dtype=np.float64)

    def truncation_error(self) -> float:
        """``1 - integral of W over the plane`` (0 for an exactly normalised kernel)."""
        return 0.0

    @abstractmethod
    def w(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Kernel value W(r, l), 1/m^2."""

    @abstractmethod
    def dw_dr(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Radial derivative dW/dr, 1/m^3."""

    def value(self, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Kernel value for separation ``(dx, dy)`` with ``r = |(dx, dy)|``, 1/m^2.

        Equal to :meth:`w` for circular kernels; a square window applies its mask.
        """
        return self.w(r, l)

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

    def value_and_gradient(
        self, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, l: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(W, dW/dx, dW/dy)`` together; subclasses may override to share work."""
        gx, gy = self.gradient(dx, dy, r, l)
        return self.value(dx, dy, r, l), gx, gy

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in vars(self).items() if not k.startswith("_"))
        return f"{type(self).__name__}({params})"


KERNELS: Registry[Kernel] = Registry("kernel")
