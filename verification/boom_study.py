"""Ice-boom feasibility study on a Missouri-like reach (the paper's section 5).

Usage::

    PYTHONPATH=$PWD python verification/boom_study.py base --hours 14 --out OUT
    PYTHONPATH=$PWD python verification/boom_study.py base --hours 2 --parcel-size 80 --out OUT
    PYTHONPATH=$PWD python verification/boom_study.py feasibility --hours 2 --out OUT

``base``: the paper's base run (boom 100 % effective, no entrainment, no
erosion), writing the analogues of Figs. 7-11 into ``OUT``:

* ``fig7-9_thickness_<h>h.png`` thickness maps behind the boom at 8, 10, 14 h
  (those reached by the run);
* ``fig_grounded.png`` grounded parcels at the end and the grounded area over time;
* ``fig10_water_surface.png`` water-surface profiles along the reach, with ice
  (at the end) and without (the ice-free steady state);
* ``fig11_boom_load_distribution.png`` boom load across the channel over time;
* ``fig_boom_load_series.png`` maximum and mean boom load over time;
* ``results.json`` every number quoted in the docs: peak load, toe thickness,
  grounded fraction, stage rise, the static-jam check, wall times, parcel
  count, and the split of wall time between ice, hydrodynamics and coupling.

``feasibility``: the sweep (riverice.sweep, on Dask) at 566 and 850 m^3/s with
entrainment and erosion on and the boom limit at its design load.

The reach is a reconstruction (see verification/missouri_reach.py).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import missouri_reach as reach  # noqa: E402

from riverice.processes import (  # noqa: E402
    BoomLimit,
    Entrainment,
    UnderIceErosion,
    static_boom_load,
)
from riverice.sweep.metrics import RunMetrics  # noqa: E402

HOUR = 3600.0


class Timed:
    """Wall-time accumulator for wrapped callables (the ice/hydro/coupling split)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    def wrap(self, name: str, fn):
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - t0

        return timed


def build(params: reach.ReachParameters, *, spacing: float = 50.0, n_across: int = 8,
          parcel_size: float = 50.0, t_io: float = 0.3, inflow_concentration: float = 0.6,
          bed_friction: float = 1.04, bank_friction: float = 1.04, spin_up_hours: float = 4.0,
          timer: Timed | None = None, coupling_interval: float | None = None):
    """The coupled simulation of the reach, started from the ice-free steady state.

    Returns ``(sim, hydro, info)``; ``info`` holds the spin-up numbers and the
    ice-free water-surface profile.
    """
    from riverice import simulation as simulation_module  # noqa: I001 (order flips on merge)
    from riverice.boundaries.images import ImageBoundary
    from riverice.forces import ExternalForces
    from riverice.geometry.channel import Boom, Channel
    from riverice.inflow import IceInflow
    from riverice.laws import ViscousPlasticLaw
    from riverice.parcels import Parcels

    Simulation = simulation_module.Simulation

    mesh, n_along = reach.reach_mesh(params, spacing=spacing, n_across=n_across)
    hydro = reach.open_water_model(params, mesh)
    t0 = time.perf_counter()
    converged, steps, residual = reach.spin_up(hydro, max_time=spin_up_hours * HOUR)
    spin_wall = time.perf_counter() - t0
    hydro.time = 0.0
    _hold_water_step(hydro)
    left, right, boom_line = reach.banks_and_boom(params, stations=n_along + 1)
    channel = Channel(left, right, [Boom(boom_line, name="RM16", n_bins=10)])
    empty = Parcels.from_arrays(np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros(0),
                                np.zeros(0))
    law = ViscousPlasticLaw(delta_min=1e-7, stoppage="isotropic", release="never")
    inflow = IceInflow(params.ice_discharge, inflow_concentration, t_io, parcel_size)
    sim = Simulation(
        empty, channel, law=law, integrator="leapfrog-implicit",
        boundary=ImageBoundary(friction_coefficient=bank_friction),
        hydrodynamics=hydro,
        forces=ExternalForces(water_drag_coefficient=0.02, bed_friction_coefficient=bed_friction),
        inflow=inflow, damping_time=60.0,
    )
    profile_s = np.linspace(0.0, params.length, 226)
    centre = _centre_points(params, profile_s)
    info = {
        "spin_up": {"converged": bool(converged), "steps": int(steps), "residual": residual,
                    "wall_time_s": spin_wall,
                    "boundary_discharge": hydro.boundary_discharge()},
        "profile_s": profile_s, "ice_free_stage": hydro.sample(centre, 0.0).eta.copy(),
        "mesh_nodes": int(mesh.n_nodes), "n_along": n_along,
    }
    if timer is not None:
        import riverice.hydro.fem as fem

        fem.ice_cover_from_parcels = timer.wrap("coupling: parcels -> nodes",
                                                fem.ice_cover_from_parcels)
        hydro.sample = timer.wrap("coupling: sample water at parcels", hydro.sample)
        hydro.step = timer.wrap("hydrodynamics: water steps", hydro.step)
        sim.step = timer.wrap("total step", sim.step)
    return sim, hydro, info


