"""Constitutive laws: at a material point, and inside a jam held by a boom.

Compares the registered laws (Hibler's viscous-plastic law with and without the
critical stoppage of eq. 50, the linear viscous law, the elastic-viscous-plastic law)
in two settings. Ice strength P = 1000 Pa in the material-point part.

**At a material point** (no simulation):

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

**Inside a jam** (one simulation per law): the small static jam of tutorial 5 -- a
channel 800 m x 100 m, a boom at x = 700 m, 96 parcels of 25 m (t_io = 0.2 m, N = 0.6)
filling x = 100-700 m, current 0.6 m/s, C_w = 0.02, no bank friction (images, at
least l/2 deep), the Gaussian in a 6l x 6l window (the Fig. 3 case's remedy for
pitfall 7), implicit velocity step, zig-zag damping 20 s -- run for the same time with
each law:

* ``VP + stoppage``: viscous-plastic, ``delta_min`` = 1e-7 1/s, stoppage freezing
  -P I (the Fig. 3 case's law);
* ``plain VP``: the same law without stoppage (the capped law). Its rest stress is
  -P/2 only once the strain rates have fallen below ``delta_min``; with 1e-7 1/s it is
  still plastic (-P) when the jam meets the rest criterion, so over this time it ends
  like the stoppage run and creeps towards the -P/2 jam only over far longer times.
  The stoppage is what holds -P for good;
* ``linear viscous``: constant ``zeta`` = 1e6 Pa s (the law's default), eta = zeta/4;
* ``EVP``: Hunke & Dukowicz, elastic time scale 30 s, ``delta_min`` = 1e-9 1/s.

Measures (as in the Fig. 3 case): the jam head from the two upstream-most rows, the
jam length against eq. 47, the relative L2 error of the parcel thicknesses over the
jam body (one parcel size off the head and the boom) against eq. 47 (rest stress -P)
and against the same balance with -P/2, the median sigma_xx / P over the body, and
the largest and median parcel speed over time (the rest criterion of the
verification cases is 0.5 mm/s). Figures: width-averaged thickness profiles against
both theories; speeds over time. ``--quick`` runs the jams at Courant number 1.0 for
2500 s, the full comparison at 0.5 for 4000 s.

Run: ``PYTHONPATH=. python verification/compare_laws.py [--quick] [--output DIR]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from riverice import analytic  # noqa: E402
from riverice.boundaries.images import ImageBoundary  # noqa: E402
from riverice.forces import ExternalForces  # noqa: E402
from riverice.geometry.channel import Channel  # noqa: E402
from riverice.hydro.prescribed import UniformCurrent  # noqa: E402
from riverice.integrators import INTEGRATORS  # noqa: E402
from riverice.kernels.gaussian import Gaussian  # noqa: E402
from riverice.laws import (  # noqa: E402
    ElasticViscousPlasticLaw,
    LinearViscousLaw,
    StrainRates,
    ViscousPlasticLaw,
)
from riverice.parcels import Parcels  # noqa: E402
from riverice.simulation import Simulation, lattice_parcels  # noqa: E402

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


# ----------------------------------------------------------------------- in a jam

JAM = dict(length=800.0, width=100.0, boom_x=700.0, fill_from=100.0, size=25.0, t_io=0.2,
           concentration=0.6, current=0.6, c_w=0.02, kernel_truncation=3.0)
"""The small jam of tutorial 5 (SI units): no bank friction, ice filling 100-700 m.

``kernel_truncation`` is the half-width of the Gaussian's square window in units
of l: 3 (a 6l x 6l window) as in the Fig. 3 case, whose docstring shows that the
paper's 4l x 4l window leaves parcels near the boom rattling (pitfall 7)."""


def jam_laws() -> dict[str, object]:
    """The laws compared in the jam (module docstring), by label."""
    return {
        "VP + stoppage (-P I)": ViscousPlasticLaw(delta_min=1e-7, stoppage="isotropic",
                                                  release="never"),
        "plain VP (capped, no stoppage)": ViscousPlasticLaw(delta_min=1e-7, stoppage="off"),
        "linear viscous (zeta = 1e6 Pa s)": LinearViscousLaw(zeta=1e6),
        "EVP (T = 30 s)": ElasticViscousPlasticLaw(),
    }


def run_jam(law, t_max: float, courant: float) -> dict:
    """Simulate the :data:`JAM` with ``law`` for ``t_max`` s; return measures and histories."""
    j = JAM
    channel = Channel.straight(j["length"], j["width"], booms_at=(j["boom_x"],))
    parcels = lattice_parcels(j["fill_from"], j["boom_x"], 0.0, j["width"], j["size"],
                              j["t_io"], j["concentration"])
    sim = Simulation(
        parcels, channel, law=law, kernel=Gaussian(truncation=j["kernel_truncation"]),
        integrator=INTEGRATORS.create("leapfrog-implicit", courant=courant),
        boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.5),
        hydrodynamics=UniformCurrent((j["current"], 0.0)),
        forces=ExternalForces(water_drag_coefficient=j["c_w"]), damping_time=20.0,
    )
    speeds = []

    def record(s: Simulation) -> None:
        v = np.hypot(s.parcels.velocity[:, 0], s.parcels.velocity[:, 1])
        speeds.append((s.time, float(v.max()), float(np.median(v))))

    start = time.perf_counter()
    sim.run(t_max, observers=[record])
    out = measure_jam(sim)
    out.update(speeds=np.array(speeds), steps=sim.step_count,
               wall_time=time.perf_counter() - start)
    return out


