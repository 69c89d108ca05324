"""Compiled (numba) element loops for the spatial terms of the shallow-water step.

:meth:`riverice.hydro.fem.FiniteElementShallowWater._spatial_terms_numpy` is the readable
reference (sparse matrices from :mod:`riverice.hydro.operators`); :func:`spatial_terms`
computes the same numbers in two fused passes over the triangles, without the
temporaries of the sparse path. A test checks that both agree; with
``NUMBA_DISABLE_JIT=1`` this runs as plain Python (slow, same numbers), and the model
then defaults to the numpy path.

Pass 1 (per triangle e, area A_e, shape-function gradients grad phi_a):
    element gradients of eta, f = q_l + q_i, and the momentum fluxes q q / H' at level n,
    lumped onto the nodes with weight A_e / 3 (the lumped Galerkin gradient and
    divergence); element gradients of the lagged eta, qx, qy, kept per triangle and
    lumped onto the nodes (their nodal projection).
Pass 2 (per triangle):
    the fluctuation (element gradient minus the element mean of the projected nodal
    gradient), the stabilisation diffusivity kappa_e, the seepage flux (eq. 9) and the
    eddy-viscosity stresses T_jk (eqs. 14-15, corrected), scattered in weak form
    -A_e grad phi_a . v_e / A_i.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def spatial_terms(
    tri,
    grad_phi,
    area,
    nodal_area,
    h_element,
    eta,
    fx,
    fy,
    qx,
    qy,
    inv_depth,
    eta_l,
    qx_l,
    qy_l,
    depth_l,
    layer_l,
    eddy_viscosity,
    stabilisation,
    gravity,
    seepage_coefficient,
    seepage_floor,
):
    """Nodal spatial terms of one step (see module docstring).

    Returns
    -------
    nodal : ndarray (n, 5)
        d(eta)/dx, d(eta)/dy, div(q_l + q_i), advection x, advection y (lumped Galerkin).
    diffusive : ndarray (n, 3)
        Weak-form lagged terms of continuity (stabilisation - seepage) and of the x, y
        momentum equations (eddy viscosity + stabilisation).
    """
    n = eta.shape[0]
    m = tri.shape[0]
    nodal = np.zeros((n, 5))
    proj = np.zeros((n, 6))
    elem = np.empty((m, 6))
    for e in range(m):
        a0, a1, a2 = tri[e, 0], tri[e, 1], tri[e, 2]
        w = area[e] / 3.0
        g = grad_phi[e]
        fxx0, fxx1, fxx2 = (
            qx[a0] * qx[a0] * inv_depth[a0],
            qx[a1] * qx[a1] * inv_depth[a1],
            (qx[a2] * qx[a2] * inv_depth[a2]),
        )
        fxy0, fxy1, fxy2 = (
            qx[a0] * qy[a0] * inv_depth[a0],
            qx[a1] * qy[a1] * inv_depth[a1],
            (qx[a2] * qy[a2] * inv_depth[a2]),
        )
        fyy0, fyy1, fyy2 = (
            qy[a0] * qy[a0] * inv_depth[a0],
            qy[a1] * qy[a1] * inv_depth[a1],
            (qy[a2] * qy[a2] * inv_depth[a2]),
        )
        ex = g[0, 0] * eta[a0] + g[1, 0] * eta[a1] + g[2, 0] * eta[a2]
        ey = g[0, 1] * eta[a0] + g[1, 1] * eta[a1] + g[2, 1] * eta[a2]
        div = (g[0, 0] * fx[a0] + g[1, 0] * fx[a1] + g[2, 0] * fx[a2]) + (
            g[0, 1] * fy[a0] + g[1, 1] * fy[a1] + g[2, 1] * fy[a2]
        )
        advx = (g[0, 0] * fxx0 + g[1, 0] * fxx1 + g[2, 0] * fxx2) + (
            g[0, 1] * fxy0 + g[1, 1] * fxy1 + g[2, 1] * fxy2
        )
        advy = (g[0, 0] * fxy0 + g[1, 0] * fxy1 + g[2, 0] * fxy2) + (
            g[0, 1] * fyy0 + g[1, 1] * fyy1 + g[2, 1] * fyy2
        )
        lex = g[0, 0] * eta_l[a0] + g[1, 0] * eta_l[a1] + g[2, 0] * eta_l[a2]
        ley = g[0, 1] * eta_l[a0] + g[1, 1] * eta_l[a1] + g[2, 1] * eta_l[a2]
        lqxx = g[0, 0] * qx_l[a0] + g[1, 0] * qx_l[a1] + g[2, 0] * qx_l[a2]
        lqxy = g[0, 1] * qx_l[a0] + g[1, 1] * qx_l[a1] + g[2, 1] * qx_l[a2]
        lqyx = g[0, 0] * qy_l[a0] + g[1, 0] * qy_l[a1] + g[2, 0] * qy_l[a2]
        lqyy = g[0, 1] * qy_l[a0] + g[1, 1] * qy_l[a1] + g[2, 1] * qy_l[a2]
        elem[e, 0] = lex
        elem[e, 1] = ley
        elem[e, 2] = lqxx
        elem[e, 3] = lqxy
        elem[e, 4] = lqyx
        elem[e, 5] = lqyy
        for a in (a0, a1, a2):
            nodal[a, 0] += w * ex
            nodal[a, 1] += w * ey
            nodal[a, 2] += w * div
            nodal[a, 3] += w * advx
            nodal[a, 4] += w * advy
            for c in range(6):
                proj[a, c] += w * elem[e, c]
    for i in range(n):
        inv = 1.0 / nodal_area[i]
        for c in range(5):
            nodal[i, c] *= inv
        for c in range(6):
            proj[i, c] *= inv

    diffusive = np.zeros((n, 3))
    seep = seepage_coefficient > 0.0
    for e in range(m):
        a0, a1, a2 = tri[e, 0], tri[e, 1], tri[e, 2]
        g = grad_phi[e]
        depth_e = (depth_l[a0] + depth_l[a1] + depth_l[a2]) / 3.0
        layer_e = (layer_l[a0] + layer_l[a1] + layer_l[a2]) / 3.0
        kappa = stabilisation * h_element[e] * math.sqrt(gravity * max(depth_e, 0.0))
        f0 = elem[e, 0] - (proj[a0, 0] + proj[a1, 0] + proj[a2, 0]) / 3.0
        f1 = elem[e, 1] - (proj[a0, 1] + proj[a1, 1] + proj[a2, 1]) / 3.0
        f2 = elem[e, 2] - (proj[a0, 2] + proj[a1, 2] + proj[a2, 2]) / 3.0
        f3 = elem[e, 3] - (proj[a0, 3] + proj[a1, 3] + proj[a2, 3]) / 3.0
        f4 = elem[e, 4] - (proj[a0, 4] + proj[a1, 4] + proj[a2, 4]) / 3.0
        f5 = elem[e, 5] - (proj[a0, 5] + proj[a1, 5] + proj[a2, 5]) / 3.0
        # continuity: stabilisation flux minus the seepage flux (eqs. 8-9)
        vx0 = kappa * f0
        vy0 = kappa * f1
        if seep and layer_e > 0.0:
            j = math.hypot(elem[e, 0], elem[e, 1])
            coef = -seepage_coefficient * layer_e / math.sqrt(max(j, seepage_floor))
            vx0 -= coef * elem[e, 0]
            vy0 -= coef * elem[e, 1]
        txy = eddy_viscosity * (elem[e, 3] + elem[e, 4])
        vx1 = 2.0 * eddy_viscosity * elem[e, 2] + kappa * f2
        vy1 = txy + kappa * f3
        vx2 = txy + kappa * f4
        vy2 = 2.0 * eddy_viscosity * elem[e, 5] + kappa * f5
        for k in range(3):
            a = tri[e, k]
            s = -area[e] / nodal_area[a]
            gx, gy = g[k, 0], g[k, 1]
            diffusive[a, 0] += s * (gx * vx0 + gy * vy0)
            diffusive[a, 1] += s * (gx * vx1 + gy * vy1)
            diffusive[a, 2] += s * (gx * vx2 + gy * vy2)
    return nodal, diffusive
