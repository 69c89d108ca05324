"""The velocity Jacobian of the implicit step: internal force (eqs. 20-28, eq. 5) and damping.

:class:`~riverice.integrators.LeapfrogImplicit` linearises the SPH internal
acceleration about V^(n-1/2) with the law's viscosities (zeta, eta) frozen:
``A = d a_int / d [u; v]`` (2n x 2n, 1/s, unknowns ``[u_0 .. u_{n-1}, v_0 ..
v_{n-1}]`` of the real parcels), the chain

    velocity gradient (eqs. 25-28) -> stress Q = sigma N t (eq. 5) -> divergence (eqs. 20-21)

with ghosts included (velocity ``v* = R v``, stress ``S* = R S R`` of their
real parcel; fixed particles have velocity zero and, when they carry the
state of a parcel, its stress, ``S* = S``: a stress map separate from the
velocity map, :meth:`~riverice.integrators.base.StepProblem.ghost_stress_map`),
plus the Jacobian ``Z`` of the zig-zag damping
(:func:`riverice.forces.zigzag_damping`).

Two constructions of the same matrix (tested equal to round-off):

- the readable reference: each operator of the chain as a ``scipy.sparse``
  matrix (:func:`gradient_operators`, :func:`divergence_operators`,
  :func:`extension_operators`, :func:`stress_extension`,
  :func:`damping_operator`) and their products (:func:`internal_jacobian`);
- the compiled assembly (:mod:`riverice.sph._compiled_jacobian`): one pass over
  the pair list builds the CSR arrays directly. On the quick Fig. 3 case (192
  parcels) it takes 2-4 ms CPU against 15-19 ms for the reference, which
  spends most of its time in the overhead of about a hundred sparse
  constructors per step.

:func:`velocity_jacobian` picks the construction by the pair geometry's
backend, like every SPH operator (``"numba"``: compiled, ``"numpy"``: reference).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from riverice.integrators.base import StepProblem


def _pair_matrix(rows_i, cols_i, vals_i, rows_j, cols_j, vals_j, n, nt) -> sp.csr_matrix:
    rows = np.concatenate([rows_i, rows_j])
    cols = np.concatenate([cols_i, cols_j])
    vals = np.concatenate([vals_i, vals_j])
    keep = rows < n
    return sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(n, nt))


def gradient_operators(problem: StepProblem) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Sparse (n, n_total) operators of eqs. 25-28.

    ``du/dx = Gx @ u_all``, ``du/dy = Gy @ u_all``.
    """
    g = problem.geometry
    m = problem.mass_all
    rho = problem.density_all
    n, nt = g.n_real, g.n_total
    i, j = g.i, g.j
    ci = m[j] / rho[i]
    cj = m[i] / rho[j]
    ops = []
    for grad in (g.gx, g.gy):
        ops.append(_pair_matrix(
            np.concatenate([i, i]), np.concatenate([j, i]),
            np.concatenate([ci * grad, -ci * grad]),
            np.concatenate([j, j]), np.concatenate([j, i]),
            np.concatenate([cj * grad, -cj * grad]), n, nt))
    return ops[0], ops[1]


