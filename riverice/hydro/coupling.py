"""The coupling step between SPH ice parcels and the finite-element water.

Ice -> water (:func:`ice_cover_from_parcels`): kernel interpolation of eq. 16
(corrected: the sum runs over the parcels j) with the Gaussian kernel of eq. 17,
``W(r, l) = exp(-r^2/l^2) / (pi l^2)`` from :mod:`riverice.kernels` (``gaussian_circle``
cut at r < 3 l: the neglected mass is e^-9 ~ 1e-4), each parcel with its own
smoothing length; any other :class:`~riverice.kernels.Kernel` can be passed. With
dA_j = m_j / M_j the parcel area:

- N(x)  = sum_j N_j dA_j W(x - x_j, l_j)                (eq. 16 as printed)
- t(x)  = sum_j t_j dA_j W(x - x_j, l_j)                (eq. 16; tapers to 0 at the ice edge)
- V(x)  = sum_j V_j N_j dA_j W / sum_j N_j dA_j W       (concentration-weighted, Shepard-
  normalised, so that the ice velocity is not diluted at the edge of the ice field)
- grounded(x) = [sum_j g_j N_j dA_j W / sum_j N_j dA_j W > 1/2]

The concentration is capped at ``max_concentration`` (the interpolation of a packed
field can overshoot N_max by the kernel's quadrature error).

Water -> ice (:class:`PointSampler`): the linear shape functions of the triangle that
contains each point (located among the triangles with the nearest centroids, with
matplotlib's trapezoid-map triangle finder as the exact fallback) give
u, v (the lower-layer velocity q_l / H'), eta, H; the surface slope is interpolated from
the lumped nodal projection of grad(eta) (continuous, unlike the element gradient).
Points outside the mesh take the values of the nearest node.
"""

from __future__ import annotations

import numpy as np
from matplotlib.tri import Triangulation
from scipy.spatial import cKDTree

from riverice.hydro.ice_layer import IceCover
from riverice.hydro.mesh import TriangleMesh
from riverice.kernels import GaussianCircle, Kernel
from riverice.parcels import Parcels

#: Truncation radius of the default Gaussian, in smoothing lengths.
GAUSSIAN_CUTOFF = 3.0


def default_kernel() -> Kernel:
    """The Gaussian of eq. 17 with a circular cut at r < 3 l (``riverice.kernels``)."""
    return GaussianCircle(truncation=GAUSSIAN_CUTOFF)


def ice_cover_from_parcels(
    mesh: TriangleMesh,
    parcels: Parcels,
    *,
    max_concentration: float = 0.6,
    kernel: Kernel | None = None,
) -> IceCover:
    """Kernel-interpolate the parcels' ice state onto the mesh nodes (eq. 16, see module).

    Parameters
    ----------
    mesh : TriangleMesh
        Target mesh.
    parcels : Parcels
        The SPH ice parcels (position, mass, density, smoothing length, concentration,
        thickness, velocity, grounded flag).
    max_concentration : float
        Cap on the interpolated N.
    kernel : Kernel, optional
        Smoothing kernel W (default :func:`default_kernel`); each parcel uses its own
        smoothing length.

    Returns
    -------
    IceCover
        Ice state on the nodes.
    """
    n = mesh.n_nodes
    if parcels is None or parcels.n == 0:
        return IceCover.open_water(n)
    kernel = default_kernel() if kernel is None else kernel
    l = parcels.smoothing_length
    area = parcels.mass / parcels.density
    radius = kernel.support * float(l.max())
    pairs = cKDTree(mesh.nodes).sparse_distance_matrix(
        cKDTree(parcels.position), radius, output_type="coo_matrix"
    )
    i, j, r = pairs.row, pairs.col, pairs.data
    # sparse_distance_matrix omits exact zeros; add node-parcel coincidences back
    tree_nodes = cKDTree(mesh.nodes)
    dist0, near = tree_nodes.query(parcels.position)
    same = dist0 == 0.0
    if same.any():
        i = np.concatenate([i, near[same]])
        j = np.concatenate([j, np.flatnonzero(same)])
        r = np.concatenate([r, np.zeros(int(same.sum()))])
    w = kernel.w(r, l[j])
    wa = w * area[j]
    conc = np.bincount(i, weights=parcels.concentration[j] * wa, minlength=n)
    thick = np.bincount(i, weights=parcels.thickness[j] * wa, minlength=n)
    wn = wa * parcels.concentration[j]
    norm = np.bincount(i, weights=wn, minlength=n)
    vel = np.zeros((n, 2))
    grounded_frac = np.zeros(n)
    ok = norm > 0
    for c in range(2):
        vel[ok, c] = np.bincount(i, weights=parcels.velocity[j, c] * wn, minlength=n)[ok] / norm[ok]
    grounded_frac[ok] = (
        np.bincount(i, weights=parcels.grounded[j].astype(float) * wn, minlength=n)[ok] / norm[ok]
    )
    return IceCover(
        concentration=np.minimum(conc, max_concentration),
        thickness=thick,
        velocity=vel,
        grounded=grounded_frac > 0.5,
    )


