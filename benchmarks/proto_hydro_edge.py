"""Prototype: an edge-based triangle pass of the shallow-water step, against the current one.

PYTHONPATH=. nice -n 10 python benchmarks/proto_hydro_edge.py [--n-along 700 --n-across 140]

Issue 5 section 4 asked whether the spatial terms of ``fem_kernels.leapfrog_step`` (stage 3,
the triangle pass and its scatter) could be evaluated as one loop over the mesh edges with
precomputed per-edge coefficients. This script builds that variant of the kernel (stages 1,
2 and 4 are the production kernel's source, unchanged; stage 3 is replaced) and times both in
the same process (CPU time, smallest of several rounds) on the benchmark's mesh and state,
after checking that they give the same new level to round-off.

Stage 3 as edges: for the triangle pass's weak-form sums (module docstring of fem_kernels),

- the fluctuation's element-gradient part and the eddy-viscosity stresses are linear in the
  lagged level with per-element coefficients: sum_b L_ab (X_b - X_a) over the edges with
  L_ab = sum_{e ∋ a, b} kappa_e A_e grad phi_a . grad phi_b, symmetric, and the viscous
  tensor M_ab = sum_e A_e grad phi_a (grad phi_b)^T (M_ba = M_ab^T), both per edge;
  kappa_e = c h_e sqrt(g H_e) depends on the state per triangle, so a triangle loop
  evaluates it first and each edge reads the kappa of its one or two triangles;
- the projection part kappa_e A_e grad phi_a . mean_e(P) is not a difference form and not
  symmetric: c_ab = sum_{e ∋ a, b} kappa_e A_e grad phi_a and the diagonal c_aa =
  c_ab summed over b / 2, so edge (a, b) adds c_ab . (P_b + P_a / 2) to a and c_ba . (P_a +
  P_b / 2) to b.

Open water only (no seepage term): a prototype, to see whether the variant can win at all.
"""

from __future__ import annotations

import argparse
import inspect
import time

import numpy as np

import riverice.hydro.fem as fem_module
import riverice.hydro.fem_kernels as fk
from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.fem_kernels import slp_vectoriser
from riverice.hydro.generators import rectangle_mesh

try:  # run as a script from the repository root
    from bench_hydro import connectivity
except ImportError:  # imported as benchmarks.proto_hydro_edge
    from benchmarks.bench_hydro import connectivity

#: order of the edges within a block: "first node" or "stride" (consecutive edges share no node)
EDGE_ORDER = "stride"

