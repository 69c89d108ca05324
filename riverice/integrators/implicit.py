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
V = 0. The sparse system (2n unknowns) is solved directly: by block-banded dense
LU with the parcels numbered along the channel
(:mod:`riverice.integrators.block_solve`, tiles of 1/``block_depth`` of the
coupling range; the default for 1000 unknowns and more), or by SuperLU
(``solver="superlu"``, the reference; the default for smaller systems). Both are
exact solves of the same system (same answer to round-off, tested). On a
compacted jam the system couples each parcel with every parcel within two kernel
windows (hundreds to a thousand entries per row) and SuperLU's factors are
nearly dense; the block solve does the same elimination with level-3 BLAS
(benchmarks/bench_implicit_solve.py; measured in benchmarks/README.md).
Iterative solves were measured and not kept: the system is not symmetric (the
zig-zag damping, the images held off the boom), and Krylov methods needed
160-520 iterations with a Jacobi preconditioner, 80-160 with
smoothed-aggregation or classical AMG (pyamg), 70-290 with block-Jacobi on
50-150 m cells (relative residual 1e-8), each iteration costing a 4-12 ms
product, where the block solve takes 0.13-2 s in all.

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
jam at rest from the same start is measured there only in part: an explicit
run on a 48-parcel jam stopped short of rest (1.1 mm/s at 1803 s, 9.2e5 steps)
was within 0.11 % (profile L2) and 0.18 % (length) of the implicit rest state
(fig3_integrators.MEASURED). The step is eq. 36
with the acceleration ``a`` taken without its viscous part (the viscous part
is implicit and imposes no limit).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from riverice.forces import apply_bed_friction
from riverice.integrators.base import INTEGRATORS, Integrator, StepProblem, courant_time_step
from riverice.integrators.jacobian import (  # noqa: F401  (internal_jacobian: former home)
    JacobianWorkspace,
    VelocityJacobian,
    compiled_jacobian,
    compiled_jacobian_times,
    csr_from_arrays,
    divergence_operators,
    extension_operators,
    gradient_operators,
    internal_jacobian,
    reference_jacobian,
    rest_shear_coefficients,
    stress_extension,
)
from riverice.integrators.viscosity import law_viscosities

ASSEMBLIES = ("auto", "compiled", "reference")
SOLVERS = ("auto", "block-tridiagonal", "superlu")
#: Smallest system (unknowns) that ``solver="auto"`` hands to the block solve: below it
#: the Python around the blocks costs more than SuperLU (measured: 192 unknowns,
#: 2.1 ms against 1.2-1.3 ms per solve; 1796 unknowns of a packed 900-parcel jam,
#: 0.13 s against 0.39 s).
AUTO_BLOCK_UNKNOWNS = 1000
#: Tiles per coupling range of the block solve
#: (:func:`~riverice.integrators.block_solve.band_partition`; 1: block tridiagonal). On the
#: 4x Fig. 3 jam at step 2200 (6940 unknowns) depth 4 took 0.79 s CPU to factor and solve
#: against 0.90 s for the block-tridiagonal LU (benchmarks/README.md).
DEFAULT_BLOCK_DEPTH = 4
#: Largest memory (bytes) of the dense blocks that ``solver="auto"`` accepts; a
#: system whose blocks would need more (a field wide against the kernel, with
#: no long axis) goes to SuperLU.
AUTO_BLOCK_MEMORY = 2e9
STICK_SLIP_SOLVES = ("auto", "schur", "bordered")
#: Largest memory (bytes) of the dense columns ``S^-1 [rhs, tangents, normals]`` of the
#: Schur-complement stick-slip solve; a step with more wall contacts than fit uses the
#: bordered systems.
SCHUR_MEMORY = 1e9


def _contact_keys(ids: np.ndarray, parcel: np.ndarray, tangent: np.ndarray) -> list[tuple]:
    """A contact's identity from step to step: parcel id and wall direction (to 0.01 rad)."""
    angle = np.round(np.arctan2(tangent[:, 1], tangent[:, 0]) % np.pi, 2)
    return list(zip(ids[parcel].tolist(), angle.tolist(), strict=True))


