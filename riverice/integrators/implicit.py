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

The linearisation is built once per step (shared by :meth:`LeapfrogImplicit.time_step`
and :meth:`LeapfrogImplicit.new_velocity`). By default ``A + Z`` is assembled in
CSR form straight from the pair list by compiled kernels, without the rows and
columns of the held parcels, and the system ``I/dt - A - Z - J`` on the free
unknowns likewise; ``assembly="reference"`` builds both by ``scipy.sparse``
products instead (:mod:`riverice.integrators.jacobian`; same numbers to
round-off, tested).

The steady state solves the same equations as the explicit scheme, so a state
at rest is a rest state of both; the transient differs by the step's
first-order error. What is measured: a viscous compaction agrees with the
explicit scheme (tests/test_simulation.py), and on the drifting Fig. 3 ice the
two differ by an amount that shrinks in proportion to the time step (observed
order ~1, verification/fig3_integrators.py). That both schemes reach the same
jam at rest from the same start is argued, not measured. The step is eq. 36
with the acceleration ``a`` taken without its viscous part (the viscous part
is implicit and imposes no limit).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from riverice.forces import apply_bed_friction
from riverice.integrators.base import INTEGRATORS, Integrator, StepProblem, courant_time_step
from riverice.integrators.jacobian import (  # noqa: F401  (internal_jacobian: former home)
    VelocityJacobian,
    compiled_jacobian,
    compiled_jacobian_times,
    csr_from_arrays,
    internal_jacobian,
    reference_jacobian,
)
from riverice.integrators.viscosity import law_viscosities