EDGE_STAGE = """
        # stage 3a: kappa_e of the triangles whose largest vertex is in this block
        for e in range(tri_start[b], tri_start[b + 1]):
            v0 = (np.uint64(tri[e, 0]) & mask) * width
            v1 = (np.uint64(tri[e, 1]) & mask) * width
            v2 = (np.uint64(tri[e, 2]) & mask) * width
            depth_e = ring[v0 + R_DEPTH] + ring[v1 + R_DEPTH] + ring[v2 + R_DEPTH]
            kappa[e] = stabilisation * h_tri[e] * math.sqrt(gravity * max(depth_e, 0.0))
        # stage 3b: the edges whose triangles are all done
        for q in range(edge_start[b], edge_start[b + 1]):
            va = (np.uint64(edges[q, 0]) & mask) * width
            vb = (np.uint64(edges[q, 1]) & mask) * width
            k1 = kappa[edge_tri[q, 0]]
            k2 = kappa[edge_tri[q, 1]]
            L = k1 * edge_coef[q, 0] + k2 * edge_coef[q, 1]
            mxx = eddy_viscosity * edge_coef[q, 2]
            mxy = eddy_viscosity * edge_coef[q, 3]
            myx = eddy_viscosity * edge_coef[q, 4]
            myy = eddy_viscosity * edge_coef[q, 5]
            cax = k1 * edge_coef[q, 6] + k2 * edge_coef[q, 8]
            cay = k1 * edge_coef[q, 7] + k2 * edge_coef[q, 9]
            cbx = k1 * edge_coef[q, 10] + k2 * edge_coef[q, 12]
            cby = k1 * edge_coef[q, 11] + k2 * edge_coef[q, 13]
            de = ring[vb + R_LETA] - ring[va + R_LETA]
            dx = ring[vb + R_LQX] - ring[va + R_LQX]
            dy = ring[vb + R_LQY] - ring[va + R_LQY]
            pa0 = ring[va + R_PEX]
            pa1 = ring[va + R_PEY]
            pa2 = ring[va + R_PQXX]
            pa3 = ring[va + R_PQXY]
            pa4 = ring[va + R_PQYX]
            pa5 = ring[va + R_PQYY]
            pb0 = ring[vb + R_PEX]
            pb1 = ring[vb + R_PEY]
            pb2 = ring[vb + R_PQXX]
            pb3 = ring[vb + R_PQXY]
            pb4 = ring[vb + R_PQYX]
            pb5 = ring[vb + R_PQYY]
            fe = L * de
            fx = L * dx
            fy = L * dy
            vxa = (2.0 * mxx + myy) * dx + myx * dy
            vya = mxy * dx + (mxx + 2.0 * myy) * dy
            vxb = (2.0 * mxx + myy) * dx + mxy * dy
            vyb = myx * dx + (mxx + 2.0 * myy) * dy
            ring[va + R_DIFF_C] += cax * (pb0 + 0.5 * pa0) + cay * (pb1 + 0.5 * pa1) - fe
            ring[va + R_DIFF_X] += cax * (pb2 + 0.5 * pa2) + cay * (pb3 + 0.5 * pa3) - fx - vxa
            ring[va + R_DIFF_Y] += cax * (pb4 + 0.5 * pa4) + cay * (pb5 + 0.5 * pa5) - fy - vya
            ring[vb + R_DIFF_C] += cbx * (pa0 + 0.5 * pb0) + cby * (pa1 + 0.5 * pb1) + fe
            ring[vb + R_DIFF_X] += cbx * (pa2 + 0.5 * pb2) + cby * (pa3 + 0.5 * pb3) + fx + vxb
            ring[vb + R_DIFF_Y] += cbx * (pa4 + 0.5 * pb4) + cby * (pa5 + 0.5 * pb5) + fy + vyb
"""


ROW_STAGE = """
        # stage 3a: kappa_e of the triangles whose largest vertex is in this block
        for e in range(tri_start[b], tri_start[b + 1]):
            v0 = (np.uint64(tri[e, 0]) & mask) * width
            v1 = (np.uint64(tri[e, 1]) & mask) * width
            v2 = (np.uint64(tri[e, 2]) & mask) * width
            depth_e = ring[v0 + R_DEPTH] + ring[v1 + R_DEPTH] + ring[v2 + R_DEPTH]
            kappa[e] = stabilisation * h_tri[e] * math.sqrt(gravity * max(depth_e, 0.0))
        # stage 3b: the weak-form sums of the nodes to update, gathered over their CSR rows
        for u in range(upd, upd_end[b]):
            wa = (np.uint64(u) & mask) * width
            ea = ring[wa + R_LETA]
            xa = ring[wa + R_LQX]
            ya = ring[wa + R_LQY]
            sc = sx = sy = scx = scy = 0.0
            for p in range(row_start[u], row_start[u + 1]):
                vb = (np.uint64(columns[p]) & mask) * width
                k1 = kappa[entry_tri[p, 0]]
                k2 = kappa[entry_tri[p, 1]]
                L = k1 * entry_coef[p, 0] + k2 * entry_coef[p, 1]
                cx = k1 * entry_coef[p, 6] + k2 * entry_coef[p, 8]
                cy = k1 * entry_coef[p, 7] + k2 * entry_coef[p, 9]
                de = ring[vb + R_LETA] - ea
                dx = ring[vb + R_LQX] - xa
                dy = ring[vb + R_LQY] - ya
                mxx = eddy_viscosity * entry_coef[p, 2]
                mxy = eddy_viscosity * entry_coef[p, 3]
                myx = eddy_viscosity * entry_coef[p, 4]
                myy = eddy_viscosity * entry_coef[p, 5]
                scx += cx
                scy += cy
                sc += cx * ring[vb + R_PEX] + cy * ring[vb + R_PEY] - L * de
                sx += cx * ring[vb + R_PQXX] + cy * ring[vb + R_PQXY]
                sx -= (L + 2.0 * mxx + myy) * dx + myx * dy
                sy += cx * ring[vb + R_PQYX] + cy * ring[vb + R_PQYY]
                sy -= mxy * dx + (L + mxx + 2.0 * myy) * dy
            scx *= 0.5
            scy *= 0.5
            ring[wa + R_DIFF_C] = sc + scx * ring[wa + R_PEX] + scy * ring[wa + R_PEY]
            ring[wa + R_DIFF_X] = sx + scx * ring[wa + R_PQXX] + scy * ring[wa + R_PQXY]
            ring[wa + R_DIFF_Y] = sy + scx * ring[wa + R_PQYX] + scy * ring[wa + R_PQYY]
"""


