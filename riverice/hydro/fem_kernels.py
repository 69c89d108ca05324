"""Compiled (numba) kernels of the shallow-water leapfrog step (the fast path of fem.py).

:class:`riverice.hydro.fem.FiniteElementShallowWater` has two paths that give the same
numbers to round-off (a test checks it over several steps with ice, grounded nodes,
seepage and all boundary kinds): the readable reference ("numpy" backend: sparse
matrices from :mod:`riverice.hydro.operators` and whole-array numpy expressions), and
these kernels ("numba" backend), which fuse the step into a few loops over
preallocated arrays without temporaries. With ``NUMBA_DISABLE_JIT=1`` they run as plain
Python (slow, same numbers) and the model defaults to the reference path.

Every formula here is the one of the reference, term by term; the equations are cited
where they are evaluated (the module docstring of :mod:`riverice.hydro.fem` states the
scheme). One step of the fast path:

:func:`node_prepass` (loop over nodes)
    Ice-layer state of levels n and n-1 (eqs. 10, 12-13), the fluxes f = q_l + q_i
    (eq. 8, no ice-carried flow through walls) and q q / H' at level n; the
    lower-layer depth floored at ``min_depth`` and the roughness sum
    S = n_b^(3/2) + N n_i^(3/2) (:mod:`riverice.hydro.friction`) for the friction.
    The caller takes their cube roots with numpy (``np.cbrt``: vectorised, about 1.2 ns
    per node, where a loop of scalar cube roots compiled by numba takes about 10 ns).
:func:`leapfrog_update` (a gather over the nodes, a loop over triangles, a node loop)
    Pass 1 (over the rows of the lumped nodal-gradient operator, a gather: no scatter
    into the nodes): the lumped Galerkin gradient and divergence of eta, f and
    q q / H' at level n, and the nodal projection of the element gradients of the
    lagged eta, qx, qy. Pass 2 (over the triangles): the fluctuation (element
    gradient minus the element mean of the projected nodal gradient), the
    stabilisation diffusivity, the seepage flux (eq. 9) and the eddy-viscosity stresses
    T_jk (eqs. 14-15, corrected), scattered in weak form. Node loop: continuity
    (eq. 11 / 13), momentum (eqs. 14-15) with semi-implicit composite friction, the
    leapfrog update X^(n+1) = X^(n-1) + 2 dt R, and q = 0 where the new level is
    grounded (eq. 12). Off the boundary (where the boundary conditions change nothing)
    the same loop applies the Robert-Asselin-Williams filter and checks the new depth.
:func:`finish_step` (loops over the boundary nodes only)
    Walls, outflow stage and inflow discharge; the Robert-Asselin-Williams filter and
    the boundary conditions again; the check for a non-positive or non-finite depth
    and the largest change of eta.
:func:`stability_rates` (loops over nodes and triangles)
    The wave and diffusion parts of the time-step limit.

Layout (what made these loops about twice as fast, measured on 1e5 nodes): every work
array is field-major (``table[k, i]``, one contiguous row per quantity; node-major rows
``table[i, k]`` cost more instructions per access in numba), node indices are uint32
(numba emits no negative-index wraparound for unsigned indices), and the kernels are
compiled with ``fastmath={"contract"}`` only, so that a * b + c becomes one fused
multiply-add (no reassociation, no assumption about NaN or infinity: the depth check
still sees them). Divisions and square roots are the expensive operations of the node
loops; each is evaluated once per node (1 / H' in the prepass), or only where it matters
(the storage coefficient where grounded, |U - V| under ice). The loops stay scalar: the
gathers from the node arrays by the triangles' indices are not vectorised by LLVM on
this CPU (it prefers no gather instructions), so the remaining cost is instruction
throughput and memory traffic: on 1e5 nodes about 3-4 ns per CSR entry in pass 1 and
12-16 ns per triangle in pass 2 (``benchmarks/README.md``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Rows of the (field-major) node table written by :func:`node_prepass`.
NODE_COLUMNS = 12

#: Rows of the (field-major) nodal terms of :func:`leapfrog_update`.
NODAL_ROWS = 14

#: numba fastmath flags of the kernels: only the contraction of a * b + c into one fused
#: multiply-add (one rounding instead of two; no reassociation, no assumptions about NaN
#: or infinity, so the depth check still sees them). The numbers differ from the numpy
#: reference by round-off only (tested to 1e-12 over 30 steps).
CONTRACT = {"contract"}

#: The element mean is sum_a x_a * THIRD, as the reference's ``element_mean`` matrix
#: (a multiplication, not a division by 3: divisions were a third of the step's cost).
THIRD = 1.0 / 3.0


@njit(cache=True, inline="always")
def ice_layer_state(depth, submerged, grounded_ice, concentration, min_depth):
    """Delta H, H', storage s and grounded flag of one node (eqs. 10, 12-13).

    Grounded where the ice is (``grounded_ice``) or where floating ice of submerged
    thickness t' reaches within ``min_depth`` of the bed. Delta H = H and H' = 0 where
    grounded (eq. 12), else Delta H = min(t', H) and H' = H - Delta H (eq. 10); the
    storage coefficient is s = 1 - N where grounded (eq. 13), else 1. Lengths in m.
    """
    grounded = grounded_ice or (submerged > 0.0 and depth - submerged < min_depth)
    if grounded:
        return depth, 0.0, 1.0 - concentration, True
    layer = min(submerged, depth)
    return layer, depth - layer, 1.0, False


@njit(cache=True, fastmath=CONTRACT)
def node_prepass(
    eta,
    qx,
    qy,
    eta_l,
    qx_l,
    qy_l,
    bed,
    concentration,
    thickness,
    grounded_ice,
    velocity,
    wall_slot,
    wall_normal,
    wall_corner,
    manning_bed_15,
    manning_ice_15,
    densities,
    min_depth,
    table,
    safe_depth,
    roughness,
):
    """Node quantities of one step (see module docstring); writes the three output arrays.

    Parameters
    ----------
    eta, qx, qy : ndarray (n,)
        Level n: surface elevation (m) and lower-layer unit discharge (m^2/s).
    eta_l, qx_l, qy_l : ndarray (n,)
        The lagged level n-1 (the same arrays as level n at a restart).
    bed : ndarray (n,)
        Bed elevation, m.
    concentration, thickness, grounded_ice, velocity : ndarray
        The ice cover: N, t (m), grounded flag, V (n, 2) in m/s.
    wall_slot : ndarray of int (n,)
        Index of the node in the wall arrays, -1 if it is not a wall node.
    wall_normal, wall_corner : ndarray
        Outward normal (k, 2) and corner flag (k,) of the wall nodes.
    manning_bed_15 : ndarray (n,)
        n_b^(3/2), s^(3/2)/m^(1/2).
    manning_ice_15 : float
        n_i^(3/2).
    densities : tuple of float
        (rho_i, rho), kg/m^3: the submerged thickness is t' = rho_i t / rho (eq. 10).
    min_depth : float
        Floor of the lower-layer depth, m.
    table : ndarray (12, n), output
        Field-major rows: eta, f_x, f_y, qx qx / H', qx qy / H', qy qy / H' (level n);
        eta, qx, qy, H / 3, Delta H / 3 (level n-1); 1 / max(H', min_depth) (level n,
        1/m: the node loop of :func:`leapfrog_update` reuses it).
    safe_depth : ndarray (n,), output
        max(H', min_depth) at level n, m (the caller replaces it by its cube root).
    roughness : ndarray (n,), output
        S = n_b^(3/2) + N n_i^(3/2) (the caller replaces it by its cube root).

    Returns
    -------
    any_layer : bool
        Whether some node has an ice layer Delta H > 0 at level n-1 (else no triangle
        has seepage, and :func:`leapfrog_update` skips its test).
    """
    rho_ice, rho_water = densities
    n = eta.shape[0]
    any_layer = False
    for i in range(n):
        c = concentration[i]
        submerged = rho_ice * thickness[i] / rho_water  # t' (eq. 10)
        g0 = grounded_ice[i]
        layer, lower, _storage, _gr = ice_layer_state(eta[i] - bed[i], submerged, g0, c, min_depth)
        safe = max(lower, min_depth)
        inv = 1.0 / safe
        # q_i = V Delta H (1 - N) (eq. 8), no normal component at walls, zero at corners
        carried = layer * (1.0 - c)
        qix = velocity[i, 0] * carried
        qiy = velocity[i, 1] * carried
        k = wall_slot[i]
        if k >= 0:
            if wall_corner[k]:
                qix = 0.0
                qiy = 0.0
            else:
                qn = qix * wall_normal[k, 0] + qiy * wall_normal[k, 1]
                qix -= qn * wall_normal[k, 0]
                qiy -= qn * wall_normal[k, 1]
        table[1, i] = qx[i] + qix
        table[2, i] = qy[i] + qiy
        table[3, i] = qx[i] * qx[i] * inv
        table[4, i] = qx[i] * qy[i] * inv
        table[5, i] = qy[i] * qy[i] * inv
        depth_l = eta_l[i] - bed[i]
        layer_l, _lo, _st, _g = ice_layer_state(depth_l, submerged, g0, c, min_depth)
        table[9, i] = depth_l * THIRD  # a third: their element means are sums
        table[10, i] = layer_l * THIRD
        table[11, i] = inv
        any_layer = any_layer or layer_l > 0.0
        safe_depth[i] = safe
        roughness[i] = manning_bed_15[i] + c * manning_ice_15
    return any_layer


@njit(cache=True, fastmath=CONTRACT)
def leapfrog_update(
    tri,
    geometry,
    row_start,
    columns,
    nodal_gradient,
    inv_nodal_area,
    table,
    eta,
    qx,
    qy,
    eta_old,
    qx_old,
    qy_old,
    bed,
    concentration,
    thickness,
    grounded_ice,
    velocity,
    cbrt_safe_depth,
    cbrt_roughness,
    manning_bed_15,
    manning_ice_15,
    continuity_source,
    span,
    eddy_viscosity,
    stabilisation,
    gravity,
    seepage_coefficient,
    seepage_floor,
    densities,
    min_depth,
    any_layer,
    nodal,
    eta_new,
    qx_new,
    qy_new,
    grounded_new,
    on_boundary,
    apply_filter,
    robert_coefficient,
    raw_alpha,
    eta_filtered,
    qx_filtered,
    qy_filtered,
):
    """Spatial terms, the leapfrog update, the filter and the depth check (module docstring).

    Parameters
    ----------
    tri : ndarray of uint32 (3, m)
        Triangle nodes, counter-clockwise (field-major: ``tri[k, e]``; unsigned, so that
        numba emits no negative-index wraparound).
    geometry : ndarray (8, m)
        Field-major rows: grad phi_0..2 (x, y interleaved, 1/m), area A_e (m^2),
        sqrt(2 A_e) (m).
    row_start, columns, nodal_gradient : ndarray
        The lumped nodal-gradient operator (1/A_i) sum_e (A_e/3) grad phi_j in CSR form:
        row pointers (n + 1,) and column indices (nnz,), both uint32, and the x, y
        weights (2, nnz), 1/m.
    inv_nodal_area : ndarray (n,)
        1 / A_i, 1/m^2.
    table : ndarray (12, n)
        From :func:`node_prepass`.
    eta, qx, qy : ndarray (n,)
        Level n.
    eta_old, qx_old, qy_old : ndarray (n,)
        The level the step starts from: n-1 (leapfrog) or n (Euler restart).
    bed, concentration, thickness, grounded_ice, velocity : ndarray
        Bed (m) and ice cover, as in :func:`node_prepass`.
    cbrt_safe_depth, cbrt_roughness : ndarray (n,)
        Cube roots of the two outputs of :func:`node_prepass`.
    manning_bed_15, manning_ice_15 : ndarray (n,), float
        n_b^(3/2) and n_i^(3/2).
    continuity_source : ndarray (n,)
        Added to d(eta)/dt (the grounded inflow flux), m/s; zero elsewhere.
    span : float
        2 dt (leapfrog) or dt (restart), s.
    eddy_viscosity, stabilisation, gravity, seepage_coefficient, seepage_floor : float
        eps (m^2/s), the stabilisation coefficient, g (m/s^2), lambda (m/s), J_0.
    densities : tuple of float
        (rho_i, rho), kg/m^3.
    min_depth : float
        Floor of the lower-layer depth, m.
    any_layer : bool
        From :func:`node_prepass`: False if no node has an ice layer (no seepage).
    nodal : ndarray (14, n), scratch
        Field-major rows: lumped terms (5), a third of the projected lagged gradients
        (6), weak-form diffusive terms (3).
    eta_new, qx_new, qy_new : ndarray (n,), output
        Level n+1: final at the nodes off the boundary (filtered, q = 0 where grounded);
        at the boundary nodes before the boundary conditions and the filter, which
        :func:`finish_step` applies.
    grounded_new : ndarray of bool (n,), output
        Grounded flag of the new level.
    on_boundary : ndarray of bool (n,)
        The wall, inflow and outflow nodes (left to :func:`finish_step`).
    apply_filter, robert_coefficient, raw_alpha : bool, float, float
        The Robert-Asselin-Williams filter (see :func:`finish_step`) and its nu, alpha.
    eta_filtered, qx_filtered, qy_filtered : ndarray (n,), output
        The filtered level n (not touched without the filter).

    Returns
    -------
    bad : int
        The first node off the boundary whose new depth is <= 0 or whose new state is not
        finite; -1 if none.
    change : float
        max |eta^(n+1) - eta^n| over the nodes off the boundary, m.
    """
    n = eta.shape[0]
    m = tri.shape[1]
    rho_ice, rho_water = densities
    # pass 1 (a gather over the rows of the lumped nodal-gradient operator, as the
    # reference's ``nodal_grad``): lumped Galerkin gradients and divergences of level n,
    # the nodal projection of the lagged gradients
    for i in range(n):
        ex = ey = dfx = dfy = axx = axy = ayx = ayy = 0.0
        lex = ley = lqxx = lqxy = lqyx = lqyy = 0.0
        for p in range(row_start[i], row_start[i + 1]):
            j = columns[p]
            wx = nodal_gradient[0, p]
            wy = nodal_gradient[1, p]
            ex += wx * eta[j]
            ey += wy * eta[j]
            dfx += wx * table[1, j]
            dfy += wy * table[2, j]
            axx += wx * table[3, j]
            axy += wy * table[4, j]
            ayx += wx * table[4, j]
            ayy += wy * table[5, j]
            lex += wx * eta_old[j]
            ley += wy * eta_old[j]
            lqxx += wx * qx_old[j]
            lqxy += wy * qx_old[j]
            lqyx += wx * qy_old[j]
            lqyy += wy * qy_old[j]
        nodal[0, i] = ex
        nodal[1, i] = ey
        nodal[2, i] = dfx + dfy  # div(q_l + q_i)
        nodal[3, i] = axx + axy  # div(q qx / H')
        nodal[4, i] = ayx + ayy  # div(q qy / H')
        # a third of the projection: its element mean in pass 2 is then a sum
        nodal[5, i] = lex * THIRD
        nodal[6, i] = ley * THIRD
        nodal[7, i] = lqxx * THIRD
        nodal[8, i] = lqxy * THIRD
        nodal[9, i] = lqyx * THIRD
        nodal[10, i] = lqyy * THIRD
        nodal[11, i] = 0.0
        nodal[12, i] = 0.0
        nodal[13, i] = 0.0
    # pass 2: lagged diffusive terms in weak form (seepage only where there is a layer)
    seep = seepage_coefficient > 0.0 and any_layer
    for e in range(m):
        a0, a1, a2 = tri[0, e], tri[1, e], tri[2, e]
        g0x, g0y = geometry[0, e], geometry[1, e]
        g1x, g1y = geometry[2, e], geometry[3, e]
        g2x, g2y = geometry[4, e], geometry[5, e]
        lex = g0x * eta_old[a0] + g1x * eta_old[a1] + g2x * eta_old[a2]
        ley = g0y * eta_old[a0] + g1y * eta_old[a1] + g2y * eta_old[a2]
        lqxx = g0x * qx_old[a0] + g1x * qx_old[a1] + g2x * qx_old[a2]
        lqxy = g0y * qx_old[a0] + g1y * qx_old[a1] + g2y * qx_old[a2]
        lqyx = g0x * qy_old[a0] + g1x * qy_old[a1] + g2x * qy_old[a2]
        lqyy = g0y * qy_old[a0] + g1y * qy_old[a1] + g2y * qy_old[a2]
        depth_e = table[9, a0] + table[9, a1] + table[9, a2]  # the table holds H / 3
        # orthogonal-projection stabilisation, kappa_e = c h_e sqrt(g H_e)
        kappa = stabilisation * geometry[7, e] * math.sqrt(gravity * max(depth_e, 0.0))
        f0 = lex - (nodal[5, a0] + nodal[5, a1] + nodal[5, a2])
        f1 = ley - (nodal[6, a0] + nodal[6, a1] + nodal[6, a2])
        f2 = lqxx - (nodal[7, a0] + nodal[7, a1] + nodal[7, a2])
        f3 = lqxy - (nodal[8, a0] + nodal[8, a1] + nodal[8, a2])
        f4 = lqyx - (nodal[9, a0] + nodal[9, a1] + nodal[9, a2])
        f5 = lqyy - (nodal[10, a0] + nodal[10, a1] + nodal[10, a2])
        # continuity: stabilisation flux minus the seepage flux q_s (eqs. 8-9)
        vx0 = kappa * f0
        vy0 = kappa * f1
        if seep:
            layer_e = table[10, a0] + table[10, a1] + table[10, a2]  # Delta H / 3
            if layer_e > 0.0:
                j = math.sqrt(lex * lex + ley * ley)  # |grad eta| (np.hypot to round-off)
                coef = -seepage_coefficient * layer_e / math.sqrt(max(j, seepage_floor))
                vx0 -= coef * lex
                vy0 -= coef * ley
        # momentum: T_jk = eps (dq_j/dx_k + dq_k/dx_j) (eqs. 14-15, corrected)
        txy = eddy_viscosity * (lqxy + lqyx)
        vx1 = 2.0 * eddy_viscosity * lqxx + kappa * f2
        vy1 = txy + kappa * f3
        vx2 = txy + kappa * f4
        vy2 = 2.0 * eddy_viscosity * lqyy + kappa * f5
        # weak form: -A_e grad phi_a . v_e (divided by A_a in the node loop)
        s = -geometry[6, e]
        vx0, vy0, vx1, vy1, vx2, vy2 = s * vx0, s * vy0, s * vx1, s * vy1, s * vx2, s * vy2
        nodal[11, a0] += g0x * vx0 + g0y * vy0
        nodal[12, a0] += g0x * vx1 + g0y * vy1
        nodal[13, a0] += g0x * vx2 + g0y * vy2
        nodal[11, a1] += g1x * vx0 + g1y * vy0
        nodal[12, a1] += g1x * vx1 + g1y * vy1
        nodal[13, a1] += g1x * vx2 + g1y * vy2
        nodal[11, a2] += g2x * vx0 + g2y * vy0
        nodal[12, a2] += g2x * vx1 + g2y * vy1
        nodal[13, a2] += g2x * vx2 + g2y * vy2
    # node loop: continuity, momentum with semi-implicit friction, leapfrog update, and
    # off the boundary the filter and the depth check
    half_nu = 0.5 * robert_coefficient
    keep = 1.0 - raw_alpha
    bad = -1
    change = 0.0
    for i in range(n):
        inv_a = inv_nodal_area[i]
        c = concentration[i]
        submerged = rho_ice * thickness[i] / rho_water
        g0 = grounded_ice[i]
        _layer, lower, storage, grounded = ice_layer_state(
            eta[i] - bed[i], submerged, g0, c, min_depth
        )
        safe = max(lower, min_depth)
        inv = table[11, i]  # 1 / safe, from the prepass (divisions dominate this loop)
        # continuity (eq. 11; eq. 13 with s = 1 - N where grounded, else s = 1)
        deta = nodal[11, i] * inv_a - nodal[2, i]
        if grounded:
            deta /= storage
        deta += continuity_source[i]
        # composite bed / ice friction rates k_b, k_s (riverice.hydro.friction)
        vx, vy = velocity[i, 0], velocity[i, 1]
        # |U| and |U - V| (sqrt of the sum of squares: libm's hypot is 10x slower)
        speed = math.sqrt(qx[i] * qx[i] + qy[i] * qy[i]) * inv
        ux, uy = qx[i] * inv - vx, qy[i] * inv - vy
        rel = math.sqrt(ux * ux + uy * uy) if c > 0.0 else 0.0  # k_s = 0 without ice
        base = gravity * cbrt_roughness[i] / (safe * cbrt_safe_depth[i])
        k_b = base * manning_bed_15[i] * speed
        k_s = base * c * manning_ice_15 * rel
        # momentum (eqs. 14-15): advection, pressure g H' grad eta, diffusion, ice drag
        pressure = gravity * lower
        rx = -nodal[3, i] - pressure * nodal[0, i] + nodal[12, i] * inv_a + k_s * lower * vx
        ry = -nodal[4, i] - pressure * nodal[1, i] + nodal[13, i] * inv_a + k_s * lower * vy
        e_new = eta_old[i] + span * deta
        damping = 1.0 / (1.0 + span * (k_b + k_s))
        x_new = (qx_old[i] + span * rx) * damping
        y_new = (qy_old[i] + span * ry) * damping
        # q_l = 0 where the new level is grounded (eq. 12)
        gr = g0 or (submerged > 0.0 and (e_new - bed[i]) - submerged < min_depth)
        if gr:
            x_new = 0.0
            y_new = 0.0
        grounded_new[i] = gr
        if on_boundary[i]:  # boundary conditions first: finish_step
            eta_new[i] = e_new
            qx_new[i] = x_new
            qy_new[i] = y_new
            continue
        if apply_filter:  # the RAW filter, as in finish_step
            d = half_nu * (eta_old[i] - 2.0 * eta[i] + e_new)
            eta_filtered[i] = eta[i] + raw_alpha * d
            e_new -= keep * d
            d = half_nu * (qx_old[i] - 2.0 * qx[i] + x_new)
            qx_filtered[i] = qx[i] + raw_alpha * d
            x_new -= keep * d
            d = half_nu * (qy_old[i] - 2.0 * qy[i] + y_new)
            qy_filtered[i] = qy[i] + raw_alpha * d
            y_new -= keep * d
            if gr:
                x_new = 0.0
                y_new = 0.0
        eta_new[i] = e_new
        qx_new[i] = x_new
        qy_new[i] = y_new
        depth = e_new - bed[i]
        if not (np.isfinite(depth) and depth > 0.0 and np.isfinite(x_new) and np.isfinite(y_new)):
            if bad < 0:
                bad = i
        else:
            change = max(change, abs(e_new - eta[i]))
    return bad, change


@njit(cache=True)
def impose_boundaries(
    eta,
    qx,
    qy,
    wall,
    wall_normal,
    wall_corner,
    outflow,
    stage,
    inflow,
    inflow_qx,
    inflow_qy,
):
    """Walls (no normal flow, q = 0 at corners), outflow stage, inflow discharge, in place.

    ``inflow_qx, inflow_qy`` are the inflow nodes' imposed discharge (m^2/s; zero where
    grounded); ``stage`` the outflow surface elevation, m.
    """
    for k in range(wall.shape[0]):
        w = wall[k]
        if wall_corner[k]:
            qx[w] = 0.0
            qy[w] = 0.0
        else:
            qn = qx[w] * wall_normal[k, 0] + qy[w] * wall_normal[k, 1]
            qx[w] -= qn * wall_normal[k, 0]
            qy[w] -= qn * wall_normal[k, 1]
    for k in range(outflow.shape[0]):
        eta[outflow[k]] = stage
    for k in range(inflow.shape[0]):
        qx[inflow[k]] = inflow_qx[k]
        qy[inflow[k]] = inflow_qy[k]


@njit(cache=True)
def finish_step(
    eta,
    qx,
    qy,
    eta_old,
    qx_old,
    qy_old,
    eta_new,
    qx_new,
    qy_new,
    grounded_new,
    eta_filtered,
    qx_filtered,
    qy_filtered,
    apply_filter,
    robert_coefficient,
    raw_alpha,
    bed,
    boundary_nodes,
    wall,
    wall_normal,
    wall_corner,
    outflow,
    stage,
    inflow,
    inflow_qx,
    inflow_qy,
    bad,
    change,
):
    """Boundary conditions, RAW filter, boundary conditions again and the depth check at the
    boundary nodes (``boundary_nodes``: wall, outflow and inflow nodes, each once).

    :func:`leapfrog_update` has done the same at the other nodes (there the boundary
    conditions change nothing) and passes its ``bad`` and ``change``. The
    Robert-Asselin-Williams filter (module docstring of :mod:`riverice.hydro.fem`):
    d = nu/2 (X^(n-1) - 2 X^n + X^(n+1)); X^n + alpha d is written to the ``*_filtered``
    arrays and X^(n+1) -= (1 - alpha) d in place. Without the filter the ``*_filtered``
    arrays are not touched.

    Returns
    -------
    bad : int
        The first node whose new depth is <= 0 or whose new state is not finite; -1 if none.
    change : float
        max |eta^(n+1) - eta^n|, m.
    """
    impose_boundaries(
        eta_new, qx_new, qy_new, wall, wall_normal, wall_corner, outflow, stage, inflow,
        inflow_qx, inflow_qy,
    )  # fmt: skip
    if apply_filter:
        half_nu = 0.5 * robert_coefficient
        keep = 1.0 - raw_alpha
        for k in range(boundary_nodes.shape[0]):
            i = boundary_nodes[k]
            d = half_nu * (eta_old[i] - 2.0 * eta[i] + eta_new[i])
            eta_filtered[i] = eta[i] + raw_alpha * d
            eta_new[i] -= keep * d
            d = half_nu * (qx_old[i] - 2.0 * qx[i] + qx_new[i])
            qx_filtered[i] = qx[i] + raw_alpha * d
            qx_new[i] -= keep * d
            d = half_nu * (qy_old[i] - 2.0 * qy[i] + qy_new[i])
            qy_filtered[i] = qy[i] + raw_alpha * d
            qy_new[i] -= keep * d
            if grounded_new[i]:
                qx_new[i] = 0.0
                qy_new[i] = 0.0
        impose_boundaries(
            eta_new, qx_new, qy_new, wall, wall_normal, wall_corner, outflow, stage, inflow,
            inflow_qx, inflow_qy,
        )  # fmt: skip
    for k in range(boundary_nodes.shape[0]):
        i = boundary_nodes[k]
        depth = eta_new[i] - bed[i]
        ok = np.isfinite(depth) and depth > 0.0
        ok = ok and np.isfinite(qx_new[i]) and np.isfinite(qy_new[i])
        if not ok:
            if bad < 0 or i < bad:
                bad = i
        else:
            change = max(change, abs(eta_new[i] - eta[i]))
    return bad, change


@njit(cache=True, fastmath=CONTRACT)
def stability_rates(
    tri,
    geometry,
    inv_nodal_area,
    min_altitude,
    eta,
    qx,
    qy,
    bed,
    concentration,
    thickness,
    grounded_ice,
    gravity,
    stabilisation,
    eddy_viscosity,
    seepage_coefficient,
    seepage_floor,
    densities,
    min_depth,
    work,
):
    """Wave and diffusion parts of the time-step limit (module docstring of fem.py).

    ``tri`` and ``geometry`` are as in :func:`leapfrog_update`; ``work`` is a (5, n)
    scratch array (per node: the wave speed |u| + sqrt(g H'), H, Delta H, the storage
    coefficient s and the Gershgorin rate), so that the triangle loop reads the ice-layer
    state of its vertices instead of evaluating it three times per triangle.

    Returns
    -------
    wave : float
        min_e h_e / (|u| + sqrt(g H'))_e, s (the caller multiplies by the Courant number).
    diffusion_rate : float
        max_i of the Gershgorin bound 2 / A_i sum_e D_e A_e |grad phi_i|^2 of the lagged
        diffusion operators, 1/s; D_e = kappa_e + eps + lambda Delta H_e /
        (sqrt(max(J_e, J_0)) s_e) (seepage over the storage coefficient).
    """
    n = eta.shape[0]
    m = tri.shape[1]
    rho_ice, rho_water = densities
    any_layer = False
    for i in range(n):
        depth = eta[i] - bed[i]
        submerged = rho_ice * thickness[i] / rho_water
        layer, lower, storage, _g = ice_layer_state(
            depth, submerged, grounded_ice[i], concentration[i], min_depth
        )
        safe = max(lower, min_depth)
        work[0, i] = math.sqrt(qx[i] * qx[i] + qy[i] * qy[i]) / safe + math.sqrt(gravity * safe)
        work[1, i] = depth
        work[2, i] = layer
        work[3, i] = storage
        work[4, i] = 0.0
        any_layer = any_layer or layer > 0.0
    wave = np.inf
    seep = seepage_coefficient > 0.0 and any_layer
    for e in range(m):
        a0, a1, a2 = tri[0, e], tri[1, e], tri[2, e]
        fastest = max(work[0, a0], work[0, a1], work[0, a2])
        wave = min(wave, min_altitude[e] / fastest)
        depth_e = (work[1, a0] + work[1, a1] + work[1, a2]) * THIRD
        diff = stabilisation * geometry[7, e] * math.sqrt(gravity * max(depth_e, 0.0))
        diff += eddy_viscosity
        if seep:
            layer_e = (work[2, a0] + work[2, a1] + work[2, a2]) * THIRD
            if layer_e > 0.0:
                storage_e = min(work[3, a0], work[3, a1], work[3, a2])
                gx = geometry[0, e] * eta[a0] + geometry[2, e] * eta[a1] + geometry[4, e] * eta[a2]
                gy = geometry[1, e] * eta[a0] + geometry[3, e] * eta[a1] + geometry[5, e] * eta[a2]
                slope = max(math.sqrt(gx * gx + gy * gy), seepage_floor)
                diff += seepage_coefficient * layer_e / (math.sqrt(slope) * storage_e)
        area_diff = geometry[6, e] * diff
        for k, a in ((0, a0), (1, a1), (2, a2)):
            gx, gy = geometry[2 * k, e], geometry[2 * k + 1, e]
            work[4, a] += (gx * gx + gy * gy) * area_diff * inv_nodal_area[a]
    largest = 0.0
    for i in range(n):
        largest = max(largest, work[4, i])
    return wave, 2.0 * largest