def _rest_shear_stress(nt_, dudx, dudy, dvdx, dvdy, eta_c, cos, sin) -> tuple:
    """Operators (n, 2n) of ``N t`` times the rest-state frame shear (xx, yy, xy parts)."""
    eta_c, c, s = (np.asarray(a, dtype=np.float64) for a in (eta_c, cos, sin))
    d = sp.diags
    g = d(-2 * c * s) @ dudx + d(c * c - s * s) @ (dudy + dvdx) + d(2 * c * s) @ dvdy
    w = nt_ * eta_c
    return d(w * (-2 * c * s)) @ g, d(w * (2 * c * s)) @ g, d(w * (c * c - s * s)) @ g


def rest_shear_jacobian(problem: StepProblem, eta_c: np.ndarray, cos: np.ndarray,
                        sin: np.ndarray) -> sp.csr_matrix:
    """Jacobian (2n, 2n) of the frame shear of a law's rest state w.r.t. [u; v].

    The stress ``eta_c g (d n^T + n d^T)`` with d = (cos, sin), n normal to d and
    ``g = 2 eps_dn = -2cs du/dx + (c^2 - s^2)(du/dy + dv/dx) + 2cs dv/dy``
    (:meth:`~riverice.laws.ViscousPlasticLaw.rest_shear`; eta_c in Pa s, zero
    for parcels without it), through eqs. 25-28 and 20-21 with ghosts, by
    sparse products (:mod:`riverice.integrators.jacobian`'s operators).
    """
    n = problem.geometry.n_real
    if not np.any(np.asarray(eta_c) > 0):
        return sp.csr_matrix((2 * n, 2 * n))
    nt_ = problem.concentration_all[:n] * problem.thickness_all[:n]
    gx, gy = gradient_operators(problem)
    dx, dy = divergence_operators(problem)
    eu, ev = extension_operators(problem)
    qxx, qyy, qxy = _rest_shear_stress(nt_, gx @ eu, gy @ eu, gx @ ev, gy @ ev, eta_c, cos, sin)
    t = stress_extension(problem)
    q_all = [t[a][0] @ qxx + t[a][1] @ qyy + t[a][2] @ qxy for a in range(3)]
    return sp.vstack([dx @ q_all[0] + dy @ q_all[2], dx @ q_all[2] + dy @ q_all[1]]).tocsr()


class Factor(Protocol):
    """A factored system matrix: ``solve(B)`` for B of shape (m,) or (m, k)."""

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """The solution of the factored system for the right-hand side(s) ``rhs``."""
        ...