#: stage 3a alone (the kappa loop): with NO_STAGE, the cost of each part of stage 3
KAPPA_STAGE = EDGE_STAGE[: EDGE_STAGE.index("        # stage 3b")]

#: no stage 3 at all (the diffusive sums stay zero): the cost of stages 1, 2 and 4
NO_STAGE = "        pass\n"

#: the edge loop without the projection part (the Laplacian and viscous terms only)
LAPLACE_STAGE = (
    "\n".join(
        line
        for line in EDGE_STAGE.splitlines()
        if " pa" not in line
        and " pb" not in line
        and "cax" not in line
        and "cay" not in line
        and "cbx" not in line
        and "cby" not in line
    )
    + """
            ring[va + R_DIFF_C] -= fe
            ring[va + R_DIFF_X] -= fx + vxa
            ring[va + R_DIFF_Y] -= fy + vya
            ring[vb + R_DIFF_C] += fe
            ring[vb + R_DIFF_X] += fx + vxb
            ring[vb + R_DIFF_Y] += fy + vyb
"""
)


#: the hybrid: kappa_e and the projection part in the triangle loop (a scatter), the
#: Laplacian and viscous terms over the edges (6 coefficients per edge)
HYBRID_STAGE = """
        # stage 3a: kappa_e and the projection part kappa_e A_e grad phi_a . mean_e(P)
        for e in range(tri_start[b], tri_start[b + 1]):
            v0 = (np.uint64(tri[e, 0]) & mask) * width
            v1 = (np.uint64(tri[e, 1]) & mask) * width
            v2 = (np.uint64(tri[e, 2]) & mask) * width
            depth_e = ring[v0 + R_DEPTH] + ring[v1 + R_DEPTH] + ring[v2 + R_DEPTH]
            kap = stabilisation * h_tri[e] * math.sqrt(gravity * max(depth_e, 0.0))
            kappa[e] = kap
            k = kap * geometry[e, 6]
            s0 = k * (ring[v0 + R_PEX] + ring[v1 + R_PEX] + ring[v2 + R_PEX])
            s1 = k * (ring[v0 + R_PEY] + ring[v1 + R_PEY] + ring[v2 + R_PEY])
            s2 = k * (ring[v0 + R_PQXX] + ring[v1 + R_PQXX] + ring[v2 + R_PQXX])
            s3 = k * (ring[v0 + R_PQXY] + ring[v1 + R_PQXY] + ring[v2 + R_PQXY])
            s4 = k * (ring[v0 + R_PQYX] + ring[v1 + R_PQYX] + ring[v2 + R_PQYX])
            s5 = k * (ring[v0 + R_PQYY] + ring[v1 + R_PQYY] + ring[v2 + R_PQYY])
            g0x, g0y = geometry[e, 0], geometry[e, 1]
            g1x, g1y = geometry[e, 2], geometry[e, 3]
            g2x, g2y = geometry[e, 4], geometry[e, 5]
            ring[v0 + R_DIFF_C] += g0x * s0 + g0y * s1
            ring[v0 + R_DIFF_X] += g0x * s2 + g0y * s3
            ring[v0 + R_DIFF_Y] += g0x * s4 + g0y * s5
            ring[v1 + R_DIFF_C] += g1x * s0 + g1y * s1
            ring[v1 + R_DIFF_X] += g1x * s2 + g1y * s3
            ring[v1 + R_DIFF_Y] += g1x * s4 + g1y * s5
            ring[v2 + R_DIFF_C] += g2x * s0 + g2y * s1
            ring[v2 + R_DIFF_X] += g2x * s2 + g2y * s3
            ring[v2 + R_DIFF_Y] += g2x * s4 + g2y * s5
""" + LAPLACE_STAGE[LAPLACE_STAGE.index("        # stage 3b") :]