ASSEMBLIES = ("auto", "compiled", "reference")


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
        jam is unchanged. Default False. (A trial on the quick Fig. 3
        configuration at Courant 1.0 found no effect on the oscillation of the
        parcels near the boom, but until the law's own ``viscosities`` was
        asked without the parcels, this option did not reach the law: every
        law defines ``viscosities`` and zeroed its critical parcels anyway. The
        option is therefore untried; the Courant number 0.3 removed the
        oscillation, see verification/fig3_static_jam.py.)
    assembly : {"auto", "compiled", "reference"}
        How the Jacobian and the linear system are built
        (:mod:`riverice.integrators.jacobian`): ``"compiled"`` straight from
        the pair list, ``"reference"`` by ``scipy.sparse`` products (the
        readable path, slower); ``"auto"`` (default) follows the pair
        geometry's backend (``"numba"``: compiled). Both give the same numbers
        to round-off (tested).
    """

    def __init__(self, courant: float = 1.0, max_time_step: float = 60.0,
                 max_growth: float = 1.5, stabilise_critical: bool = False,
                 assembly: str = "auto") -> None:
        from riverice.validation import check_choice

        super().__init__(courant, max_time_step, max_growth)
        self.stabilise_critical = bool(stabilise_critical)
        self.assembly = check_choice("assembly", assembly, ASSEMBLIES)

    def linear_parts(self, problem: StepProblem) -> LinearParts:
        """The linearisation of the step, built once and kept on ``problem``.

        :meth:`time_step` and :meth:`new_velocity` of the same step share it:
        the second call returns the object the first one stored on ``problem``.

        Parameters
        ----------
        problem : StepProblem
            The step.

        Returns
        -------
        LinearParts
            ``A + Z``, ``u0 = [u; v]`` at V^(n-1/2) and ``(A + Z) u0``.
        """
        cached = getattr(problem, "_implicit_parts", None)
        if cached is not None and cached.owner is self:
            return cached
        p = problem.parcels
        # the law's linearisation about the stress it returned at t^n, which the
        # simulation advanced over the previous step (its dt hint); None at the first step
        dt_law = problem.dt_previous if np.isfinite(problem.dt_previous) else None
        zeta, eta = law_viscosities(problem.law, problem.rates, problem.pressure, p,
                                    include_critical=self.stabilise_critical, dt=dt_law)
        compiled = (self.assembly == "compiled" or self.assembly == "auto"
                    and getattr(problem.geometry, "backend", "numpy") == "numba")
        u0 = np.concatenate([p.velocity[:, 0], p.velocity[:, 1]])
        if compiled:
            # held parcels' rows and columns are dropped from the system: not assembled;
            # (A + Z) u0 over all rows without the matrix (same numbers to round-off)
            held = problem.held if problem.held.size and problem.held.any() else None
            jac = compiled_jacobian(problem, zeta, eta, skip=held)
            a_u0 = compiled_jacobian_times(problem, zeta, eta, p.velocity)
        else:
            jac = reference_jacobian(problem, zeta, eta)
            a_u0 = jac.matrix @ u0
        parts = LinearParts(jac, u0, a_u0, self)
        problem._implicit_parts = parts
        return parts

    def time_step(self, problem: StepProblem) -> float:
        """Eq. 36 with the rate-independent part of the acceleration, s."""
        p = problem.parcels
        n = p.n
        lin = self.linear_parts(problem).a_u0
        a = (problem.frozen_acceleration() - np.column_stack([lin[:n], lin[n:]])
             + problem.drag_acceleration(p.velocity))
        speed = np.hypot(p.velocity[:, 0], p.velocity[:, 1])
        dt = courant_time_step(p.smoothing_length, speed, a, problem.sound_speed, self.courant)
        return self.limit(dt, problem)

    def new_velocity(self, problem: StepProblem, dt: float) -> np.ndarray:
        """Solve the linearised implicit step for V^(n+1/2), then bed friction (eqs. 38-39)."""
        p = problem.parcels
        n = p.n
        parts = self.linear_parts(problem)
        v0 = p.velocity
        jxx, jxy, jyy = drag_jacobian(problem)
        a0 = problem.frozen_acceleration() + problem.drag_acceleration(v0)
        free = np.ones(2 * n, dtype=bool)
        if problem.held.size and problem.held.any():
            free[np.concatenate([problem.held, problem.held])] = False
        idx = np.flatnonzero(free)
        if parts.jacobian.diagonal is not None:
            system, rhs = _system_compiled(parts, n, dt, jxx, jxy, jyy, a0, free)
        else:
            system, rhs = _system_reference(parts, n, dt, jxx, jxy, jyy, a0, idx)
        sol = np.zeros(2 * n)
        if idx.size:
            sol[idx] = spla.spsolve(system, rhs[idx])
        v1 = np.column_stack([sol[:n], sol[n:]])
        if np.any(problem.bed_friction > 0):
            g = problem.bed_friction > 0
            eff = (v1[g] - v0[g]) / dt
            v1[g] = apply_bed_friction(v0[g], eff, problem.bed_friction[g], dt)
        return v1


@dataclass(frozen=True)
class LinearParts:
    """What :class:`LeapfrogImplicit` builds once per step.

    Attributes
    ----------
    jacobian : VelocityJacobian
        ``A + Z`` (1/s); with the compiled assembly without the rows and
        columns of the held parcels.
    u0 : ndarray, shape (2n,)
        ``[u; v]`` at V^(n-1/2), m/s.
    a_u0 : ndarray, shape (2n,)
        ``(A + Z) u0``, m/s^2.
    owner : LeapfrogImplicit
        The integrator that built it (another integrator instance rebuilds).
    """

    jacobian: VelocityJacobian
    u0: np.ndarray
    a_u0: np.ndarray
    owner: object


def drag_jacobian(problem: StepProblem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Jacobian of the water-drag acceleration (eqs. 31-32) at V^(n-1/2), per parcel, 1/s.

    ``d/dV [k |V_w - V| (V_w - V)] = -k (|w| I + w w^T / |w|)`` with
    ``w = V_w - V`` (zero where ``w = 0``).

    Parameters
    ----------
    problem : StepProblem
        Current, drag factor and the parcels' velocities.

    Returns
    -------
    jxx, jxy, jyy : ndarray, shape (n,)
        The symmetric 2 x 2 block of each parcel.
    """
    rel = problem.water_velocity - problem.parcels.velocity
    mag = np.hypot(rel[:, 0], rel[:, 1])
    k = problem.drag_factor
    safe = np.where(mag > 0, mag, 1.0)
    jxx = -k * (mag + np.where(mag > 0, rel[:, 0] ** 2 / safe, 0.0))
    jyy = -k * (mag + np.where(mag > 0, rel[:, 1] ** 2 / safe, 0.0))
    jxy = -k * np.where(mag > 0, rel[:, 0] * rel[:, 1] / safe, 0.0)
    return jxx, jxy, jyy


def _system_reference(parts, n, dt, jxx, jxy, jyy, a0, idx):
    """``(I/dt - A - Z - J)`` on the free unknowns and the right-hand side, by sparse algebra."""
    jac = sp.bmat([[sp.diags(jxx), sp.diags(jxy)], [sp.diags(jxy), sp.diags(jyy)]])
    full = (parts.jacobian.matrix + jac).tocsr()
    rhs = parts.u0 / dt + np.concatenate([a0[:, 0], a0[:, 1]]) - full @ parts.u0
    system = (sp.identity(2 * n, format="csr") / dt - full).tocsr()
    return system[idx][:, idx].tocsc(), rhs


def _system_compiled(parts, n, dt, jxx, jxy, jyy, a0, free):
    """The same system, assembled in place from the CSR arrays of ``A + Z`` (compiled)."""
    from riverice.sph._compiled_jacobian import implicit_system

    a = parts.jacobian.matrix
    ptr, ind, val = implicit_system(a.indptr, a.indices, a.data, parts.jacobian.diagonal, n,
                                    1.0 / dt, jxx, jxy, jyy, free)
    system = csr_from_arrays(val, ind, ptr, ptr.shape[0] - 1)
    u, v = parts.u0[:n], parts.u0[n:]
    j_u0 = np.concatenate([jxx * u + jxy * v, jxy * u + jyy * v])
    rhs = parts.u0 / dt + np.concatenate([a0[:, 0], a0[:, 1]]) - (parts.a_u0 + j_u0)
    return system, rhs