def solve_stick_slip(system: sp.csc_matrix, rhs: np.ndarray, dof: np.ndarray, n: int,
                     mass: np.ndarray, parcel: np.ndarray, tangent: np.ndarray,
                     capacity: np.ndarray, max_iterations: int = 8,
                     initial_stick: np.ndarray | None = None,
                     hold_normal: np.ndarray | None = None,
                     factor: Factor | None = None,
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve ``system v = rhs + f`` with Coulomb stick-slip friction f at wall contacts.

    Eq. 40 (F_f = F_N tan(phi_B), F_c = 0) read as a static and dynamic
    Coulomb law with the rule of eqs. 38-39 (friction stops the motion it can
    stop and never reverses it): each contact r (parcel k, wall tangent t)
    either sticks, ``t . v_k = 0``, with the friction acceleration
    ``phi_r = -lambda_r`` its Lagrange multiplier, allowed while
    ``|phi_r| m_k <= capacity_r``; or slips, with ``phi_r`` of magnitude
    ``capacity_r / m_k`` against the tendency, allowed while it does not push
    the parcel along its own direction (``phi_r (t . v_k) <= 0``). Starting from
    every contact sticking, contacts that break a condition switch (an active
    set iteration, at most ``max_iterations`` solves; ``initial_stick``, the
    contacts' state at the previous step, shortens it).

    A contact marked in ``hold_normal`` belongs to a parcel stopped by the
    critical stoppage (eq. 50). The stoppage holds that parcel normal to the
    wall, ``n . v_k = 0`` (a row with its own multiplier, the hold's reaction,
    which is not friction), and the friction decides only whether it stays or
    slides along the wall. The row is there whether the contact sticks or
    slips, so the active set iterates on the tangential rows alone. Without it
    a stopped wall parcel's normal velocity is free while its stress is frozen
    at the critical state, and any lateral imbalance makes it creep across the
    wall with nothing to stop it (the paper-size Fig. 4 jam: 0.6-1.3 mm/s from
    6 h to 12 h with every parcel stopped). A parcel with two or more contacts
    (a corner) gets no normal row: the walls' tangents span the plane, and each
    wall's friction governs the motion along it. The rejected variants are in
    docs/theory.rst ("Bank friction at rest").

    Each iteration is a saddle-point system, ``[[S, C^T], [C, 0]] [v; lambda]
    = [b; 0]`` with C the rows of the constraints (the sticking contacts'
    tangents, the held normals). Without ``factor`` it is solved as it stands
    by SuperLU, a new factorisation per iteration (the reference). With
    ``factor`` (the step's system factored once, by
    :meth:`LeapfrogImplicit.factorize`) it is solved through the Schur
    complement: ``S^-1`` applied once to the right-hand side and to the
    tangent and normal columns of every contact, after which each iteration
    is a dense system of one row per constraint,
    ``(C S^-1 C^T) lambda = C S^-1 b``, and ``v = S^-1 (b - C^T lambda)``.
    The same equations, solved exactly both ways: the answers differ by
    round-off (tested).

    Parameters
    ----------
    system : sparse matrix, (m, m)
        The step's system ``I/dt - A - J`` restricted to the free unknowns, 1/s.
    rhs : ndarray, (m,)
        Its right-hand side, m/s^2.
    dof : ndarray of int, (m,)
        The global unknown of each row (``k`` for u_k, ``n + k`` for v_k).
    n : int
        Number of parcels.
    mass : ndarray, (n,)
        Parcel masses, kg.
    parcel, tangent, capacity : ndarray
        The contacts: parcel index (c,), unit wall tangent (c, 2), capacity (c,), N.
    max_iterations : int
        Largest number of active-set solves.
    initial_stick : ndarray of bool, (c,), optional
        First guess of which contacts stick (default: all).
    hold_normal : ndarray of bool, (c,), optional
        Contacts of parcels stopped by eq. 50, held normal to the wall
        (default: none).
    factor : object with ``solve(B)``, optional
        ``system`` factored (``B`` of shape (m,) or (m, k)); default None:
        the bordered systems by SuperLU.

    Returns
    -------
    (v, friction, stick) : tuple of ndarray
        The solution on the free unknowns (m/s), the friction force on each
        parcel, (n, 2), N, and which contacts stick, (c,) (held parcels' contacts:
        True).
    """
    where = np.full(2 * n, -1, dtype=np.intp)
    where[dof] = np.arange(dof.size)
    ru, rv = where[parcel], where[n + parcel]
    ok = (ru >= 0) & (rv >= 0)  # contacts of held parcels are not solved
    parcel, tangent, capacity, ru, rv = (a[ok] for a in (parcel, tangent, capacity, ru, rv))
    held_n = (np.zeros(parcel.size, dtype=bool) if hold_normal is None
              else np.asarray(hold_normal, dtype=bool)[ok])
    # only a parcel with one contact: at a corner the walls' tangents span the plane,
    # and a normal row would fix the motion along the other wall, which its friction
    # governs (and flip that contact's slip test on round-off)
    held_n &= np.bincount(parcel, minlength=n)[parcel] == 1
    nrm = np.flatnonzero(held_n)  # the same rows in every iteration, stick or slip
    limit = capacity / mass[parcel]  # m/s^2
    stick = np.ones(parcel.size, dtype=bool)
    if initial_stick is not None:
        stick = np.asarray(initial_stick, dtype=bool)[ok].copy()
    phi = np.zeros(parcel.size)
    if (~stick).any():  # a contact sliding at the last step: full friction against the drive
        drive = rhs[ru] * tangent[:, 0] + rhs[rv] * tangent[:, 1]
        phi[~stick] = -np.sign(drive[~stick]) * limit[~stick]
    m = dof.size
    if factor is not None:
        sol = _active_set_schur(factor, rhs, ru, rv, tangent, nrm, limit, stick, phi,
                                max_iterations)
        friction = np.zeros((n, 2))
        np.add.at(friction, parcel, (phi * mass[parcel])[:, None] * tangent)
        state = np.ones(ok.size, dtype=bool)
        state[ok] = stick
        return sol, friction, state
    sol = None
    for _ in range(max_iterations):
        slip = ~stick
        b = rhs.copy()
        np.add.at(b, ru[slip], phi[slip] * tangent[slip, 0])
        np.add.at(b, rv[slip], phi[slip] * tangent[slip, 1])
        rows = np.flatnonzero(stick)
        k = rows.size
        if k or nrm.size:
            # constraint directions: the tangents of the sticking contacts, then the
            # normals (t rotated by 90 degrees) of the stopped parcels' contacts
            cx = np.concatenate([tangent[rows, 0], -tangent[nrm, 1]])
            cy = np.concatenate([tangent[rows, 1], tangent[nrm, 0]])
            cu = np.concatenate([ru[rows], ru[nrm]])
            cv = np.concatenate([rv[rows], rv[nrm]])
            kk = cx.size
            c = sp.csr_matrix((np.concatenate([cx, cy]),
                               (np.concatenate([np.arange(kk), np.arange(kk)]),
                                np.concatenate([cu, cv]))), shape=(kk, m))
            big = sp.bmat([[system, c.T], [c, None]], format="csc")
            full = spla.spsolve(big, np.concatenate([b, np.zeros(kk)]))
            sol, lam = full[:m], full[m:m + k]
            phi[rows] = -lam
        else:
            sol = spla.spsolve(system, b)
        v_t = sol[ru] * tangent[:, 0] + sol[rv] * tangent[:, 1]
        if _update_active_set(stick, phi, limit, v_t):
            break
    friction = np.zeros((n, 2))
    np.add.at(friction, parcel, (phi * mass[parcel])[:, None] * tangent)
    state = np.ones(ok.size, dtype=bool)
    state[ok] = stick
    return sol, friction, state


def _update_active_set(stick: np.ndarray, phi: np.ndarray, limit: np.ndarray,
                       v_t: np.ndarray) -> bool:
    """One update of the stick-slip active set (eq. 40's Coulomb rule), in place.

    ``stick`` (bool), ``phi`` (friction accelerations, m/s^2), ``limit`` (their
    Coulomb bounds, m/s^2) and ``v_t`` (the solved tangential velocities, m/s)
    per contact. A sticking contact that needs more than its bound slides at the
    bound; a sliding one whose friction would push it along its slip sticks; a
    sliding one without a direction yet gets one against its slip (stuck if it
    has none). Returns True when nothing changes (the set is consistent).
    """
    too_much = stick & (np.abs(phi) > limit)
    reversing = ~stick & (phi * v_t > 0)
    unset = ~stick & (phi == 0) & (limit > 0)
    if not too_much.any() and not reversing.any() and not unset.any():
        return True
    phi[too_much] = np.sign(phi[too_much]) * limit[too_much]
    stick[too_much] = False
    stick[reversing] = True
    phi[unset] = -np.sign(v_t[unset]) * limit[unset]
    stick[unset & (v_t == 0)] = True
    return False


def _active_set_schur(factor: Factor, rhs: np.ndarray, ru: np.ndarray, rv: np.ndarray,
                      tangent: np.ndarray, nrm: np.ndarray, limit: np.ndarray,
                      stick: np.ndarray, phi: np.ndarray,
                      max_iterations: int) -> np.ndarray | None:
    """The active-set iteration of :func:`solve_stick_slip` through the Schur complement.

    ``phi`` (the friction accelerations, m/s^2) and ``stick`` are updated in
    place, as the bordered iteration updates them; returns the solution of the
    last iteration's system, m/s.
    """
    m = rhs.size
    c = ru.size
    # S^-1 of the right-hand side, of each contact's tangent column and of the held normals
    columns = np.zeros((m, 1 + c + nrm.size))
    columns[:, 0] = rhs
    r = np.arange(c)
    np.add.at(columns, (ru, 1 + r), tangent[:, 0])
    np.add.at(columns, (rv, 1 + r), tangent[:, 1])
    q = np.arange(nrm.size)
    np.add.at(columns, (ru[nrm], 1 + c + q), -tangent[nrm, 1])
    np.add.at(columns, (rv[nrm], 1 + c + q), tangent[nrm, 0])
    solved = np.asarray(factor.solve(columns)).reshape(m, -1)
    # their tangential (all contacts) and normal (held contacts) components, m/s
    along = solved[ru] * tangent[:, 0, None] + solved[rv] * tangent[:, 1, None]
    across = -solved[ru[nrm]] * tangent[nrm, 1, None] + solved[rv[nrm]] * tangent[nrm, 0, None]
    g_t, g_n = along[:, 0], across[:, 0]
    tt, tn = along[:, 1:1 + c], along[:, 1 + c:]
    nt, nn = across[:, 1:1 + c], across[:, 1 + c:]
    last = None  # (slipping contacts, their phi, sticking contacts, multipliers) of the solve
    for _ in range(max_iterations):
        rows = np.flatnonzero(stick)
        s_idx = np.flatnonzero(~stick)
        # components of S^-1 b, b = rhs + the sliding contacts' friction along their tangents
        b_t = g_t + tt[:, s_idx] @ phi[s_idx]
        b_n = g_n + nt[:, s_idx] @ phi[s_idx]
        k = rows.size
        if k or nrm.size:
            schur = np.block([[tt[np.ix_(rows, rows)], tn[rows]], [nt[:, rows], nn]])
            lam = np.linalg.solve(schur, np.concatenate([b_t[rows], b_n]))
            lam_k, lam_n = lam[:k], lam[k:]
            phi[rows] = -lam_k
            v_t = b_t - tt[:, rows] @ lam_k - tn @ lam_n
        else:
            lam_k, lam_n = np.zeros(0), np.zeros(0)
            v_t = b_t
        last = (s_idx, phi[s_idx].copy(), rows, lam_k, lam_n)
        if _update_active_set(stick, phi, limit, v_t):
            break
    if last is None:  # no iteration allowed: nothing solved (as the bordered loop)
        return None
    s_idx, phi_s, rows, lam_k, lam_n = last
    return (solved[:, 0] + solved[:, 1 + s_idx] @ phi_s - solved[:, 1 + rows] @ lam_k
            - solved[:, 1 + c:1 + c + lam_n.size] @ lam_n)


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
    solver : {"auto", "block-tridiagonal", "superlu"}
        The direct solve of the step's system: ``"block-tridiagonal"``, dense
        block LU with the parcels numbered along the channel
        (:mod:`riverice.integrators.block_solve`), or ``"superlu"``, the
        general sparse LU of ``scipy.sparse.linalg.spsolve`` (the reference).
        ``"auto"`` (default): block-tridiagonal for systems of at least
        :data:`AUTO_BLOCK_UNKNOWNS` unknowns whose blocks fit in
        :data:`AUTO_BLOCK_MEMORY`, else SuperLU. Both solve the same
        system exactly; their answers differ by round-off (tested). With wall
        contacts (stick-slip friction) the same choice factors the system for
        the Schur-complement iterations of :func:`solve_stick_slip` (see
        ``stick_slip_solve``).
    blas_threads : int or None
        Threads of the BLAS library during the block solve (default 1;
        None: the library's own setting).
    block_depth : int
        The block solve's tiles per coupling range
        (:func:`~riverice.integrators.block_solve.band_partition`):
        1 is the block-tridiagonal form; the default
        :data:`DEFAULT_BLOCK_DEPTH` (4) takes fewer operations in smaller
        BLAS calls (:class:`~riverice.integrators.block_solve.BlockBandedLU`).
        The same system is solved; answers differ by round-off.
    hold_stopped_at_walls : bool
        A parcel stopped by eq. 50 that presses on a wall is left to the
        wall's static friction along the wall (the stick-slip decides whether
        it stays or slides); with this option (default True) the stoppage
        still holds it normal to the wall, as it holds every other stopped
        parcel (``hold_normal`` of :func:`solve_stick_slip`; not at a corner,
        where two walls' friction governs both directions). False leaves the
        normal velocity free (the rule before 2026-12-17, under which the wall
        parcels of a jam at rest could creep normal to the banks without end).
    stick_slip_solve : {"schur", "bordered", "auto"}
        How :func:`solve_stick_slip` solves the active-set systems of the
        wall contacts: ``"schur"`` (default) factors the step's system once
        (:meth:`factorize`) and takes every iteration through the Schur
        complement, a dense system of one row per constraint; ``"bordered"``
        (the reference, the only rule before 2026-12-22) factors the bordered
        system of each iteration by SuperLU; ``"auto"`` takes the Schur
        complement only where :attr:`solver` sends the system to the block
        solve (from :data:`AUTO_BLOCK_UNKNOWNS` unknowns on with
        ``solver="auto"``) and the bordered systems below. The same equations;
        the answers differ by round-off (tested). A step whose dense columns
        would need more than :data:`SCHUR_MEMORY` uses the bordered systems.
        Measured on the quick Fig. 4 case (2026-12-22, 500 unknowns, up to 126
        contacts): 58 ms CPU per step with ``"schur"``, 98 ms with the bordered
        systems; one step of the paper-size jam packed against the boom (1660
        unknowns, 260 contacts): 0.44-0.67 s against 1.16 s.
    """

    #: Solves the Coulomb stick-slip of wall contacts (:func:`solve_stick_slip`).
    solves_wall_friction = True

    def __init__(self, courant: float = 1.0, max_time_step: float = 60.0,
                 max_growth: float = 1.5, stabilise_critical: bool = False,
                 assembly: str = "auto", solver: str = "auto",
                 blas_threads: int | None = 1, block_depth: int = DEFAULT_BLOCK_DEPTH,
                 hold_stopped_at_walls: bool = True, stick_slip_solve: str = "schur") -> None:
        from riverice.validation import check_choice

        super().__init__(courant, max_time_step, max_growth)
        self.stabilise_critical = bool(stabilise_critical)
        self.assembly = check_choice("assembly", assembly, ASSEMBLIES)
        self.solver = check_choice("solver", solver, SOLVERS)
        if blas_threads is not None and (isinstance(blas_threads, bool)
                                         or not isinstance(blas_threads, int | np.integer)
                                         or blas_threads < 1):
            raise ValueError(f"blas_threads = {blas_threads!r}; must be a positive integer or "
                             "None (the BLAS library's own setting)")
        self.blas_threads = None if blas_threads is None else int(blas_threads)
        if (isinstance(block_depth, bool) or not isinstance(block_depth, int | np.integer)
                or block_depth < 1):
            raise ValueError(f"block_depth = {block_depth!r}; must be a positive integer")
        self.block_depth = int(block_depth)
        if not isinstance(hold_stopped_at_walls, bool | np.bool_):
            raise ValueError(f"hold_stopped_at_walls = {hold_stopped_at_walls!r}; must be True "
                             "or False")
        self.hold_stopped_at_walls = bool(hold_stopped_at_walls)
        self.stick_slip_solve = check_choice("stick_slip_solve", stick_slip_solve,
                                             STICK_SLIP_SOLVES)
        self._stick_memory: dict = {}  # contact -> stuck at the last step (a first guess only)
        #: The last solve: ``solver`` and, for the block solve, its ``blocks``
        #: (tiles), ``largest`` tile, estimated ``work`` (flop, ``band_work``),
        #: ``order`` and ``depth``.
        self.last_solve: dict = {}
        self._workspace = None  # the block solve's buffers, kept between steps
        self._jacobian_workspace = None  # the compiled assembly's scratch buffers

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
        rest = problem.law.rest_shear(problem.pressure, p) if hasattr(
            problem.law, "rest_shear") else None
        if rest is not None and not np.any(np.asarray(rest[0]) > 0):
            rest = None
        if compiled:
            # held parcels' rows and columns are dropped from the system: not assembled;
            # (A + Z) u0 over all rows without the matrix (same numbers to round-off);
            # the frame shear of a rest state (stoppage "pariset-hausser") in the same pass
            held = problem.held if problem.held.size and problem.held.any() else None
            coefficients = None if rest is None else rest_shear_coefficients(problem, *rest)
            if self._jacobian_workspace is None:
                self._jacobian_workspace = JacobianWorkspace()
            jac = compiled_jacobian(problem, zeta, eta, skip=held,
                                    workspace=self._jacobian_workspace, rest=coefficients)
            a_u0 = compiled_jacobian_times(problem, zeta, eta, p.velocity, rest=coefficients)
        else:
            jac = reference_jacobian(problem, zeta, eta)
            a_u0 = jac.matrix @ u0
            if rest is not None:
                # the frame shear of a rest state, by sparse products (the reference)
                r_mat = rest_shear_jacobian(problem, *rest)
                jac = VelocityJacobian((jac.matrix + r_mat).tocsr())
                a_u0 = a_u0 + r_mat @ u0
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
        if idx.size and problem.wall_contacts is not None and len(problem.wall_contacts[0]):
            keys = _contact_keys(p.ids, *problem.wall_contacts[:2])
            guess = np.array([self._stick_memory.get(k, True) for k in keys], dtype=bool)
            columns = 1 + 2 * len(problem.wall_contacts[0])  # S^-1 of these (at most)
            schur = (self.stick_slip_solve == "schur"
                     or (self.stick_slip_solve == "auto" and not self._superlu_for(idx.size)))
            factor = (self.factorize(system, problem, idx)
                      if schur and 8.0 * idx.size * columns <= SCHUR_MEMORY else None)
            with _blas_threads(self.blas_threads):  # the dense algebra of the Schur path too
                sol[idx], friction, stick = solve_stick_slip(
                    system.tocsc(), rhs[idx], idx, n, p.mass, *problem.wall_contacts,
                    initial_stick=guess,
                    hold_normal=(p.stopped[problem.wall_contacts[0]]
                                 if self.hold_stopped_at_walls else None),
                    factor=factor)
            self._stick_memory = dict(zip(keys, stick.tolist(), strict=True))
            problem.wall_friction = friction
        elif idx.size:
            sol[idx] = self.solve(system, rhs[idx], problem, idx)
        v1 = np.column_stack([sol[:n], sol[n:]])
        if np.any(problem.bed_friction > 0):
            g = problem.bed_friction > 0
            eff = (v1[g] - v0[g]) / dt
            v1[g] = apply_bed_friction(v0[g], eff, problem.bed_friction[g], dt)
        return v1

    def memory(self) -> dict:
        """The contacts' stick states of the last step (the active set's first guess)."""
        return dict(self._stick_memory)

    def restore_memory(self, memory: dict) -> None:
        """Put back the stick states saved by :meth:`memory`."""
        self._stick_memory = dict(memory)

    def _superlu_for(self, unknowns: int) -> bool:
        """Whether :attr:`solver` sends a system of ``unknowns`` to SuperLU."""
        return self.solver == "superlu" or (self.solver == "auto"
                                            and unknowns < AUTO_BLOCK_UNKNOWNS)

    def solve(self, system: sp.spmatrix, rhs: np.ndarray, problem: StepProblem,
              dof: np.ndarray) -> np.ndarray:
        """Solve the step's system ``system x = rhs`` on the free unknowns, by :attr:`solver`.

        Parameters
        ----------
        system : sparse matrix, (m, m)
            ``I/dt - A - Z - J`` on the free unknowns, 1/s.
        rhs : ndarray, (m,)
            Right-hand side, m/s^2.
        problem : StepProblem
            The step (positions and pairs, for the block order).
        dof : ndarray of int, (m,)
            Global unknown of each row (``k`` for u_k, ``n + k`` for v_k).

        Returns
        -------
        ndarray, (m,)
            The new velocities on the free unknowns, m/s.
        """
        if self._superlu_for(rhs.size):
            self.last_solve = dict(solver="superlu")
            return spla.spsolve(system, rhs)
        return self.factorize(system, problem, dof).solve(rhs)

    def factorize(self, system: sp.spmatrix, problem: StepProblem, dof: np.ndarray) -> Factor:
        """The step's system factored by :attr:`solver`, for several right-hand sides.

        Parameters
        ----------
        system, problem, dof
            As for :meth:`solve`.

        Returns
        -------
        object
            With ``solve(B)`` for ``B`` of shape (m,) or (m, k). By
            :attr:`solver`: ``"superlu"``, SuperLU's factors
            (``scipy.sparse.linalg.splu``); ``"block-tridiagonal"``, a
            :class:`~riverice.integrators.block_solve.BlockBandedLU` (its
            factors live in the integrator's workspace until its next
            factorisation); ``"auto"``, the block factors from
            :data:`AUTO_BLOCK_UNKNOWNS` unknowns on and a dense LU (LAPACK)
            below, where SuperLU's solve of a hundred or more right-hand sides
            costs more than the whole dense factorisation (measured on the quick
            Fig. 4 jam, 500 unknowns and 225 columns: SuperLU 70-100 ms, dense
            LU 16 ms).
        """
        if self.solver == "superlu":
            self.last_solve = dict(solver="superlu")
            return spla.splu(sp.csc_matrix(system))
        if self.solver == "auto" and dof.size < AUTO_BLOCK_UNKNOWNS:
            self.last_solve = dict(solver="dense")
            with _blas_threads(self.blas_threads):
                lu = sla.lu_factor(system.toarray(), check_finite=False)
            return _ThreadLimited(_DenseLU(lu), self.blas_threads)
        from riverice.integrators import block_solve

        n = problem.parcels.n
        matrix = system.tocsr()
        parcel = np.where(dof < n, dof, dof - n).astype(np.int64)
        component = (dof >= n).astype(np.int64)
        g = problem.geometry
        backend = "numba" if getattr(g, "backend", "numpy") == "numba" else "numpy"
        perm, starts, work, order = block_solve.strip_order(
            matrix, problem.parcels.position, parcel, component, pairs=parcel_pairs(problem),
            backend=backend)
        reach = block_solve.coupling_reach(matrix, perm, backend)
        if self.block_depth > 1:
            starts = block_solve.band_partition(matrix, perm, self.block_depth, backend,
                                                reach=reach)
        last = block_solve.band_extent(reach, starts)
        work = block_solve.band_work(starts, last)
        sizes = np.diff(starts).astype(np.float64)
        widths = (starts[last + 1] - starts[1:]).astype(np.float64)
        memory = 8.0 * (np.sum(sizes ** 2) + 2.0 * np.sum(sizes * widths))
        if self.solver == "auto" and memory > AUTO_BLOCK_MEMORY:
            self.last_solve = dict(solver="superlu", block_memory=float(memory))
            return spla.splu(sp.csc_matrix(system))
        self.last_solve = dict(solver="block-tridiagonal", blocks=int(sizes.size),
                               largest=int(sizes.max(initial=0)), work=work, order=order,
                               depth=self.block_depth)
        if self._workspace is None:
            self._workspace = block_solve.BlockWorkspace()
        with _blas_threads(self.blas_threads):
            lu = block_solve.BlockBandedLU.factor(matrix, perm, starts, backend,
                                                  self._workspace, last=last)
        return _ThreadLimited(lu, self.blas_threads)


class _DenseLU:
    """``scipy.linalg.lu_factor`` factors with ``solve(B)``."""

    def __init__(self, lu: tuple) -> None:
        self.lu = lu

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return sla.lu_solve(self.lu, rhs, check_finite=False)


class _ThreadLimited:
    """A factorisation whose ``solve`` runs with the BLAS limited to ``threads``."""

    def __init__(self, factors, threads: int | None) -> None:
        self.factors = factors
        self.threads = threads

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        with _blas_threads(self.threads):
            return self.factors.solve(rhs)


_BLAS_CONTROLLER = None


def _blas_threads(threads: int | None):
    """A context that limits the BLAS library to ``threads`` (None: no change)."""
    global _BLAS_CONTROLLER
    if threads is None:
        return contextlib.nullcontext()
    if _BLAS_CONTROLLER is None:
        from threadpoolctl import ThreadpoolController

        _BLAS_CONTROLLER = ThreadpoolController()
    return _BLAS_CONTROLLER.limit(limits=threads, user_api="blas")


def parcel_pairs(problem: StepProblem) -> tuple[np.ndarray, np.ndarray]:
    """Coupled parcels (i, j < n) of the step: real pairs, and through the ghosts that follow.

    A pair of parcel k with a ghost whose velocity follows its parcel s
    (an image, ``v* = R v``) couples k with s; fixed particles (R = 0)
    couple nothing. For the reverse Cuthill-McKee order of the block solve.
    """
    n = problem.parcels.n
    g = problem.geometry
    i, j = np.asarray(g.i, dtype=np.int64), np.asarray(g.j, dtype=np.int64)
    src = np.asarray(problem.ghost_source, dtype=np.int64)
    if src.size == 0:
        keep = j < n
        return i[keep], j[keep]
    follows = np.abs(np.asarray(problem.ghost_reflection).reshape(src.size, -1)).sum(1) > 0
    ghost = np.clip(j - n, 0, src.size - 1)
    keep = (i < n) & ((j < n) | follows[ghost])
    return i[keep], np.where(j < n, j, src[ghost])[keep]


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
    from riverice.sph._compiled_jacobian import implicit_system_fill, implicit_system_size

    a = parts.jacobian.matrix
    m, nnz = implicit_system_size(a.indptr, a.indices, n, free)
    index = np.int32 if max(nnz, m) < np.iinfo(np.int32).max else np.int64
    ptr = np.empty(m + 1, dtype=index)
    ind = np.empty(nnz, dtype=index)
    val = np.empty(nnz)
    implicit_system_fill(a.indptr, a.indices, a.data, parts.jacobian.diagonal, n, 1.0 / dt,
                         jxx, jxy, jyy, free, ptr, ind, val)
    system = csr_from_arrays(val, ind, ptr, m)
    u, v = parts.u0[:n], parts.u0[n:]
    j_u0 = np.concatenate([jxx * u + jxy * v, jxy * u + jyy * v])
    rhs = parts.u0 / dt + np.concatenate([a0[:, 0], a0[:, 1]]) - (parts.a_u0 + j_u0)
    return system, rhs
