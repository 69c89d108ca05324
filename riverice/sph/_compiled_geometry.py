"""Compiled pair geometry for the built-in kernels (the numba path of :func:`pair_geometry`).

The numpy path evaluates the kernel through :meth:`Kernel.value_and_gradient`
with one temporary array per operation; here one numba loop per kernel does
the gathers and arithmetic in a single pass. The exponentials of the Gaussian
are left to ``np.exp`` between two loops, because numpy vectorises them and a
numba loop does not. Kernels not listed in :func:`compiled_geometry` fall back
to the numpy path. The tests check that both paths give the same numbers.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from riverice.kernels import cubic_spline, quintic, wendland
from riverice.kernels.base import Kernel
from riverice.kernels.cubic_spline import CubicSpline
from riverice.kernels.gaussian import Gaussian, GaussianCircle, GaussianRenormalised
from riverice.kernels.quintic import QuinticSpline
from riverice.kernels.wendland import WendlandC2

_GAUSSIANS = (Gaussian, GaussianCircle, GaussianRenormalised)
_SPLINES = {
    CubicSpline: (1, cubic_spline.SIGMA_2D),
    WendlandC2: (2, wendland.SIGMA_2D),
    QuinticSpline: (3, quintic.SIGMA_2D),
}


@njit(cache=True)
def _separations(x, y, l, i, j, uniform):
    """dx, dy, r and the exponents -r^2/l_i^2, -r^2/l_j^2 of every pair."""
    p = i.shape[0]
    dx = np.empty(p)
    dy = np.empty(p)
    r = np.empty(p)
    ei = np.empty(p)
    ej = np.empty(p) if not uniform else np.empty(0)
    for k in range(p):
        a = i[k]
        b = j[k]
        ddx = x[a] - x[b]
        ddy = y[a] - y[b]
        r2 = ddx * ddx + ddy * ddy
        dx[k] = ddx
        dy[k] = ddy
        r[k] = math.sqrt(r2)
        la = l[a]
        ei[k] = -r2 / (la * la)
        if not uniform:
            lb = l[b]
            ej[k] = -r2 / (lb * lb)
    return dx, dy, r, ei, ej


@njit(cache=True)
def _gaussian_side(scale, square, edge, ddx, ddy, rr, lk, ek):
    lim = edge * lk
    if square:
        inside = abs(ddx) <= lim and abs(ddy) <= lim
    else:
        inside = rr < lim
    if not inside:
        return 0.0, 0.0
    inv = 1.0 / (lk * lk)
    w = ek * scale * inv
    return w, -2.0 * inv * w


@njit(cache=True)
def _gaussian_combine(l, i, j, dx, dy, r, ei, ej, scale, square, edge, uniform):
    """W_ij and grad W_ij from the exponentials ei = exp(-r^2/l_i^2), ej likewise.

    W_ij is written over ``ei`` (each entry is read before it is overwritten), which
    saves one pair-sized array at the step's memory peak.
    """
    p = i.shape[0]
    w = ei
    gx = np.empty(p)
    gy = np.empty(p)
    for k in range(p):
        ddx = dx[k]
        ddy = dy[k]
        rr = r[k]
        wa, fa = _gaussian_side(scale, square, edge, ddx, ddy, rr, l[i[k]], ei[k])
        if uniform:
            ww = wa
            ff = fa
        else:
            wb, fb = _gaussian_side(scale, square, edge, ddx, ddy, rr, l[j[k]], ej[k])
            ww = 0.5 * (wa + wb)
            ff = 0.5 * (fa + fb)
        w[k] = ww
        gx[k] = ff * ddx
        gy[k] = ff * ddy
    return w, gx, gy


@njit(cache=True)
def _spline_side(kind, sigma, rr, lk):
    """(W, (dW/dr)/r) of the cubic (1), Wendland C2 (2) or quintic (3) spline."""
    inv_l = 1.0 / lk
    q = rr * inv_l
    norm = sigma * inv_l * inv_l
    if kind == 1:
        if q >= 2.0:
            return 0.0, 0.0
        b = 2.0 - q
        a = 1.0 - q if q < 1.0 else 0.0
        w = norm * (0.25 * b * b * b - a * a * a)
        dwdr = norm * inv_l * (-0.75 * b * b + 3.0 * a * a)
    elif kind == 2:
        if q >= 2.0:
            return 0.0, 0.0
        a = 1.0 - 0.5 * q
        a3 = a * a * a
        w = norm * a3 * a * (1.0 + 2.0 * q)
        dwdr = norm * inv_l * (-5.0 * q * a3)
    else:
        if q >= 3.0:
            return 0.0, 0.0
        a = 3.0 - q
        b = 2.0 - q if q < 2.0 else 0.0
        c = 1.0 - q if q < 1.0 else 0.0
        a2 = a * a
        b2 = b * b
        c2 = c * c
        w = norm * (a2 * a2 * a - 6.0 * b2 * b2 * b + 15.0 * c2 * c2 * c)
        dwdr = norm * inv_l * (-5.0 * a2 * a2 + 30.0 * b2 * b2 - 75.0 * c2 * c2)
    if rr > 0.0:
        return w, dwdr / rr
    return w, 0.0


@njit(cache=True)
def _spline_geometry(x, y, l, i, j, kind, sigma, uniform):
    p = i.shape[0]
    dx = np.empty(p)
    dy = np.empty(p)
    r = np.empty(p)
    w = np.empty(p)
    gx = np.empty(p)
    gy = np.empty(p)
    for k in range(p):
        a = i[k]
        b = j[k]
        ddx = x[a] - x[b]
        ddy = y[a] - y[b]
        rr = math.sqrt(ddx * ddx + ddy * ddy)
        wa, fa = _spline_side(kind, sigma, rr, l[a])
        if uniform:
            ww = wa
            ff = fa
        else:
            wb, fb = _spline_side(kind, sigma, rr, l[b])
            ww = 0.5 * (wa + wb)
            ff = 0.5 * (fa + fb)
        dx[k] = ddx
        dy[k] = ddy
        r[k] = rr
        w[k] = ww
        gx[k] = ff * ddx
        gy[k] = ff * ddy
    return dx, dy, r, w, gx, gy


def compiled_geometry(
    kernel: Kernel,
    positions: np.ndarray,
    l: np.ndarray,
    i: np.ndarray,
    j: np.ndarray,
    uniform: bool,
) -> tuple[np.ndarray, ...] | None:
    """``(dx, dy, r, w, gx, gy)`` of the symmetrised kernel (eq. 18), or None if not compiled."""
    x = np.ascontiguousarray(positions[:, 0])
    y = np.ascontiguousarray(positions[:, 1])
    if type(kernel) in _GAUSSIANS:
        square = kernel.window == "square"
        edge = kernel.search_radius_factor
        scale = kernel.normalisation
        dx, dy, r, ei, ej = _separations(x, y, l, i, j, uniform)
        np.exp(ei, out=ei)
        np.exp(ej, out=ej)
        w, gx, gy = _gaussian_combine(l, i, j, dx, dy, r, ei, ej, scale, square, edge, uniform)
        return dx, dy, r, w, gx, gy
    spec = _SPLINES.get(type(kernel))
    if spec is not None:
        return _spline_geometry(x, y, l, i, j, spec[0], spec[1], uniform)
    return None
