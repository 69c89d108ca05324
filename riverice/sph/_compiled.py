"""Fused numba loops over pairs: the compiled path of the SPH operators.

Each function here does, in one pass over the pairs, what the numpy path does
with gathers, temporaries and ``np.bincount``; the tests check that both give
the same numbers. ``NUMBA_DISABLE_JIT=1`` runs the same code as plain Python.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def scatter_weighted(i, j, w, a, n):
    """``out[i] += a[j] w``, ``out[j] += a[i] w`` (eqs. 16 and 18)."""
    out = np.zeros(n)
    for k in range(i.shape[0]):
        p = i[k]
        q = j[k]
        out[p] += a[q] * w[k]
        out[q] += a[p] * w[k]
    return out


@njit(cache=True)
def scatter_weighted_vector(i, j, w, m, ax, ay, n):
    """:func:`scatter_weighted` of ``m``, ``ax`` and ``ay`` in one pass over the pairs.

    Returns ``(sum m_j W, sum ax_j W, sum ay_j W)`` per particle, each summed in
    the same order as three separate :func:`scatter_weighted` calls (same numbers).
    """
    out_m = np.zeros(n)
    out_x = np.zeros(n)
    out_y = np.zeros(n)
    for k in range(i.shape[0]):
        p = i[k]
        q = j[k]
        wk = w[k]
        out_m[p] += m[q] * wk
        out_m[q] += m[p] * wk
        out_x[p] += ax[q] * wk
        out_x[q] += ax[p] * wk
        out_y[p] += ay[q] * wk
        out_y[q] += ay[p] * wk
    return out_m, out_x, out_y


@njit(cache=True)
def scatter_velocity_gradient(i, j, gx, gy, u, v, m, n):
    """Sums of eqs. 25-28 before the division by (M_i)_k."""
    dudx = np.zeros(n)
    dudy = np.zeros(n)
    dvdx = np.zeros(n)
    dvdy = np.zeros(n)
    for k in range(i.shape[0]):
        p = i[k]
        q = j[k]
        du = u[q] - u[p]
        dv = v[q] - v[p]
        tx = gx[k]
        ty = gy[k]
        mp = m[p]
        mq = m[q]
        dudx[p] += mq * du * tx
        dudy[p] += mq * du * ty
        dvdx[p] += mq * dv * tx
        dvdy[p] += mq * dv * ty
        dudx[q] += mp * du * tx
        dudy[q] += mp * du * ty
        dvdx[q] += mp * dv * tx
        dvdy[q] += mp * dv * ty
    return dudx, dudy, dvdx, dvdy


@njit(cache=True)
def scatter_internal_force(i, j, gx, gy, axx, ayy, axy, m, n):
    """Sums of eqs. 20-21: the acceleration R_k / (M_i)_k."""
    ax = np.zeros(n)
    ay = np.zeros(n)
    for k in range(i.shape[0]):
        p = i[k]
        q = j[k]
        sxx = axx[p] + axx[q]
        syy = ayy[p] + ayy[q]
        sxy = axy[p] + axy[q]
        fx = sxx * gx[k] + sxy * gy[k]
        fy = sxy * gx[k] + syy * gy[k]
        ax[p] += m[q] * fx
        ay[p] += m[q] * fy
        ax[q] -= m[p] * fx
        ay[q] -= m[p] * fy
    return ax, ay