def _hold_water_step(hydro, margin: float = 0.7) -> None:
    """Work around a time-step ratchet in ``FiniteElementShallowWater.run`` (reported).

    ``run`` shortens its last step to land on the coupling time and then keeps
    the shortened step as its "previous step" for the next call, so with one
    call per ice step the water step shrinks call after call (measured on this
    reach: 36 water steps per 60 s at the first call, 675 at the twelfth, the
    stability limit staying at 1.93 s). Here each coupling call transfers the
    ice cover, then fixes the water step at ``margin`` x the stability limit of
    the new state; should the limit fall below that step within the call, the
    step is halved and the call continues (``step`` checks before it changes
    anything). Same arithmetic as ``advance`` otherwise.
    """
    import riverice.hydro.fem as fem

    def advance_with_fixed_step(dt, parcels=None):
        if parcels is not None:
            hydro.set_ice_cover(fem.ice_cover_from_parcels(
                hydro.mesh, parcels, max_concentration=hydro.max_concentration))
        hydro.fixed_time_step = None
        hydro.fixed_time_step = margin * hydro.stable_time_step()
        until = hydro.time + dt
        for _ in range(20):
            try:
                hydro.run(until)
                return
            except ValueError as exc:
                if "stability limit" not in str(exc):
                    raise
                hydro.fixed_time_step *= 0.5
        hydro.run(until)

    hydro.advance = advance_with_fixed_step


