"""Leapfrog with a linearly implicit velocity step (a faster stress integration, pitfall 5).

The explicit scheme must resolve the viscous time scale ``l^2 M Delta_min / P``
(milliseconds for Delta_min = 1e-4 1/s): about a million steps for the Fig. 3
jam. Here the viscous stress, the zig-zag damping and the water drag are taken
at the new velocity V^(n+1/2), linearised about V^(n-1/2):

    (V^(n+1/2) - V^(n-1/2)) / dt = a^n + (A + Z + J) (V^(n+1/2) - V^(n-1/2))

where ``a^n`` is the full acceleration at t^n (internal resistance of eqs.
20-21 from the law's stress, drag of eqs. 31-32, wind, gravity, boundary
forces, damping), ``A`` the Jacobian of the SPH internal force with respect to
the velocities with the law's viscosities (zeta, eta) frozen over the step
(eqs. 25-28 into eq. 5 into eqs. 20-21, ghosts included), ``Z`` that of the
zig-zag damping and ``J`` that of the drag (Newton). For a linear-viscous law
the stress part is exact backward Euler; for the viscous-plastic law it is one
Picard iteration per step. Parcels in the critical state (eq. 50) have a
rate-independent stress and zero viscosity; stopped parcels are held at
V = 0. The sparse system (2n unknowns) is solved directly (SuperLU).

Only the time step changes: the steady state solves the same equations, so
the jam at rest is the same as with the explicit scheme (tested, and measured
on the Fig. 3 case). The step is eq. 36 with the acceleration ``a`` taken
without its viscous part (the viscous part is implicit and imposes no limit).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from riverice.forces import apply_bed_friction
from riverice.integrators.base import INTEGRATORS, Integrator, StepProblem, courant_time_step
from riverice.integrators.viscosity import law_viscosities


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

    Returns ``T[a][b]``: contribution of real component b to all component a,
    components ordered (xx, yy, xy).
    """
    n = problem.geometry.n_real
    nt = problem.geometry.n_total
    src = problem.ghost_source
    ng = src.size
    r = problem.ghost_reflection.reshape(ng, 2, 2)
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


@INTEGRATORS.register("leapfrog-implicit")
class LeapfrogImplicit(Integrator):
    """Leapfrog (eq. 35) with a linearly implicit viscous + drag velocity step.

    See the module docstring.

    Parameters
    ----------
    courant, max_time_step, max_growth : float
        See :class:`~riverice.integrators.base.Integrator`.
    stabilise_critical : bool
        Use the capped viscosities of eq. 6 in the Jacobian also for parcels in
        the critical state of eq. 50 (whose true stress does not depend on the
        strain rate). The stress of those parcels stays eq. 50's; the extra
        term is ``L (eps^(n+1) - eps^n)``, which vanishes at rest, so the static
        jam is unchanged. Default False: tried on the quick Fig. 3
        configuration at Courant 1.0 it did not remove the oscillation of the
        parcels near the boom (95th-percentile speed still 6.5 cm/s at 5500 s);
        the Courant number 0.3 did (see verification/fig3_static_jam.py).
    """

    def __init__(self, courant: float = 1.0, max_time_step: float = 60.0,
                 max_growth: float = 1.5, stabilise_critical: bool = False) -> None:
        super().__init__(courant, max_time_step, max_growth)
        self.stabilise_critical = bool(stabilise_critical)

    def _linear_parts(self, problem: StepProblem):
        p = problem.parcels
        n = p.n
        zeta, eta = law_viscosities(problem.law, problem.rates, problem.pressure, p,
                                    include_critical=self.stabilise_critical)
        a_mat = internal_jacobian(problem, zeta, eta)
        if problem.damping_rate > 0:
            z = damping_operator(problem)
            eu, ev = extension_operators(problem)
            a_mat = a_mat + sp.vstack([z @ eu, z @ ev]).tocsr()
        u0 = np.concatenate([p.velocity[:, 0], p.velocity[:, 1]])
        return a_mat, u0, n

    def time_step(self, problem: StepProblem) -> float:
        """Eq. 36 with the rate-independent part of the acceleration, s."""
        p = problem.parcels
        a_mat, u0, n = self._linear_parts(problem)
        problem._implicit_cache = (a_mat, u0)  # reused by new_velocity in the same step
        lin = a_mat @ u0
        a = (problem.frozen_acceleration() - np.column_stack([lin[:n], lin[n:]])
             + problem.drag_acceleration(p.velocity))
        speed = np.hypot(p.velocity[:, 0], p.velocity[:, 1])
        dt = courant_time_step(p.smoothing_length, speed, a, problem.sound_speed, self.courant)
        return self.limit(dt, problem)

    def new_velocity(self, problem: StepProblem, dt: float) -> np.ndarray:
        """Solve the linearised implicit step for V^(n+1/2), then bed friction (eqs. 38-39)."""
        p = problem.parcels
        cache = getattr(problem, "_implicit_cache", None)
        if cache is None:
            a_mat, u0, n = self._linear_parts(problem)
        else:
            a_mat, u0 = cache
            n = p.n
        v0 = p.velocity
        rel = problem.water_velocity - v0
        mag = np.hypot(rel[:, 0], rel[:, 1])
        k = problem.drag_factor
        safe = np.where(mag > 0, mag, 1.0)
        jxx = -k * (mag + np.where(mag > 0, rel[:, 0] ** 2 / safe, 0.0))
        jyy = -k * (mag + np.where(mag > 0, rel[:, 1] ** 2 / safe, 0.0))
        jxy = -k * np.where(mag > 0, rel[:, 0] * rel[:, 1] / safe, 0.0)
        jac = sp.bmat([[sp.diags(jxx), sp.diags(jxy)], [sp.diags(jxy), sp.diags(jyy)]])
        full = (a_mat + jac).tocsr()
        a0 = problem.frozen_acceleration() + problem.drag_acceleration(v0)
        rhs = u0 / dt + np.concatenate([a0[:, 0], a0[:, 1]]) - full @ u0
        system = (sp.identity(2 * n, format="csr") / dt - full).tocsr()
        free = np.ones(2 * n, dtype=bool)
        if problem.held.size and problem.held.any():
            free[np.concatenate([problem.held, problem.held])] = False
        sol = np.zeros(2 * n)
        if free.any():
            idx = np.flatnonzero(free)
            sub = system[idx][:, idx].tocsc()
            sol[idx] = spla.spsolve(sub, rhs[idx])
        v1 = np.column_stack([sol[:n], sol[n:]])
        if np.any(problem.bed_friction > 0):
            g = problem.bed_friction > 0
            eff = (v1[g] - v0[g]) / dt
            v1[g] = apply_bed_friction(v0[g], eff, problem.bed_friction[g], dt)
        return v1
