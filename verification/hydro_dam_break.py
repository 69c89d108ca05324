"""Stoker's wet-bed dam break (SWASHES §4.1.1), judged by the relative L1 error at t = 6 s.

L = 10 m, dam at x0 = 5 m, h_l = 0.005 m, h_r = 0.001 m, flat frictionless bed,
channel 0.2 m wide with two cells across, walls at both ends (the waves do not reach
them by t = 6 s). Reference: Stoker's solution (a rarefaction, a constant state h_m,
u_m and a shock of speed s); h_m solves
2 (sqrt(g h_l) - sqrt(g h_m)) = (h_m - h_r) sqrt(g (h_m + h_r) / (2 h_m h_r)).

The scheme is a centred Galerkin scheme without a shock-capturing limiter: wiggles
behind the shock are expected and shown in the plot; the L1 error converges at about
first order (the solution is discontinuous).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from riverice.constants import GRAVITY
from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.generators import rectangle_mesh
from riverice.verify import Case

_ROOT = str(Path(__file__).resolve().parents[1])
if _ROOT not in sys.path:  # the runner loads this file by path; the helper sits beside it
    sys.path.insert(0, _ROOT)

from verification._hydro_common import (  # noqa: E402
    HydroCaseResult,
    centreline_profile,
    level_result,
    meets_thresholds,
    new_figure,
    save_figure,
    to_case_result,
)

LENGTH = 10.0
WIDTH = 0.2
DAM = 5.0
H_LEFT = 0.005
H_RIGHT = 0.001
T_END = 6.0


def stoker(x: np.ndarray, t: float, h_l: float = H_LEFT, h_r: float = H_RIGHT):
    """Depth (m) and unit discharge (m^2/s) of Stoker's solution at time ``t`` (s)."""
    g = GRAVITY
    c_l = np.sqrt(g * h_l)

    def f(hm):
        return 2 * (c_l - np.sqrt(g * hm)) - (hm - h_r) * np.sqrt(g * (hm + h_r) / (2 * hm * h_r))

    hm = brentq(f, h_r, h_l, xtol=1e-15)
    cm = np.sqrt(g * hm)
    um = 2 * (c_l - cm)
    s = hm * um / (hm - h_r)
    xi = (np.asarray(x, np.float64) - DAM) / t
    h = np.where(xi < -c_l, h_l, 0.0)
    u = np.zeros_like(xi)
    fan = (xi >= -c_l) & (xi <= um - cm)
    h = np.where(fan, (2 * c_l - xi) ** 2 / (9 * g), h)
    u = np.where(fan, 2 * (c_l + xi) / 3, u)
    mid = (xi > um - cm) & (xi < s)
    h = np.where(mid, hm, h)
    u = np.where(mid, um, u)
    h = np.where(xi >= s, h_r, h)
    return h, h * u


def run_level(n_along: int, courant: float = 0.5):
    """One level; returns the model at t = 6 s."""
    mesh = rectangle_mesh(LENGTH, WIDTH, n_along, 2, closed=True)
    x = mesh.nodes[:, 0]
    eta0 = np.where(x < DAM, H_LEFT, H_RIGHT)
    eta0[np.isclose(x, DAM)] = 0.5 * (H_LEFT + H_RIGHT)
    model = FiniteElementShallowWater(mesh, eta0, manning_bed=0.0, courant=courant, min_depth=1e-5)
    model.run(T_END)
    return model


def run_case(levels=(200, 400, 800), plot: bool = True, out_dir=None) -> HydroCaseResult:
    """Run the dam break on ``levels`` cells along the 10 m channel."""
    results, profiles = [], []
    for n in levels:
        model = run_level(n)
        x = model.mesh.nodes[:, 0]
        h_ref, q_ref = stoker(x, model.time)
        q = model.discharge[:, 0]
        results.append(level_result(model, LENGTH / n, h_ref, q, q_ref, model.mass_error()))
        profiles.append(
            (
                centreline_profile(model.mesh, model.depth),
                centreline_profile(model.mesh, model.discharge[:, 0]),
            )
        )
    passed = meets_thresholds(results, steady=False)
    path = None
    if plot:
        fig, axes = new_figure(2, figsize=(7, 5), sharex=True)
        xr = np.linspace(0, LENGTH, 2000)
        h_ref, q_ref = stoker(xr, T_END)
        for (xs, hs), (_, qs) in profiles:
            axes[0].plot(xs, hs, "-", lw=0.8, label=f"FE, {len(xs) - 1} cells")
            axes[1].plot(xs, qs, "-", lw=0.8)
        axes[0].plot(xr, h_ref, "k-", lw=1, label="Stoker")
        axes[1].plot(xr, q_ref, "k-", lw=1)
        axes[0].set_ylabel("depth [m]")
        axes[1].set_ylabel("q [m^2/s]")
        axes[1].set_xlabel("x [m]")
        axes[0].set_title("Stoker wet dam break at t = 6 s (wiggles at the shock expected)")
        axes[0].legend()
        path = save_figure(fig, "hydro_dam_break", out_dir)
    return HydroCaseResult(
        name="hydro_dam_break",
        levels=results,
        passed=passed,
        criteria="finest level: depth L1 <= 1 %, discharge L1 <= 2 % (ANUGA thresholds)",
        notes="closed channel: the mass error is the relative volume drift",
        plot=path,
    )


if __name__ == "__main__":
    print(run_case().summary())


def _case(out_dir, quick: bool):
    return to_case_result(run_case((200, 400, 800), out_dir=out_dir))


CASE = Case(
    name="hydro_dam_break",
    description="Stoker's wet-bed dam break (SWASHES), relative L1 errors at t = 6 s; wiggles at "
    "the shock shown in the plot.",
    function=_case,
)
