"""The Gaussian kernel of the paper (eq. 17), truncated by a square or a circle.

Eq. 17: ``W(r, l) = exp(-r^2 / l^2) / (pi l^2)``. Its integral over the whole
plane is 1, but a simulation only sums over a finite neighbourhood, so the
kernel used in practice is *truncated*. Two truncations are offered:

``window="square"`` (the paper's choice, section 3.4 and eq. 45)
    W is kept where ``|dx| <= T l`` and ``|dy| <= T l`` (half-width ``T``,
    default 2, i.e. the 4l x 4l window). Its integral is ``erf(T)^2``, so the
    truncation error is ``1 - erf(T)^2`` (9.3e-3 for T = 2). On a lattice of
    spacing l the window holds 5 x 5 parcels, corners at ``2 sqrt(2) l``
    included, and the density sum gives eq. 45's 0.999928. The radial
    ``support`` is therefore ``sqrt(2) T`` (the corners), while the neighbour
    search must be run with ``window="square"`` and radius
    ``search_radius_factor * l = T l``.
``window="circle"``
    W is kept where ``r < T l``. Its integral is ``1 - exp(-T^2)``, so the
    truncation error is ``exp(-T^2)`` (1.8e-2 for T = 2). On the same lattice
    with T = 2 only the 3 x 3 parcels strictly inside ``r < 2l`` remain and the
    sum is about 0.959, which leaves a free-drifting field about 4 % below
    N_max (see the reading notes on eq. 45). Search with ``window="circle"``
    and radius ``T l``.

Gradient sums feel the cut more than the density does. On the spacing-l
lattice, the SPH gradient of a linear field (eqs. 25-28, and likewise the
stress divergence of eqs. 20-21) comes out 0.4 % low with the square window
but 15 % low (factor 0.848) with the circle ``r < 2l``, whose cut removes the
ring at ``r = 2l`` that carries much of the gradient weight; ``T = 3`` brings
the circle within 1 %. The tests check both figures.

``renormalise=True`` divides W by the truncated integral, so that the integral
of the truncated kernel is 1 to round-off. Note that this does *not* improve a
lattice sum that already overshoots the continuous integral: with the square
window on the spacing-l lattice the renormalised sum is 0.999928 / erf(2)^2 =
1.0093.

The square window is closed (``|dx| <= T l``) because eq. 45 counts the
parcels lying exactly on its edge; the neighbour searches use an open window
(``|dx| < R``), so the square search radius carries a relative margin of
:data:`EDGE_MARGIN` that makes such edge parcels be found. The gradient is
that of the smooth Gaussian inside the window and zero outside: the jump of the
truncated kernel at the window edge (``exp(-T^2)/(pi l^2)`` on the circle) is
not represented, as in the paper.
"""

from __future__ import annotations

import math

import numpy as np

from riverice.kernels.base import KERNELS, Kernel
from riverice.validation import check_choice, check_positive

#: Relative widening of the closed square window and its search radius, so that
#: parcels exactly on the window edge (eq. 45's lattice) are kept and found.
EDGE_MARGIN = 1e-9

WINDOWS = ("square", "circle")


