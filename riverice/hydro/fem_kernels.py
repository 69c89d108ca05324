"""Compiled (numba) kernels of the shallow-water leapfrog step (the fast path of fem.py).

:class:`riverice.hydro.fem.FiniteElementShallowWater` has two paths that give the same
numbers to round-off (a test checks it over several steps with ice, grounded nodes,
seepage and all boundary kinds): the readable reference ("numpy" backend: sparse
matrices from :mod:`riverice.hydro.operators` and whole-array numpy expressions), and
these kernels ("numba" backend). With ``NUMBA_DISABLE_JIT=1`` they run as plain Python
(slow, same numbers) and the model defaults to the reference path.

Every formula here is the one of the reference, term by term; the equations are cited
where they are evaluated (the module docstring of :mod:`riverice.hydro.fem` states the
scheme). :func:`leapfrog_step` does the whole step off the boundary in four stages:

1. node prepass: ice-layer state of levels n and n-1 (eqs. 10, 12-13), the fluxes
   f = q_l + q_i (eq. 8, no ice-carried flow through walls) and q q / H' at level n,
   1 / H' and the friction base g S^(1/3) / H'^(4/3) (S = n_b^(3/2) + N n_i^(3/2),
   :mod:`riverice.hydro.friction`) with the cube root of :func:`cube_root`;
2. gather over the rows of the lumped nodal-gradient operator (no scatter): the lumped
   Galerkin gradient of eta and divergences of f and q q / H' at level n, and the nodal
   projection of the element gradients of the lagged eta, qx, qy;
3. triangle pass: the fluctuation (element gradient minus the element mean of the
   projected nodal gradient), the stabilisation diffusivity, the seepage flux (eq. 9)
   and the eddy-viscosity stresses T_jk (eqs. 14-15, corrected), scattered in weak form;
4. node update: continuity (eq. 11 / 13), momentum (eqs. 14-15) with semi-implicit
   composite friction, the leapfrog update X^(n+1) = X^(n-1) + 2 dt R, q = 0 where the
   new level is grounded (eq. 12); off the boundary (where the boundary conditions change
   nothing) the Robert-Asselin-Williams filter and the depth check.

:func:`finish_step` then applies walls, outflow stage and inflow discharge, the filter
and the boundary conditions again and the depth check at the boundary nodes only, and
:func:`stability_rates` evaluates the time-step limit (every ``limit_interval`` steps).

How the step is arranged (each point measured on 1e5 nodes before it was kept; the
figures are in ``benchmarks/README.md``):

- A wavefront over blocks of nodes (:func:`wavefront_schedule`): the four stages run
  block by block in node order, each as soon as what it reads is complete, so that the
  per-node values between stages live in a small ring (512 node rows of 256 bytes on
  the benchmark mesh, in the L2 cache) instead of full-size tables: one pass over the
  input arrays, no temporaries, and the values of a stage are still in cache when the
  next reads them.
- The ring is node-major (one row of RING_WIDTH doubles per node: a stage's values of one
  node are adjacent) and flat with unsigned offsets, node indices are uint32: numba adds
  a negative-index wraparound to every signed index.
- No numpy call inside the step: the friction's cube root is :func:`cube_root` (four
  division-free Newton steps) in a loop of its own, which vectorises: 3.6 ns per node,
  where the two ``np.cbrt`` calls took 14-15 ns per value each on the benchmark machine
  (AMD Zen 3, no SIMD cube root in numpy there).
- ``fastmath={"contract"}`` only (a * b + c becomes one fused multiply-add; no
  reassociation, no assumption about NaN or infinity, so the depth check still sees them)
  and ``error_model="numpy"`` (no Python zero-division checks; no division here can be by
  zero). The kernels compile with LLVM's SLP vectoriser (:func:`slp_vectoriser`).

The loops over CSR entries and triangles stay scalar: they read node data by index, and
LLVM emits no gather instructions for them on this CPU (AVX2 has no scatter). The
remaining cost is instruction throughput, the same per node on meshes inside and outside
the caches: on 1e5 nodes about 3 ns per CSR entry, 18 ns per triangle, 10 ns per node
in the prepass and 21 in the update, 90 ns per node in all (``benchmarks/README.md``).
An edge-based form of stage 3 (per-edge coefficients, kappa_e per triangle; prototype in
``benchmarks/proto_hydro_edge.py``) gives the same numbers but was measured 4-23 % slower
on the whole kernel, so the triangle pass stays.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import config as numba_config
from numba.extending import intrinsic, overload

#: numba fastmath flags of the kernels: only the contraction of a * b + c into one fused
#: multiply-add (one rounding instead of two; no reassociation, no assumptions about NaN
#: or infinity, so the depth check still sees them). The numbers differ from the numpy
#: reference by round-off only (tested to 1e-12 over 30 steps).
CONTRACT = {"contract"}


@contextlib.contextmanager
def slp_vectoriser() -> Iterator[None]:
    """Compile numba functions inside the block with LLVM's SLP vectoriser enabled.

    Numba leaves LLVM's superword-level-parallelism vectoriser off by default
    (``NUMBA_SLP_VECTORIZE=0``); it reads the setting when it compiles, so the kernels of
    the step are called inside this block and compile with it on their first call (or
    load that code from numba's cache). It packs the step's independent scalar
    operations on adjacent ring columns into SIMD instructions: about 10 % off
    :func:`leapfrog_step` on 1e5 nodes (``benchmarks/README.md``). It reorders nothing
    (no fast-math): the results equal the scalar code's to round-off. Other numba code
    compiled in the block is affected the same way; the setting is restored on exit.
    """
    saved = numba_config.SLP_VECTORIZE
    numba_config.SLP_VECTORIZE = 1
    try:
        yield
    finally:
        numba_config.SLP_VECTORIZE = saved


#: The element mean is sum_a x_a * THIRD, as the reference's ``element_mean`` matrix
#: (a multiplication, not a division by 3: divisions were a third of the step's cost).
THIRD = 1.0 / 3.0

#: 3 as a uint32 (for the 32-bit integer division of :func:`cube_root`).
THREE = np.uint32(3)


def float_bits(x: float) -> int:
    """The IEEE 754 bit pattern of the float64 ``x`` as an int64 (a reinterpretation)."""
    return int(np.float64(x).view(np.int64))


def bits_float(b: int) -> float:
    """The float64 whose IEEE 754 bit pattern is the int64 ``b`` (inverse of float_bits)."""
    return float(np.int64(b).view(np.float64))


@intrinsic
def _bitcast_to_int(typingctx, x):
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _bitcast_to_float(typingctx, b):
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@overload(float_bits, inline="always")
def _float_bits_compiled(x):
    return lambda x: _bitcast_to_int(x)


@overload(bits_float, inline="always")
def _bits_float_compiled(b):
    return lambda b: _bitcast_to_float(b)


#: Initial estimate of z^(-1/3) from the high 32 bits of z: hi(y0) = CBRT_MAGIC - hi(z) // 3
#: (the biased exponent divided by -3; the constant is tuned so that |y0 z^(1/3) - 1| <=
#: 0.035 over the mantissas, and four Newton steps then reach round-off). 32-bit, so that
#: a loop of cube roots vectorises (AVX2 has no 64-bit integer division or high multiply).
CBRT_MAGIC = np.uint32(0x553EF000)

#: The range of :func:`cube_root` (outside it z is clamped for the estimate).
CBRT_RANGE = (1e-300, 1e300)


@njit(cache=True, inline="always")
def cube_root(z):
    """z^(1/3) of a float z in CBRT_RANGE, to within 4 units in the last place (np.cbrt).

    Four division-free Newton steps y <- y (4 - z y^3) / 3 for y = z^(-1/3) from a
    bit-pattern estimate, then z^(1/3) = z y^2. No branch and no call: a loop of it
    vectorises, 3-4 ns per value, where libm's cbrt takes 18 ns and numpy's ``np.cbrt``
    14 ns (on the benchmark machine, AMD Zen 3). Outside CBRT_RANGE the
    estimate uses the nearest bound, so that z = 0 gives 0 exactly, inf gives inf and NaN
    gives NaN, and other values are not cube roots; the friction base S / H'^4 in the
    step lies far inside the range (H' >= ``min_depth``).
    """
    y = bits_float(
        np.int64(CBRT_MAGIC - np.uint32(float_bits(min(max(z, 1e-300), 1e300)) >> 32) // THREE)
        << 32
    )
    y = y * (4.0 - z * y * y * y) * THIRD
    y = y * (4.0 - z * y * y * y) * THIRD
    y = y * (4.0 - z * y * y * y) * THIRD
    y = y * (4.0 - z * y * y * y) * THIRD
    return z * y * y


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


#: Columns of a node's row in the work ring of :func:`leapfrog_step` (node-major: the
#: values a stage reads of one node are adjacent, so that a node costs one address and a
#: few cache lines). Unsigned (np.uint64), so that the kernel's index arithmetic stays
#: unsigned (numba adds a negative-index wraparound to every signed index). Cache line 1:
#: level n as the gather reads it (eta, f = q_l + q_i, q q / H'), 1/H' and the friction
#: base; line 2: the lagged eta, qx, qy, a third of H and Delta H, and from column 13 a
#: third of the projected lagged gradients (eta x, y; qx x, y; qy x, y); then the
#: weak-form diffusive sums of the three equations, t' and H' of level n, the lumped
#: terms (grad eta, div f, div(q qx / H'), div(q qy / H')) and the storage coefficient s
#: of level n (the prepass's ice-layer state, which the node update reads).
(
    R_ETA, R_FX, R_FY, R_FXX, R_FXY, R_FYY, R_INV, R_BASE,
    R_LETA, R_LQX, R_LQY, R_DEPTH, R_LAYER,
    R_PEX, R_PEY, R_PQXX, R_PQXY, R_PQYX, R_PQYY,
    R_DIFF_C, R_DIFF_X, R_DIFF_Y, R_SUBMERGED, R_LOWER,
    R_GRAD_X, R_GRAD_Y, R_DIV_F, R_ADV_X, R_ADV_Y, R_STORAGE,
) = (np.uint64(k) for k in range(30))  # fmt: skip
#: Doubles per node row of the ring (a power of two: the row offset is a shift).
RING_WIDTH = 32

#: Nodes per block of the wavefront (the stages' loops run over one block at a time).
WAVEFRONT_BLOCK = 128


def wavefront_schedule(
    row_start: np.ndarray, columns: np.ndarray, triangles: np.ndarray, block: int = WAVEFRONT_BLOCK
) -> dict[str, np.ndarray | int]:
    """Order of the fused step's stages over blocks of nodes, and its ring size.

    :func:`leapfrog_step` runs four stages (node prepass, gather of the lumped terms,
    triangle pass, node update) as a wavefront over blocks of ``block`` nodes in index
    order: the prepass of node j must precede the gather of every row that reads j, the
    gather of a row every triangle with that vertex, and every triangle of a node its
    update. For block b (rows r0..r1): prepass up to ``pre_end[b]`` (the farthest column
    of rows <= r1), gather rows r0..r1, the triangles whose largest vertex is in the block
    (sorted by it: ``order``, ``tri_start``), update up to ``upd_end[b]`` (the nodes whose
    farthest neighbour has been gathered). The per-node work values live in a ring of
    ``ring_size`` rows (a power of two, node j in row j & (ring_size - 1)), checked here to
    be long enough that no node's row is reused before its update. Any node numbering is
    correct; a small bandwidth (a banded numbering, e.g. reverse Cuthill-McKee) keeps the
    ring small and in cache.

    Parameters
    ----------
    row_start, columns : ndarray
        CSR pattern of the node adjacency (with the diagonal), sorted or not.
    triangles : ndarray (m, 3)
        Triangle nodes.
    block : int
        Nodes per block.

    Returns
    -------
    dict
        ``order`` (m,) the triangle order, ``tri_start`` (blocks + 1,) the first triangle
        (in that order) of each block, ``pre_end`` and ``upd_end`` (blocks,),
        ``ring_size`` and ``block``.
    """
    if int(block) != block or block < 1:
        raise ValueError(f"block = {block!r} must be an integer >= 1")
    n = row_start.size - 1
    rows = np.repeat(np.arange(n), np.diff(row_start))
    cols = columns.astype(np.int64)
    reach = np.arange(n)
    np.maximum.at(reach, rows, cols)
    last = triangles.max(axis=1)
    order = np.argsort(last, kind="stable")
    n_blocks = -(-n // block)
    starts = np.arange(n_blocks + 1) * block
    starts[-1] = n
    tri_start = np.searchsorted(last[order], starts)
    pmax = np.maximum.accumulate(reach)
    ends = starts[1:]
    pre_end = pmax[ends - 1] + 1
    upd_end = np.searchsorted(pmax, ends - 1, side="right")
    upd_end[-1] = n
    # node j + R reuses the row of node j: its prepass must come in a later block
    # than the update of j
    pre_block = np.searchsorted(pre_end, np.arange(n), side="right")
    upd_block = np.searchsorted(upd_end, np.arange(n), side="right")
    size = 1
    while size < n and np.any(pre_block[size:] <= upd_block[: n - size]):
        size *= 2
    return {
        "order": order,
        "tri_start": tri_start.astype(np.int64),
        "pre_end": pre_end.astype(np.int64),
        "upd_end": upd_end.astype(np.int64),
        "ring_size": size,
        "block": int(block),
    }


@njit(cache=True, fastmath=CONTRACT, error_model="numpy")
def leapfrog_step(
    block,
    pre_end,
    upd_end,
    tri_start,
    ring,
    tri,
    geometry,
    row_start,
    columns,
    nodal_gradient,
    inv_nodal_area,
    bed,
    eta,
    qx,
    qy,
    eta_old,
    qx_old,
    qy_old,
    concentration,
    thickness,
    grounded_ice,
    velocity,
    wall_slot,
    wall_normal,
    wall_corner,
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
    on_boundary,
    apply_filter,
    robert_coefficient,
    raw_alpha,
    eta_new,
    qx_new,
    qy_new,
    grounded_new,
    eta_filtered,
    qx_filtered,
    qy_filtered,
):
    """One leapfrog step off the boundary: spatial terms, update, filter, depth check.

    The four stages of the module docstring run as a wavefront over blocks of nodes
    (:func:`wavefront_schedule`); their per-node values live in the node-major ``ring``
    (columns ``R_*``), so that between stages they stay in cache.

    Parameters
    ----------
    block, pre_end, upd_end, tri_start : int, ndarray
        The schedule of :func:`wavefront_schedule`.
    ring : ndarray (ring_size * RING_WIDTH,), scratch
        The work ring (node rows of RING_WIDTH doubles), ``ring_size`` a power of two.
    tri : ndarray of uint32 (m, 3)
        Triangle nodes, counter-clockwise, in the schedule's order.
    geometry : ndarray (m, 8)
        Per triangle (same order): grad phi_0..2 (x, y interleaved, 1/m), area A_e (m^2),
        sqrt(2 A_e) (m).
    row_start, columns, nodal_gradient : ndarray
        The lumped nodal-gradient operator (1/A_i) sum_e (A_e/3) grad phi_j in CSR form:
        row pointers (n + 1,) and column indices (nnz,), both uint32, and the x, y
        weights (nnz, 2), 1/m.
    inv_nodal_area, bed : ndarray (n,)
        1 / A_i (1/m^2) and the bed elevation (m).
    eta, qx, qy : ndarray (n,)
        Level n: surface elevation (m) and lower-layer unit discharge (m^2/s).
    eta_old, qx_old, qy_old : ndarray (n,)
        The level the step starts from: n-1 (leapfrog) or n (Euler restart); also the
        lagged level of the diffusive terms.
    concentration, thickness, grounded_ice, velocity : ndarray
        The ice cover: N, t (m), grounded flag, V (n, 2) in m/s.
    wall_slot, wall_normal, wall_corner : ndarray
        Index of each node in the wall arrays (-1 off the walls), the wall nodes' outward
        normals (k, 2) and corner flags (k,).
    manning_bed_15, manning_ice_15 : ndarray (n,), float
        n_b^(3/2) and n_i^(3/2), s^(3/2)/m^(1/2).
    continuity_source : ndarray (n,)
        Added to d(eta)/dt (the grounded inflow flux), m/s; zero elsewhere.
    span : float
        2 dt (leapfrog) or dt (restart), s.
    eddy_viscosity, stabilisation, gravity, seepage_coefficient, seepage_floor : float
        eps (m^2/s), the stabilisation coefficient, g (m/s^2), lambda (m/s), J_0.
    densities : tuple of float
        (rho_i, rho), kg/m^3: the submerged thickness is t' = rho_i t / rho (eq. 10).
    min_depth : float
        Floor of the lower-layer depth, m.
    on_boundary : ndarray of bool (n,)
        The wall, inflow and outflow nodes (left to :func:`finish_step`).
    apply_filter, robert_coefficient, raw_alpha : bool, float, float
        The Robert-Asselin-Williams filter (see :func:`finish_step`) and its nu, alpha.
    eta_new, qx_new, qy_new : ndarray (n,), output
        Level n+1: final at the nodes off the boundary (filtered, q = 0 where grounded);
        at the boundary nodes before the boundary conditions and the filter, which
        :func:`finish_step` applies.
    grounded_new : ndarray of bool (n,), output
        Grounded flag of the new level.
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
    width = np.uint64(RING_WIDTH)
    mask = np.uint64(ring.shape[0] // RING_WIDTH - 1)
    rho_ice, rho_water = densities
    half_nu = 0.5 * robert_coefficient
    keep = 1.0 - raw_alpha
    bad = -1
    change = 0.0
    pre = 0
    upd = 0
    seep = False  # some node prepassed so far has an ice layer (and lambda > 0)
    for b in range(pre_end.shape[0]):
        r0 = b * block
        r1 = min(r0 + block, n)
        # stage 1, node prepass: ice-layer state of levels n and n-1 (eqs. 10, 12-13),
        # the fluxes f = q_l + q_i (eq. 8, no ice-carried flow through walls), q q / H'
        for j in range(pre, pre_end[b]):
            w = (np.uint64(j) & mask) * width
            c = concentration[j]
            submerged = rho_ice * thickness[j] / rho_water  # t' (eq. 10)
            g0 = grounded_ice[j]
            depth = eta[j] - bed[j]
            layer, lower, storage, _g = ice_layer_state(depth, submerged, g0, c, min_depth)
            ring[w + R_SUBMERGED] = submerged
            ring[w + R_LOWER] = lower
            ring[w + R_STORAGE] = storage  # 1 but where grounded
            inv = 1.0 / max(lower, min_depth)
            carried = layer * (1.0 - c)  # q_i = V Delta H (1 - N) (eq. 8)
            qix = velocity[j, 0] * carried
            qiy = velocity[j, 1] * carried
            k = wall_slot[j]
            if k >= 0:  # no normal component at walls, zero at corners
                if wall_corner[k]:
                    qix = 0.0
                    qiy = 0.0
                else:
                    qn = qix * wall_normal[k, 0] + qiy * wall_normal[k, 1]
                    qix -= qn * wall_normal[k, 0]
                    qiy -= qn * wall_normal[k, 1]
            x = qx[j]
            y = qy[j]
            ring[w + R_ETA] = eta[j]
            ring[w + R_FX] = x + qix
            ring[w + R_FY] = y + qiy
            ring[w + R_FXX] = x * x * inv
            ring[w + R_FXY] = x * y * inv
            ring[w + R_FYY] = y * y * inv
            ring[w + R_INV] = inv
            # friction base g S^(1/3) / H'^(4/3) = g (S / H'^4)^(1/3), S = n_b^(3/2) +
            # N n_i^(3/2) (riverice.hydro.friction); the cube root in its own loop below
            inv2 = inv * inv
            ring[w + R_BASE] = (manning_bed_15[j] + c * manning_ice_15) * inv2 * inv2
            ring[w + R_LETA] = eta_old[j]
            ring[w + R_LQX] = qx_old[j]
            ring[w + R_LQY] = qy_old[j]
            depth_l = eta_old[j] - bed[j]
            layer_l, _lo, _s, _g = ice_layer_state(depth_l, submerged, g0, c, min_depth)
            ring[w + R_DEPTH] = depth_l * THIRD  # a third: their element means are sums
            ring[w + R_LAYER] = layer_l * THIRD
            seep = seep or layer_l > 0.0
        # the cube roots in a loop of their own: it vectorises (4 at a time with AVX2), and
        # their chains of dependent multiplications do not stall the long loop above;
        # in segments that do not wrap around the ring, so that the offset is affine
        lo = pre
        while lo < pre_end[b]:
            start = np.uint64(lo) & mask
            hi = min(pre_end[b], lo + int(mask + np.uint64(1) - start))
            first = np.uint64(lo)
            for j in range(first, np.uint64(hi)):
                w = (start + (j - first)) * width + R_BASE
                ring[w] = gravity * cube_root(ring[w])
            lo = hi
        pre = pre_end[b]
        # stage 2, gather over the rows of the lumped nodal-gradient operator (as the
        # reference's ``nodal_grad``): lumped Galerkin gradient of eta and divergences of
        # f and q q / H' at level n, the nodal projection of the lagged gradients
        for i in range(r0, r1):
            ex = ey = dfx = dfy = axx = axy = ayx = ayy = 0.0
            lex = ley = lqxx = lqxy = lqyx = lqyy = 0.0
            for p in range(row_start[i], row_start[i + 1]):
                v = (np.uint64(columns[p]) & mask) * width
                wx = nodal_gradient[p, 0]
                wy = nodal_gradient[p, 1]
                ex += wx * ring[v + R_ETA]
                ey += wy * ring[v + R_ETA]
                dfx += wx * ring[v + R_FX]
                dfy += wy * ring[v + R_FY]
                axx += wx * ring[v + R_FXX]
                axy += wy * ring[v + R_FXY]
                ayx += wx * ring[v + R_FXY]
                ayy += wy * ring[v + R_FYY]
                lex += wx * ring[v + R_LETA]
                ley += wy * ring[v + R_LETA]
                lqxx += wx * ring[v + R_LQX]
                lqxy += wy * ring[v + R_LQX]
                lqyx += wx * ring[v + R_LQY]
                lqyy += wy * ring[v + R_LQY]
            w = (np.uint64(i) & mask) * width
            ring[w + R_GRAD_X] = ex
            ring[w + R_GRAD_Y] = ey
            ring[w + R_DIV_F] = dfx + dfy  # div(q_l + q_i)
            ring[w + R_ADV_X] = axx + axy  # div(q qx / H')
            ring[w + R_ADV_Y] = ayx + ayy  # div(q qy / H')
            # a third of the projection: its element mean in stage 3 is then a sum
            ring[w + R_PEX] = lex * THIRD
            ring[w + R_PEY] = ley * THIRD
            ring[w + R_PQXX] = lqxx * THIRD
            ring[w + R_PQXY] = lqxy * THIRD
            ring[w + R_PQYX] = lqyx * THIRD
            ring[w + R_PQYY] = lqyy * THIRD
            ring[w + R_DIFF_C] = 0.0
            ring[w + R_DIFF_X] = 0.0
            ring[w + R_DIFF_Y] = 0.0
        # stage 3, the triangles whose largest vertex is in this block: the fluctuation
        # (element gradient minus the element mean of the projected nodal gradient), the
        # stabilisation diffusivity, the seepage flux (eq. 9) and the eddy-viscosity
        # stresses T_jk (eqs. 14-15, corrected) of the lagged level, in weak form
        for e in range(tri_start[b], tri_start[b + 1]):
            v0 = (np.uint64(tri[e, 0]) & mask) * width
            v1 = (np.uint64(tri[e, 1]) & mask) * width
            v2 = (np.uint64(tri[e, 2]) & mask) * width
            g0x, g0y = geometry[e, 0], geometry[e, 1]
            g1x, g1y = geometry[e, 2], geometry[e, 3]
            g2x, g2y = geometry[e, 4], geometry[e, 5]
            lex = g0x * ring[v0 + R_LETA] + g1x * ring[v1 + R_LETA] + g2x * ring[v2 + R_LETA]
            ley = g0y * ring[v0 + R_LETA] + g1y * ring[v1 + R_LETA] + g2y * ring[v2 + R_LETA]
            lqxx = g0x * ring[v0 + R_LQX] + g1x * ring[v1 + R_LQX] + g2x * ring[v2 + R_LQX]
            lqxy = g0y * ring[v0 + R_LQX] + g1y * ring[v1 + R_LQX] + g2y * ring[v2 + R_LQX]
            lqyx = g0x * ring[v0 + R_LQY] + g1x * ring[v1 + R_LQY] + g2x * ring[v2 + R_LQY]
            lqyy = g0y * ring[v0 + R_LQY] + g1y * ring[v1 + R_LQY] + g2y * ring[v2 + R_LQY]
            # the ring holds H / 3 and Delta H / 3: their element means are sums
            depth_e = ring[v0 + R_DEPTH] + ring[v1 + R_DEPTH] + ring[v2 + R_DEPTH]
            # orthogonal-projection stabilisation, kappa_e = c h_e sqrt(g H_e)
            kappa = stabilisation * geometry[e, 7] * math.sqrt(gravity * max(depth_e, 0.0))
            f0 = lex - (ring[v0 + R_PEX] + ring[v1 + R_PEX] + ring[v2 + R_PEX])
            f1 = ley - (ring[v0 + R_PEY] + ring[v1 + R_PEY] + ring[v2 + R_PEY])
            f2 = lqxx - (ring[v0 + R_PQXX] + ring[v1 + R_PQXX] + ring[v2 + R_PQXX])
            f3 = lqxy - (ring[v0 + R_PQXY] + ring[v1 + R_PQXY] + ring[v2 + R_PQXY])
            f4 = lqyx - (ring[v0 + R_PQYX] + ring[v1 + R_PQYX] + ring[v2 + R_PQYX])
            f5 = lqyy - (ring[v0 + R_PQYY] + ring[v1 + R_PQYY] + ring[v2 + R_PQYY])
            # continuity: stabilisation flux minus the seepage flux q_s (eqs. 8-9)
            vx0 = kappa * f0
            vy0 = kappa * f1
            if seep and seepage_coefficient > 0.0:  # the vertices are prepassed: exact
                layer_e = ring[v0 + R_LAYER] + ring[v1 + R_LAYER] + ring[v2 + R_LAYER]
                if layer_e > 0.0:
                    slope = math.sqrt(lex * lex + ley * ley)  # |grad eta| (hypot: round-off)
                    coef = -seepage_coefficient * layer_e / math.sqrt(max(slope, seepage_floor))
                    vx0 -= coef * lex
                    vy0 -= coef * ley
            # momentum: T_jk = eps (dq_j/dx_k + dq_k/dx_j) (eqs. 14-15, corrected)
            txy = eddy_viscosity * (lqxy + lqyx)
            vx1 = 2.0 * eddy_viscosity * lqxx + kappa * f2
            vy1 = txy + kappa * f3
            vx2 = txy + kappa * f4
            vy2 = 2.0 * eddy_viscosity * lqyy + kappa * f5
            # weak form: -A_e grad phi_a . v_e (divided by A_a in stage 4)
            s = -geometry[e, 6]
            vx0, vy0, vx1, vy1, vx2, vy2 = s * vx0, s * vy0, s * vx1, s * vy1, s * vx2, s * vy2
            ring[v0 + R_DIFF_C] += g0x * vx0 + g0y * vy0
            ring[v0 + R_DIFF_X] += g0x * vx1 + g0y * vy1
            ring[v0 + R_DIFF_Y] += g0x * vx2 + g0y * vy2
            ring[v1 + R_DIFF_C] += g1x * vx0 + g1y * vy0
            ring[v1 + R_DIFF_X] += g1x * vx1 + g1y * vy1
            ring[v1 + R_DIFF_Y] += g1x * vx2 + g1y * vy2
            ring[v2 + R_DIFF_C] += g2x * vx0 + g2y * vy0
            ring[v2 + R_DIFF_X] += g2x * vx1 + g2y * vy1
            ring[v2 + R_DIFF_Y] += g2x * vx2 + g2y * vy2
        # stage 4, node update: continuity (eq. 11 / 13), momentum (eqs. 14-15) with
        # semi-implicit composite friction, the leapfrog update X^(n+1) = X^(n-1) + 2 dt R,
        # q = 0 where the new level is grounded (eq. 12); off the boundary (where the
        # boundary conditions change nothing) the RAW filter and the depth check
        for u in range(upd, upd_end[b]):
            w = (np.uint64(u) & mask) * width
            inv_a = inv_nodal_area[u]
            c = concentration[u]
            submerged = ring[w + R_SUBMERGED]  # the ice-layer state of level n, prepassed
            lower = ring[w + R_LOWER]
            storage = ring[w + R_STORAGE]
            g0 = grounded_ice[u]
            inv = ring[w + R_INV]
            # continuity (eq. 11; eq. 13 with s = 1 - N where grounded, else s = 1)
            deta = ring[w + R_DIFF_C] * inv_a - ring[w + R_DIV_F]
            if storage != 1.0:  # grounded (s = 1 - N; s = 1 gives the same numbers)
                deta /= storage
            deta += continuity_source[u]
            # composite bed / ice friction rates k_b, k_s (riverice.hydro.friction)
            vx, vy = velocity[u, 0], velocity[u, 1]
            xq, yq = qx[u], qy[u]
            # |U| and |U - V| (sqrt of the sum of squares: libm's hypot is 10x slower)
            speed = math.sqrt(xq * xq + yq * yq) * inv
            ux, uy = xq * inv - vx, yq * inv - vy
            rel = math.sqrt(ux * ux + uy * uy) if c > 0.0 else 0.0  # k_s = 0 without ice
            base = ring[w + R_BASE]
            k_b = base * manning_bed_15[u] * speed
            k_s = base * c * manning_ice_15 * rel
            # momentum (eqs. 14-15): advection, pressure g H' grad eta, diffusion, ice drag
            pressure = gravity * lower
            drag = k_s * lower
            rx = -ring[w + R_ADV_X] - pressure * ring[w + R_GRAD_X] + ring[w + R_DIFF_X] * inv_a
            ry = -ring[w + R_ADV_Y] - pressure * ring[w + R_GRAD_Y] + ring[w + R_DIFF_Y] * inv_a
            rx += drag * vx
            ry += drag * vy
            e_new = eta_old[u] + span * deta
            damping = 1.0 / (1.0 + span * (k_b + k_s))
            x_new = (qx_old[u] + span * rx) * damping
            y_new = (qy_old[u] + span * ry) * damping
            # q_l = 0 where the new level is grounded (eq. 12)
            gr = g0 or (submerged > 0.0 and (e_new - bed[u]) - submerged < min_depth)
            if gr:
                x_new = 0.0
                y_new = 0.0
            grounded_new[u] = gr
            if on_boundary[u]:  # boundary conditions first: finish_step
                eta_new[u] = e_new
                qx_new[u] = x_new
                qy_new[u] = y_new
                continue
            if apply_filter:  # the RAW filter, as in finish_step
                d = half_nu * (eta_old[u] - 2.0 * eta[u] + e_new)
                eta_filtered[u] = eta[u] + raw_alpha * d
                e_new -= keep * d
                d = half_nu * (qx_old[u] - 2.0 * xq + x_new)
                qx_filtered[u] = xq + raw_alpha * d
                x_new -= keep * d
                d = half_nu * (qy_old[u] - 2.0 * yq + y_new)
                qy_filtered[u] = yq + raw_alpha * d
                y_new -= keep * d
                if gr:
                    x_new = 0.0
                    y_new = 0.0
            eta_new[u] = e_new
            qx_new[u] = x_new
            qy_new[u] = y_new
            depth = e_new - bed[u]
            finite = np.isfinite(depth) and np.isfinite(x_new) and np.isfinite(y_new)
            if not (finite and depth > 0.0):
                if bad < 0:
                    bad = u
            else:
                change = max(change, abs(e_new - eta[u]))
        upd = upd_end[b]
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

    ``tri`` (m, 3) and ``geometry`` (m, 8) are as in :func:`leapfrog_step` and
    ``min_altitude`` (m,) in the same triangle order; ``work`` is a (5, n)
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
    m = tri.shape[0]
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
        a0, a1, a2 = tri[e, 0], tri[e, 1], tri[e, 2]
        fastest = max(work[0, a0], work[0, a1], work[0, a2])
        wave = min(wave, min_altitude[e] / fastest)
        depth_e = (work[1, a0] + work[1, a1] + work[1, a2]) * THIRD
        diff = stabilisation * geometry[e, 7] * math.sqrt(gravity * max(depth_e, 0.0))
        diff += eddy_viscosity
        if seep:
            layer_e = (work[2, a0] + work[2, a1] + work[2, a2]) * THIRD
            if layer_e > 0.0:
                storage_e = min(work[3, a0], work[3, a1], work[3, a2])
                gx = geometry[e, 0] * eta[a0] + geometry[e, 2] * eta[a1] + geometry[e, 4] * eta[a2]
                gy = geometry[e, 1] * eta[a0] + geometry[e, 3] * eta[a1] + geometry[e, 5] * eta[a2]
                slope = max(math.sqrt(gx * gx + gy * gy), seepage_floor)
                diff += seepage_coefficient * layer_e / (math.sqrt(slope) * storage_e)
        area_diff = geometry[e, 6] * diff
        for k, a in ((0, a0), (1, a1), (2, a2)):
            gx, gy = geometry[e, 2 * k], geometry[e, 2 * k + 1]
            work[4, a] += (gx * gx + gy * gy) * area_diff * inv_nodal_area[a]
    largest = 0.0
    for i in range(n):
        largest = max(largest, work[4, i])
    return wave, 2.0 * largest
