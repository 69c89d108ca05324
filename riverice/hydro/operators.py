"""Sparse finite-element operators of a P1 triangle mesh with lumped mass.

All operators are ``scipy.sparse`` CSR matrices built once per mesh, so that a time
step is a handful of sparse products on arrays of nodal values (no Python loop over
elements). Notation: n nodes, m triangles, phi_i the linear shape function of node i,
A_e the triangle area, A_i the lumped nodal area (sum of A_e/3 over the triangles
around node i, the row sum of the consistent mass matrix).

- ``grad_x, grad_y`` (m x n): the constant gradient of a P1 field on each triangle.
- ``nodal_grad_x, nodal_grad_y`` (n x n): the lumped Galerkin projection of that
  gradient onto the nodes, (1/A_i) * sum_e (A_e/3) grad_e f.  Applied to a flux this
  is the lumped Galerkin divergence  (1/A_i) int phi_i div(q) dA.
- ``weak_div_x, weak_div_y`` (n x m): the weak (integrated-by-parts) divergence of a
  piecewise-constant vector field v: (1/A_i) * (-sum_e A_e grad phi_i . v_e), i.e.
  (1/A_i) int phi_i div(v) dA with zero normal flux on the boundary.
- ``element_mean`` (m x n): the mean of the three nodal values.
- :meth:`MeshOperators.fluctuation`: grad_e f minus the element mean of the projected
  nodal gradient: the part of the gradient the nodal projection cannot see (the P1-P1
  spurious "checkerboard" modes live here).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from riverice.hydro.mesh import TriangleMesh


class MeshOperators:
    """The sparse operators of one :class:`TriangleMesh` (see the module docstring).

    Parameters
    ----------
    mesh : TriangleMesh
        The mesh.
    """

    def __init__(self, mesh: TriangleMesh) -> None:
        self.mesh = mesh
        n, m = mesh.n_nodes, mesh.n_triangles
        rows = np.repeat(np.arange(m), 3)
        cols = mesh.triangles.ravel()
        gx = mesh.grad_phi[..., 0].ravel()
        gy = mesh.grad_phi[..., 1].ravel()
        self.grad_x = sp.csr_matrix((gx, (rows, cols)), shape=(m, n))
        self.grad_y = sp.csr_matrix((gy, (rows, cols)), shape=(m, n))
        inv_ai = 1.0 / mesh.nodal_area
        third = np.repeat(mesh.area / 3.0, 3)
        average = sp.csr_matrix((third * inv_ai[cols], (cols, rows)), shape=(n, m))
        self.average = average
        self.nodal_grad_x = (average @ self.grad_x).tocsr()
        self.nodal_grad_y = (average @ self.grad_y).tocsr()
        a_e = np.repeat(mesh.area, 3)
        self.weak_div_x = sp.csr_matrix((-a_e * gx * inv_ai[cols], (cols, rows)), shape=(n, m))
        self.weak_div_y = sp.csr_matrix((-a_e * gy * inv_ai[cols], (cols, rows)), shape=(n, m))
        self.element_mean = sp.csr_matrix((np.full(3 * m, 1.0 / 3.0), (rows, cols)), shape=(m, n))
        # |grad phi_a|^2 A_e, for the Gershgorin bound of a diffusion operator
        self._stiff_diag = sp.csr_matrix(
            ((gx**2 + gy**2) * a_e * inv_ai[cols], (cols, rows)), shape=(n, m)
        )
        # Stacked versions: one sparse product for several fields at once.
        self.grad = sp.vstack([self.grad_x, self.grad_y]).tocsr()
        self.nodal_grad = sp.vstack([self.nodal_grad_x, self.nodal_grad_y]).tocsr()
        self.weak_div = sp.hstack([self.weak_div_x, self.weak_div_y]).tocsr()

    def fluctuation(
        self, fields: np.ndarray, element_gradient: np.ndarray | None = None
    ) -> np.ndarray:
        """Fluctuating part of the element gradient of nodal ``fields`` (n,) or (n, k).

        ``grad_e f - mean_e(nodal_grad f)``, stacked x over y as (2m,) or (2m, k). Computed
        as two cheap products rather than one precomputed matrix (whose stencil is wide).
        ``element_gradient`` may pass ``grad @ fields`` if already computed.
        """
        n, m = self.mesh.n_nodes, self.mesh.n_triangles
        ge = self.grad @ fields if element_gradient is None else element_gradient
        ng = self.nodal_grad @ fields
        out = np.empty_like(ge)
        out[:m] = ge[:m] - self.element_mean @ ng[:n]
        out[m:] = ge[m:] - self.element_mean @ ng[n:]
        return out

    def diffusion_rate(self, diffusivity_e: np.ndarray) -> np.ndarray:
        """Gershgorin bound of the largest eigenvalue of -div(D grad) per node, 1/s.

        ``2 / A_i * sum_e D_e A_e |grad phi_i|^2`` for element diffusivities
        ``diffusivity_e`` (m,), m^2/s.
        """
        return 2.0 * (self._stiff_diag @ diffusivity_e)

    def diffuse(
        self, field: np.ndarray, diffusivity_e: np.ndarray, *, fluctuation: bool = False
    ) -> np.ndarray:
        """Lumped weak form of div(D grad f) at the nodes, for nodal ``field`` (n,) or (n, k).

        With ``fluctuation=True`` only the fluctuating part of the gradient
        (:attr:`fluctuation_x`, :attr:`fluctuation_y`) is diffused: the orthogonal-
        projection stabilisation, which vanishes for fields the nodal gradient
        represents exactly (in particular for a constant or linear field).
        """
        g = self.fluctuation(field) if fluctuation else self.grad @ field
        m = self.mesh.n_triangles
        d = diffusivity_e if field.ndim == 1 else diffusivity_e[:, None]
        g[:m] *= d
        g[m:] *= d
        return self.weak_div @ g