def row_kernel():
    """The production kernel's source with stage 3 replaced by ROW_STAGE, compiled."""
    return _variant(ROW_STAGE, "leapfrog_step_row", "entry_tri, entry_coef, kappa, h_tri")


def edge_kernel():
    """The production kernel's source with stage 3 replaced by EDGE_STAGE, compiled."""
    return _variant(
        EDGE_STAGE, "leapfrog_step_edge", "edge_start, edges, edge_tri, edge_coef, kappa, h_tri"
    )


def _variant(stage: str, name: str, extra: str):
    src = inspect.getsource(fk.leapfrog_step.py_func)
    start = src.index("        # stage 3, the triangles")
    end = src.index("        # stage 4, node update")
    src = src[:start] + stage.lstrip("\n") + src[end:]
    src = src.replace("cache=True", "cache=False")
    src = src.replace(
        "def leapfrog_step(\n    block,",
        f"def {name}(\n    {extra},\n    block,",
    )
    namespace = dict(vars(fk))
    exec(compile(src, "<leapfrog_step_edge>", "exec"), namespace)  # noqa: S102
    return namespace[name]


def edge_arrays(tri: np.ndarray, geometry: np.ndarray, tri_start: np.ndarray, n: int):
    """Edges (a < b), their one or two triangles and their 14 coefficients, scheduled."""
    m = tri.shape[0]
    t64 = tri.astype(np.int64)
    grads = geometry[:, :6].reshape(m, 3, 2)
    area = geometry[:, 6]
    pairs = ((0, 1), (1, 2), (0, 2))
    rows = []
    for k, ll in pairs:
        a, b = t64[:, k], t64[:, ll]
        swap = a > b
        lo, hi = np.where(swap, b, a), np.where(swap, a, b)
        ga = np.where(swap[:, None], grads[:, ll], grads[:, k])
        gb = np.where(swap[:, None], grads[:, k], grads[:, ll])
        rows.append((lo, hi, np.arange(m), ga, gb))
    lo = np.concatenate([r[0] for r in rows])
    hi = np.concatenate([r[1] for r in rows])
    te = np.concatenate([r[2] for r in rows])
    ga = np.concatenate([r[3] for r in rows])
    gb = np.concatenate([r[4] for r in rows])
    ar = area[te]
    key = lo * n + hi
    order = np.argsort(key, kind="stable")
    key, lo, hi, te, ga, gb, ar = (x[order] for x in (key, lo, hi, te, ga, gb, ar))
    first = np.r_[True, key[1:] != key[:-1]]
    idx = np.cumsum(first) - 1
    n_edges = idx[-1] + 1
    slot = np.r_[0, (~first).astype(np.int64)[1:]]  # 0 for the first triangle, 1 for the second
    et = np.zeros((n_edges, 2), dtype=np.int64)
    coef = np.zeros((n_edges, 14))
    et[idx, slot] = te
    single = np.bincount(idx, minlength=n_edges) == 1
    et[single, 1] = et[single, 0]  # second weight zero
    coef[idx, slot] = ar * np.einsum("ij,ij->i", ga, gb)
    coef[:, 2] = np.bincount(idx, ar * ga[:, 0] * gb[:, 0], n_edges)
    coef[:, 3] = np.bincount(idx, ar * ga[:, 0] * gb[:, 1], n_edges)
    coef[:, 4] = np.bincount(idx, ar * ga[:, 1] * gb[:, 0], n_edges)
    coef[:, 5] = np.bincount(idx, ar * ga[:, 1] * gb[:, 1], n_edges)
    coef[idx, 6 + 2 * slot] = ar * ga[:, 0]
    coef[idx, 7 + 2 * slot] = ar * ga[:, 1]
    coef[idx, 10 + 2 * slot] = ar * gb[:, 0]
    coef[idx, 11 + 2 * slot] = ar * gb[:, 1]
    ends = np.stack([lo[first], hi[first]], axis=1)
    # block of an edge: the later of its triangles' blocks (triangles are scheduled by block)
    tri_block = np.searchsorted(tri_start, np.arange(m), side="right") - 1
    eb = np.maximum(tri_block[et[:, 0]], tri_block[et[:, 1]])
    if EDGE_ORDER == "first node":
        eo = np.lexsort((ends[:, 0], eb))  # by block, then by first node
    else:  # by block, then by b - a (a direction class on banded meshes), then by a
        eo = np.lexsort((ends[:, 0], ends[:, 1] - ends[:, 0], eb))
    ends, et, coef, eb = ends[eo], et[eo], coef[eo], eb[eo]
    edge_start = np.searchsorted(eb, np.arange(tri_start.size))
    return (
        edge_start.astype(np.int64),
        np.ascontiguousarray(ends, dtype=np.uint32),
        np.ascontiguousarray(et, dtype=np.uint32),
        np.ascontiguousarray(coef),
    )


