"""Seiche in a closed flat basin: period error and amplitude loss per period.

Basin L = 100 m x 10 m, depth 2 m, frictionless, all walls. Initial surface
eta = H + a cos(pi x / L), a = 1 mm (linear regime), at rest. Linear theory: the
fundamental mode keeps its shape, eta = H + a cos(k x) cos(w t), q_x = (a w / k) sin(k x)
sin(w t), k = pi/L, w = k sqrt(g H), period T = 2 L / sqrt(g H) = 45.15 s.

Measured over 5 periods from the node at x = 0: the period (mean spacing of the
upward zero crossings of eta - H, linearly interpolated) and the amplitude loss
per period (from a least-squares fit of log|peak| against time): the loss measures
the damping of the RAW filter and the stabilisation. Depth/discharge errors are
against the linear solution at the end time (they include the phase error), relative
to the mode's envelopes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from riverice.constants import GRAVITY
from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.generators import rectangle_mesh
from riverice.verify import Case

_ROOT = str(Path(__file__).resolve().parents[1])
if _ROOT not in sys.path:  # the runner loads this file by path; the helper sits beside it
    sys.path.insert(0, _ROOT)

from verification._hydro_common import (  # noqa: E402
    HydroCaseResult,
    finish_figure,
    level_result,
    new_figure,
    to_case_result,
)

LENGTH = 100.0
WIDTH = 10.0
DEPTH = 2.0
AMPLITUDE = 1e-3
PERIODS = 5
#: Acceptance: period error and amplitude loss per period at the finest level.
PERIOD_TOLERANCE = 0.005
LOSS_TOLERANCE = 0.01

OMEGA = np.pi / LENGTH * np.sqrt(GRAVITY * DEPTH)
PERIOD = 2 * np.pi / OMEGA


def linear_seiche(x: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Depth (m) and unit discharge (m^2/s) of the linear fundamental mode."""
    k = np.pi / LENGTH
    h = DEPTH + AMPLITUDE * np.cos(k * x) * np.cos(OMEGA * t)
    q = AMPLITUDE * OMEGA / k * np.sin(k * x) * np.sin(OMEGA * t)
    return h, q


def run_level(n_along: int, periods: int = PERIODS, **params) -> dict:
    """Run one level; returns the model, the record at x = 0, the period and the loss."""
    mesh = rectangle_mesh(LENGTH, WIDTH, n_along, max(n_along // 10, 2), closed=True)
    x = mesh.nodes[:, 0]
    model = FiniteElementShallowWater(mesh, linear_seiche(x, 0.0)[0], manning_bed=0.0, **params)
    probe = int(np.argmin(np.hypot(x, mesh.nodes[:, 1])))
    times, signal = [0.0], [AMPLITUDE]
    while model.time < periods * PERIOD:
        model.step()
        times.append(model.time)
        signal.append(model.eta[probe] - DEPTH)
    t, s = np.array(times), np.array(signal)
    up = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    crossings = t[up] - s[up] * (t[up + 1] - t[up]) / (s[up + 1] - s[up])
    period = float(np.mean(np.diff(crossings)))
    peaks = np.flatnonzero((s[1:-1] > s[:-2]) & (s[1:-1] >= s[2:])) + 1
    peaks = np.concatenate([[0], peaks[s[peaks] > 0.5 * AMPLITUDE]])
    slope = np.polyfit(t[peaks], np.log(s[peaks]), 1)[0]
    loss = float(1.0 - np.exp(slope * period))
    return {"model": model, "t": t, "signal": s, "period": period, "loss_per_period": loss}


def run_case(levels=(20, 40, 80), plot: bool = True, out_dir=None) -> HydroCaseResult:
    """Run the seiche on ``levels`` cells along the basin."""
    results, records = [], []
    for n in levels:
        r = run_level(n)
        model = r["model"]
        x = model.mesh.nodes[:, 0]
        h_ref, q_ref = linear_seiche(x, model.time)
        k = np.pi / LENGTH
        # errors relative to the mode's envelopes a cos(kx) and (a w / k) sin(kx)
        env_h = AMPLITUDE * np.cos(k * x)
        env_q = AMPLITUDE * OMEGA / k * np.sin(k * x)
        results.append(
            level_result(
                model,
                LENGTH / n,
                h_ref,
                model.discharge[:, 0],
                q_ref,
                model.mass_error(),
                extra={
                    "period_error": r["period"] / PERIOD - 1.0,
                    "loss_per_period": r["loss_per_period"],
                },
                scales=(env_h, env_q),
            )
        )
        records.append(r)
    fine = results[-1]
    passed = (
        abs(fine.extra["period_error"]) <= PERIOD_TOLERANCE
        and abs(fine.extra["loss_per_period"]) <= LOSS_TOLERANCE
        and all(abs(lv.mass_error) < 1e-12 for lv in results)
    )
    path = None
    if plot:
        fig, ax = new_figure()
        for n, r in zip(levels, records, strict=True):
            ax.plot(r["t"], r["signal"] * 1e3, lw=0.8, label=f"FE, {n} cells")
        tt = np.linspace(0, PERIODS * PERIOD, 1000)
        ax.plot(tt, AMPLITUDE * np.cos(OMEGA * tt) * 1e3, "k--", lw=0.8, label="linear theory")
        title = "Seiche in a closed basin"
        path = finish_figure(
            fig, ax, "hydro_seiche", out_dir, "t [s]", "eta - H at x = 0 [mm]", title
        )
    extra = {
        f"{n} cells": f"period error {lv.extra['period_error']:+.2e}, "
        f"amplitude loss/period {lv.extra['loss_per_period']:+.2e}"
        for n, lv in zip(levels, results, strict=True)
    }
    return HydroCaseResult(
        name="hydro_seiche",
        levels=results,
        passed=passed,
        criteria=f"finest level: |period error| <= {PERIOD_TOLERANCE:.1%}, amplitude loss per "
        f"period <= {LOSS_TOLERANCE:.0%}; volume conserved to round-off",
        notes="errors at t = 5 T relative to the mode's envelopes a cos(kx), (a w/k) sin(kx)",
        plot=path,
        extra=extra,
    )


if __name__ == "__main__":
    print(run_case().summary())


def _case(out_dir, quick: bool):
    from riverice.verify import Metric

    levels = (40, 80) if quick else (20, 40, 80)
    res = run_case(levels, out_dir=out_dir)
    fine = res.levels[-1]
    extra = [
        Metric(
            "relative period error, finest level",
            abs(fine.extra["period_error"]),
            PERIOD_TOLERANCE,
            reason="P1 lumped mass is second order in space; 0.5 % is twice the 40-cell error",
        ),
        Metric(
            "amplitude loss per period, finest level",
            abs(fine.extra["loss_per_period"]),
            LOSS_TOLERANCE,
            reason="RAW filter (nu = 0.05, alpha = 0.53) and projection "
            "stabilisation must not damp a resolved mode by more than 1 % per period",
        ),
        Metric(
            "volume drift, closed basin",
            max(abs(lv.mass_error) for lv in res.levels),
            1e-12,
            reason="lumped-mass leapfrog with walls conserves volume to round-off",
        ),
    ]
    return to_case_result(res, extra, order_floor=1.5)


CASE = Case(
    name="hydro_seiche",
    description="Fundamental seiche in a closed flat basin: period error, amplitude loss per "
    "period (filter damping) and volume conservation.",
    function=_case,
)