def divergence_operators(problem: StepProblem) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Sparse (n, n_total) operators of eqs. 20-21 acting on ``Q = sigma N t``.

    ``(R_x/M)_k = (Dx @ Qxx_all + Dy @ Qxy_all)_k``,
    ``(R_y/M)_k = (Dx @ Qxy_all + Dy @ Qyy_all)_k``.
    """
    g = problem.geometry
    m = problem.mass_all
    rho = problem.density_all
    n, nt = g.n_real, g.n_total
    i, j = g.i, g.j
    ops = []
    for grad in (g.gx, g.gy):
        ops.append(_pair_matrix(
            np.concatenate([i, i]), np.concatenate([i, j]),
            np.concatenate([m[j] / rho[i] ** 2 * grad, m[j] / rho[j] ** 2 * grad]),
            np.concatenate([j, j]), np.concatenate([j, i]),
            np.concatenate([-m[i] / rho[j] ** 2 * grad, -m[i] / rho[i] ** 2 * grad]), n, nt))
    return ops[0], ops[1]


def damping_operator(problem: StepProblem) -> sp.csr_matrix:
    """Sparse (n, n_total) operator of the zig-zag damping.

    See :func:`riverice.forces.zigzag_damping`.
    """
    g = problem.geometry
    m = problem.mass_all
    rho = problem.density_all
    n, nt = g.n_real, g.n_total
    i, j = g.i, g.j
    ci = problem.damping_rate * m[j] * g.w / rho[i]
    cj = problem.damping_rate * m[i] * g.w / rho[j]
    return _pair_matrix(np.concatenate([i, i]), np.concatenate([j, i]), np.concatenate([ci, -ci]),
                        np.concatenate([j, j]), np.concatenate([i, j]), np.concatenate([cj, -cj]),
                        n, nt)


def extension_operators(problem: StepProblem) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Sparse (n_total, 2n) maps from real velocities [u; v] to u_all, v_all (ghosts v* = R v)."""
    n = problem.geometry.n_real
    nt = problem.geometry.n_total
    src = problem.ghost_source
    ng = src.size
    refl = problem.ghost_reflection.reshape(ng, 2, 2)
    gi = n + np.arange(ng)
    eye = np.arange(n)
    eu = sp.csr_matrix((np.concatenate([np.ones(n), refl[:, 0, 0], refl[:, 0, 1]]),
                        (np.concatenate([eye, gi, gi]), np.concatenate([eye, src, n + src]))),
                       shape=(nt, 2 * n))
    ev = sp.csr_matrix((np.concatenate([np.ones(n), refl[:, 1, 0], refl[:, 1, 1]]),
                        (np.concatenate([eye, gi, gi]), np.concatenate([n + eye, src, n + src]))),
                       shape=(nt, 2 * n))
    return eu, ev


def stress_extension(problem: StepProblem) -> list[list[sp.csr_matrix]]:
    """Maps (n_total, n) from real Q components to all: ghosts S* = R S R.

    The ghosts' stress map (:meth:`StepProblem.ghost_stress_map`): for images
    their velocity map, for fixed particles that carry their parcel's stress
    ``R = I`` (else 0). Returns ``T[a][b]``: contribution of real component b
    to all component a, components ordered (xx, yy, xy).
    """
    n = problem.geometry.n_real
    nt = problem.geometry.n_total
    src, refl = problem.ghost_stress_map()
    ng = src.size
    r = refl.reshape(ng, 2, 2)
    a, b, c = r[:, 0, 0], r[:, 0, 1], r[:, 1, 1]
    coef = {  # S* = R S R with R = [[a, b], [b, c]]
        ("xx", "xx"): a * a, ("xx", "yy"): b * b, ("xx", "xy"): 2 * a * b,
        ("yy", "xx"): b * b, ("yy", "yy"): c * c, ("yy", "xy"): 2 * b * c,
        ("xy", "xx"): a * b, ("xy", "yy"): b * c, ("xy", "xy"): a * c + b * b,
    }
    comps = ("xx", "yy", "xy")
    eye = np.arange(n)
    gi = n + np.arange(ng)
    out = []
    for ca in comps:
        row = []
        for cb in comps:
            diag = np.ones(n) if ca == cb else np.zeros(n)
            row.append(sp.csr_matrix((np.concatenate([diag, coef[(ca, cb)]]),
                                      (np.concatenate([eye, gi]), np.concatenate([eye, src]))),
                                     shape=(nt, n)))
        out.append(row)
    return out