def measure_jam(sim: Simulation) -> dict:
    """Head, length, profile and errors against eq. 47 (-P) and the -P/2 balance (SI)."""
    j = JAM
    p = sim.parcels
    across = max(1, round(j["width"] / j["size"]))
    x_sorted = np.sort(p.position[:, 0])
    row1, row2 = x_sorted[:across].mean(), x_sorted[across:2 * across].mean()
    head = row1 - 0.5 * (row2 - row1)
    length = j["boom_x"] - head
    xj = p.position[:, 0] - head
    body = (xj >= j["size"]) & (xj <= length - j["size"])
    theory = dict(t_io=j["t_io"], v_water=j["current"], c_w=j["c_w"])
    volume = analytic.ice_volume_per_width(j["concentration"], j["t_io"],
                                           j["boom_x"] - j["fill_from"])
    out = dict(head=head, length=length, xj=xj, thickness=p.thickness.copy())
    for key, factor in (("eq47", 1.0), ("half", 0.5)):
        t_th = analytic.jam_thickness_eq47(np.clip(xj[body], 0.0, None),
                                           rest_stress_factor=factor, **theory)
        out[f"l2_{key}"] = float(np.sqrt(np.sum((p.thickness[body] - t_th) ** 2)
                                         / np.sum(t_th**2)))
        out[f"length_{key}"] = analytic.jam_length_eq47(volume, rest_stress_factor=factor,
                                                        **theory)[0]
    out["length_error"] = length / out["length_eq47"] - 1.0
    out["sxx_over_p"] = float(np.median(p.sxx[body] / p.pressure[body]))
    return out


def plot_jams(path: Path, jams: dict[str, dict]) -> None:
    """Width-averaged thickness profiles of every law against eq. 47 and the -P/2 balance."""
    j = JAM
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, r in jams.items():
        bins = np.arange(0.0, r["length"] + j["size"], j["size"] / 2)
        k = np.digitize(r["xj"], bins)
        prof = np.array([(r["xj"][k == b].mean(), r["thickness"][k == b].mean())
                         for b in np.unique(k)])
        ax.plot(*prof.T, "o-", ms=3, label=f"{name}: L2 {100 * r['l2_eq47']:.1f} %")
    ref = next(iter(jams.values()))
    theory = dict(t_io=j["t_io"], v_water=j["current"], c_w=j["c_w"])
    for key, factor, style, label in (("eq47", 1.0, "k-", "eq. 47 (rest stress -P)"),
                                      ("half", 0.5, "k--", "same balance, rest stress -P/2")):
        xs = np.linspace(0.0, ref[f"length_{key}"], 200)
        ax.plot(xs, analytic.jam_thickness_eq47(xs, rest_stress_factor=factor, **theory),
                style, lw=1.5, label=f"{label}: L = {ref[f'length_{key}']:.0f} m")
    ax.set(xlabel="distance from the jam head x_j (m)", ylabel="width-averaged thickness (m)",
           title="One jam, four laws (L2 against eq. 47)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_speeds(path: Path, jams: dict[str, dict]) -> None:
    """Largest and median parcel speed over time, per law (log scale)."""
    fig, ax = plt.subplots(figsize=(8, 4.2))
    for name, r in jams.items():
        t, vmax, vmed = r["speeds"].T
        (line,) = ax.semilogy(t, vmax, lw=1, label=f"{name}: largest")
        ax.semilogy(t, vmed, "--", lw=1, color=line.get_color(), label="median")
    ax.axhline(5e-4, color="k", lw=0.8)
    ax.text(50.0, 6e-4, "rest criterion 0.5 mm/s", fontsize=7)
    ax.set(xlabel="time (s)", ylabel="parcel speed (m/s)",
           title="Does the jam come to rest?")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def jam_table(jams: dict[str, dict]) -> list[str]:
    """Markdown rows of the jam comparison."""
    ref = next(iter(jams.values()))
    lines = [
        f"Jam comparison (eq. 47: L = {ref['length_eq47']:.0f} m; rest stress -P/2: "
        f"L = {ref['length_half']:.0f} m).",
        "",
        "| law | jam length (m) | vs eq. 47 | L2 vs eq. 47 | L2 vs -P/2 balance | "
        "median sigma_xx / P | largest / median speed at the end (mm/s) | steps | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in jams.items():
        _, vmax, vmed = r["speeds"][-1]
        lines.append(
            f"| {name} | {r['length']:.0f} | {100 * r['length_error']:+.1f} % | "
            f"{100 * r['l2_eq47']:.1f} % | {100 * r['l2_half']:.1f} % | {r['sxx_over_p']:+.2f} | "
            f"{1000 * vmax:.1f} / {1000 * vmed:.1f} | {r['steps']} | {r['wall_time']:.0f} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    """Draw both figures and write ``summary.md``; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer points (docs build)")
    parser.add_argument("--output", type=Path, default=Path("out/compare_laws"),
                        help="folder for the figures and the tables (default: "
                        "out/compare_laws, relative to the current folder)")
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
    t_max, courant = (2500.0, 1.0) if args.quick else (4000.0, 0.5)
    jams = {name: run_jam(law, t_max, courant) for name, law in jam_laws().items()}
    plot_jams(args.output / "laws_in_a_jam_profiles.png", jams)
    plot_speeds(args.output / "laws_in_a_jam_speeds.png", jams)
    lines += ["", f"After {t_max:.0f} s of simulated time, Courant number {courant}.", ""]
    lines += jam_table(jams)
    summary = "\n".join(lines) + "\n"
    (args.output / "summary.md").write_text(summary)
    print(summary)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