def entry_arrays(tri, geometry, row_start, columns):
    """Per CSR entry (a, b), b != a: its one or two triangles and 10 coefficients."""
    m = tri.shape[0]
    t64 = tri.astype(np.int64)
    grads = geometry[:, :6].reshape(m, 3, 2)
    area = geometry[:, 6]
    nnz = columns.size
    et = np.zeros((nnz, 2), dtype=np.int64)
    coef = np.zeros((nnz, 10))
    count = np.zeros(nnz, dtype=np.int64)
    rs = row_start.astype(np.int64)
    cols = columns.astype(np.int64)
    n = rs.size - 1
    keys = np.repeat(np.arange(n), np.diff(rs)) * n + cols
    for k in range(3):
        for ll in range(3):
            if k == ll:
                continue
            a, b = t64[:, k], t64[:, ll]
            pos = np.searchsorted(keys, a * n + b)  # CSR keys row * n + col are sorted
            ga, gb = grads[:, k], grads[:, ll]
            slot = count[pos]
            count[pos] += 1
            et[pos, slot] = np.arange(m)
            coef[pos, slot] = area * np.einsum("ij,ij->i", ga, gb)
            coef[pos, 2] += area * ga[:, 0] * gb[:, 0]
            coef[pos, 3] += area * ga[:, 0] * gb[:, 1]
            coef[pos, 4] += area * ga[:, 1] * gb[:, 0]
            coef[pos, 5] += area * ga[:, 1] * gb[:, 1]
            coef[pos, 6 + 2 * slot] = area * ga[:, 0]
            coef[pos, 7 + 2 * slot] = area * ga[:, 1]
    single = count == 1
    et[single, 1] = et[single, 0]
    return np.ascontiguousarray(et, dtype=np.uint32), np.ascontiguousarray(coef)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-along", type=int, default=700)
    parser.add_argument("--n-across", type=int, default=140)
    parser.add_argument("--calls", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--edge-order", default="stride", choices=("stride", "first node"))
    args = parser.parse_args()
    global EDGE_ORDER
    EDGE_ORDER = args.edge_order
    mesh = rectangle_mesh(
        7000.0, 1400.0, args.n_along, args.n_across, bed=lambda x, y: 1e-4 * (7000 - x)
    )
    model = FiniteElementShallowWater(
        mesh,
        3.0 + 0.0 * mesh.bed,
        inflow_discharge=1400.0 * 3.0,
        outflow_stage=3.0,
        initial_discharge=(1.0, 0.0),
        eddy_viscosity=0.1,
    )
    for _ in range(3):
        model.step()
    captured = {}
    original = fem_module.leapfrog_step

    def capture(*a):
        captured["args"] = a
        return original(*a)

    fem_module.leapfrog_step = capture
    model.step()
    fem_module.leapfrog_step = original
    args0 = list(captured["args"])
    c = model._compiled()
    sch = c.schedule
    edge_start, edges, edge_tri, edge_coef = edge_arrays(
        c.triangles, c.geometry, sch["tri_start"], mesh.n_nodes
    )
    entry_tri, entry_coef = entry_arrays(c.triangles, c.geometry, c.row_start, c.columns)
    kappa = np.zeros(mesh.n_triangles)
    h_tri = np.ascontiguousarray(c.geometry[:, 7])
    print(
        f"{mesh.n_nodes} nodes, {mesh.n_triangles} triangles, {edges.shape[0]} edges, "
        f"{c.columns.size} CSR entries, ring {c.ring.size // fk.RING_WIDTH} rows"
    )
    with slp_vectoriser():
        kernel = edge_kernel()
        out = [np.empty(mesh.n_nodes) for _ in range(3)]
        ref = [np.empty(mesh.n_nodes) for _ in range(3)]
        a_ref = args0[:40] + ref + args0[43:]
        a_edge = args0[:40] + out + args0[43:]
        r1 = original(*a_ref)
        r2 = kernel(edge_start, edges, edge_tri, edge_coef, kappa, h_tri, *a_edge)
        rkernel = row_kernel()
        out_row = [np.empty(mesh.n_nodes) for _ in range(3)]
        a_row = args0[:40] + out_row + args0[43:]
        # the row gather reads a neighbour's ring row after the neighbour's update: a ring
        # twice as long keeps those rows alive on banded meshes (checked by the comparison)
        a_row[4] = np.zeros(2 * args0[4].size)
        r3 = rkernel(entry_tri, entry_coef, kappa, h_tri, *a_row)
    print("returns:", r1, r2, r3)
    for name, x, y, z in zip(("eta", "qx", "qy"), ref, out, out_row, strict=True):
        print(f"  row variant, {name}: max |row - triangle| {np.abs(x - z).max():.3e}")
        scale = np.abs(x).max()
        dev = np.abs(x - y).max()
        inc = np.abs(x - args0[15 + ("eta", "qx", "qy").index(name)]).max()
        print(
            f"  {name}: max |edge - triangle| {dev:.3e} (of max |{name}| {scale:.3e}; "
            f"of the step's change {inc:.3e}: {dev / inc:.2e} relative)"
        )

    def t_ref():
        original(*a_ref)

    def t_edge():
        kernel(edge_start, edges, edge_tri, edge_coef, kappa, h_tri, *a_edge)

    def t_row():
        rkernel(entry_tri, entry_coef, kappa, h_tri, *a_row)

    extra = "edge_start, edges, edge_tri, edge_coef, kappa, h_tri"
    parts = {}
    with slp_vectoriser():
        for label, stage in (
            ("no stage 3 (wrong numbers)", NO_STAGE),
            ("stage 3a only, kappa (wrong numbers)", KAPPA_STAGE),
            ("edges without projection (wrong numbers)", LAPLACE_STAGE),
            ("hybrid: projection in the triangles, the rest over edges", HYBRID_STAGE),
        ):
            k = _variant(stage, "part", extra)
            scratch = [np.empty(mesh.n_nodes) for _ in range(3)]
            a_part = args0[:40] + scratch + args0[43:]
            k(edge_start, edges, edge_tri, edge_coef, kappa, h_tri, *a_part)
            parts[label] = (k, a_part)
            if label.startswith("hybrid"):
                dev = max(np.abs(x - y).max() for x, y in zip(ref, scratch, strict=True))
                print(f"  hybrid: max |hybrid - triangle| over eta, qx, qy {dev:.3e}")

    def part(label):
        k, a_part = parts[label]
        return lambda: k(edge_start, edges, edge_tri, edge_coef, kappa, h_tri, *a_part)

    timed = [("triangle (production)", t_ref), ("edge", t_edge), ("row gather", t_row)]
    timed += [(label, part(label)) for label in parts]
    adj = connectivity(mesh)
    xv = np.random.default_rng(0).random(mesh.n_nodes)
    timed.append(("connectivity mat-vec (x10)", lambda: [adj @ xv for _ in range(10)]))
    res = {name: [] for name, _ in timed}
    for _ in range(args.rounds):
        for name, f in timed:
            t0 = time.process_time()
            for _ in range(args.calls):
                f()
            res[name].append((time.process_time() - t0) / args.calls)
    mv = min(res["connectivity mat-vec (x10)"]) / 10
    for name, t in res.items():
        t = np.array(t) * 1e3
        if name.startswith("connectivity"):
            print(f"  connectivity mat-vec: {t.min() / 10:.3f}-{t.max() / 10:.3f} ms CPU per call")
            continue
        print(
            f"  leapfrog_step, {name}: {t.min():.3f}-{t.max():.3f} ms CPU per call "
            f"(rounds of {args.calls}), {t.min() * 1e6 / mesh.n_nodes:.1f} ns per node, "
            f"{t.min() * 1e-3 / mv:.1f} mat-vecs"
        )


if __name__ == "__main__":
    main()