def internal_jacobian(problem: StepProblem, zeta: np.ndarray, eta: np.ndarray) -> sp.csr_matrix:
    """Jacobian A (2n, 2n) of the internal acceleration (eqs. 20-28, eq. 5) w.r.t. [u; v]."""
    n = problem.geometry.n_real
    nt_ = problem.concentration_all[:n] * problem.thickness_all[:n]
    gx, gy = gradient_operators(problem)
    dx, dy = divergence_operators(problem)
    eu, ev = extension_operators(problem)
    dudx, dudy = gx @ eu, gy @ eu
    dvdx, dvdy = gx @ ev, gy @ ev
    d = sp.diags
    qxx = d(nt_ * (zeta + eta)) @ dudx + d(nt_ * (zeta - eta)) @ dvdy
    qyy = d(nt_ * (zeta - eta)) @ dudx + d(nt_ * (zeta + eta)) @ dvdy
    qxy = d(nt_ * eta) @ (dudy + dvdx)
    t = stress_extension(problem)
    q_all = [t[a][0] @ qxx + t[a][1] @ qyy + t[a][2] @ qxy for a in range(3)]
    ax = dx @ q_all[0] + dy @ q_all[2]
    ay = dx @ q_all[2] + dy @ q_all[1]
    return sp.vstack([ax, ay]).tocsr()



@dataclass(frozen=True)
class VelocityJacobian:
    """The linearised velocity operator ``A + Z`` of one step (module docstring).

    Attributes
    ----------
    matrix : scipy.sparse.csr_matrix, shape (2n, 2n)
        ``d a / d [u; v]`` of the internal acceleration plus the zig-zag damping, 1/s.
    diagonal : ndarray of int, shape (n, 4), or None
        Positions in ``matrix.data`` of the entries (k, k), (k, n + k),
        (n + k, k) and (n + k, n + k), all stored (compiled assembly); None for
        the reference construction.
    skipped : ndarray of bool, shape (n,), or None
        Parcels whose rows and columns were left out (held parcels, which the
        implicit step drops; compiled assembly only). None: the full matrix.
    """

    matrix: sp.csr_matrix
    diagonal: np.ndarray | None = None
    skipped: np.ndarray | None = None


def reference_jacobian(problem: StepProblem, zeta: np.ndarray, eta: np.ndarray
                       ) -> VelocityJacobian:
    """``A + Z`` by sparse products: :func:`internal_jacobian` plus :func:`damping_operator`.

    Parameters
    ----------
    problem : StepProblem
        The step (pairs, masses, densities, N, t, ghosts, damping rate).
    zeta, eta : ndarray, shape (n,)
        Bulk and shear viscosities of eq. 5 frozen over the step, Pa s.

    Returns
    -------
    VelocityJacobian
        With ``diagonal = None``.
    """
    a_mat = internal_jacobian(problem, zeta, eta)
    if problem.damping_rate > 0:
        z = damping_operator(problem)
        eu, ev = extension_operators(problem)
        a_mat = a_mat + sp.vstack([z @ eu, z @ ev]).tocsr()
    return VelocityJacobian(a_mat.tocsr())


class JacobianWorkspace:
    """Scratch buffers of :func:`compiled_jacobian`, kept from one step to the next.

    The compiled assembly gathers the rows' 2 x 2 blocks in a buffer (tens of
    MB on a compacted 3600-parcel jam) before writing the CSR arrays; fresh
    memory costs a page fault per page at its first touch, so an integrator
    keeps one workspace (it grows when a step needs more). The matrix returned
    does not use it.
    """

    def __init__(self) -> None:
        self.columns = np.zeros(0, dtype=np.int64)
        self.values = np.zeros((0, 4))