class PointSampler:
    """Locates points in the mesh and interpolates nodal fields with the P1 shape functions.

    Parameters
    ----------
    mesh : TriangleMesh
        The mesh.
    """

    #: Candidate triangles tried per point (nearest centroids).
    candidates = 8

    def __init__(self, mesh: TriangleMesh) -> None:
        self.mesh = mesh
        self._tree = cKDTree(mesh.nodes)
        self._centroids = cKDTree(mesh.nodes[mesh.triangles].mean(axis=1))
        self._finder = None

    def locate(self, points: np.ndarray) -> np.ndarray:
        """Index of the triangle containing each point (k,), -1 outside the mesh.

        The ``candidates`` triangles with the nearest centroids are tested with their
        barycentric coordinates; a point none of them contains falls back to
        matplotlib's trapezoid-map triangle finder (exact, but slow to build for large
        meshes, so it is built only when needed).
        """
        pts = np.asarray(points, np.float64).reshape(-1, 2)
        k = min(self.candidates, self.mesh.n_triangles)
        _, cand = self._centroids.query(pts, k=k)
        cand = np.asarray(cand).reshape(pts.shape[0], k)
        tri = np.full(pts.shape[0], -1, dtype=np.int64)
        p0 = self.mesh.nodes[self.mesh.triangles[cand, 0]]  # (n, k, 2)
        g = self.mesh.grad_phi[cand]  # (n, k, 3, 2)
        d = pts[:, None, :] - p0
        lam1 = g[..., 1, 0] * d[..., 0] + g[..., 1, 1] * d[..., 1]
        lam2 = g[..., 2, 0] * d[..., 0] + g[..., 2, 1] * d[..., 1]
        tol = -1e-12
        ok = (lam1 >= tol) & (lam2 >= tol) & (1.0 - lam1 - lam2 >= tol)
        found = ok.any(axis=1)
        tri[found] = cand[found, np.argmax(ok[found], axis=1)]
        if not found.all():
            if self._finder is None:
                m = self.mesh
                self._finder = Triangulation(
                    m.nodes[:, 0], m.nodes[:, 1], m.triangles
                ).get_trifinder()
            rest = ~found
            tri[rest] = self._finder(pts[rest, 0], pts[rest, 1])
        return tri

    def weights(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Node indices (k, 3) and barycentric weights (k, 3) of ``points`` (k, 2).

        Outside the mesh: the nearest node with weight 1.
        """
        pts = np.asarray(points, np.float64).reshape(-1, 2)
        tri = self.locate(pts)
        inside = tri >= 0
        idx = np.zeros((pts.shape[0], 3), dtype=np.int64)
        wts = np.zeros((pts.shape[0], 3))
        if inside.any():
            t = tri[inside]
            nodes = self.mesh.triangles[t]
            p0 = self.mesh.nodes[nodes[:, 0]]
            g = self.mesh.grad_phi[t]  # (k, 3, 2)
            d = pts[inside] - p0
            lam1 = g[:, 1, 0] * d[:, 0] + g[:, 1, 1] * d[:, 1]
            lam2 = g[:, 2, 0] * d[:, 0] + g[:, 2, 1] * d[:, 1]
            idx[inside] = nodes
            wts[inside] = np.column_stack([1.0 - lam1 - lam2, lam1, lam2])
        if (~inside).any():
            _, near = self._tree.query(pts[~inside])
            idx[~inside] = near[:, None]
            wts[~inside, 0] = 1.0
        return idx, wts

    def interpolate(self, points: np.ndarray, *fields: np.ndarray) -> list[np.ndarray]:
        """Values of each nodal ``field`` (n,) at ``points`` (k, 2)."""
        idx, wts = self.weights(points)
        return [np.einsum("ka,ka->k", f[idx], wts) for f in fields]
