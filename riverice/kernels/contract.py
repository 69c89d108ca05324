"""A check of the kernel contract, run once on a kernel from outside riverice.

The built-in kernels are tested one by one (``tests/test_kernels.py``); a plug-in kernel is
not. A kernel that returns the wrong shape, is not normalised, is not zero beyond its
support or whose ``dw_dr`` is not the derivative of its ``w`` gives wrong ice without an
error, so :class:`~riverice.simulation.Simulation` calls :func:`check_kernel` on such a
kernel before its first step, and the error names the kernel and what is wrong.
"""

from __future__ import annotations

import math

import numpy as np

from riverice.kernels.base import Kernel

#: Smoothing lengths the contract is checked at, m (the kernel must scale with l).
CHECK_LENGTHS = (1.0, 25.0)

#: Tolerance on the integral of W over the plane (against 1 - truncation_error).
NORMALISATION_TOLERANCE = 1e-3

#: Tolerance on dw_dr against a central difference of w, relative to max |dw_dr|.
DERIVATIVE_TOLERANCE = 1e-4


def _fail(kernel: Kernel, what: str) -> ValueError:
    named = kernel.kernel if isinstance(kernel, _Calling) else kernel
    return ValueError(f"kernel {type(named).__name__} {what}; allowed: the contract of "
                      "riverice.kernels.base.Kernel (arrays shaped like r, W zero beyond "
                      "support * l, integral of W over the plane 1 - truncation_error(), "
                      "dw_dr the derivative of w)")


class _Calling:
    """Calls a kernel's methods, turning any exception they raise into one naming them."""

    def __init__(self, kernel: Kernel) -> None:
        self.kernel = kernel

    def __getattr__(self, method: str):
        bound = getattr(self.kernel, method)
        if not callable(bound):
            return bound

        def call(*args):
            try:
                return bound(*args)
            except Exception as exc:  # noqa: BLE001 - a plug-in may raise anything
                shapes = ", ".join(str(np.shape(a)) for a in args)
                raise _fail(self.kernel, f"{method} raised {type(exc).__name__}: {exc} (called "
                                         f"with arrays of shapes {shapes})") from exc

        return call


