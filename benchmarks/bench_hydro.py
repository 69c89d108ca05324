"""Benchmark of the finite-element shallow-water step: PYTHONPATH=. python benchmarks/bench_hydro.py

1. Node-updates per second of one leapfrog step on a mesh of about 1e5 nodes, against
   one scipy.sparse matrix-vector product with the mesh's node connectivity (the
   memory-bound floor of an explicit FE step), timed in the same run, both as wall time
   (best of several calls) and as process CPU time per call (robust when other jobs share
   the machine; the smallest ratio of several rounds is reported). Target: one full step
   <= 10x that product. ``--backend numpy`` times the readable reference path instead of
   the compiled kernels.
2. With ``--reach``: steady state of a 10 km reach at 25 m resolution (wall time, steps).
3. With ``--kernels``: the CPU time of each compiled kernel per call (smallest and median
   over the timed steps), in mat-vecs, and the rest of the step (the Python around them).
   The step is one fused kernel, ``leapfrog_step``, plus ``finish_step`` on the boundary
   nodes and ``stability_rates`` every ``limit_interval`` steps.

Measured figures, and what was tried: ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import time

import numpy as np
import scipy.sparse as sp

import riverice.hydro.fem as fem_module
from riverice.hydro.fem import FiniteElementShallowWater
from riverice.hydro.generators import channel_mesh, rectangle_mesh
from riverice.hydro.steady import run_to_steady


def best_of(f, repeat: int, clock=time.perf_counter) -> float:
    """Smallest time of ``repeat`` calls on ``clock`` (wall by default), s."""
    times = []
    for _ in range(repeat):
        t0 = clock()
        f()
        times.append(clock() - t0)
    return min(times)


def cpu_per_call(f, calls: int) -> float:
    """Process CPU time per call over ``calls`` calls, s (robust on a shared machine)."""
    t0 = time.process_time()
    for _ in range(calls):
        f()
    return (time.process_time() - t0) / calls


def connectivity(mesh) -> sp.csr_matrix:
    """Node adjacency (with the diagonal) of the mesh as a CSR matrix."""
    t = mesh.triangles
    rows = np.repeat(t, 3, axis=1).ravel()
    cols = np.tile(t, (1, 3)).ravel()
    a = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(mesh.n_nodes,) * 2)
    a.data[:] = 1.0
    return a


#: The compiled kernels a step calls (names in riverice.hydro.fem).
KERNELS = ("leapfrog_step", "finish_step", "stability_rates")


@contextlib.contextmanager
def kernel_timers(record: dict):
    """Wrap the step's kernels so that each call's CPU time is appended to ``record[name]``."""
    originals = {name: getattr(fem_module, name) for name in KERNELS}

    def timed(name, kernel):
        def call(*args):
            t0 = time.process_time()
            result = kernel(*args)
            record.setdefault(name, []).append(time.process_time() - t0)
            return result

        return call

    try:
        for name, kernel in originals.items():
            setattr(fem_module, name, timed(name, kernel))
        yield record
    finally:
        for name, kernel in originals.items():
            setattr(fem_module, name, kernel)


def step_benchmark(
    n_along: int = 700,
    n_across: int = 140,
    repeat: int = 5,
    backend: str = "numba",
    rounds: int = 3,
    kernels: bool = False,
) -> dict:
    """Time one leapfrog step and one connectivity mat-vec on the same mesh.

    The CPU-time ratio is the smallest of ``rounds`` alternations of 20 steps and 200
    mat-vecs (other jobs on a shared machine only ever make either slower). With
    ``kernels``, a further 40 steps with each kernel call timed (``kernel_cpu_s``).
    """
    mesh = rectangle_mesh(7000.0, 1400.0, n_along, n_across, bed=lambda x, y: 1e-4 * (7000 - x))
    model = FiniteElementShallowWater(
        mesh,
        3.0 + 0.0 * mesh.bed,
        inflow_discharge=1400.0 * 3.0,
        outflow_stage=3.0,
        initial_discharge=(1.0, 0.0),
        eddy_viscosity=0.1,
        backend=backend,
    )
    for _ in range(3):
        model.step()  # warm up, leave the Euler start behind
    t_step = best_of(model.step, repeat)
    adj = connectivity(mesh)
    x = np.random.default_rng(0).random(mesh.n_nodes)
    t_mv = best_of(lambda: adj @ x, 20)
    cpu = []
    for _ in range(rounds):  # CPU over more calls (20 steps include 2 stability limits)
        cpu.append((cpu_per_call(model.step, 20), cpu_per_call(lambda: adj @ x, 200)))
    cpu_step, cpu_mv = min(c[0] for c in cpu), min(c[1] for c in cpu)
    per_kernel = {}
    if kernels:
        with kernel_timers(per_kernel):
            per_step = cpu_per_call(model.step, 40)
        per_kernel["step"] = [per_step]
    return {
        "kernel_cpu_s": per_kernel,
        "nodes": mesh.n_nodes,
        "triangles": mesh.n_triangles,
        "backend": model.backend,
        "step_s": t_step,
        "step_cpu_s": cpu_step,
        "node_updates_per_s": mesh.n_nodes / t_step,
        "matvec_s": t_mv,
        "matvec_cpu_s": cpu_mv,
        "ratio": t_step / t_mv,
        "ratio_cpu": min(c[0] / c[1] for c in cpu),
    }


def reach_benchmark(
    length: float = 10_000.0, dx: float = 25.0, width: float = 200.0, backend: str = "numba"
) -> dict:
    """Steady state of a gently meandering 10 km reach at ``dx`` resolution."""

    def centreline(u):
        x = length * u
        return np.column_stack([x, 300.0 * np.sin(2 * np.pi * x / 4000.0)])

    n_along = int(round(length / dx))
    n_across = max(int(round(width / dx)), 2)
    mesh = channel_mesh(centreline, width, n_along, n_across, bed=lambda s, n: 2e-4 * (length - s))
    model = FiniteElementShallowWater(
        mesh,
        np.maximum(mesh.bed + 2.0, 4.0),
        inflow_discharge=600.0,
        outflow_stage=4.0,
        manning_bed=0.03,
        eddy_viscosity=1.0,
        backend=backend,
    )
    t0, c0 = time.perf_counter(), time.process_time()
    res = run_to_steady(model, tol=1e-6, max_time=2e5)
    return {
        "nodes": mesh.n_nodes,
        "wall_s": time.perf_counter() - t0,
        "cpu_s": time.process_time() - c0,
        "steps": res.steps,
        "model_time_s": res.time,
        "converged": res.converged,
        "residual": res.residual,
    }


def print_step_benchmark(r: dict) -> None:
    """Print the result of :func:`step_benchmark`."""
    print(
        f"leapfrog step ({r['backend']}): {r['nodes']} nodes, {r['triangles']} triangles: "
        f"{r['step_s'] * 1e3:.1f} ms wall (best of 5), {r['step_cpu_s'] * 1e3:.1f} ms CPU"
        f" = {r['node_updates_per_s']:.3g} node-updates/s (wall), "
        f"{r['nodes'] / r['step_cpu_s']:.3g} per CPU second"
    )
    print(
        f"connectivity mat-vec: {r['matvec_s'] * 1e3:.3f} ms wall, "
        f"{r['matvec_cpu_s'] * 1e3:.3f} ms CPU"
    )
    verdict = "PASS" if r["ratio_cpu"] <= 10 else "MISS"
    print(
        f"ratio step / mat-vec: {r['ratio']:.1f} wall, {r['ratio_cpu']:.1f} CPU "
        f"(target <= 10: {verdict})"
    )


def print_kernel_times(r: dict) -> None:
    """Print the per-kernel CPU times of :func:`step_benchmark` (``kernels=True``)."""
    times, mv = r["kernel_cpu_s"], r["matvec_cpu_s"]
    per_step = times.pop("step")[0]
    calls = len(times["leapfrog_step"])
    in_kernels = 0.0
    for name, t in times.items():
        t = np.asarray(t)
        in_kernels += t.sum() / calls
        print(
            f"  {name:16s} {len(t):3d} calls: min {t.min() * 1e3:6.3f} ms, median "
            f"{np.median(t) * 1e3:6.3f} ms CPU per call ({t.min() / mv:.1f} mat-vecs)"
        )
    rest = per_step - in_kernels
    print(f"  rest of the step (the Python around them): {rest * 1e3:.3f} ms CPU per step (mean)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reach", action="store_true", help="also run the 10 km steady reach")
    parser.add_argument("--reach-only", action="store_true", help="only the 10 km reach")
    parser.add_argument("--backend", default="numba", choices=("numba", "numpy"))
    parser.add_argument("--kernels", action="store_true", help="also time each kernel")
    args = parser.parse_args()
    print(f"cores visible: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}")
    if not args.reach_only:
        result = step_benchmark(backend=args.backend, kernels=args.kernels)
        print_step_benchmark(result)
        if args.kernels and args.backend == "numba":
            print_kernel_times(result)
    if args.reach or args.reach_only:
        s = reach_benchmark(backend=args.backend)
        print(
            f"10 km reach at 25 m ({s['nodes']} nodes): converged={s['converged']} in "
            f"{s['steps']} steps, {s['model_time_s']:.0f} s model time, {s['wall_s']:.1f} s wall "
            f"({s['cpu_s']:.1f} s CPU, {s['cpu_s'] / s['steps'] * 1e3:.2f} ms CPU per step), "
            f"residual {s['residual']:.2e} m/s"
        )
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
