"""SWASHES bump cases: lake at rest over an immersed bump, and steady subcritical flow.

Bed z_b = 0.2 - 0.05 (x - 10)^2 for 8 < x < 12 m, 0 elsewhere, L = 25 m (SWASHES
§3.1.1 and §3.1.3). Channel width 1 m, two cells across, free-slip banks, no friction.

- Lake at rest: eta = 0.5 m (bump immersed), q = 0, all walls. The scheme is
  well-balanced if eta and q stay at round-off; with eta as the unknown and the
  pressure term g H' grad(eta), this holds by construction (grad eta = 0 exactly), and
  the case checks that no other term (friction, stabilisation, filter) breaks it.
- Subcritical: q = 4.42 m^2/s upstream, h = 2 m downstream. Reference: for each x
  the subcritical root of the Bernoulli-continuity cubic
  q^2 / (2 g h^2) + h + z_b = q^2 / (2 g h_out^2) + h_out.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from riverice.constants import GRAVITY
from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.generators import rectangle_mesh
from riverice.hydro.steady import run_to_steady
from riverice.verify import Case

_ROOT = str(Path(__file__).resolve().parents[1])
if _ROOT not in sys.path:  # the runner loads this file by path; the helper sits beside it
    sys.path.insert(0, _ROOT)

from verification._hydro_common import (  # noqa: E402
    HydroCaseResult,
    centreline_profile,
    finish_figure,
    meets_thresholds,
    new_figure,
    steady_level_result,
    to_case_result,
)

LENGTH = 25.0
WIDTH = 1.0
UNIT_Q = 4.42
DEPTH_OUT = 2.0


def bump(x, _y=None):
    """SWASHES bed elevation, m."""
    x = np.asarray(x, np.float64)
    return np.where(np.abs(x - 10.0) < 2.0, 0.2 - 0.05 * (x - 10.0) ** 2, 0.0)


def bernoulli_depth(x: np.ndarray) -> np.ndarray:
    """Subcritical root of the Bernoulli-continuity cubic at each x, m."""
    energy = UNIT_Q**2 / (2 * GRAVITY * DEPTH_OUT**2) + DEPTH_OUT
    hc = (UNIT_Q**2 / GRAVITY) ** (1.0 / 3.0)
    return np.array(
        [
            brentq(
                lambda h, z=z: UNIT_Q**2 / (2 * GRAVITY * h * h) + h + z - energy,
                hc,
                10.0,
                xtol=1e-14,
            )
            for z in bump(x)
        ]
    )


def run_lake_at_rest(steps: int = 10_000, n_along: int = 50) -> dict:
    """Run the lake at rest for ``steps`` steps; max deviations of eta and |q| (m, m^2/s)."""
    mesh = rectangle_mesh(LENGTH, WIDTH, n_along, 2, bed=bump, closed=True)
    model = FiniteElementShallowWater(mesh, 0.5, manning_bed=0.03, eddy_viscosity=0.1)
    for _ in range(steps):
        model.step()
    return {
        "steps": model.steps,
        "eta_max_error": float(np.abs(model.eta - 0.5).max()),
        "q_max": float(np.abs(model.discharge).max()),
        "mass_error": model.mass_error(),
    }


def run_subcritical_level(n_along: int, tol: float = 1e-8, max_time: float = 600.0):
    """One level of the subcritical case; returns (model, steady result, reference depth)."""
    mesh = rectangle_mesh(LENGTH, WIDTH, n_along, 2, bed=bump)
    model = FiniteElementShallowWater(
        mesh,
        DEPTH_OUT,
        manning_bed=0.0,
        initial_discharge=(UNIT_Q, 0.0),
        inflow_discharge=UNIT_Q * WIDTH,
        outflow_stage=DEPTH_OUT,
    )
    steady = run_to_steady(model, tol=tol, max_time=max_time)
    return model, steady, bernoulli_depth(mesh.nodes[:, 0])


def run_case(
    levels=(50, 100, 200), plot: bool = True, lake_steps: int = 10_000, out_dir=None
) -> HydroCaseResult:
    """Lake at rest (``lake_steps`` steps) and the subcritical bump on ``levels`` cells."""
    lake = run_lake_at_rest(lake_steps)
    results, profiles = [], []
    for n in levels:
        model, steady, ref = run_subcritical_level(n)
        q = model.discharge[:, 0]
        results.append(steady_level_result(model, LENGTH / n, ref, q, UNIT_Q, WIDTH, steady))
        profiles.append(centreline_profile(model.mesh, model.depth + model.mesh.bed))
    balanced = lake["eta_max_error"] < 1e-12 and lake["q_max"] < 1e-12
    passed = balanced and meets_thresholds(results)
    path = None
    if plot:
        fig, ax = new_figure()
        for xs, etas in profiles:
            ax.plot(xs, etas, ".", ms=3, label=f"FE, {len(xs) - 1} cells")
        xr = np.linspace(0, LENGTH, 500)
        ax.plot(xr, bernoulli_depth(xr) + bump(xr), "k-", lw=1, label="Bernoulli")
        ax.plot(xr, bump(xr), "-", color="0.5", lw=1, label="bed")
        title = "SWASHES subcritical flow over a bump"
        path = finish_figure(
            fig, ax, "hydro_bump_subcritical", out_dir, "x [m]", "elevation [m]", title
        )
    return HydroCaseResult(
        name="hydro_bump",
        levels=results,
        passed=passed,
        criteria="lake at rest at round-off (< 1e-12) and, at the finest level, depth L1 <= 1 %, "
        "discharge L1 <= 2 %",
        notes="mass error column: |Q_in - Q_out| / Q at the steady state",
        plot=path,
        extra={"lake at rest": lake},
    )


if __name__ == "__main__":
    print(run_case().summary())


def _case(out_dir, quick: bool):
    from riverice.verify import Metric

    levels = (25, 50) if quick else (50, 100, 200)
    steps = 1000 if quick else 10_000
    res = run_case(levels, lake_steps=steps, out_dir=out_dir)
    lake = res.extra["lake at rest"]
    extra = [
        Metric(
            f"lake at rest: max |eta - 0.5 m| after {steps} steps",
            lake["eta_max_error"],
            1e-12,
            unit="m",
            reason="well-balanced: eta and q must stay at round-off",
        ),
        Metric(
            f"lake at rest: max |q| after {steps} steps",
            lake["q_max"],
            1e-12,
            unit="m^2/s",
            reason="well-balanced: eta and q must stay at round-off",
        ),
    ]
    out = to_case_result(res, extra, order_floor=1.5)
    out.notes.append(f"lake at rest run for {steps} steps ({'quick' if quick else 'full'} variant)")
    return out


CASE = Case(
    name="hydro_bump",
    description="SWASHES immersed bump: lake at rest (well-balancedness) and steady subcritical "
    "flow (q = 4.42 m^2/s, h_out = 2 m) against the Bernoulli-continuity cubic.",
    function=_case,
)
