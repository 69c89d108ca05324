"""One full ice step on ~1e5 parcels in a jam-like state, against cKDTree.query_pairs.

The state: a lattice compacted four-fold along the flow (spacing 12.5 m along x,
50 m across, l = 50 m: the smoothing-length floor of a jam whose parcels were
50 m x 50 m), t = 0.8 m at N_max, in a straight channel with a boom at the
downstream end, a 0.6 m/s current, the viscous-plastic law with the eq. 50
stoppage, images at the banks and the boom. One "full ice step" is
Simulation.step(): ghosts, neighbour search, pair geometry, density, strain
rates, stress, internal force, drag, boundary forces, zig-zag damping,
integration, constraints, smoothing length, boom load.

Reference in the same process: ``scipy.spatial.cKDTree(positions).query_pairs(r)``
with the kernel's square-window search radius (Chebyshev metric, as the
square window needs), on the same positions. Target (issue 3): ratio <= 3.

Usage: ``PYTHONPATH=. python benchmarks/bench_ice_step.py [n_parcels] [integrator] [search]
[--clock wall|cpu] [--implicit-parcels N] [--memory [N]]`` (defaults: 100000,
leapfrog-rk4, linked-list, wall, 2000, no memory run). ``--clock cpu`` times with
:func:`time.process_time` (CPU time of this process), which is less disturbed by other
load on a shared machine than the wall clock.

After the step of ``integrator`` at ``n_parcels`` the script times the implicit
step (``"leapfrog-implicit"``, the default integrator of the simulation) on the
same kind of state at ``--implicit-parcels`` parcels (0: skip), twice: with the
compiled Jacobian assembly and with the sparse-product reference
(``LeapfrogImplicit(assembly=...)``), and prints both against cKDTree and
their ratio. Its sparse direct solve (2 unknowns per parcel, a two-hop stencil
of ~290 parcels per row in this dense state) grows much faster than linearly,
so it is timed at a medium size; the <= 3 target is the explicit step's.

``--memory [N]`` adds the peak memory of two full steps at N parcels (default 1e6; each
in a fresh process, after a warm-up step on a small state so that numba's compilation is
not counted): the growth of the peak resident set over the built state, against the
growth of ``cKDTree.query_pairs`` on the same positions in another fresh process. The
step keeps eq. 18's geometry, eight numbers a pair (64 bytes), where the reference keeps
two (16 bytes), plus the parcels' own arrays; target: ratio <= 5, i.e. the geometry and
a quarter more (Linux only: it reads VmHWM from /proc/self/status).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from riverice.boundaries.images import ImageBoundary
from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.laws import ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels


def build(n_target: int, integrator, search: str = "linked-list") -> Simulation:
    """A jam-like state of about ``n_target`` parcels."""
    width = 2000.0
    rows = int(width / 50.0)
    cols = max(2, n_target // rows)
    dx = 12.5
    length = cols * dx
    channel = Channel.straight(length + 100.0, width, booms_at=(length + 1.0,))
    p = lattice_parcels(0.0, 50.0, 0.0, 50.0, 50.0, 0.2, 0.6)  # mass of one 50 x 50 m parcel
    # the same masses compacted four-fold along x: spacing 12.5 m, density 4x
    xs = (np.arange(cols) + 0.5) * dx
    ys = (np.arange(rows) + 0.5) * 50.0
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pos = np.column_stack([gx.ravel(), gy.ravel()])
    m = np.full(pos.shape[0], p.mass[0])
    from riverice.parcels import Parcels

    q = Parcels.from_arrays(pos, m, 50.0, 0.2, 0.6,
                            velocity=np.tile([0.01, 0.0], (pos.shape[0], 1)))
    q.density[:] = 917 * 0.6 * 0.2
    q.initial_density[:] = q.density
    law = ViscousPlasticLaw(delta_min=1e-7, stoppage="isotropic", release="never")
    return Simulation(q, channel, law=law, integrator=integrator, neighbour_search=search,
                      boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0),
                      hydrodynamics=UniformCurrent((0.6, 0.0)))


CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}


def best_of(f, repeat: int, clock=time.perf_counter) -> float:
    """The shortest of ``repeat`` runs of ``f``, s, timed by ``clock``."""
    times = []
    for _ in range(repeat):
        t0 = clock()
        f()
        times.append(clock() - t0)
    return min(times)


def time_step_against_kdtree(sim: Simulation, clock, repeat: int = 3) -> tuple[float, float]:
    """Best-of-``repeat`` times of one ``sim.step()`` and of cKDTree.query_pairs, s."""
    pos = sim.parcels.position.copy()
    radius = float(sim.kernel.search_radius(50.0))
    sim.step()  # warm-up (numba compilation, first allocation)
    state = sim.state.copy()

    def one_step():
        sim.state = state.copy()
        sim.step()

    def reference():
        cKDTree(pos).query_pairs(radius, p=np.inf, output_type="ndarray")

    return best_of(one_step, repeat, clock), best_of(reference, repeat, clock)


# Run in a fresh process (VmHWM starts at the interpreter's own peak after exec); the
# growth of the peak over the built state is what the measured call adds.
_MEMORY_SCRIPT = """
import json, sys
import numpy as np
from benchmarks.bench_ice_step import build
from benchmarks._peak_memory import status

what, n = sys.argv[1], int(sys.argv[2])
if what == "step":
    build(2000, "leapfrog-rk4", "linked-list").step()  # compile (or load the cache) first