def _centre_points(params, s):
    c = reach.centreline(params)
    seg = np.hypot(*np.diff(c, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    return np.column_stack([np.interp(s, cum, c[:, 0]), np.interp(s, cum, c[:, 1])])


class Recorder:
    """Observer: snapshots at given times, grounded area and parcel count over time."""

    def __init__(self, snapshot_times, every: float = 120.0) -> None:
        self.snapshot_times = sorted(snapshot_times)
        self.snapshots: dict[float, dict[str, np.ndarray]] = {}
        self.every = every
        self._next = 0.0
        self.series: list[tuple[float, int, float, float]] = []
        self.peak_parcels = 0
        self.wall0 = time.perf_counter()

    def __call__(self, sim) -> None:
        p = sim.parcels
        self.peak_parcels = max(self.peak_parcels, p.n)
        for ts in self.snapshot_times:
            if ts not in self.snapshots and sim.time >= ts - 1e-6 and not any(
                    abs(v["time"] - sim.time) < 1e-6 for v in self.snapshots.values()):
                self.snapshots[ts] = {"x": p.position[:, 0].copy(), "y": p.position[:, 1].copy(),
                                      "t": p.thickness.copy(), "grounded": p.grounded.copy(),
                                      "time": sim.time}
        if sim.time >= self._next:
            if int(self._next) % 600 == 0:
                print(f"t = {sim.time / HOUR:6.2f} h  parcels {p.n:5d}  steps {sim.step_count}  "
                      f"wall {time.perf_counter() - self.wall0:7.1f} s", flush=True)
            area = p.mass / np.maximum(p.density, 1e-12)
            self.series.append((sim.time, p.n, float(area[p.grounded].sum()),
                                float(p.thickness.max()) if p.n else 0.0))
            self._next += self.every


def run_case(params: reach.ReachParameters, hours: float, out: Path, *,
             entrainment: bool = False, erosion: bool = False, boom_limit: float | None = None,
             profile: bool = False, figures: bool = True, max_wall: float = math.inf,
             **build_kw) -> dict[str, Any]:
    """Run one case for ``hours`` simulated hours; write figures and results.json to ``out``.

    ``max_wall``: stop (and report what was reached) after this many seconds of wall time.
    """
    out.mkdir(parents=True, exist_ok=True)
    timer = Timed()
    t_build = time.perf_counter()
    sim, hydro, info = build(params, timer=timer, **build_kw)
    build_wall = time.perf_counter() - t_build
    processes = [Entrainment(enabled=entrainment), UnderIceErosion(enabled=erosion),
                 BoomLimit(enabled=boom_limit is not None,
                           design_load=boom_limit if boom_limit else 1.0)]
    metrics = RunMetrics()
    snap_times = [h * HOUR for h in (8.0, 10.0, 14.0) if h <= hours + 1e-9]
    if hours * HOUR not in snap_times:
        snap_times.append(hours * HOUR)
    rec = Recorder(snap_times)
    metrics.start(sim)
    observers = [*processes, metrics, rec]
    t0 = time.perf_counter()
    profiler = None
    if profile:
        from pyinstrument import Profiler

        profiler = Profiler()
        profiler.start()
    error = ""
    try:
        sim.run(hours * HOUR, observers=observers,
                stop_when=lambda s: time.perf_counter() - t0 > max_wall)
    except Exception as exc:  # keep what was obtained; report the failure
        error = f"{type(exc).__name__}: {exc}"
    wall = time.perf_counter() - t0
    rec.snapshot_times.append(sim.time)  # the final state is always mapped
    rec(sim)
    if profiler is not None:
        profiler.stop()
        (out / "profile.txt").write_text(profiler.output_text(unicode=False, color=False))
    boom = sim.channel.booms[0] if sim.channel.booms else processes[2].removed_booms[0]
    times, loads = boom.load_series()
    centre = _centre_points(params, info["profile_s"])
    stage_ice = hydro.sample(centre, sim.time).eta.copy()
    passed = sum(pr.removed_mass for pr in processes[:2]) / sim.rho_ice
    m = metrics.result(sim, passed_by_processes=passed, extra_booms=processes[2].removed_booms)
    # static jam check: toe thickness = mean thickness of parcels within 2 parcel sizes of the boom
    p = sim.parcels
    size = build_kw.get("parcel_size", 50.0)
    near = np.zeros(p.n, dtype=bool)
    if p.n:
        proj = boom.line.project(p.position)
        near = proj.distance < 2.0 * size
    toe = float(p.thickness[near].mean()) if near.any() else float("nan")
    mean_load = loads.mean(axis=1) if loads.size else np.zeros(0)
    final_mean = float(np.mean(mean_load[-max(1, len(mean_load) // 20):])) if loads.size else 0.0
    static = static_boom_load(toe) if math.isfinite(toe) else float("nan")
    split = dict(timer.seconds)
    total = split.get("total step", wall)
    hyd = split.get("hydrodynamics: water steps", 0.0)
    cpl = split.get("coupling: parcels -> nodes", 0.0) + split.get(
        "coupling: sample water at parcels", 0.0)
    results = {
        "what_ran": {"hours_requested": hours, "max_wall_s": max_wall,
                     "stopped_by_wall_limit": bool(sim.time < hours * HOUR - 1e-6
                                                   and not error),
                     "entrainment": entrainment, "erosion": erosion,
                     "boom_limit_N_per_m": boom_limit, **{k: v for k, v in build_kw.items()}},
        "error": error,
        "simulated_time_s": sim.time, "steps": sim.step_count,
        "wall_time_run_s": wall, "wall_time_build_and_spin_up_s": build_wall,
        "spin_up": info["spin_up"], "mesh_nodes": info["mesh_nodes"],
        "peak_parcels": rec.peak_parcels, "final_parcels": int(p.n),
        "time_split_s": {"ice (SPH step minus water and coupling)": total - hyd - cpl,
                         "hydrodynamics (FE water steps)": hyd, "coupling": cpl,
                         "details": split},
        "metrics": m,
        "max_boom_load_bin_N_per_m": m["max_boom_load"],
        "max_mean_boom_load_N_per_m": float(mean_load.max()) if mean_load.size else 0.0,
        "final_mean_boom_load_N_per_m": final_mean,
        "toe_thickness_m": toe,
        "static_load_at_toe_N_per_m": static,
        "ratio_simulated_mean_to_static": final_mean / static if static > 0 else float("nan"),
        "grounded_fraction_near_boom": float(p.grounded[near].mean()) if near.any() else 0.0,
        "stage_rise_profile_max_m": float(np.max(stage_ice - info["ice_free_stage"])),
        "mass_out_kg": sim.state.mass_out, "mass_in_kg": sim.state.mass_in,
        "process_events": {pr.name: pr.events[:20] for pr in processes},
        "process_removed_volume_m3": {pr.name: pr.removed_mass / sim.rho_ice
                                      for pr in processes},
    }
    (out / "results.json").write_text(json.dumps(_clean(results), indent=2))
    np.savez(out / "series.npz", load_times=times, loads=loads, series=np.array(rec.series),
             profile_s=info["profile_s"], stage_ice=stage_ice,
             stage_free=info["ice_free_stage"])
    if figures:
        _figures(out, params, rec, times, loads, info, stage_ice, sim)
    return results


def _clean(x):
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x


def _figures(out, params, rec, times, loads, info, stage_ice, sim) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    left, right, boom_line = reach.banks_and_boom(params)
    c = boom_line.mean(axis=0)
    for _ts, snap in sorted(rec.snapshots.items()):
        fig, ax = plt.subplots(figsize=(9, 4.5))
        ax.plot(left[:, 0], left[:, 1], "k-", lw=0.8)
        ax.plot(right[:, 0], right[:, 1], "k-", lw=0.8)
        ax.plot(boom_line[:, 0], boom_line[:, 1], "r-", lw=2, label="boom (RM 16)")
        sc = ax.scatter(snap["x"], snap["y"], c=snap["t"], s=6, cmap="viridis")
        fig.colorbar(sc, ax=ax, label="ice thickness (m)")
        ax.set_xlim(c[0] - 3500, c[0] + 500)
        ax.set_ylim(c[1] - 1200, c[1] + 800)
        ax.set_aspect("equal")
        ax.set_title(f"Ice thickness behind the boom, t = {snap['time'] / HOUR:.1f} h "
                     "(reconstructed reach)")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(loc="lower left", fontsize=8)
        fig.tight_layout()
        fig.savefig(out / f"fig7-9_thickness_{snap['time'] / HOUR:.0f}h.png", dpi=110)
        plt.close(fig)
    series = np.array(rec.series) if rec.series else np.zeros((0, 4))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    p = sim.parcels
    a1.plot(left[:, 0], left[:, 1], "k-", lw=0.8)
    a1.plot(right[:, 0], right[:, 1], "k-", lw=0.8)
    a1.plot(boom_line[:, 0], boom_line[:, 1], "r-", lw=2)
    a1.scatter(p.position[~p.grounded, 0], p.position[~p.grounded, 1], s=4, c="tab:blue",
               label="floating")
    a1.scatter(p.position[p.grounded, 0], p.position[p.grounded, 1], s=6, c="tab:brown",
               label="grounded")
    a1.set_xlim(c[0] - 3500, c[0] + 500)
    a1.set_ylim(c[1] - 1200, c[1] + 800)
    a1.set_aspect("equal")
    a1.legend(fontsize=8)
    a1.set_title(f"Grounded ice at t = {sim.time / HOUR:.1f} h")
    if series.size:
        a2.plot(series[:, 0] / HOUR, series[:, 2] / 1e4, "tab:brown")
    a2.set_xlabel("time (h)")
    a2.set_ylabel("grounded area (ha)")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig_grounded.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    rm = 20.0 - info["profile_s"] / reach.MILE
    ax.plot(rm, info["ice_free_stage"], "b--", label="without ice (steady, 566 m$^3$/s)")
    ax.plot(rm, stage_ice, "k-", label=f"with ice, t = {sim.time / HOUR:.1f} h")
    ax.axvline(16.0, color="r", lw=1, label="boom (RM 16)")
    ax.invert_xaxis()
    ax.set_xlabel("river mile")
    ax.set_ylabel("water-surface elevation (m)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig10_water_surface.png", dpi=110)
    plt.close(fig)

    if loads.size:
        fig, ax = plt.subplots(figsize=(8, 4))
        edges = np.linspace(0.0, 1.0, loads.shape[1] + 1)
        mid = 0.5 * (edges[:-1] + edges[1:]) * params.width
        for frac in (0.25, 0.5, 0.75, 1.0):
            k = min(len(times) - 1, int(frac * (len(times) - 1)))
            lo = max(0, k - 50)
            ax.plot(mid, loads[lo:k + 1].mean(axis=0) / 1e3, marker="o",
                    label=f"t = {times[k] / HOUR:.1f} h")
        ax.set_xlabel("distance along the boom from the right bank (m)")
        ax.set_ylabel("boom load (kN/m)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        ax.set_title("Boom load across the channel (means over the last 50 records)")
        fig.tight_layout()
        fig.savefig(out / "fig11_boom_load_distribution.png", dpi=110)
        plt.close(fig)
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.plot(times / HOUR, loads.max(axis=1) / 1e3, lw=0.6, label="largest bin")
        ax.plot(times / HOUR, loads.mean(axis=1) / 1e3, lw=1.0, label="mean across the boom")
        ax.axhspan(40, 50, color="orange", alpha=0.2, label="paper: 40-50 kN/m")
        ax.set_xlabel("time (h)")
        ax.set_ylabel("boom load (kN/m)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / "fig_boom_load_series.png", dpi=110)
        plt.close(fig)


# ------------------------------------------------------------------ sweep member
class BoomStudyMember:
    """Sweep member: one coupled run of the reach (``riverice.sweep`` member protocol).

    Keys understood in the member's parameters: ``hydraulics.discharge`` (m^3/s),
    ``hydraulics.manning_ice``, ``processes.entrainment`` / ``processes.erosion``
    (bool), ``processes.boom_limit`` (design load N/m, 0 = 100 % effective).
    """

    def __init__(self, hours: float, max_wall: float = math.inf, **build_kw) -> None:
        self.hours = float(hours)
        self.max_wall = float(max_wall)
        self.build_kw = build_kw

    def __call__(self, member, folder):
        from dataclasses import replace

        kv = member.as_dict()
        params = replace(reach.ReachParameters(),
                         discharge=float(kv.get("hydraulics.discharge", 566.0)),
                         manning_ice=float(kv.get("hydraulics.manning_ice", 0.02)))
        limit = float(kv.get("processes.boom_limit", 0.0))
        res = run_case(params, self.hours, Path(folder),
                       entrainment=bool(kv.get("processes.entrainment", False)),
                       erosion=bool(kv.get("processes.erosion", False)),
                       boom_limit=limit if limit > 0 else None, max_wall=self.max_wall,
                       **self.build_kw)
        if res["error"]:
            raise RuntimeError(res["error"])
        m = dict(res["metrics"])
        m["toe_thickness"] = res["toe_thickness_m"]
        m["entrained_m3"] = res["process_removed_volume_m3"]["entrainment"]
        m["eroded_m3"] = res["process_removed_volume_m3"]["erosion"]
        m["wall_time_run"] = res["wall_time_run_s"]
        return m


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", choices=["base", "feasibility"])
    ap.add_argument("--hours", type=float, default=14.0)
    ap.add_argument("--parcel-size", type=float, default=50.0)
    ap.add_argument("--spacing", type=float, default=50.0)
    ap.add_argument("--n-across", type=int, default=8)
    ap.add_argument("--spin-up-hours", type=float, default=4.0)
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--boom-limits", default="0",
                    help="comma-separated design loads of the boom, N/m (0 = 100 %% effective)")
    ap.add_argument("--discharges", default="566,850", help="comma-separated, m^3/s")
    ap.add_argument("--max-wall", type=float, default=math.inf,
                    help="stop a run after this many wall-clock seconds (results still written)")
    ap.add_argument("--out", type=Path, default=Path("boom-study-output"))
    args = ap.parse_args(argv)
    kw = dict(parcel_size=args.parcel_size, spacing=args.spacing, n_across=args.n_across,
              spin_up_hours=args.spin_up_hours)
    if args.case == "base":
        res = run_case(reach.ReachParameters(), args.hours, args.out, profile=args.profile,
                       max_wall=args.max_wall, **kw)
        print(json.dumps(_clean({k: v for k, v in res.items() if k != "process_events"}),
                         indent=2))
        return 0 if not res["error"] else 3
    from riverice.sweep import parse_vary, run_sweep, sweep_members

    # workers must import this module: put verification/ on their path
    here = str(Path(__file__).resolve().parent)
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [here, *[p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]])
    members = sweep_members([
        parse_vary(f"hydraulics.discharge={args.discharges}"),
        parse_vary("processes.entrainment=true"),
        parse_vary("processes.erosion=true"),
        parse_vary(f"processes.boom_limit={args.boom_limits}"),
    ])
    result = run_sweep(members, BoomStudyMember(args.hours, max_wall=args.max_wall, **kw),
                       args.out,
                       workers=args.workers,
                       on_result=lambda r: print(r.status, r.member.name, r.error, flush=True))
    print(f"summary: {result.summary_csv}")
    return 0 if not result.failed else 4


if __name__ == "__main__":
    sys.exit(main())