def rest_shear_coefficients(problem: StepProblem, eta_c: np.ndarray, cos: np.ndarray,
                            sin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The frame shear of a law's rest state as the compiled kernels take it.

    The rest state is that of the critical stoppage (eq. 50, stoppage
    ``"pariset-hausser"``); its stress enters the internal resistance of
    eqs. 20-21, whose velocity derivative the Jacobian is, like every other stress.

    The stress ``eta_c g (d n^T + n d^T)`` of
    :meth:`~riverice.laws.ViscousPlasticLaw.rest_shear` (d = (cos, sin), n
    normal to d), with
    ``g = 2 eps_dn = -2cs du/dx + (c^2 - s^2)(du/dy + dv/dx) + 2cs dv/dy``,
    times ``N t``: ``(Q_xx, Q_yy, Q_xy) = a g`` and ``g = b . (du/dx, du/dy,
    dv/dx, dv/dy)``. The same term as :func:`riverice.integrators.implicit.
    rest_shear_jacobian` builds by sparse products.

    Parameters
    ----------
    problem : StepProblem
        The step (N and t of the parcels).
    eta_c : ndarray, shape (n,)
        Shear viscosity of the rest state, Pa s (zero: none).
    cos, sin : ndarray, shape (n,)
        The frame direction d.

    Returns
    -------
    a : ndarray, shape (n, 3)
        ``N t eta_c (-2cs, 2cs, c^2 - s^2)``, Pa s m.
    b : ndarray, shape (n, 4)
        ``(-2cs, c^2 - s^2, c^2 - s^2, 2cs)``, dimensionless.
    """
    n = problem.geometry.n_real
    c, s = np.asarray(cos, dtype=np.float64), np.asarray(sin, dtype=np.float64)
    w = (problem.concentration_all[:n] * problem.thickness_all[:n]
         * np.asarray(eta_c, dtype=np.float64))
    cs2, cc_ss = 2.0 * c * s, c * c - s * s
    a = np.column_stack([-w * cs2, w * cs2, w * cc_ss])
    b = np.column_stack([-cs2, cc_ss, cc_ss, cs2])
    return a, b


def compiled_jacobian(problem: StepProblem, zeta: np.ndarray, eta: np.ndarray,
                      skip: np.ndarray | None = None,
                      workspace: JacobianWorkspace | None = None,
                      rest: tuple[np.ndarray, np.ndarray] | None = None) -> VelocityJacobian:
    """``A + Z`` assembled from the pair list by the compiled kernels (one pass per stage).

    Parameters
    ----------
    problem : StepProblem
        The step (pairs, masses, densities, N, t, ghosts, damping rate).
    zeta, eta : ndarray, shape (n,)
        Bulk and shear viscosities of eq. 5 frozen over the step, Pa s.
    skip : ndarray of bool, shape (n,), optional
        Parcels to leave out, as rows and as columns (the held parcels of the
        implicit step); default none.
    workspace : JacobianWorkspace, optional
        Scratch buffers to reuse (default: fresh ones).
    rest : tuple of ndarray, optional
        :func:`rest_shear_coefficients`: the frame shear of a rest state,
        included in the stress (default none).

    Returns
    -------
    VelocityJacobian
        With the positions of the diagonal 2 x 2 blocks.
    """
    from riverice.sph import _compiled_jacobian as kernel

    n = problem.geometry.n_real
    skip_mask = np.zeros(n, dtype=np.bool_) if skip is None else np.asarray(skip, dtype=np.bool_)
    if skip_mask.shape != (n,):
        raise ValueError(f"skip must have shape ({n},), got {skip_mask.shape}")
    work = workspace if workspace is not None else JacobianWorkspace()
    indptr, indices, data, diagonal, work.columns, work.values = kernel.jacobian_csr(
        *_kernel_arguments(problem, zeta, eta, rest), skip_mask, work.columns, work.values)
    matrix = csr_from_arrays(data, indices, indptr, 2 * n)
    return VelocityJacobian(matrix, diagonal, skip_mask if skip_mask.any() else None)


def csr_from_arrays(data: np.ndarray, indices: np.ndarray, indptr: np.ndarray,
                    size: int) -> sp.csr_matrix:
    """A square CSR matrix of sorted rows from compiled arrays (32-bit indices when they fit).

    Parameters
    ----------
    data, indices, indptr : ndarray
        The CSR arrays (column indices sorted within each row).
    size : int
        Number of rows and columns.

    Returns
    -------
    scipy.sparse.csr_matrix
    """
    if indptr[-1] < np.iinfo(np.int32).max and size < np.iinfo(np.int32).max:
        indices = indices.astype(np.int32, copy=False)
        indptr = indptr.astype(np.int32, copy=False)
    matrix = sp.csr_matrix((data, indices, indptr), shape=(size, size))
    matrix.has_sorted_indices = True
    return matrix


def compiled_jacobian_times(problem: StepProblem, zeta: np.ndarray, eta: np.ndarray,
                            velocity: np.ndarray,
                            rest: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """``(A + Z) [u; v]`` without forming the matrix (compiled, O(pairs)), m/s^2.

    Parameters
    ----------
    problem : StepProblem
        The step.
    zeta, eta : ndarray, shape (n,)
        Bulk and shear viscosities of eq. 5, Pa s.
    velocity : ndarray, shape (n, 2)
        (u, v) of the real parcels, m/s.
    rest : tuple of ndarray, optional
        :func:`rest_shear_coefficients` (default none).

    Returns
    -------
    ndarray, shape (2n,)
        ``[a_x; a_y]`` of the real parcels.
    """
    from riverice.sph import _compiled_jacobian as kernel

    vel = np.asarray(velocity, dtype=np.float64)
    ax, ay = kernel.jacobian_times(*_kernel_arguments(problem, zeta, eta, rest),
                                   np.ascontiguousarray(vel[:, 0]),
                                   np.ascontiguousarray(vel[:, 1]))
    return np.concatenate([ax, ay])


def _kernel_arguments(problem: StepProblem, zeta: np.ndarray, eta: np.ndarray,
                      rest: tuple[np.ndarray, np.ndarray] | None = None) -> tuple:
    g = problem.geometry
    n = g.n_real
    nt_ = problem.concentration_all[:n] * problem.thickness_all[:n]
    zeta = np.asarray(zeta, dtype=np.float64)
    eta = np.asarray(eta, dtype=np.float64)
    refl = np.ascontiguousarray(problem.ghost_reflection, dtype=np.float64).reshape(-1, 2, 2)
    src = np.ascontiguousarray(problem.ghost_source, dtype=np.int64)
    s_src, s_refl = problem.ghost_stress_map()
    s_refl = np.ascontiguousarray(s_refl, dtype=np.float64).reshape(-1, 2, 2)
    s_src = np.ascontiguousarray(s_src, dtype=np.int64)
    if rest is None:  # no rows: the kernels add no rest-state shear
        rest_a, rest_b = np.zeros((0, 3)), np.zeros((0, 4))
    else:
        rest_a, rest_b = (np.ascontiguousarray(a, dtype=np.float64) for a in rest)
        if rest_a.shape != (n, 3) or rest_b.shape != (n, 4):
            raise ValueError(f"rest coefficients must have shapes ({n}, 3) and ({n}, 4), got "
                             f"{rest_a.shape} and {rest_b.shape}")
    return (np.asarray(g.i, dtype=np.int64), np.asarray(g.j, dtype=np.int64), g.gx, g.gy, g.w,
            np.asarray(problem.mass_all, dtype=np.float64),
            np.asarray(problem.density_all, dtype=np.float64), n, src, refl, s_src, s_refl,
            nt_ * (zeta + eta), nt_ * (zeta - eta), nt_ * eta, rest_a, rest_b,
            float(problem.damping_rate))


def velocity_jacobian(problem: StepProblem, zeta: np.ndarray, eta: np.ndarray
                      ) -> VelocityJacobian:
    """``A + Z`` of the step, by the construction of the geometry's backend (module docstring).

    Parameters
    ----------
    problem : StepProblem
        The step; ``problem.geometry.backend`` chooses: ``"numba"`` the
        compiled assembly, ``"numpy"`` the sparse-product reference.
    zeta, eta : ndarray, shape (n,)
        Bulk and shear viscosities of eq. 5 frozen over the step, Pa s.

    Returns
    -------
    VelocityJacobian
        The operator, 1/s.
    """
    if getattr(problem.geometry, "backend", "numpy") == "numba":
        return compiled_jacobian(problem, zeta, eta)
    return reference_jacobian(problem, zeta, eta)
