"""The paper's scheme: leapfrog positions (eq. 35), RK4 velocity under drag (section 3.1)."""

from __future__ import annotations

import warnings

import numpy as np

from riverice.forces import apply_bed_friction
from riverice.integrators.base import INTEGRATORS, Integrator, StepProblem, courant_time_step
from riverice.integrators.viscosity import law_viscosities, viscous_time_step
from riverice.validation import check_positive


@INTEGRATORS.register("leapfrog-rk4")
class LeapfrogRK4(Integrator):
    """Explicit leapfrog with an RK4 velocity update under water drag (eqs. 19, 35, 36).

    The velocity solves ``dV/dt = a + k |V_w - V| (V_w - V)`` over the step
    by classical fourth-order Runge-Kutta, with every acceleration except the
    water drag (``a``: internal resistance, wind, gravity, boundary forces)
    frozen at t^n (section 3.1: drag is quadratic in V, so it is the term that
    needs the RK4). Bed friction of grounded parcels is then applied with the
    local-coordinate rule (eqs. 38-39). Positions follow eq. 35.

    The time step is eq. 36 (``a`` including the drag at V^(n-1/2)) and, since
    the viscous stress is explicit, the viscous limit
    :func:`~riverice.integrators.viscosity.viscous_time_step` (milliseconds
    for Delta_min = 1e-4 1/s: docs/theory.rst, "Time stepping"), with the shear
    viscosity of a law's rest state added (``rest_shear``: the
    ``"pariset-hausser"`` stoppage's eta_c, whose parcels the law reports with
    zero viscosity; measured on the quick Fig. 4 jam at step 236 with 12
    critical parcels: limit 2.7e-5 s with it, 1.1e-3 s without, and the
    explicit run blew up within 19 steps at the longer step).

    Parameters
    ----------
    courant, max_time_step, max_growth : float
        See :class:`~riverice.integrators.base.Integrator`.
    viscous_coefficient : float
        C of the viscous limit.
    """

    #: The explicit step's viscous limit is said once, when it holds the step this many
    #: times below eq. 36's.
    slow_factor = 100.0

    def __init__(self, courant: float = 1.0, max_time_step: float = 60.0,
                 max_growth: float = 1.5, viscous_coefficient: float = 0.1) -> None:
        super().__init__(courant, max_time_step, max_growth)
        self.viscous_coefficient = check_positive("viscous_coefficient", viscous_coefficient)
        if self.viscous_coefficient > 0.5:
            warnings.warn(
                f"viscous_coefficient = {viscous_coefficient!r} is above 0.5: the explicit "
                "viscous limit dt < C l^2 / nu is then too long for the explicit stress to "
                "stay stable (C = 0.1 was found stable), and nothing else limits it",
                stacklevel=2)
        self._said_slow = False

    def time_step(self, problem: StepProblem) -> float:
        """Min of eq. 36 and the explicit viscous limit, s."""
        p = problem.parcels
        n = p.n
        a = problem.frozen_acceleration() + problem.drag_acceleration(p.velocity)
        speed = np.hypot(p.velocity[:, 0], p.velocity[:, 1])
        dt = courant_time_step(p.smoothing_length, speed, a, problem.sound_speed, self.courant)
        # the law's linearisation about the stress it returned at t^n, advanced by the
        # simulation over the previous step (its dt hint); None at the first step
        dt_law = problem.dt_previous if np.isfinite(problem.dt_previous) else None
        zeta, eta = law_viscosities(problem.law, problem.rates, problem.pressure, p, dt=dt_law)
        rest_shear = getattr(problem.law, "rest_shear", None)
        if rest_shear is not None:
            # the frame shear 2 eta_c eps_dn of a rest state ("pariset-hausser") is viscous
            # too, with the capped eta_c of eq. 6, though the law reports its critical
            # parcels with zero viscosity: without it the step ignores the stiffest term
            eta = eta + np.asarray(rest_shear(problem.pressure, p)[0], dtype=np.float64)
        dt_v = viscous_time_step(zeta, eta, problem.concentration_all[:n],
                                 problem.thickness_all[:n], problem.density_all[:n],
                                 p.smoothing_length, self.viscous_coefficient)
        if problem.damping_rate > 0:
            dt_v = min(dt_v, 1.0 / problem.damping_rate)
        if dt_v * self.slow_factor < dt and not getattr(self, "_said_slow", True):
            self._said_slow = True
            warnings.warn(
                f"leapfrog-rk4: the explicit viscous limit holds the time step at {dt_v:.3g} s, "
                f"where eq. 36 alone would allow {dt:.3g} s ({dt / dt_v:.3g} times as many "
                "steps); a lower viscosity cap (the law's delta_min higher) shortens it, and "
                "methods.integrator = 'leapfrog-implicit' is not limited by it",
                stacklevel=2)
        return self.limit(min(dt, dt_v), problem)

    def new_velocity(self, problem: StepProblem, dt: float) -> np.ndarray:
        """RK4 of ``dV/dt = a_frozen + drag(V)`` from V^(n-1/2), then bed friction (eqs. 38-39)."""
        v0 = problem.parcels.velocity
        a = problem.frozen_acceleration()

        def rhs(v: np.ndarray) -> np.ndarray:
            return a + problem.drag_acceleration(v)

        k1 = rhs(v0)
        k2 = rhs(v0 + 0.5 * dt * k1)
        k3 = rhs(v0 + 0.5 * dt * k2)
        k4 = rhs(v0 + dt * k3)
        v1 = v0 + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if np.any(problem.bed_friction > 0):
            g = problem.bed_friction > 0
            eff = (v1[g] - v0[g]) / dt
            v1[g] = apply_bed_friction(v0[g], eff, problem.bed_friction[g], dt)
        return v1
