"""Unstructured meshes of linear (P1) triangles for the shallow-water model (units: m).

A :class:`TriangleMesh` holds the nodes, the counter-clockwise triangles, the bed
elevation at the nodes and the tagged boundary edges (``"inflow"``, ``"outflow"``,
``"wall"``). It checks its own validity on construction: an inverted (clockwise) or
degenerate triangle, an edge shared by more than two triangles or an unknown tag is
a ``ValueError`` that names the offending element and its values.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from riverice.validation import check_finite_array

#: The boundary tags the solver understands.
BOUNDARY_TAGS = ("inflow", "outflow", "wall")

#: A triangle whose doubled area is below this fraction of its longest edge squared
#: counts as degenerate.
DEGENERATE_RELATIVE_AREA = 1e-10

Tagger = Callable[[np.ndarray, np.ndarray], "np.ndarray | list[str]"]


class TriangleMesh:
    """A mesh of linear triangles with a bed elevation and tagged boundary edges.

    Parameters
    ----------
    nodes : array_like, shape (n, 2)
        Node coordinates, m.
    triangles : array_like of int, shape (m, 3)
        Node indices of each triangle, counter-clockwise.
    bed : float or array_like, shape (n,)
        Bed elevation z_b at the nodes, m (the depth is H = eta - z_b).
    boundary_tags : mapping or callable, optional
        Either a mapping ``tag -> array (k, 2)`` of boundary edges given as node
        pairs (any order), or a callable ``tagger(midpoints, outward_normals)``
        returning one tag per boundary edge. Boundary edges not tagged are walls.

    Attributes
    ----------
    area : ndarray, shape (m,)
        Triangle areas, m^2.
    grad_phi : ndarray, shape (m, 3, 2)
        Constant gradients of the three linear shape functions per triangle, 1/m.
    nodal_area : ndarray, shape (n,)
        Lumped (row-sum) mass of each node, sum of a third of the areas around it, m^2.
    boundary_edges : ndarray of int, shape (k, 2)
        Boundary edges oriented with the interior on the left.
    edge_tags : ndarray of str, shape (k,)
        Tag of each boundary edge.

    Raises
    ------
    ValueError
        If a triangle is inverted or degenerate, an index is out of range, an edge
        belongs to more than two triangles, a tagged edge is not on the boundary or a
        tag is not one of :data:`BOUNDARY_TAGS`.
    """

    def __init__(
        self,
        nodes,
        triangles,
        bed=0.0,
        boundary_tags: Mapping[str, np.ndarray] | Tagger | None = None,
    ) -> None:
        xy = np.ascontiguousarray(nodes, dtype=np.float64)
        if xy.ndim != 2 or xy.shape[1] != 2 or xy.shape[0] < 3:
            raise ValueError(f"nodes must have shape (n >= 3, 2), got {xy.shape}")
        check_finite_array("nodes", xy)
        uniq, counts = np.unique(xy, axis=0, return_counts=True)
        if (counts > 1).any():
            twin = uniq[counts > 1][0]
            ks = np.flatnonzero((xy == twin).all(axis=1))[:2].tolist()
            raise ValueError(f"nodes {ks[0]} and {ks[1]} are both at {twin.tolist()} m; every "
                             "node needs its own position (a slit would join them)")
        raw = np.asarray(triangles)
        if raw.dtype.kind not in "iu":
            whole = raw.dtype.kind == "f" and bool(np.all(np.isfinite(raw)
                                                          & (raw == np.round(raw))))
            if not whole:
                raise ValueError(f"triangles must hold integer node indices, got dtype "
                                 f"{raw.dtype} (e.g. {raw.ravel()[:3].tolist()})")
        tri = np.ascontiguousarray(raw, dtype=np.int64)
        if tri.ndim != 2 or tri.shape[1] != 3 or tri.shape[0] < 1:
            raise ValueError(f"triangles must have shape (m >= 1, 3), got {tri.shape}")
        if tri.min() < 0 or tri.max() >= xy.shape[0]:
            bad = int(np.argmax((tri < 0).any(axis=1) | (tri >= xy.shape[0]).any(axis=1)))
            raise ValueError(
                f"triangles[{bad}] = {tri[bad].tolist()} refers to a node outside "
                f"[0, {xy.shape[0] - 1}]"
            )
        bed_arr = np.asarray(bed, np.float64)
        try:
            zb = np.ascontiguousarray(np.broadcast_to(bed_arr, (xy.shape[0],)))
        except ValueError:
            raise ValueError(f"bed has shape {bed_arr.shape}; allowed: a scalar or "
                             f"({xy.shape[0]},), one elevation per node, m") from None
        check_finite_array("bed", zb)
        self.nodes = xy
        self.triangles = tri
        self.bed = zb.copy()
        self._geometry()
        self._boundary(boundary_tags)

    # ------------------------------------------------------------------ geometry
    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.shape[0])

    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return int(self.triangles.shape[0])

    def _geometry(self) -> None:
        p = self.nodes[self.triangles]  # (m, 3, 2)
        e1 = p[:, 1] - p[:, 0]
        e2 = p[:, 2] - p[:, 0]
        twice_area = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        edges = np.stack([p[:, 2] - p[:, 1], p[:, 0] - p[:, 2], p[:, 1] - p[:, 0]], axis=1)
        edge_len = np.hypot(edges[..., 0], edges[..., 1])
        longest = edge_len.max(axis=1)
        degenerate = np.abs(twice_area) <= DEGENERATE_RELATIVE_AREA * longest**2
        if degenerate.any():
            k = int(np.argmax(degenerate))
            raise ValueError(
                f"triangle {k} (nodes {self.triangles[k].tolist()}) is degenerate: "
                f"area {0.5 * twice_area[k]!r} m^2 with longest edge {longest[k]!r} m"
            )
        if (twice_area < 0).any():
            k = int(np.argmax(twice_area < 0))
            raise ValueError(
                f"triangle {k} (nodes {self.triangles[k].tolist()}) is inverted "
                f"(clockwise, signed area {0.5 * twice_area[k]!r} m^2); triangles must be "
                "counter-clockwise"
            )
        self.area = 0.5 * twice_area
        # grad phi_a = perp(opposite edge) / (2A): for edge vector (ex, ey) opposite node a,
        # grad phi_a = (-ey, ex) / (2A).
        self.grad_phi = (
            np.stack([-edges[..., 1], edges[..., 0]], axis=-1) / twice_area[:, None, None]
        )
        #: Smallest altitude of each triangle, m: the length used in the Courant number.
        self.min_altitude = twice_area / longest
        self.nodal_area = np.bincount(
            self.triangles.ravel(), weights=np.repeat(self.area / 3.0, 3), minlength=self.n_nodes
        )
        orphan = self.nodal_area <= 0
        if orphan.any():
            k = int(np.argmax(orphan))
            raise ValueError(f"node {k} at {self.nodes[k].tolist()} belongs to no triangle")

    def _boundary(self, boundary_tags) -> None:
        tri = self.triangles
        # directed edges of every triangle in counter-clockwise order
        a = tri[:, [0, 1, 2]].ravel()
        b = tri[:, [1, 2, 0]].ravel()
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        key = lo * self.n_nodes + hi
        uniq, inverse, counts = np.unique(key, return_inverse=True, return_counts=True)
        if (counts > 2).any():
            k = int(uniq[np.argmax(counts > 2)])
            raise ValueError(
                f"edge ({k // self.n_nodes}, {k % self.n_nodes}) is shared by "
                f"{int(counts.max())} triangles; a valid mesh has at most two"
            )
        on_boundary = counts[inverse] == 1
        self.boundary_edges = np.column_stack([a[on_boundary], b[on_boundary]])
        #: The triangle each boundary edge belongs to.
        self.boundary_triangle = np.flatnonzero(on_boundary) // 3
        self._boundary_keys = key[on_boundary]
        self.n_edges = int(uniq.size)
        d = self.nodes[self.boundary_edges[:, 1]] - self.nodes[self.boundary_edges[:, 0]]
        self.edge_length = np.hypot(d[:, 0], d[:, 1])
        #: Outward unit normal of each boundary edge (interior on the left).
        self.edge_normal = np.column_stack([d[:, 1], -d[:, 0]]) / self.edge_length[:, None]
        self.edge_midpoint = 0.5 * (
            self.nodes[self.boundary_edges[:, 0]] + self.nodes[self.boundary_edges[:, 1]]
        )
        self.edge_tags = self._resolve_tags(boundary_tags)

    def _resolve_tags(self, boundary_tags) -> np.ndarray:
        k = self.boundary_edges.shape[0]
        tags = np.full(k, "wall", dtype=object)
        if boundary_tags is None:
            return tags.astype(str)
        if callable(boundary_tags):
            got = np.asarray(boundary_tags(self.edge_midpoint, self.edge_normal), dtype=object)
            if got.shape != (k,):
                raise ValueError(
                    f"boundary_tags callable returned shape {got.shape}; expected ({k},)"
                )
            tags[:] = got
        else:
            order = np.argsort(self._boundary_keys)
            sorted_keys = self._boundary_keys[order]
            for name, edges in boundary_tags.items():
                e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
                if e.size == 0:
                    continue
                kk = np.minimum(e[:, 0], e[:, 1]) * self.n_nodes + np.maximum(e[:, 0], e[:, 1])
                pos = np.clip(np.searchsorted(sorted_keys, kk), 0, sorted_keys.size - 1)
                found = sorted_keys[pos] == kk
                if not found.all():
                    bad = int(np.argmax(~found))
                    raise ValueError(
                        f"boundary_tags[{name!r}] edge {e[bad].tolist()} is not a boundary edge"
                    )
                tags[order[pos]] = name
        for t in np.unique(tags.astype(str)):
            if t not in BOUNDARY_TAGS:
                raise ValueError(
                    f"boundary tag {t!r} is not one of {', '.join(map(repr, BOUNDARY_TAGS))}"
                )
        return tags.astype(str)

    # ------------------------------------------------------------------ queries
    def edges_tagged(self, tag: str) -> np.ndarray:
        """Boundary edges (k, 2) carrying ``tag``."""
        return self.boundary_edges[self.edge_tags == tag]

    def nodes_tagged(self, tag: str) -> np.ndarray:
        """Sorted indices of the nodes on edges tagged ``tag``."""
        return np.unique(self.edges_tagged(tag).ravel())

    def boundary_node_length(self, tag: str) -> np.ndarray:
        """Lumped boundary length of each node on ``tag`` edges (half of each edge), m.

        Returns an array of shape (n,) that is zero off the tagged boundary; its sum
        is the total length of the tagged boundary.
        """
        mask = self.edge_tags == tag
        e = self.boundary_edges[mask]
        w = np.repeat(0.5 * self.edge_length[mask], 2)
        return np.bincount(e.ravel(), weights=w, minlength=self.n_nodes)

    def boundary_node_normal(self, tag: str) -> np.ndarray:
        """Length-weighted mean outward unit normal (n, 2) at nodes on ``tag`` edges.

        Zero at nodes not on such edges.
        """
        mask = self.edge_tags == tag
        e = self.boundary_edges[mask]
        nrm = self.edge_normal[mask] * self.edge_length[mask, None]
        out = np.zeros((self.n_nodes, 2))
        for c in range(2):
            out[:, c] = np.bincount(
                e.ravel(), weights=np.repeat(nrm[:, c], 2), minlength=self.n_nodes
            )
        mag = np.hypot(out[:, 0], out[:, 1])
        ok = mag > 0
        out[ok] /= mag[ok, None]
        return out

    def total_area(self) -> float:
        """Area of the mesh, m^2."""
        return float(self.area.sum())

    def bandwidth(self) -> int:
        """Largest difference of the node indices of a triangle: the numbering's bandwidth.

        The compiled shallow-water step keeps the values of about four bandwidths of
        nodes in a ring in cache (``riverice.hydro.fem_kernels.wavefront_schedule``): a
        banded numbering (the generators') keeps it small; see :meth:`renumbered`.
        """
        return int((self.triangles.max(axis=1) - self.triangles.min(axis=1)).max())

    def renumbered(self, order: np.ndarray | None = None) -> tuple[TriangleMesh, np.ndarray]:
        """The same mesh with its nodes in another order (bed and boundary tags carried along).

        Parameters
        ----------
        order : array_like of int (n,), optional
            Node k of the new mesh is node ``order[k]`` of this one (a permutation).
            Default: the reverse Cuthill-McKee order of the node adjacency from a
            pseudo-peripheral node (:func:`riverice.hydro.ordering.reverse_cuthill_mckee`),
            which makes the numbering banded; worth it for a mesh read from a file in an
            arbitrary order.

        Returns
        -------
        mesh : TriangleMesh
            The renumbered mesh (the triangles keep their order and orientation).
        order : ndarray of int (n,)
            The permutation used: ``new.nodes == old.nodes[order]``.

        Raises
        ------
        ValueError
            If ``order`` is not a permutation of range(n).
        """
        n = self.n_nodes
        if order is None:
            import scipy.sparse as sp

            from riverice.hydro.ordering import reverse_cuthill_mckee

            t = self.triangles
            rows = np.repeat(t, 3, axis=1).ravel()
            cols = np.tile(t, (1, 3)).ravel()
            adjacency = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
            order = reverse_cuthill_mckee(adjacency)
        order = np.asarray(order)
        if order.shape != (n,) or not np.array_equal(np.sort(order), np.arange(n)):
            raise ValueError(f"order must be a permutation of range({n}); got shape {order.shape}")
        new_of_old = np.empty(n, dtype=np.int64)
        new_of_old[order] = np.arange(n)
        tags = {
            tag: new_of_old[self.boundary_edges[self.edge_tags == tag]]
            for tag in np.unique(self.edge_tags)
        }
        mesh = TriangleMesh(self.nodes[order], new_of_old[self.triangles], self.bed[order], tags)
        return mesh, order.astype(np.int64)

    def __repr__(self) -> str:
        counts = {t: int((self.edge_tags == t).sum()) for t in BOUNDARY_TAGS}
        return (
            f"TriangleMesh(n_nodes={self.n_nodes}, n_triangles={self.n_triangles}, "
            f"boundary_edges={counts})"
        )


def refine_uniform(
    mesh: TriangleMesh, bed: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None
) -> TriangleMesh:
    """Split every triangle into four through its edge midpoints (2x resolution).

    Parameters
    ----------
    mesh : TriangleMesh
        The mesh to refine.
    bed : callable, optional
        ``bed(x, y)`` giving the bed elevation at the new nodes, m; by default the
        mean of the edge's end nodes (linear interpolation).

    Returns
    -------
    TriangleMesh
        The refined mesh; boundary edges inherit their parent edge's tag.
    """
    n = mesh.n_nodes
    tri = mesh.triangles
    a = tri[:, [0, 1, 2]].ravel()
    b = tri[:, [1, 2, 0]].ravel()
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = lo * n + hi
    uniq, inverse = np.unique(key, return_inverse=True)
    mid_index = n + inverse.reshape(-1, 3)  # midpoint of edge (0,1), (1,2), (2,0)
    ulo, uhi = uniq // n, uniq % n
    mid_xy = 0.5 * (mesh.nodes[ulo] + mesh.nodes[uhi])
    nodes = np.vstack([mesh.nodes, mid_xy])
    if bed is None:
        mid_z = 0.5 * (mesh.bed[ulo] + mesh.bed[uhi])
    else:
        mid_z = np.asarray(bed(mid_xy[:, 0], mid_xy[:, 1]), dtype=np.float64)
    zb = np.concatenate([mesh.bed, np.broadcast_to(mid_z, (uniq.size,))])
    v0, v1, v2 = tri[:, 0], tri[:, 1], tri[:, 2]
    m01, m12, m20 = mid_index[:, 0], mid_index[:, 1], mid_index[:, 2]
    new_tri = np.concatenate(
        [
            np.column_stack([v0, m01, m20]),
            np.column_stack([m01, v1, m12]),
            np.column_stack([m20, m12, v2]),
            np.column_stack([m01, m12, m20]),
        ]
    )
    tags: dict[str, list] = {t: [] for t in BOUNDARY_TAGS}
    bkey = np.minimum(mesh.boundary_edges[:, 0], mesh.boundary_edges[:, 1]) * n + np.maximum(
        mesh.boundary_edges[:, 0], mesh.boundary_edges[:, 1]
    )
    mid_of_edge = n + np.searchsorted(uniq, bkey)
    for (p, q), m, t in zip(mesh.boundary_edges, mid_of_edge, mesh.edge_tags, strict=True):
        tags[str(t)].extend([(p, m), (m, q)])
    return TriangleMesh(nodes, new_tri, zb, {t: np.array(v, np.int64) for t, v in tags.items()})
