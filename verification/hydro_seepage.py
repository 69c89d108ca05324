"""Grounded-ice seepage: a fully grounded porous ice reach against V_s = lambda sqrt(J) (eq. 9).

A flat-bed reach L = 1000 m, 100 m wide, entirely filled by grounded ice of concentration
N = 0.5 (q_l = 0: the water passes through the ice layer only, Delta H = H, eqs. 12-13).
Given a unit discharge q = 0.2 m^2/s and the downstream depth 3 m, the one-dimensional
seepage relation q = lambda H sqrt(J), J = -dH/dx, integrates to

    H(x)^3 = H_out^3 + 3 q^2 (L - x) / lambda^2,     lambda = 1.6 m/s.

The model runs to a steady state; the discharge error is that of the nodal seepage
discharge lambda H sqrt(J) against q.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.generators import rectangle_mesh
from riverice.hydro.ice_layer import SEEPAGE_COEFFICIENT, IceCover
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

LENGTH = 1000.0
WIDTH = 100.0
UNIT_Q = 0.2
DEPTH_OUT = 3.0
CONCENTRATION = 0.5


def seepage_depth(x: np.ndarray, length: float = LENGTH) -> np.ndarray:
    """Exact depth of a grounded reach of ``length`` (m) at ``x`` (m), m."""
    return (DEPTH_OUT**3 + 3.0 * UNIT_Q**2 * (length - np.asarray(x)) / SEEPAGE_COEFFICIENT**2) ** (
        1.0 / 3.0
    )


def run_level(n_along: int, tol: float = 1e-7, max_time: float = 2e5, length: float = LENGTH):
    """One level; returns (model, steady result, reference depth)."""
    mesh = rectangle_mesh(length, WIDTH, n_along, 2)
    x = mesh.nodes[:, 0]
    ice = IceCover.uniform(mesh.n_nodes, CONCENTRATION, 10.0, grounded=True)
    ref = seepage_depth(x, length)
    # start from the straight line between the end depths (not the answer)
    guess = DEPTH_OUT + (ref.max() - DEPTH_OUT) * (length - x) / length
    model = FiniteElementShallowWater(
        mesh, guess, inflow_discharge=UNIT_Q * WIDTH, outflow_stage=DEPTH_OUT, ice_cover=ice
    )
    steady = run_to_steady(model, tol=tol, max_time=max_time)
    return model, steady, ref


def run_case(
    levels=(10, 20, 40), plot: bool = True, out_dir=None, length: float = LENGTH
) -> HydroCaseResult:
    """Run the seepage case on ``levels`` cells along the reach."""
    results, profiles = [], []
    for n in levels:
        model, steady, ref = run_level(n, length=length)
        q = model.total_discharge()[:, 0]
        results.append(steady_level_result(model, LENGTH / n, ref, q, UNIT_Q, WIDTH, steady))
        profiles.append(centreline_profile(model.mesh, model.depth))
    passed = meets_thresholds(results)
    path = None
    if plot:
        fig, ax = new_figure()
        for xs, hs in profiles:
            ax.plot(xs, hs, "o", ms=3, label=f"FE, {len(xs) - 1} cells")
        xr = np.linspace(0, length, 300)
        ax.plot(xr, seepage_depth(xr, length), "k-", lw=1, label=r"$q = \lambda H \sqrt{J}$")
        title = "Seepage through a grounded ice reach"
        path = finish_figure(fig, ax, "hydro_seepage", out_dir, "x [m]", "depth H [m]", title)
    return HydroCaseResult(
        name="hydro_seepage",
        levels=results,
        passed=passed,
        criteria="finest level: depth L1 <= 1 %, discharge L1 <= 2 %, steady state reached",
        notes="mass error column: |Q_in - Q_out| / Q at the steady state",
        plot=path,
    )


if __name__ == "__main__":
    print(run_case().summary())


def _case(out_dir, quick: bool):
    if quick:
        res = run_case((5, 10), out_dir=out_dir, length=250.0)
        res.notes += "; quick variant: 250 m reach"
    else:
        res = run_case((10, 20, 40), out_dir=out_dir)
    return to_case_result(res, order_floor=1.5)


CASE = Case(
    name="hydro_seepage",
    description="Fully grounded porous ice reach: steady seepage depth profile against "
    "q = lambda H sqrt(J) (eq. 9).",
    function=_case,
)
