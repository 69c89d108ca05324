"""Backwater (M1) curve in a wide rectangular Manning channel, open water and under fixed ice.

Reference: the gradually-varied-flow ODE integrated upstream with scipy from the
downstream stage,

    dH'/dx = (S_0 - S_f(H')) / (1 - q^2 / (g H'^3)),

with S_f = n_b^2 q^2 / H^(10/3) in open water and, under a fixed (V = 0) solid ice sheet
(N = 1, no seepage), the classical composite roughness
n_c = ((n_b^(3/2) + n_i^(3/2))/2)^(2/3) on the hydraulic radius R = H'/2,
S_f = n_c^2 q^2 / (H'^2 R^(4/3)), H' = H - t' (eqs. 10, 14); the model's friction
(:mod:`riverice.hydro.friction`) is written differently and must reduce to it. The ice
variant is the analytical check of the ice-shear term.

Set-up: L = 5 km, width 200 m (2 cells across, free-slip banks: a wide channel),
S_0 = 1e-3, n_b = 0.03, q = 2 m^2/s (normal depth 1.47 m open), downstream depth
3 m. The model starts from the level-pool/normal-depth guess and runs to a steady
state (max |dH/dt| < tol).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.generators import rectangle_mesh
from riverice.hydro.ice_layer import IceCover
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

LENGTH = 5000.0
WIDTH = 200.0
SLOPE = 1e-3
N_BED = 0.03
N_ICE = 0.03
UNIT_Q = 2.0
DEPTH_OUT = 3.0
ICE_THICKNESS = 0.5


def gvf_reference(x: np.ndarray, ice: bool) -> np.ndarray:
    """Total depth H(x) from the GVF ODE (lower-layer depth + t' under ice), m."""
    tsub = RHO_ICE * ICE_THICKNESS / RHO_WATER if ice else 0.0

    def rhs(_x, h):
        if ice:  # classical composite roughness on R = H'/2 (independent of the model code)
            n_c = ((N_BED**1.5 + N_ICE**1.5) / 2.0) ** (2.0 / 3.0)
            sf = n_c**2 * UNIT_Q**2 / (h**2 * (h / 2.0) ** (4.0 / 3.0))
        else:
            sf = N_BED**2 * UNIT_Q**2 / h ** (10.0 / 3.0)
        return (SLOPE - sf) / (1.0 - UNIT_Q**2 / (GRAVITY * h**3))

    xs = np.sort(np.unique(x))[::-1]
    sol = solve_ivp(rhs, (LENGTH, 0.0), [DEPTH_OUT - tsub], t_eval=xs, rtol=1e-11, atol=1e-12)
    return np.interp(x, xs[::-1], sol.y[0][::-1]) + tsub


def run_level(n_along: int, ice: bool, tol: float = 1e-8, max_time: float = 4e4):
    """Run one level; returns (model, steady result, reference depth)."""
    mesh = rectangle_mesh(LENGTH, WIDTH, n_along, 2, bed=lambda x, y: SLOPE * (LENGTH - x))
    x = mesh.nodes[:, 0]
    cover = IceCover.uniform(mesh.n_nodes, 1.0 if ice else 0.0, ICE_THICKNESS if ice else 0.0)
    ref = gvf_reference(x, ice)
    model = FiniteElementShallowWater(
        mesh,
        mesh.bed + np.maximum(ref.min(), DEPTH_OUT - SLOPE * (LENGTH - x)),
        initial_discharge=(UNIT_Q, 0.0),
        inflow_discharge=UNIT_Q * WIDTH,
        outflow_stage=DEPTH_OUT,
        manning_bed=N_BED,
        manning_ice=N_ICE,
        seepage_coefficient=0.0,
        ice_cover=cover,
    )
    steady = run_to_steady(model, tol=tol, max_time=max_time)
    return model, steady, ref


def run_case(
    levels=(25, 50, 100), ice: bool = False, plot: bool = True, out_dir=None
) -> HydroCaseResult:
    """Run the backwater case on the given along-channel resolutions (cells over 5 km)."""
    results, profiles = [], []
    for n in levels:
        model, steady, ref = run_level(n, ice)
        q = model.discharge[:, 0]
        results.append(steady_level_result(model, LENGTH / n, ref, q, UNIT_Q, WIDTH, steady))
        profiles.append((centreline_profile(model.mesh, model.depth), ref, model.mesh.nodes[:, 0]))
    passed = meets_thresholds(results)
    name = "hydro_backwater_ice" if ice else "hydro_backwater"
    path = None
    if plot:
        fig, ax = new_figure()
        for (xs, hs), _ref, _x in profiles:
            ax.plot(xs, hs, ".", ms=3, label=f"FE, {len(xs) - 1} cells")
        xr = np.linspace(0, LENGTH, 400)
        ax.plot(xr, gvf_reference(xr, ice), "k-", lw=1, label="GVF ODE")
        title = "M1 backwater" + (" under a fixed ice cover" if ice else "")
        path = finish_figure(fig, ax, name, out_dir, "x [m]", "depth H [m]", title)
    return HydroCaseResult(
        name=name,
        levels=results,
        passed=passed,
        criteria="finest level: depth L1 <= 1 %, discharge L1 <= 2 %, steady state reached",
        notes="mass error column: |Q_in - Q_out| / Q at the steady state",
        plot=path,
    )


if __name__ == "__main__":
    print(run_case(ice=False).summary())
    print(run_case(ice=True).summary())


def _case_for(ice: bool):
    def body(out_dir, quick: bool):
        levels = (25, 50) if quick else (25, 50, 100)
        return to_case_result(run_case(levels, ice=ice, out_dir=out_dir), order_floor=1.5)

    return body


CASE = [
    Case(
        name="hydro_backwater",
        description="M1 backwater curve, wide rectangular Manning channel, against the GVF ODE.",
        function=_case_for(False),
    ),
    Case(
        name="hydro_backwater_ice",
        description="M1 backwater under a fixed solid ice cover (n_i = 0.03) against the GVF ODE "
        "with the composite roughness: the check of the ice-shear term.",
        function=_case_for(True),
    ),
]
