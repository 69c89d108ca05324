"""Steady-state driver: step a hydrodynamic model until max |dH/dt| falls below a tolerance."""

from __future__ import annotations

from dataclasses import dataclass

from riverice.hydro.base import Hydrodynamics
from riverice.validation import check_positive


@dataclass(frozen=True)
class SteadyResult:
    """Outcome of :func:`run_to_steady`.

    Attributes
    ----------
    converged : bool
        Whether max |dH/dt| fell below ``tol``.
    steps : int
        Time steps taken by this call.
    time : float
        Model time at the end, s.
    residual : float
        max |dH/dt| over the nodes at the last step, m/s.
    """

    converged: bool
    steps: int
    time: float
    residual: float


def run_to_steady(
    model: Hydrodynamics, tol: float = 1e-7, max_time: float = 1e5, check_every: int = 10
) -> SteadyResult:
    """Step ``model`` until its last max |dH/dt| (``model.last_rate``, m/s) is below ``tol``.

    Parameters
    ----------
    model : FiniteElementShallowWater
        A model with ``step()``, ``time`` and ``last_rate``.
    tol : float
        Tolerance on max |dH/dt|, m/s.
    max_time : float
        Give up after this much model time, s (``converged=False``).
    check_every : int
        Steps between checks (the residual must hold at a check).

    Returns
    -------
    SteadyResult
    """
    tol = check_positive("tol", tol)
    max_time = check_positive("max_time", max_time)
    start_steps, end = model.steps, model.time + max_time
    while model.time < end:
        for _ in range(check_every):
            model.step()
        if model.last_rate < tol:
            return SteadyResult(True, model.steps - start_steps, model.time, model.last_rate)
    return SteadyResult(False, model.steps - start_steps, model.time, model.last_rate)