def _array(kernel: Kernel, method: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    try:
        out = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise _fail(kernel, f"{method} returned {type(value).__name__}, not numbers") from None
    if out.shape != shape:
        raise _fail(kernel, f"{method} returned shape {out.shape} for arguments of shape "
                            f"{shape}")
    if not np.all(np.isfinite(out)):
        raise _fail(kernel, f"{method} returned non-finite values")
    return out


def _radial_integral(kernel: Kernel, l: float) -> float:
    """2 pi int_0^(support l) W(r) r dr by the composite Simpson rule on 4001 points."""
    r = np.linspace(0.0, kernel.support * l, 4001)
    f = _array(kernel, "w", kernel.w(r, np.full_like(r, l)), r.shape) * r
    h = r[1] - r[0]
    return 2.0 * math.pi * h / 3.0 * float(f[0] + f[-1] + 4.0 * f[1:-1:2].sum()
                                           + 2.0 * f[2:-1:2].sum())


def _square_integral(kernel: Kernel, l: float) -> float:
    """The integral of ``value`` over the search square, by the midpoint rule (800^2)."""
    half = kernel.search_radius_factor * l
    m = 800
    c = (np.arange(m) + 0.5) / m * 2.0 * half - half
    dx, dy = (a.ravel() for a in np.meshgrid(c, c))
    r = np.hypot(dx, dy)
    w = _array(kernel, "value", kernel.value(dx, dy, r, np.full_like(r, l)), r.shape)
    return float(w.sum()) * (2.0 * half / m) ** 2


def check_kernel(kernel: Kernel) -> None:
    """Raise ValueError, naming the kernel, unless it keeps the kernel contract.

    Checked at l = 1 m and 25 m: ``support`` positive and finite and ``window`` one of
    ``"circle"``/``"square"``; ``w``, ``dw_dr``, ``value``, ``gradient`` and
    ``value_and_gradient`` return finite arrays shaped like ``r``; W zero beyond
    ``support * l`` (a circular window); the integral of W over the plane within 1e-3
    of ``1 - truncation_error()``; ``dw_dr`` within 1e-4 (of its largest value) of a
    central difference of ``w``.

    Parameters
    ----------
    kernel : Kernel
        The kernel to check.

    Raises
    ------
    ValueError
        For the first broken rule, naming the kernel's class and the rule.
    """
    support = getattr(kernel, "support", None)
    kernel = _Calling(kernel)  # type: ignore[assignment]
    if not isinstance(support, int | float) or not (math.isfinite(support) and support > 0):
        raise _fail(kernel, f"has support = {support!r} (in units of l)")
    if kernel.window not in ("circle", "square"):
        raise _fail(kernel, f"has window = {kernel.window!r}; one of 'circle', 'square'")
    for l in CHECK_LENGTHS:
        r = np.linspace(0.0, 1.2 * support * l, 241)
        lengths = np.full_like(r, l)
        angle = np.linspace(0.0, 2.0 * math.pi, r.size)
        dx, dy = r * np.cos(angle), r * np.sin(angle)
        w = _array(kernel, "w", kernel.w(r, lengths), r.shape)
        dwdr = _array(kernel, "dw_dr", kernel.dw_dr(r, lengths), r.shape)
        _array(kernel, "value", kernel.value(dx, dy, r, lengths), r.shape)
        gradient = kernel.gradient(dx, dy, r, lengths)
        if not (isinstance(gradient, tuple | list) and len(gradient) == 2):
            raise _fail(kernel, "gradient did not return a pair (dW/dx, dW/dy)")
        for g in gradient:
            _array(kernel, "gradient", g, r.shape)
        both = kernel.value_and_gradient(dx, dy, r, lengths)
        if not (isinstance(both, tuple | list) and len(both) == 3):
            raise _fail(kernel, "value_and_gradient did not return (W, dW/dx, dW/dy)")
        for g in both:
            _array(kernel, "value_and_gradient", g, r.shape)
        outside = r >= support * l * (1.0 + 1e-9)
        if kernel.window == "circle" and np.any(w[outside] != 0.0):
            k = int(np.flatnonzero(outside & (w != 0.0))[0])
            raise _fail(kernel, f"has W({r[k]:.6g} m, l = {l:g} m) = {w[k]:.6g} 1/m^2 beyond "
                                f"its support {support:g} l")
        integral = _radial_integral(kernel, l) if kernel.window == "circle" else \
            _square_integral(kernel, l)
        expected = 1.0 - float(kernel.truncation_error())
        if abs(integral - expected) > NORMALISATION_TOLERANCE:
            raise _fail(kernel, f"integrates to {integral:.6g} over the plane at l = {l:g} m, "
                                f"not {expected:.6g} (W must be in 1/m^2 and scale as 1/l^2)")
        inside = (r > 0.02 * support * l) & (r < 0.98 * support * l)
        step = 1e-5 * support * l
        ri = r[inside]
        central = (np.asarray(kernel.w(ri + step, lengths[inside]), dtype=np.float64)
                   - np.asarray(kernel.w(ri - step, lengths[inside]), dtype=np.float64)) \
            / (2.0 * step)
        scale = max(float(np.abs(dwdr[inside]).max()), float(np.abs(central).max()), 1e-300)
        bad = np.abs(dwdr[inside] - central) > DERIVATIVE_TOLERANCE * scale
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise _fail(kernel, f"has dw_dr({ri[k]:.6g} m, l = {l:g} m) = "
                                f"{dwdr[inside][k]:.6g} 1/m^3, but the slope of w there is "
                                f"{central[k]:.6g}")
