"""Compiled assembly of the velocity Jacobian of the SPH internal force (eqs. 20-28, eq. 5).

The implicit velocity step (:class:`~riverice.integrators.LeapfrogImplicit`)
needs ``A = d a_int / d [u; v]``: the internal acceleration of eqs. 20-21,
of the stress ``Q = sigma N t`` of eq. 5 with the viscosities (zeta, eta)
frozen, of the velocity gradient of eqs. 25-28, ghosts included (velocity
``v* = R v`` and stress ``S* = R S R`` of their real parcels). The readable
reference, :func:`riverice.integrators.jacobian.reference_jacobian`, builds it
as a chain of ``scipy.sparse`` products; here the same matrix is assembled in
CSR form straight from the pair list, in three compiled passes:

1. :func:`real_adjacency`: the pairs as a neighbour list of each real parcel,
   with the kernel gradient taken with respect to that parcel.
2. :func:`stress_blocks`: for each real parcel q, ``Q_q`` (xx, yy, xy) as a
   combination of the velocities (u_s, v_s) of the real parcels s it depends
   on (q, its real neighbours, the real parcels behind its ghost neighbours):
   a 3 x 2 block per (q, s).
3. :func:`jacobian_csr`: for each real parcel k, ``(a_x, a_y)_k`` of eqs.
   20-21 as a combination of the ``Q`` of k and of its neighbours (ghost
   neighbours through ``R Q R`` with the ghosts' stress map, which for a
   fixed particle carrying its parcel's stress is ``R = I`` while its
   velocity map is zero), i.e. a sum of the blocks of step 2, gathered
   in a dense accumulator (a two-hop stencil); plus the zig-zag damping of
   :func:`riverice.forces.zigzag_damping`. The rows go to a growing buffer
   of 2 x 2 blocks, then into the CSR arrays (column indices sorted);
   :func:`implicit_system_size` and :func:`implicit_system_fill` then give
   the step's system on the free unknowns.

Unknowns are ordered ``[u_0 .. u_{n-1}, v_0 .. v_{n-1}]`` (SI: the matrix is
in 1/s). ``NUMBA_DISABLE_JIT=1`` runs the same code as plain Python. The
tests check that both constructions give the same matrix to round-off.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def real_adjacency(i, j, gx, gy, w, n):
    """Neighbour list of each real parcel (index < n) from the pair arrays.

    Returns ``(offsets, neighbour, grad_x, grad_y, weight)``: the neighbours of
    real parcel k are ``neighbour[offsets[k]:offsets[k + 1]]``, with the
    kernel gradient with respect to ``r_k`` (1/m^3; ``-(gx, gy)`` when k is
    the pair's second member) and the kernel value W (1/m^2).
    """
    count = np.zeros(n + 1, dtype=np.int64)
    for p in range(i.shape[0]):
        if i[p] < n:
            count[i[p] + 1] += 1
        if j[p] < n:
            count[j[p] + 1] += 1
    offsets = np.cumsum(count)
    total = offsets[n]
    neighbour = np.empty(total, dtype=np.int64)
    grad_x = np.empty(total)
    grad_y = np.empty(total)
    weight = np.empty(total)
    fill = offsets[:n].copy()
    for p in range(i.shape[0]):
        a = i[p]
        b = j[p]
        if a < n:
            s = fill[a]
            neighbour[s] = b
            grad_x[s] = gx[p]
            grad_y[s] = gy[p]
            weight[s] = w[p]
            fill[a] += 1
        if b < n:
            s = fill[b]
            neighbour[s] = a
            grad_x[s] = -gx[p]
            grad_y[s] = -gy[p]
            weight[s] = w[p]
            fill[b] += 1
    return offsets, neighbour, grad_x, grad_y, weight


@njit(cache=True)
def _source_map(r, n, src, refl):
    """Real parcel and velocity map (a00, a01, a10, a11) of particle r: identity if real."""
    if r < n:
        return r, 1.0, 0.0, 0.0, 1.0
    g = r - n
    return src[g], refl[g, 0, 0], refl[g, 0, 1], refl[g, 1, 0], refl[g, 1, 1]


@njit(cache=True)
def stress_blocks(offsets, neighbour, grad_x, grad_y, mass, density, n, src, refl,
                  c_bulk_plus, c_bulk_minus, c_shear, rest_a, rest_b, skip):
    """``Q = sigma N t`` of each real parcel as blocks over the real velocities (eq. 5, eqs. 25-28).

    With ``(du/dx)_q = sum_r (m_r / M_q) dW_qr/dx_q (u_r - u_q)`` (eq. 25,
    and eqs. 26-28 likewise; a ghost r has ``u_r = R00 u_s + R01 v_s``,
    ``v_r = R10 u_s + R11 v_s`` of its real parcel s) and eq. 5 with
    frozen viscosities::

        Q_xx = c_bulk_plus du/dx + c_bulk_minus dv/dy
        Q_yy = c_bulk_minus du/dx + c_bulk_plus dv/dy
        Q_xy = c_shear (du/dy + dv/dx)

    (``c_bulk_plus = N t (zeta + eta)``, ``c_bulk_minus = N t (zeta - eta)``,
    ``c_shear = N t eta``, Pa s m), plus, when ``rest_a`` has n rows, the rank-one
    frame shear of a rest state, ``(Q_xx, Q_yy, Q_xy) += rest_a[q] g`` with
    ``g = rest_b[q] . (du/dx, du/dy, dv/dx, dv/dy)`` (:func:`rest_shear_coefficients`;
    zero rows for parcels without it). Returns ``(block_offsets, block_count,
    block_column, block_value)``: the blocks of parcel q are rows
    ``block_offsets[q] .. block_offsets[q] + block_count[q]``; ``block_value``
    has shape (n_blocks, 6), the derivatives of (Q_xx, Q_yy, Q_xy) with
    respect to (u_s, v_s) in the order xx_u, xx_v, yy_u, yy_v, xy_u, xy_v,
    where s = ``block_column``. The first block of each parcel is the parcel
    itself; no other block has a column s with ``skip[s]`` (parcels whose
    columns the caller drops).
    """
    block_offsets = np.empty(n + 1, dtype=np.int64)
    block_offsets[0] = 0
    for q in range(n):
        block_offsets[q + 1] = block_offsets[q] + (offsets[q + 1] - offsets[q]) + 1
    total = block_offsets[n]
    block_count = np.zeros(n, dtype=np.int64)
    block_column = np.empty(total, dtype=np.int64)
    grad = np.zeros((total, 8))  # d(dudx, dudy, dvdx, dvdy)/d(u_s, v_s)
    slot = np.full(n, -1, dtype=np.int64)
    for q in range(n):
        base = block_offsets[q]
        block_column[base] = q
        slot[q] = base
        used = 1
        inv_m = 1.0 / density[q]
        for e in range(offsets[q], offsets[q + 1]):
            r = neighbour[e]
            c = mass[r] * inv_m
            tx = c * grad_x[e]
            ty = c * grad_y[e]
            # the -u_q, -v_q parts of (u_r - u_q), (v_r - v_q)
            grad[base, 0] -= tx
            grad[base, 2] -= ty
            grad[base, 5] -= tx
            grad[base, 7] -= ty
            s, a00, a01, a10, a11 = _source_map(r, n, src, refl)
            if a00 == 0.0 and a01 == 0.0 and a10 == 0.0 and a11 == 0.0:
                continue  # a fixed particle: zero velocity
            if skip[s] and s != q:
                continue
            b = slot[s]
            if b < 0:
                b = base + used
                used += 1
                slot[s] = b
                block_column[b] = s
            grad[b, 0] += tx * a00
            grad[b, 1] += tx * a01
            grad[b, 2] += ty * a00
            grad[b, 3] += ty * a01
            grad[b, 4] += tx * a10
            grad[b, 5] += tx * a11
            grad[b, 6] += ty * a10
            grad[b, 7] += ty * a11
        block_count[q] = used
        for b in range(base, base + used):
            slot[block_column[b]] = -1
    block_value = np.zeros((total, 6))
    with_rest = rest_a.shape[0] == n
    for q in range(n):
        cp = c_bulk_plus[q]
        cm = c_bulk_minus[q]
        cs = c_shear[q]
        base = block_offsets[q]
        for b in range(base, base + block_count[q]):
            for side in range(2):  # 0: u_s, 1: v_s
                dudx = grad[b, side]
                dudy = grad[b, 2 + side]
                dvdx = grad[b, 4 + side]
                dvdy = grad[b, 6 + side]
                block_value[b, side] = cp * dudx + cm * dvdy
                block_value[b, 2 + side] = cm * dudx + cp * dvdy
                block_value[b, 4 + side] = cs * (dudy + dvdx)
                if with_rest:
                    g = (rest_b[q, 0] * dudx + rest_b[q, 1] * dudy + rest_b[q, 2] * dvdx
                         + rest_b[q, 3] * dvdy)
                    block_value[b, side] += rest_a[q, 0] * g
                    block_value[b, 2 + side] += rest_a[q, 1] * g
                    block_value[b, 4 + side] += rest_a[q, 2] * g
    return block_offsets, block_count, block_column, block_value


@njit(cache=True)
def _row_weights(k, offsets, neighbour, grad_x, grad_y, mass, density, n, src, refl,
                 parcel, weight):
    """Weights of eqs. 20-21 on the Q of the parcels that row k depends on.

    Fills ``parcel[:used]`` and ``weight[:used]`` (work arrays of at least
    ``1 + degree`` rows) and returns ``used``:
    ``(a_x, a_y)_k = sum_e weight[e] . Q_parcel[e]`` with ``weight[e]`` =
    (ax_xx, ax_yy, ax_xy, ay_xx, ay_yy, ay_xy), the factors
    ``m dW/dx / M^2`` of eqs. 20-21 (m/kg), parcel k first. Ghost neighbours
    enter through ``Q* = R Q R`` of their real parcel; here ``src, refl`` are
    the ghosts' stress map (R = I for a fixed particle carrying its parcel's
    stress, R = 0 for one with a constant stress).
    """
    parcel[0] = k
    for c in range(6):
        weight[0, c] = 0.0
    inv_m2 = 1.0 / (density[k] * density[k])
    used = 1
    for e in range(offsets[k], offsets[k + 1]):
        p = neighbour[e]
        mp = mass[p]
        # the Q_k / M_k^2 part of each pair term
        weight[0, 0] += mp * grad_x[e] * inv_m2
        weight[0, 2] += mp * grad_y[e] * inv_m2
        weight[0, 5] += mp * grad_x[e] * inv_m2
        weight[0, 4] += mp * grad_y[e] * inv_m2
        # the Q_p / M_p^2 part
        ax = mp * grad_x[e] / (density[p] * density[p])
        ay = mp * grad_y[e] / (density[p] * density[p])
        if p < n:
            parcel[used] = p
            weight[used, 0] = ax
            weight[used, 1] = 0.0
            weight[used, 2] = ay
            weight[used, 3] = 0.0
            weight[used, 4] = ay
            weight[used, 5] = ax
            used += 1
            continue
        g = p - n
        a = refl[g, 0, 0]
        b = refl[g, 0, 1]
        c = refl[g, 1, 1]
        if a == 0.0 and b == 0.0 and c == 0.0 and refl[g, 1, 0] == 0.0:
            continue  # a fixed particle with its own, constant stress
        # S* = R S R, R = [[a, b], [b, c]]: (xx, yy, xy)* in terms of (xx, yy, xy);
        # a_x = ax Q*_xx + ay Q*_xy, a_y = ax Q*_xy + ay Q*_yy
        parcel[used] = src[g]
        weight[used, 0] = ax * a * a + ay * a * b
        weight[used, 1] = ax * b * b + ay * b * c
        weight[used, 2] = ax * 2.0 * a * b + ay * (a * c + b * b)
        weight[used, 3] = ax * a * b + ay * b * b
        weight[used, 4] = ax * b * c + ay * c * c
        weight[used, 5] = ax * (a * c + b * b) + ay * 2.0 * b * c
        used += 1
    return used


@njit(cache=True)
def jacobian_csr(i, j, gx, gy, w, mass, density, n, src, refl, stress_src, stress_refl,
                 c_bulk_plus, c_bulk_minus, c_shear, rest_a, rest_b, damping_rate, skip,
                 out_col, out_val):
    """CSR arrays of the (2n, 2n) Jacobian of the internal acceleration plus the zig-zag damping.

    See the module docstring. ``src, refl`` map the ghosts' velocities
    (``v* = R v``), ``stress_src, stress_refl`` their stresses (``Q* = R Q R``;
    the same for images, R = I for a fixed particle carrying its parcel's
    stress, whose velocity map is zero). Returns ``(indptr, indices, data, diagonal)``
    where ``diagonal`` (shape (n, 4)) holds the positions in ``data`` of the
    entries (k, k), (k, n + k), (n + k, k) and (n + k, n + k), which are
    always stored (possibly as zeros) so that a caller can add diagonal
    terms in place. Column indices are sorted within each row. Parcels with
    ``skip[k]`` (held at rest by the implicit step, which drops their rows
    and columns) get neither rows nor columns: their rows hold only the
    diagonal block, as zeros, and no row has entries in their columns
    (the stress of a skipped parcel still enters the rows of its neighbours).
    ``out_col`` (int64) and ``out_val`` (shape (c, 4)) are scratch buffers for
    the rows' blocks, replaced by larger ones when too small; they are
    returned last, for the caller to keep (a page fault per page of fresh
    memory is a large part of the cost otherwise). The row accumulator is
    indexed by the column parcel, so each entry is summed in the same order
    as before (the same numbers to the bit).
    """
    offsets, neighbour, grad_x, grad_y, weight_w = real_adjacency(i, j, gx, gy, w, n)
    b_off, b_cnt, b_col, b_val = stress_blocks(
        offsets, neighbour, grad_x, grad_y, mass, density, n, src, refl,
        c_bulk_plus, c_bulk_minus, c_shear, rest_a, rest_b, skip)
    max_degree = 0
    for k in range(n):
        max_degree = max(max_degree, offsets[k + 1] - offsets[k])
    parcel = np.empty(max_degree + 1, dtype=np.int64)
    weight = np.empty((max_degree + 1, 6))
    # the 2 x 2 blocks d(a_x, a_y)_k / d(u_s, v_s) of each row, in row order, in the
    # caller's buffers (out_col, out_val; grown here if too small, and returned)
    capacity = out_col.shape[0]
    if capacity < 4 * b_off[n] or out_val.shape[0] != capacity:
        capacity = max(16, 4 * b_off[n])
        out_col = np.empty(capacity, dtype=np.int64)
        out_val = np.empty((capacity, 4))  # ax_u, ax_v, ay_u, ay_v
    row_start = np.zeros(n + 1, dtype=np.int64)
    # accumulator indexed by the column parcel; mark[s] == k: s is a column of row k
    acc = np.zeros((n, 4))
    mark = np.full(n, -1, dtype=np.int64)
    columns = np.empty(n, dtype=np.int64)
    for k in range(n):
        used = 1
        columns[0] = k
        mark[k] = k
        used_p = 0
        if not skip[k]:
            used_p = _row_weights(k, offsets, neighbour, grad_x, grad_y, mass, density, n,
                                  stress_src, stress_refl, parcel, weight)
        for e in range(used_p):
            q = parcel[e]
            wxx = weight[e, 0]
            wyy = weight[e, 1]
            wxy = weight[e, 2]
            vxx = weight[e, 3]
            vyy = weight[e, 4]
            vxy = weight[e, 5]
            # the first block of q is q itself, the only one that can be a skipped column
            first = b_off[q] + 1 if skip[q] else b_off[q]
            for b in range(first, b_off[q] + b_cnt[q]):
                s = b_col[b]
                if mark[s] != k:
                    mark[s] = k
                    columns[used] = s
                    used += 1
                qxx = b_val[b, 0]
                qyy = b_val[b, 2]
                qxy = b_val[b, 4]
                acc[s, 0] += wxx * qxx + wyy * qyy + wxy * qxy
                acc[s, 2] += vxx * qxx + vyy * qyy + vxy * qxy
                qxx = b_val[b, 1]
                qyy = b_val[b, 3]
                qxy = b_val[b, 5]
                acc[s, 1] += wxx * qxx + wyy * qyy + wxy * qxy
                acc[s, 3] += vxx * qxx + vyy * qyy + vxy * qxy
        if damping_rate != 0.0 and not skip[k]:
            # the neighbours' columns are already among the stress columns of row k
            inv_m = damping_rate / density[k]
            for e in range(offsets[k], offsets[k + 1]):
                c = mass[neighbour[e]] * weight_w[e] * inv_m
                acc[k, 0] -= c  # -u_k
                acc[k, 3] -= c  # -v_k
                s, a00, a01, a10, a11 = _source_map(neighbour[e], n, src, refl)
                if skip[s] or (a00 == 0.0 and a01 == 0.0 and a10 == 0.0 and a11 == 0.0):
                    continue
                if mark[s] != k:
                    mark[s] = k
                    columns[used] = s
                    used += 1
                acc[s, 0] += c * a00
                acc[s, 1] += c * a01
                acc[s, 2] += c * a10
                acc[s, 3] += c * a11
        start = row_start[k]
        if start + used > capacity:
            capacity = max(2 * capacity, start + used)
            grown_col = np.empty(capacity, dtype=np.int64)
            grown_col[:start] = out_col[:start]
            grown_val = np.empty((capacity, 4))
            grown_val[:start] = out_val[:start]
            out_col = grown_col
            out_val = grown_val
        ordered = columns[:used]
        ordered.sort()
        for r in range(used):
            s = ordered[r]
            out_col[start + r] = s
            for c in range(4):
                out_val[start + r, c] = acc[s, c]
                acc[s, c] = 0.0
        row_start[k + 1] = start + used
    total = row_start[n]
    # row k (a_x) and row n + k (a_y) each hold 2 entries per block column
    indptr = np.empty(2 * n + 1, dtype=np.int64)
    indptr[0] = 0
    for k in range(n):
        indptr[k + 1] = 2 * row_start[k + 1]
        indptr[n + k + 1] = 2 * total + 2 * row_start[k + 1]
    indices = np.empty(4 * total, dtype=np.int64)
    data = np.empty(4 * total)
    diagonal = np.empty((n, 4), dtype=np.int64)
    for k in range(n):
        start = row_start[k]
        used = row_start[k + 1] - start
        row_x = indptr[k]
        row_y = indptr[n + k]
        for r in range(used):
            s = out_col[start + r]
            indices[row_x + r] = s
            indices[row_x + used + r] = n + s
            indices[row_y + r] = s
            indices[row_y + used + r] = n + s
            data[row_x + r] = out_val[start + r, 0]
            data[row_x + used + r] = out_val[start + r, 1]
            data[row_y + r] = out_val[start + r, 2]
            data[row_y + used + r] = out_val[start + r, 3]
            if s == k:
                diagonal[k, 0] = row_x + r
                diagonal[k, 1] = row_x + used + r
                diagonal[k, 2] = row_y + r
                diagonal[k, 3] = row_y + used + r
    return indptr, indices, data, diagonal, out_col, out_val


@njit(cache=True)
def jacobian_times(i, j, gx, gy, w, mass, density, n, src, refl, stress_src, stress_refl,
                   c_bulk_plus, c_bulk_minus, c_shear, rest_a, rest_b, damping_rate, u, v):
    """``(A + Z) [u; v]`` without the matrix: the chain of eqs. 25-28, 5, 20-21 at (u, v).

    The same linear map as :func:`jacobian_csr` (ghosts ``v* = R v`` by
    ``src, refl``, ``Q* = R Q R`` by ``stress_src, stress_refl``; the rest
    state's frame shear by ``rest_a, rest_b``; zig-zag damping), evaluated in
    O(pairs) passes.
    Returns ``(a_x, a_y)`` of the real parcels, m/s^2.
    """
    nt = mass.shape[0]
    ua = np.empty(nt)
    va = np.empty(nt)
    ua[:n] = u
    va[:n] = v
    for g in range(nt - n):
        s = src[g]
        ua[n + g] = refl[g, 0, 0] * u[s] + refl[g, 0, 1] * v[s]
        va[n + g] = refl[g, 1, 0] * u[s] + refl[g, 1, 1] * v[s]
    dudx = np.zeros(n)
    dudy = np.zeros(n)
    dvdx = np.zeros(n)
    dvdy = np.zeros(n)
    for p in range(i.shape[0]):
        a = i[p]
        b = j[p]
        du = ua[b] - ua[a]
        dv = va[b] - va[a]
        if a < n:
            c = mass[b]
            dudx[a] += c * du * gx[p]
            dudy[a] += c * du * gy[p]
            dvdx[a] += c * dv * gx[p]
            dvdy[a] += c * dv * gy[p]
        if b < n:  # dW/dx_b = -dW/dx_a and u_a - u_b = -du
            c = mass[a]
            dudx[b] += c * du * gx[p]
            dudy[b] += c * du * gy[p]
            dvdx[b] += c * dv * gx[p]
            dvdy[b] += c * dv * gy[p]
    qxx = np.zeros(nt)
    qyy = np.zeros(nt)
    qxy = np.zeros(nt)
    with_rest = rest_a.shape[0] == n
    for k in range(n):
        inv = 1.0 / density[k]
        ex = dudx[k] * inv
        ey = dvdy[k] * inv
        qxx[k] = c_bulk_plus[k] * ex + c_bulk_minus[k] * ey
        qyy[k] = c_bulk_minus[k] * ex + c_bulk_plus[k] * ey
        qxy[k] = c_shear[k] * (dudy[k] + dvdx[k]) * inv
        if with_rest:
            g = (rest_b[k, 0] * ex + rest_b[k, 1] * dudy[k] * inv + rest_b[k, 2] * dvdx[k] * inv
                 + rest_b[k, 3] * ey)
            qxx[k] += rest_a[k, 0] * g
            qyy[k] += rest_a[k, 1] * g
            qxy[k] += rest_a[k, 2] * g
    for g in range(nt - n):
        s = stress_src[g]
        ra = stress_refl[g, 0, 0]
        rb = stress_refl[g, 0, 1]
        rc = stress_refl[g, 1, 1]
        qxx[n + g] = ra * ra * qxx[s] + rb * rb * qyy[s] + 2.0 * ra * rb * qxy[s]
        qyy[n + g] = rb * rb * qxx[s] + rc * rc * qyy[s] + 2.0 * rb * rc * qxy[s]
        qxy[n + g] = ra * rb * qxx[s] + rb * rc * qyy[s] + (ra * rc + rb * rb) * qxy[s]
    for k in range(nt):
        inv2 = 1.0 / (density[k] * density[k])
        qxx[k] *= inv2
        qyy[k] *= inv2
        qxy[k] *= inv2
    out_x = np.zeros(n)
    out_y = np.zeros(n)
    damp_x = np.zeros(n)
    damp_y = np.zeros(n)
    for p in range(i.shape[0]):
        a = i[p]
        b = j[p]
        sxx = qxx[a] + qxx[b]
        syy = qyy[a] + qyy[b]
        sxy = qxy[a] + qxy[b]
        fx = sxx * gx[p] + sxy * gy[p]
        fy = sxy * gx[p] + syy * gy[p]
        du = ua[b] - ua[a]
        dv = va[b] - va[a]
        if a < n:
            out_x[a] += mass[b] * fx
            out_y[a] += mass[b] * fy
            damp_x[a] += mass[b] * w[p] * du
            damp_y[a] += mass[b] * w[p] * dv
        if b < n:
            out_x[b] -= mass[a] * fx
            out_y[b] -= mass[a] * fy
            damp_x[b] -= mass[a] * w[p] * du
            damp_y[b] -= mass[a] * w[p] * dv
    for k in range(n):
        c = damping_rate / density[k]
        out_x[k] += c * damp_x[k]
        out_y[k] += c * damp_y[k]
    return out_x, out_y


@njit(cache=True)
def implicit_system_size(indptr, indices, n, free):
    """Rows and stored entries of :func:`implicit_system_fill`'s system (free rows and columns)."""
    m = 0
    nnz = 0
    for r in range(2 * n):
        if free[r]:
            m += 1
            for e in range(indptr[r], indptr[r + 1]):
                if free[indices[e]]:
                    nnz += 1
    return m, nnz


@njit(cache=True)
def implicit_system_fill(indptr, indices, data, diagonal, n, inv_dt, jxx, jxy, jyy, free,
                         out_ptr, out_idx, out_val):
    """CSR arrays of ``(I / dt - A - J)`` restricted to the free unknowns, into the out arrays.

    ``A`` from :func:`jacobian_csr` (with its ``diagonal`` positions), ``J``
    the drag Jacobian (per parcel: jxx on (k, k), jxy on (k, n + k) and
    (n + k, k), jyy on (n + k, n + k); 1/s), ``free`` (length 2n) the
    unknowns that are solved for; the others are held at zero and dropped,
    as rows and as columns. Column order is kept (the renumbering is monotone).
    ``out_ptr``, ``out_idx``, ``out_val`` have the sizes of
    :func:`implicit_system_size` (plus one for the pointers); the index arrays
    may be 32-bit.
    """
    n2 = 2 * n
    new_index = np.full(n2, -1, dtype=np.int64)
    m = 0
    for c in range(n2):
        if free[c]:
            new_index[c] = m
            m += 1
    out_ptr[0] = 0
    row = 0
    pos = 0
    for r in range(n2):
        if not free[r]:
            continue
        # the row's two diagonal-block entries and what the step adds to them
        k = r if r < n else r - n
        if r < n:
            d_a = diagonal[k, 0]
            add_a = inv_dt - jxx[k]
            d_b = diagonal[k, 1]
            add_b = 0.0 - jxy[k]
        else:
            d_a = diagonal[k, 2]
            add_a = 0.0 - jxy[k]
            d_b = diagonal[k, 3]
            add_b = inv_dt - jyy[k]
        for e in range(indptr[r], indptr[r + 1]):
            c = indices[e]
            if free[c]:
                out_idx[pos] = new_index[c]
                extra = 0.0
                if e == d_a:
                    extra = add_a
                elif e == d_b:
                    extra = add_b
                out_val[pos] = extra - data[e]
                pos += 1
        row += 1
        out_ptr[row] = pos
