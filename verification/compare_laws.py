"""Constitutive laws: flow curves, and what the critical stoppage holds as a parcel stops.

A material-point comparison of the registered laws (no simulation of a jam; that
comparison needs the ice simulator). Ice strength P = 1000 Pa throughout.

* **Flow curve.** Isotropic compression at strain rate ``-a`` in both directions:
  sigma_xx / P against ``a`` for Hibler's viscous-plastic law with three viscosity caps
  (``delta_min`` = 1e-4, 1e-7, 1e-9 1/s), the linear viscous law with the bulk viscosity
  of the default cap, ``zeta = P / (2 * 1e-4 1/s)``, and the elastic-viscous-plastic law
  after its stress has relaxed. A plastic law holds -P at any rate; below its cap it
  turns viscous and relaxes to -P/2 -- the rest stress of a capped law (pitfall 1 of
  the reading notes), against the -P from which eq. 47 follows.
* **Stopping parcel.** A parcel decelerates from 3 mm/s to rest while it is squeezed
  ever more slowly (isotropic strain rate falling as the speed does). Each stoppage mode
  of eq. 50 freezes a different stress when the critical conditions are met; the
  figure shows sigma_xx / P through the deceleration.

Run: ``PYTHONPATH=. python verification/compare_laws.py [--quick] [--output DIR]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from riverice.laws import (  # noqa: E402
    ElasticViscousPlasticLaw,
    LinearViscousLaw,
    StrainRates,
    ViscousPlasticLaw,
)
from riverice.parcels import Parcels  # noqa: E402

P = 1000.0  # Pa


def isotropic(rate: float) -> StrainRates:
    """Isotropic compression at ``rate`` (1/s) in both directions, one parcel."""
    z = np.zeros(1)
    return StrainRates(dudx=np.array([-rate]), dudy=z, dvdx=z, dvdy=np.array([-rate]))


def one_parcel(speed: float = 0.0) -> Parcels:
    """A single 50 m parcel moving at ``speed`` (m/s) along x."""
    return Parcels.from_arrays(
        position=np.zeros((1, 2)),
        mass=[917.0 * 0.6 * 1.0 * 2500.0],
        smoothing_length=[50.0],
        thickness=[1.0],
        concentration=[0.6],
        velocity=np.array([[speed, 0.0]]),
    )


def evp_relaxed(law: ElasticViscousPlasticLaw, rate: float, steps: int) -> float:
    """sigma_xx / P of the EVP law after ``steps`` sub-steps of T/10 at a constant rate."""
    parcels = one_parcel()
    dt = law.elastic_time_scale / 10.0
    sxx = np.zeros(1)
    for _ in range(steps):
        sxx, _, _ = law.stress(isotropic(rate), np.array([P]), parcels, dt=dt)
    return float(sxx[0] / P)


def flow_curves(rates: np.ndarray, evp_steps: int) -> dict[str, np.ndarray]:
    """sigma_xx / P against the isotropic strain rate for each law."""
    curves = {}
    for cap in (1e-4, 1e-7, 1e-9):
        law = ViscousPlasticLaw(stoppage="off", delta_min=cap)
        curves[f"viscous-plastic, delta_min = {cap:g} 1/s"] = np.array(
            [law.stress(isotropic(a), np.array([P]))[0][0] / P for a in rates]
        )
    linear = LinearViscousLaw(zeta=P / (2 * 1e-4))
    curves["linear viscous, zeta = P / (2e-4 1/s)"] = np.array(
        [linear.stress(isotropic(a), np.array([P]))[0][0] / P for a in rates]
    )
    evp = ElasticViscousPlasticLaw()
    curves["elastic-viscous-plastic (relaxed)"] = np.array(
        [evp_relaxed(evp, a, evp_steps) for a in rates]
    )
    return curves


def stopping_parcel(n_steps: int) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, float]]:
    """sigma_xx / P of a decelerating parcel for each stoppage mode; also when it froze."""
    speed = 3e-3 * np.linspace(1.0, 0.0, n_steps) ** 2  # m/s, falling to rest
    rate = 1e-4 * speed / speed[0] + 1e-9  # 1/s, the squeeze slows with the parcel
    out, frozen_at = {}, {}
    for mode in ("off", "paper", "plastic", "isotropic"):
        law = ViscousPlasticLaw(stoppage=mode)
        parcels = one_parcel(speed[0])
        values = []
        for k in range(n_steps):
            parcels.velocity[0, 0] = speed[k]
            sxx, _, _ = law.stress(isotropic(rate[k]), np.array([P]), parcels)
            values.append(sxx[0] / P)
            if parcels.critical[0] and mode not in frozen_at:
                frozen_at[mode] = float(speed[k])
        out[mode] = np.array(values)
    return speed, out, frozen_at


def main(argv: list[str] | None = None) -> int:
    """Draw both figures and write ``summary.md``; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer points (docs build)")
    parser.add_argument("--output", type=Path, default=Path("out/compare_laws"))
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)

    rates = np.logspace(-10, -1, 19 if args.quick else 46)
    curves = flow_curves(rates, evp_steps=200 if args.quick else 400)
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for name, values in curves.items():
        style = "s--" if "linear" in name else ("^:" if "elastic" in name else "o-")
        ax.semilogx(rates, values, style, ms=4, label=name)
    ax.axhline(-1.0, color="k", lw=0.8)
    ax.axhline(-0.5, color="k", lw=0.8, ls="--")
    ax.set_xlabel("isotropic compression rate a (1/s)")
    ax.set_ylabel("sigma_xx / P")
    ax.set_ylim(-1.6, 0.05)
    ax.set_title("Flow curves: plastic (-P) above the cap, viscous towards -P/2 below")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(args.output / "laws_flow_curves.png", dpi=110)
    plt.close(fig)

    speed, histories, frozen_at = stopping_parcel(120 if args.quick else 400)
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for mode, values in histories.items():
        ax.plot(speed * 1000, values, "-", label=f"stoppage = {mode!r}")
    ax.invert_xaxis()
    ax.set_xlabel("parcel speed (mm/s), decreasing to rest")
    ax.set_ylabel("sigma_xx / P")
    ax.set_title("A parcel coming to rest: what eq. 50 freezes")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output / "laws_stopping_parcel.png", dpi=110)
    plt.close(fig)

    fast = int(np.argmin(np.abs(np.log10(rates) + 2.0)))  # a = 1e-2 1/s
    lines = [
        f"| law | sigma_xx / P at a = {rates[fast]:.0e} 1/s | at a = {rates[0]:.0e} 1/s |",
        "|---|---|---|",
    ]
    for name, values in curves.items():
        lines.append(f"| {name} | {values[fast]:+.3f} | {values[0]:+.3f} |")
    lines += [
        "",
        "| stoppage mode | sigma_xx / P at rest | froze at speed (mm/s) |",
        "|---|---|---|",
    ]
    for mode, values in histories.items():
        at = f"{frozen_at[mode] * 1000:.2f}" if mode in frozen_at else "never"
        lines.append(f"| {mode} | {values[-1]:+.3f} | {at} |")
    summary = "\n".join(lines) + "\n"
    (args.output / "summary.md").write_text(summary)
    print(summary)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
