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
import functools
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
        @functools.wraps(fn)  # keeps the signature (the runner looks for ``max_dt``)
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
        inflow=inflow, damping_time=60.0, coupling_interval=coupling_interval,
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


def _hold_water_step(hydro, margin: float = 0.7, refresh: int = 10) -> None:
    """Water stepping of a coupling call: after the ice cover is transferred, steps of
    ``margin`` x the stability limit, the limit re-evaluated every ``refresh`` steps.

    The model's own stepping (``FiniteElementShallowWater.run``: 0.9 x a limit
    re-evaluated every 10 steps, the evaluation not tied to a change of the ice
    cover) drives the depth on the reconstructed bar negative at t = 3.9 h of
    the base run (``NegativeDepthError`` at x, y = 6520, 645 m): a new ice cover
    can lower the limit by two orders of magnitude (measured: from 1.3 s to
    0.011 s, a node whose lower layer becomes thin while its discharge is still
    that of open water) and the stale limit is used for up to 10 steps. Here
    the limit is evaluated right after the transfer. The previous version of
    this function held that first step for the whole call, so a transient
    spike made every water step of the call 100 times too short (measured: one
    13-s call in 4 took 1744 water steps instead of 15; most of the hydro time
    of the jam phase); re-evaluating every ``refresh`` steps lets the step grow
    back as soon as the spike has passed. Each change of the step restarts the
    leapfrog with a forward-Euler step (at most one in ``refresh``). Should
    the limit fall below the step within a chunk, the step is halved (``step``
    checks before it changes anything).
    """
    import riverice.hydro.fem as fem

    def advance_in_chunks(dt, parcels=None):
        if parcels is not None:
            hydro.set_ice_cover(fem.ice_cover_from_parcels(
                hydro.mesh, parcels, max_concentration=hydro.max_concentration))
        until = hydro.time + dt
        tol = 1e-12 * max(1.0, abs(until))
        while until - hydro.time > tol:
            hydro.fixed_time_step = None
            step = margin * hydro.stable_time_step()
            remaining = until - hydro.time
            # land on ``until`` in equal steps when it is within reach of this chunk
            chunk = remaining if remaining <= refresh * step * (1 + 1e-9) else refresh * step
            hydro.fixed_time_step = chunk / max(1, math.ceil(chunk / step * (1 - 1e-9)))
            for _ in range(20):
                try:
                    hydro.run(hydro.time + chunk)
                    break
                except ValueError as exc:
                    if "stability limit" not in str(exc):
                        raise
                    hydro.fixed_time_step *= 0.5
                    chunk = min(chunk, until - hydro.time)
            else:
                hydro.run(hydro.time + chunk)
        hydro.fixed_time_step = None

    hydro.advance = advance_in_chunks