sim = build(n, "leapfrog-rk4", "linked-list")
base = status("VmRSS")
if what == "step":
    sim.step()
    sim.step()  # the second step builds its pairs while the first step's are released
    pairs = len(sim.last_problem.geometry)
else:
    from scipy.spatial import cKDTree
    radius = float(sim.kernel.search_radius(50.0))
    pairs = len(cKDTree(sim.parcels.position).query_pairs(radius, p=np.inf,
                                                          output_type="ndarray"))
print(json.dumps({"base": base, "peak": status("VmHWM"), "pairs": pairs}))
"""

GIB = 2.0**30


def peak_memory(what: str, n: int) -> dict:
    """``{"base", "peak", "pairs"}`` of a fresh process doing ``what`` ("step" or "kdtree")."""
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=str(root))
    proc = subprocess.run([sys.executable, "-c", _MEMORY_SCRIPT, what, str(n)],
                          capture_output=True, text=True, env=env, cwd=root)
    if proc.returncode != 0:
        raise RuntimeError(f"the {what} memory run failed: {proc.stderr.strip()[-500:]}")
    return json.loads(proc.stdout)


def report_memory(n: int) -> None:
    """Print the peak-memory growth of two full steps against cKDTree.query_pairs."""
    print(f"\nPeak memory at {n} parcels (fresh processes; growth of the peak resident set)")
    if not Path("/proc/self/status").exists():
        print("  (skipped: needs Linux /proc/self/status)")
        return
    step, ref = peak_memory("step", n), peak_memory("kdtree", n)
    grow_step = step["peak"] - step["base"]
    grow_ref = ref["peak"] - ref["base"]
    ratio = grow_step / grow_ref
    print(f"  two full steps:      +{grow_step / GIB:.2f} GiB, {step['pairs']} pairs (with "
          f"ghosts), {grow_step / step['pairs']:.0f} bytes a pair; "
          f"peak {step['peak'] / GIB:.2f} GiB")
    print(f"  cKDTree.query_pairs: +{grow_ref / GIB:.2f} GiB, {ref['pairs']} pairs, "
          f"{grow_ref / ref['pairs']:.0f} bytes a pair")
    print(f"  ratio step / query_pairs = {ratio:.2f} (target <= 5): "
          f"{'PASS' if ratio <= 5 else 'MISS'}")


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(
        description="One full ice step on a jam-like state against cKDTree.query_pairs "
                    "(target, issue 3: ratio <= 3).")
    parser.add_argument("n_parcels", nargs="?", type=lambda v: int(float(v)), default=100_000,
                        help="parcels in the state (default 100000; 1e5 accepted)")
    parser.add_argument("integrator", nargs="?", default="leapfrog-rk4",
                        help="integrator name (default leapfrog-rk4)")
    parser.add_argument("search", nargs="?", default="linked-list",
                        help="neighbour search name (default linked-list)")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall",
                        help="wall clock or CPU time of this process (default wall)")
    parser.add_argument("--implicit-parcels", type=lambda v: int(float(v)), default=2000,
                        help="parcels for the implicit-step timing (0: skip; default 2000)")
    parser.add_argument("--memory", nargs="?", type=lambda v: int(float(v)), default=0,
                        const=1_000_000, metavar="N",
                        help="also measure the peak memory of two steps at N parcels "
                             "(default 1e6) against cKDTree.query_pairs (fresh processes)")
    return parser.parse_args(argv)


def main(argv: list[str]) -> int:
    args = parse_args(argv[1:])
    clock_name, n_implicit = args.clock, args.implicit_parcels
    clock = CLOCKS[clock_name]
    n, integrator, search = args.n_parcels, args.integrator, args.search
    print(f"load average: {os.getloadavg()[0]:.2f} (1 min)")
    sim = build(n, integrator, search)
    t_step, t_ref = time_step_against_kdtree(sim, clock)
    npairs = len(sim.last_problem.geometry)
    ratio = t_step / t_ref
    print(f"parcels: {sim.parcels.n}, pairs (with ghosts): {npairs}, integrator: {integrator}, "
          f"search: {search}, clock: {clock_name}")
    print(f"cKDTree.query_pairs: {t_ref:.3f} s")
    print(f"full ice step:       {t_step:.3f} s")
    print(f"ratio step / query_pairs = {ratio:.2f} (target <= 3): "
          f"{'PASS' if ratio <= 3 else 'MISS'}")
    if n_implicit > 0:
        from riverice.integrators import LeapfrogImplicit

        times = {}
        for assembly in ("compiled", "reference"):
            sim = build(n_implicit, LeapfrogImplicit(assembly=assembly), search)
            times[assembly] = time_step_against_kdtree(sim, clock, repeat=2)
        t_ref = min(t for _, t in times.values())
        print(f"implicit step (leapfrog-implicit) at {sim.parcels.n} parcels, "
              f"pairs (with ghosts): {len(sim.last_problem.geometry)}:")
        print(f"cKDTree.query_pairs: {t_ref:.4f} s")
        for assembly, (t_step, _) in times.items():
            print(f"  {assembly:9s} Jacobian: step {t_step:.3f} s, "
                  f"ratio step / query_pairs = {t_step / t_ref:.1f}")
        speedup = times["reference"][0] / times["compiled"][0]
        print(f"  implicit step, reference / compiled = {speedup:.2f}")
    if args.memory:
        report_memory(args.memory)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