@KERNELS.register("gaussian")
class Gaussian(Kernel):
    """Gaussian kernel of eq. 17, ``W = exp(-r^2/l^2) / (pi l^2)``, truncated.

    Parameters
    ----------
    truncation : float, default 2.0
        Truncation distance T in units of l: the half-width of the square window
        or the radius of the circular one.
    window : {"square", "circle"}, default "square"
        Shape of the truncation; "square" is the paper's 4l x 4l window (for T = 2).
    renormalise : bool, default False
        Divide by the integral of the truncated kernel so that it integrates to 1.

    Attributes
    ----------
    support : float
        Radial extent in units of l: ``T`` for the circle, ``sqrt(2) T`` (the
        window corners, plus :data:`EDGE_MARGIN`) for the square.
    search_radius_factor : float
        Radius in units of l to pass to the neighbour search with ``window``:
        ``T`` (square: plus :data:`EDGE_MARGIN`).

    Notes
    -----
    Truncation error ``1 - integral of W dA`` (see :meth:`truncation_error`):
    ``1 - erf(T)^2`` for the square, ``exp(-T^2)`` for the circle, 0 when
    renormalised (to round-off).
    """

    def __init__(
        self, truncation: float = 2.0, window: str = "square", renormalise: bool = False
    ) -> None:
        self.truncation = check_positive("truncation", truncation)
        self.window = check_choice("window", window, WINDOWS)
        self.renormalise = bool(renormalise)
        t = self.truncation
        if self.window == "square":
            self._edge = t * (1.0 + EDGE_MARGIN)
            self.support = math.sqrt(2.0) * self._edge
            self._raw_integral = math.erf(t) ** 2
        else:
            self._edge = t
            self.support = t
            self._raw_integral = -math.expm1(-t * t)
        self._scale = (1.0 / self._raw_integral if self.renormalise else 1.0) / math.pi

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(truncation={self.truncation!r}, window={self.window!r}, "
            f"renormalise={self.renormalise!r})"
        )

    @property
    def normalisation(self) -> float:
        """Prefactor c of ``W = c exp(-r^2/l^2) / l^2``: ``1/pi`` or, renormalised, ``1/(pi I)``.

        ``I`` is the integral of the truncated eq. 17 (``1 - truncation error``
        before renormalisation).
        """
        return float(self._scale)

    @property
    def search_radius_factor(self) -> float:
        """Search radius in units of l: the square half-width (with margin) or the circle radius."""
        return float(self._edge)

    def truncation_error(self) -> float:
        """``1 - integral of W dA`` over the truncated support.

        ``1 - erf(T)^2`` (square window), ``exp(-T^2)`` (circle), or 0 when
        renormalised.
        """
        return 0.0 if self.renormalise else 1.0 - self._raw_integral

    def w(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Radial profile of eq. 17 (times the renormalisation factor), 1/m^2.

        Zero for ``r >= support * l``. For the square window this is the profile
        inside the circumscribed circle; use :meth:`value` for the masked kernel.
        """
        r = np.asarray(r, dtype=np.float64)
        l = np.asarray(l, dtype=np.float64)
        q2 = (r / l) ** 2
        val = np.exp(-q2) * (self._scale / (l * l))
        return np.where(r < self.support * l, val, 0.0)

    def dw_dr(self, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """``dW/dr = -2 r / l^2 * W`` inside the support, 0 outside, 1/m^3."""
        r = np.asarray(r, dtype=np.float64)
        l = np.asarray(l, dtype=np.float64)
        return -2.0 * r / (l * l) * self.w(r, l)

    def _inside(self, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        if self.window == "square":
            edge = self._edge * l
            return (np.abs(dx) <= edge) & (np.abs(dy) <= edge)
        return r < self._edge * l

    def value(self, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, l: np.ndarray) -> np.ndarray:
        """Truncated kernel of eq. 17 for separation ``(dx, dy)``, 1/m^2."""
        r = np.asarray(r, dtype=np.float64)
        l = np.asarray(l, dtype=np.float64)
        val = np.exp(-((r / l) ** 2)) * (self._scale / (l * l))
        return np.where(self._inside(dx, dy, r, l), val, 0.0)

    def value_and_gradient(
        self, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, l: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(W, dW/dx, dW/dy)`` of eq. 17 with one exponential per point."""
        l = np.asarray(l, dtype=np.float64)
        val = self.value(dx, dy, r, l)
        f = (-2.0 / (l * l)) * val
        return val, f * dx, f * dy

    def gradient(
        self, dx: np.ndarray, dy: np.ndarray, r: np.ndarray, l: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Gradient of eq. 17 with respect to the first point, ``-2 (dx, dy) / l^2 * W``, 1/m^3.

        Zero outside the window (the edge jump is not represented).
        """
        l = np.asarray(l, dtype=np.float64)
        f = -2.0 / (l * l) * self.value(dx, dy, r, l)
        return f * dx, f * dy


@KERNELS.register("gaussian_circle")
class GaussianCircle(Gaussian):
    """The Gaussian of eq. 17 truncated at ``r < T l`` (circular support, default T = 2).

    Truncation error ``exp(-T^2)`` (1.8e-2 for T = 2). See :class:`Gaussian`.
    """

    def __init__(
        self, truncation: float = 2.0, window: str = "circle", renormalise: bool = False
    ) -> None:
        super().__init__(truncation=truncation, window=window, renormalise=renormalise)


@KERNELS.register("gaussian_renormalised")
class GaussianRenormalised(Gaussian):
    """The Gaussian of eq. 17, circular support, divided by ``1 - exp(-T^2)``.

    Integrates to 1 over its support to round-off. See :class:`Gaussian`.
    """

    def __init__(
        self, truncation: float = 2.0, window: str = "circle", renormalise: bool = True
    ) -> None:
        super().__init__(truncation=truncation, window=window, renormalise=renormalise)