def _centre_points(params, s):
    c = reach.centreline(params)
    seg = np.hypot(*np.diff(c, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    return np.column_stack([np.interp(s, cum, c[:, 0]), np.interp(s, cum, c[:, 1])])


class Recorder:
    """Observer: snapshots at given times, grounded area and parcel count over time."""

    def __init__(self, snapshot_times, every: float = 120.0, profile_points=None) -> None:
        self.snapshot_times = sorted(snapshot_times)
        self.profile_points = profile_points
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
                if self.profile_points is not None:  # water-surface profile (Fig. 10)
                    self.snapshots[ts]["eta"] = sim.hydrodynamics.sample(
                        self.profile_points, sim.time).eta.copy()
        if sim.time >= self._next:
            if int(self._next) % 600 == 0:
                print(f"t = {sim.time / HOUR:6.2f} h  parcels {p.n:5d}  steps {sim.step_count}  "
                      f"wall {time.perf_counter() - self.wall0:7.1f} s", flush=True)
            area = p.mass / np.maximum(p.density, 1e-12)
            self.series.append((sim.time, p.n, float(area[p.grounded].sum()),
                                float(p.thickness.max()) if p.n else 0.0))
            self._next += self.every


class _ProfileFrom:
    """Observer: switch the profiler on once the simulated time passes ``from_time`` (s)."""

    def __init__(self, profiler, from_time: float) -> None:
        self.profiler = profiler
        self.from_time = from_time  # not ``start``: the runner calls an observer's start()
        self.on = False

    def __call__(self, sim) -> None:
        if not self.on and sim.time >= self.from_time:
            self.profiler.enable()
            self.on = True


def study_scenario(hours: float, overrides=()) -> Any:
    """The ``missouri`` built-in scenario with ``time.end = hours`` and ``overrides``.

    Its data drive a study run: flows and n_i (``hydraulics.*``), the ice
    (``ice.*``), the processes (``processes.*``), the coupling interval and the
    output and checkpoint intervals (``time.*``, ``output.*``); the mesh is the
    reconstructed reach of ``missouri_reach`` (not the scenario's plane bed).
    """
    from riverice.scenario import load_scenario

    # the study's bed friction (an assumption: the paper gives none) on its own mesh; the
    # built-in scenario keeps it off (see missouri.toml)
    return load_scenario("missouri", [f"time.end={hours * HOUR!r}", "ice.initial_cover=false",
                                      "output.figures=false", "ice.bed_friction=1.04",
                                      *overrides])


def _params_of(data) -> reach.ReachParameters:
    from dataclasses import replace

    h = data["hydraulics"]
    return replace(reach.ReachParameters(), discharge=float(h["discharge"]),
                   manning_ice=float(h["manning_ice"]))


class _WallLimit:
    """Observer: stop the run (``_WallLimitReached``) after ``seconds`` of wall time."""

    def __init__(self, seconds: float) -> None:
        self.seconds = seconds
        self.t0 = time.perf_counter()

    def __call__(self, sim) -> None:
        if time.perf_counter() - self.t0 > self.seconds:
            raise _WallLimitReached(f"wall-time limit of {self.seconds:g} s reached")


class _WallLimitReached(RuntimeError):
    pass


def run_case(params: reach.ReachParameters | None, hours: float, out: Path, *,
             entrainment: bool = False, erosion: bool = False, boom_limit: float | None = None,
             profile: bool = False, profile_from: float = 0.0, figures: bool = True,
             max_wall: float = math.inf, overrides=(), resume: bool = False,
             resume_max_steps: int = 0, **build_kw) -> dict[str, Any]:
    """Run one case for ``hours`` simulated hours; write figures and results.json to ``out``.

    The run goes through the scenario runner's loop
    (:func:`riverice.scenario.runner.run_loop`: the processes, the state checks
    and failure diagnosis with ``FAILED.txt``, snapshots, ``timeseries.nc``,
    checkpoints in ``out/checkpoints``) with the ``missouri`` scenario's data
    (:func:`study_scenario`). ``params``: None = from the scenario data (the
    discharge and n_i there); ``entrainment``, ``erosion``, ``boom_limit`` are
    turned into ``processes.*`` overrides. ``resume``: continue from the newest
    checkpoint in ``out`` (the scenario, the study's recorders and timers come
    from the checkpoint; ``time.max_steps`` becomes ``resume_max_steps``, 0 = no
    limit). ``max_wall``: stop (and report what was reached) after
    this many seconds of wall time.
    """
    import pickle

    from riverice.io.checkpoint import latest_checkpoint, load_checkpoint
    from riverice.observers import restore_observers
    from riverice.scenario.build import build_processes
    from riverice.scenario.runner import SimulationFailure, make_observers, run_loop

    out.mkdir(parents=True, exist_ok=True)
    t_build = time.perf_counter()
    if resume:
        payload = load_checkpoint(latest_checkpoint(out / "checkpoints"))
        sim, data = payload["simulation"], payload["scenario"]
        data["time"]["end"] = hours * HOUR
        data["time"]["max_steps"] = int(resume_max_steps)
        study = sim.study
        with open(out / "study_info.pkl", "rb") as fh:
            info = pickle.load(fh)
    else:
        procs = [f"processes.entrainment={str(bool(entrainment)).lower()}",
                 f"processes.erosion={str(bool(erosion)).lower()}",
                 f"processes.boom_limit={float(boom_limit or 0.0)!r}"]
        sc = study_scenario(hours, [*procs, *overrides])
        data = sc.data
        sc.write(out / "scenario.toml")
        params = _params_of(data) if params is None else params
        timer = Timed()
        ice = data["ice"]
        kw = dict(parcel_size=ice["parcel_size"], t_io=ice["inflow_thickness"],
                  inflow_concentration=ice["inflow_concentration"],
                  bank_friction=ice["bank_friction"], bed_friction=ice["bed_friction"],
                  coupling_interval=data["hydraulics"]["coupling_interval"])
        kw.update(build_kw)
        sim, hydro, info = build(params, timer=timer, **kw)
        info["params"] = params
        info["build_kw"] = kw
        with open(out / "study_info.pkl", "wb") as fh:
            pickle.dump(info, fh)
        snap_times = [h * HOUR for h in (8.0, 10.0, 14.0) if h <= hours + 1e-9]
        metrics = RunMetrics()
        rec = Recorder(snap_times, profile_points=_centre_points(params, info["profile_s"]))
        metrics.start(sim)
        # the scenario's processes, then the study's recorders: all in sim.processes, so
        # that a checkpoint holds their state (the runner applies them after every step)
        sim.processes = [*build_processes(data), metrics, rec]
        sim.study = {"timer": timer, "metrics": metrics, "recorder": rec,
                     "wall_s": 0.0, "cpu_s": 0.0}
        study = sim.study
    params = info["params"]
    build_kw = info["build_kw"]
    timer, metrics, rec = study["timer"], study["metrics"], study["recorder"]
    # the scenario's processes (riverice.processes.Process: name, removed_mass, events)
    processes = [pr for pr in sim.processes if pr is not metrics and pr is not rec
                 and hasattr(pr, "removed_mass")]
    if hours * HOUR not in rec.snapshot_times:
        rec.snapshot_times.append(hours * HOUR)
    build_wall = time.perf_counter() - t_build
    observers = make_observers(data, out, progress=False)
    if resume:
        restore_observers(observers, payload["observers"])
    profiler = None
    if profile:
        import cProfile

        profiler = cProfile.Profile()
        if profile_from <= 0.0:
            profiler.enable()
        else:  # profile only the slice after ``profile_from`` hours (e.g. the jam phase)
            observers.append(_ProfileFrom(profiler, profile_from * HOUR))
    if math.isfinite(max_wall):
        observers.append(_WallLimit(max_wall))
    t0, c0 = time.perf_counter(), time.process_time()
    error = ""
    try:
        run_loop(sim, data, out, observers)
    except _WallLimitReached:
        pass
    except SimulationFailure as exc:  # keep what was obtained; report the failure
        error = f"SimulationFailure: {exc}"
    wall = time.perf_counter() - t0
    study["wall_s"] += wall
    study["cpu_s"] += time.process_time() - c0
    wall_total, cpu_total = study["wall_s"], study["cpu_s"]
    rec.snapshot_times.append(sim.time)  # the final state is always mapped
    rec(sim)
    if profiler is not None:
        import io
        import pstats

        profiler.disable()
        profiler.dump_stats(out / "profile.pstats")
        text = io.StringIO()
        stats = pstats.Stats(profiler, stream=text).sort_stats("cumulative")
        stats.print_stats(60)
        stats.sort_stats("tottime").print_stats(40)
        (out / "profile.txt").write_text(text.getvalue())
    hydro = sim.hydrodynamics
    limit = next((pr for pr in processes if isinstance(pr, BoomLimit)), None)
    removed_booms = limit.removed_booms if limit is not None else []
    boom = sim.channel.booms[0] if sim.channel.booms else removed_booms[0]
    times, loads = boom.load_series()
    centre = _centre_points(params, info["profile_s"])
    stage_ice = hydro.sample(centre, sim.time).eta.copy()
    passed = sum(pr.removed_mass for pr in processes
                 if isinstance(pr, Entrainment | UnderIceErosion)) / sim.rho_ice
    m = metrics.result(sim, passed_by_processes=passed, extra_booms=removed_booms)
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
    total = split.get("total step", wall_total)
    hyd = split.get("hydrodynamics: water steps", 0.0)
    cpl = split.get("coupling: parcels -> nodes", 0.0) + split.get(
        "coupling: sample water at parcels", 0.0)
    removed = {pr.name: pr.removed_mass / sim.rho_ice for pr in processes}
    results = {
        "what_ran": {"hours_requested": hours, "max_wall_s": max_wall,
                     "stopped_by_wall_limit": bool(sim.time < hours * HOUR - 1e-6
                                                   and not error),
                     "processes": dict(data["processes"]),
                     "discharge": params.discharge, "manning_ice": params.manning_ice,
                     "coupling_interval_s": data["hydraulics"]["coupling_interval"],
                     "resumed": resume, **{k: v for k, v in build_kw.items()}},
        "error": error,
        "simulated_time_s": sim.time, "steps": sim.step_count,
        "water_steps": int(getattr(hydro, "steps", -1)),
        "wall_time_run_s": wall_total, "cpu_time_run_s": cpu_total,
        "wall_time_build_and_spin_up_s": build_wall,
        "spin_up": info["spin_up"], "mesh_nodes": info["mesh_nodes"],
        "peak_parcels": rec.peak_parcels, "final_parcels": int(p.n),
        "time_split_s": {"ice (SPH step minus water and coupling)": total - hyd - cpl,
                         "hydrodynamics (FE water steps)": hyd, "coupling": cpl,
                         "outside the step (processes, observers, output)": wall_total - total,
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
        "process_removed_volume_m3": removed,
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


def _hours_label(t: float) -> str:
    """'8', '10', '8.3' for t = 8, 10, 8.28 h (t in s)."""
    return f"{t / HOUR:.1f}".rstrip("0").rstrip(".")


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
        fig.savefig(out / f"fig7-9_thickness_{_hours_label(snap['time'])}h.png", dpi=90)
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
    fig.savefig(out / "fig_grounded.png", dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    rm = 20.0 - info["profile_s"] / reach.MILE
    ax.plot(rm, info["ice_free_stage"], "b--", label="without ice (steady, 566 m$^3$/s)")
    shown = [snap for _, snap in sorted(rec.snapshots.items()) if "eta" in snap]
    if not any(abs(snap["time"] - sim.time) < 1e-6 for snap in shown):
        shown.append({"time": sim.time, "eta": stage_ice})
    for snap in shown:
        ax.plot(rm, snap["eta"], "-", lw=1.0, label=f"with ice, t = {snap['time'] / HOUR:.1f} h")
    ax.axvline(16.0, color="r", lw=1, label="boom (RM 16)")
    ax.invert_xaxis()
    ax.set_xlabel("river mile")
    ax.set_ylabel("water-surface elevation (m)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig10_water_surface.png", dpi=90)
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
        fig.savefig(out / "fig11_boom_load_distribution.png", dpi=90)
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
        fig.savefig(out / "fig_boom_load_series.png", dpi=90)
        plt.close(fig)


def compare_runs(reference: Path, other: Path, hours=(3.0, 4.0, 5.0, 6.0)) -> dict[str, Any]:
    """Differences between two runs' boom loads, thickness and grounded area at ``hours``.

    Reads each folder's ``series.npz``; the mean load across the boom is
    averaged over the 10 minutes before each time (the records are noisy).
    Returns (and writes to ``other/compare.json``) per time: the reference's
    and the other's mean boom load (N/m), largest thickness (m) and grounded
    area (m^2), and the relative differences.
    """
    def at(folder, t):
        z = np.load(folder / "series.npz")
        lt, loads, ser = z["load_times"], z["loads"], z["series"]
        win = (lt > t - 600.0) & (lt <= t + 1e-6)
        load = float(loads[win].mean()) if win.any() else 0.0
        k = int(np.argmin(np.abs(ser[:, 0] - t)))
        return {"mean_boom_load": load, "max_thickness": float(ser[k, 3]),
                "grounded_area": float(ser[k, 2])}

    rows = {}
    for h in hours:
        a, b = at(reference, h * HOUR), at(other, h * HOUR)
        rows[f"{h:g} h"] = {
            "reference": a, "other": b,
            "relative_difference": {k: (b[k] - a[k]) / a[k] if a[k] else float("nan")
                                    for k in a}}
    (other / "compare.json").write_text(json.dumps(_clean(rows), indent=2))
    return rows


def feasibility_evidence(root: Path, floe: float = 0.3) -> dict[str, Any]:
    """Water speed against Ashton's under-turning velocity along the boom, per member.

    For each member folder of a feasibility sweep in ``root``: the water speed
    and depth at 60 points along the boom at the end of the run (newest
    checkpoint), the critical velocity V_c of ``floe``-thick floes (m) there,
    and the largest V_c any floe thickness (0.05-3 m) reaches at that depth
    (Ashton's F_c falls with t/H, so V_c(t) has a maximum). Writes
    ``evidence.json`` and ``feasibility_boom_velocity.png`` into ``root``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from riverice.io.checkpoint import latest_checkpoint, load_checkpoint
    from riverice.processes.entrainment import critical_entrainment_velocity

    fig, ax = plt.subplots(figsize=(8, 4))
    rows: dict[str, Any] = {}
    thicknesses = np.linspace(0.05, 3.0, 300)
    for folder in sorted(Path(root).glob("discharge=*")):
        if not (folder / "checkpoints").is_dir():
            continue
        q = folder.name.split("discharge=")[1].split("__")[0]
        sim = load_checkpoint(latest_checkpoint(folder / "checkpoints"))["simulation"]
        v = sim.channel.booms[0].line.vertices if sim.channel.booms else None
        if v is None:
            continue
        pts = v[0] + np.linspace(0.02, 0.98, 60)[:, None] * (v[-1] - v[0])
        w = sim.hydrodynamics.sample(pts, sim.time)
        speed, depth = np.hypot(w.u, w.v), np.asarray(w.depth)
        vc = critical_entrainment_velocity(np.full(pts.shape[0], floe), depth)
        vc_any = np.array([critical_entrainment_velocity(thicknesses, np.full(thicknesses.size, h))
                           .max() for h in depth])
        res = json.loads((folder / "results.json").read_text())
        rows[q] = {"time_s": sim.time,
                   "water_speed_along_boom_min_mean_max_m_s": [float(speed.min()),
                                                               float(speed.mean()),
                                                               float(speed.max())],
                   "depth_along_boom_min_max_m": [float(depth.min()), float(depth.max())],
                   f"critical_velocity_t={floe:g}m_min_max_m_s": [float(vc.min()),
                                                                  float(vc.max())],
                   "largest_critical_velocity_any_thickness_min_max_m_s": [
                       float(vc_any.min()), float(vc_any.max())],
                   "fraction_of_boom_faster_than_vc": float(np.mean(speed > vc)),
                   "fraction_of_boom_faster_than_any_vc": float(np.mean(speed > vc_any)),
                   "ice_in_m3": res["mass_in_kg"] / sim.rho_ice,
                   "ice_in_reach_at_end_m3": float(sim.parcels.mass.sum()) / sim.rho_ice,
                   "removed_m3": res["process_removed_volume_m3"]}
        d = np.hypot(*(pts - v[0]).T)
        (line,) = ax.plot(d, speed, "-", label=f"water speed, {q} m$^3$/s")
        ax.plot(d, vc, "--", color=line.get_color(),
                label=f"Ashton $V_c$ (t = {floe:g} m), {q} m$^3$/s")
        ax.plot(d, vc_any, ":", color=line.get_color(),
                label=f"largest $V_c$ of any thickness, {q} m$^3$/s")
    ax.set_xlabel("distance along the boom from its first vertex (m)")
    ax.set_ylabel("velocity (m/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("At the boom, end of the run: water speed vs the under-turning threshold")
    fig.tight_layout()
    fig.savefig(Path(root) / "feasibility_boom_velocity.png", dpi=90)
    plt.close(fig)
    (Path(root) / "evidence.json").write_text(json.dumps(_clean(rows), indent=2))
    return rows


# ------------------------------------------------------------------ sweep member
class BoomStudyMember:
    """Sweep member: one coupled run of the reach (``riverice.sweep`` member protocol).

    The member's parameters are ``missouri`` scenario keys (``hydraulics.discharge``,
    ``hydraulics.manning_ice``, ``processes.entrainment``, ``processes.erosion``,
    ``processes.boom_limit`` (design load N/m, 0 = 100 % effective), ...), applied
    as overrides; the run goes through the scenario runner's loop (:func:`run_case`),
    so a member has the snapshots, time series, checkpoints and ``FAILED.txt`` of
    any scenario run. A member that failed or was stopped part-way is resumed
    from its newest checkpoint when the sweep is re-run.
    """

    def __init__(self, hours: float, max_wall: float = math.inf, figures: bool = True,
                 **build_kw) -> None:
        self.hours = float(hours)
        self.max_wall = float(max_wall)
        self.figures = bool(figures)
        self.build_kw = build_kw

    def settings(self, member) -> dict:
        """What ``member`` runs (the sweep skips a finished member only if unchanged):
        the simulated hours, its overrides and the build options; the wall-time limit
        and the figures do not change the results and are left out."""
        plain = (int, float, str, bool, type(None))
        build = {k: v if isinstance(v, plain) else repr(v) for k, v in self.build_kw.items()}
        return {"member": "boom-study", "hours": self.hours,
                "overrides": list(member.overrides), "build": build}

    def __call__(self, member, folder):
        folder = Path(folder)
        resume = any((folder / "checkpoints").glob("checkpoint_*.pkl"))
        res = run_case(None, self.hours, folder, max_wall=self.max_wall, resume=resume,
                       figures=self.figures, overrides=list(member.overrides), **self.build_kw)
        if res["error"]:
            raise RuntimeError(res["error"])
        if res["what_ran"]["stopped_by_wall_limit"]:
            raise RuntimeError(f"stopped by the wall-time limit at t = {res['simulated_time_s']:g}"
                               " s (re-run the sweep to resume from the checkpoint)")
        m = dict(res["metrics"])
        m["toe_thickness"] = res["toe_thickness_m"]
        removed = res["process_removed_volume_m3"]
        m["entrained_m3"] = removed.get("entrainment", 0.0)
        m["eroded_m3"] = removed.get("erosion", 0.0)
        m["wall_time_run"] = res["wall_time_run_s"]
        return m


def verdict(res: dict[str, Any]) -> str:
    """The base run's answer in words: did the boom hold the ice, and at what load.

    Parameters
    ----------
    res : dict
        :func:`run_case`'s result (``metrics``, loads in N/m, masses in kg, the run's
        processes in ``what_ran``, and ``error``).

    Returns
    -------
    str
        A few lines for the terminal.
    """
    m = res.get("metrics", {})
    hours = res.get("simulated_time_s", float("nan")) / 3600.0
    if res.get("error"):
        return f"no answer: the run failed after {hours:.3g} simulated hours: {res['error']}"
    limit = float(res.get("what_ran", {}).get("processes", {}).get("boom_limit", 0.0) or 0.0)
    boom = ("a 100 % effective boom (holds any load; processes.boom_limit = 0)"
            if limit == 0 else f"a boom failing above {limit:g} N/m")
    passed = float(m.get("passed_ice_volume", float("nan")))
    held = ("the boom held all the ice" if m.get("retained")
            else f"{passed:.4g} m^3 of ice passed the boom or left the reach")
    return "\n".join([
        f"answer after {hours:.3g} simulated hours, with {boom} on the reconstructed reach:",
        f"  {held};",
        f"  largest boom load {res.get('max_boom_load_bin_N_per_m', float('nan')) / 1e3:.3g}"
        f" kN/m (one of the boom's bins), mean across the boom late in the run "
        f"{res.get('final_mean_boom_load_N_per_m', float('nan')) / 1e3:.3g} kN/m, "
        f"against {res.get('static_load_at_toe_N_per_m', float('nan')) / 1e3:.3g} kN/m "
        "from static jam theory at the toe;",
        f"  thickest ice {float(m.get('max_thickness', float('nan'))):.3g} m, water stage "
        f"raised by up to {float(m.get('stage_rise', float('nan'))):.3g} m.",
    ])


def _number(kind: type, low: float, low_open: bool, what: str):
    """An argparse type: a ``kind`` number above ``low`` (or at it, if not ``low_open``)."""
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number; allowed: {what}"
                                             ) from None
        if not (value > low if low_open else value >= low) or value != value:
            raise argparse.ArgumentTypeError(f"{text!r}; allowed: {what}")
        return value
    return parse


def _number_list(low: float, low_open: bool, what: str):
    """An argparse type: comma-separated numbers, each checked as :func:`_number`."""
    one = _number(float, low, low_open, what)

    def parse(text: str) -> str:
        items = [t.strip() for t in text.split(",")]
        if not all(items):
            raise argparse.ArgumentTypeError(f"{text!r}: an empty value; allowed: {what}, "
                                             "separated by commas")
        for item in items:
            one(item)
        return ",".join(items)
    return parse


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", choices=["base", "feasibility", "compare", "evidence"])
    ap.add_argument("--hours", type=_number(float, 0.0, True, "simulated hours > 0"),
                    default=14.0)
    ap.add_argument("--parcel-size", type=_number(float, 0.0, True, "a size > 0, m"),
                    default=50.0)
    ap.add_argument("--spacing", type=_number(float, 0.0, True, "a mesh spacing > 0, m"),
                    default=50.0)
    ap.add_argument("--n-across", type=_number(int, 1, False, "an integer >= 1"), default=8)
    ap.add_argument("--spin-up-hours", type=_number(float, 0.0, False, "hours >= 0"),
                    default=4.0)
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--profile-from", type=float, default=0.0,
                    help="with --profile: profile only after this many simulated hours")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--boom-limits", default="0",
                    type=_number_list(0.0, False, "design loads >= 0, N/m"),
                    help="comma-separated design loads of the boom, N/m (0 = 100 %% effective)")
    ap.add_argument("--discharges", default="566,850",
                    type=_number_list(0.0, True, "discharges > 0, m^3/s"),
                    help="comma-separated, m^3/s")
    ap.add_argument("--max-wall", type=float, default=math.inf,
                    help="stop a run after this many wall-clock seconds (results still written)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a key of the missouri scenario (e.g. "
                         "hydraulics.coupling_interval=60); repeatable")
    ap.add_argument("--resume", action="store_true",
                    help="base: continue the run in --out from its newest checkpoint")
    ap.add_argument("--out", type=Path, default=Path("boom-study-output"))
    ap.add_argument("--reference", type=Path,
                    help="compare: the reference run's folder (--out is the other run)")
    args = ap.parse_args(argv)
    if args.case == "compare" and args.reference is None:
        ap.error("compare needs --reference (the reference run's folder; --out is the other)")
    try:
        return _run(args)
    except (ValueError, OSError) as exc:  # bad input or files: one line, not a traceback
        print(f"boom_study.py {args.case}: error: {exc}", file=sys.stderr)
        return 1


def _run(args: argparse.Namespace) -> int:
    """The case of :func:`main` with its checked arguments."""
    if args.case == "evidence":
        if not any(Path(args.out).glob("discharge=*/checkpoints")):
            raise ValueError(f"no feasibility sweep members (discharge=*/checkpoints) in "
                             f"{str(args.out)!r}; give the --out of a `feasibility` run")
        print(json.dumps(_clean(feasibility_evidence(args.out)), indent=2))
        return 0
    if args.case == "compare":
        rows = compare_runs(args.reference, args.out)
        print(json.dumps(_clean(rows), indent=2))
        return 0
    kw = dict(parcel_size=args.parcel_size, spacing=args.spacing, n_across=args.n_across,
              spin_up_hours=args.spin_up_hours)
    if args.case == "base":
        res = run_case(None, args.hours, args.out, profile=args.profile,
                       profile_from=args.profile_from, max_wall=args.max_wall,
                       overrides=args.set, resume=args.resume, **kw)
        print(json.dumps(_clean({k: v for k, v in res.items() if k != "process_events"}),
                         indent=2))
        print(verdict(res))
        return 0 if not res["error"] else 3
    from riverice.sweep import parse_vary, run_sweep, sweep_members

    # workers must import this module: put verification/ on their path
    here = str(Path(__file__).resolve().parent)
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [here, *[p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]])
    members = sweep_members([
        *[parse_vary(item) for item in args.set],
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
    feasibility_evidence(args.out)
    return 0 if not result.failed else 4


if __name__ == "__main__":
    sys.exit(main())
