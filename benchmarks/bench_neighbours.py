"""Neighbour searches against scipy's cKDTree, timed in one process (issue 2, part 5).

Workload: a jittered lattice (spacing 1 m, jitter ±0.25 m), smoothing length
l = 1 m, search radius 2l, circular window, at N = 1e4, 1e5, 4e5 (and 1e6 with
``--large``). The reference time is
``scipy.spatial.cKDTree(p).query_pairs(2.0, output_type="ndarray")``, *tree
construction included*, measured in the same run and interleaved with the
methods (repeat by repeat) so that a change in machine load hits both. Every
time is the best of ``--repeats``; numba kernels are compiled (warmed up)
before any timing. Each method's pair set is checked against cKDTree's.

Targets at N = 4e5 (ratios method / cKDTree):

* the fastest method ≤ 0.5;
* heapsort and linked list each ≤ 1.0; quadtree ≤ 2.0;
* a density pass (eq. 18) over the found pairs ≤ 0.25, timed the simulator's
  way: ``riverice.sph.pair_geometry`` (separations, the symmetrised Gaussian
  W_kj of eq. 17 *and its gradient*, which the other SPH sums reuse) plus
  ``riverice.sph.mass_density``; the sum alone (geometry given) is shown too;
* ``--scaling``: fitted exponent of time against N over 1e5 .. 1e6 ≤ 1.15
  (linked list) and ≤ 1.25 (heapsort);
* peak memory of a 1e6 search ≤ 1 GiB (peak resident set of a fresh process
  that builds the 1e6 lattice and searches it; ``--no-memory`` skips it).

Run: ``PYTHONPATH=. python benchmarks/bench_neighbours.py [--large] [--scaling]
[--clock cpu]``. ``--clock cpu`` times with the process's CPU time instead of
wall time: every timed path runs on one thread, so on a machine shared with
other jobs this is the steadier measure (the targets are stated for wall time).
The exit code is 0 whatever the outcome; the verdicts are printed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from riverice.neighbours import NEIGHBOUR_SEARCHES, jittered_lattice

RADIUS = 2.0  # m: 2l with l = 1 m
SMOOTHING_LENGTH = 1.0  # m
GIB = 1024**3

#: (label, registry name, parameters) of the methods timed.
METHODS: list[tuple[str, str, dict]] = [
    ("linked-list", "linked-list", {}),
    ("heapsort", "heapsort", {}),
    ("heapsort (paper list)", "heapsort", {"strips": False}),
    ("quadtree", "quadtree", {}),
    ("kdtree adapter", "kdtree", {}),
]

#: Ratio targets at N = 4e5 (method time / cKDTree time).
TARGETS: dict[str, float] = {"linked-list": 1.0, "heapsort": 1.0, "quadtree": 2.0}
FASTEST_TARGET = 0.5
DENSITY_TARGET = 0.25
EXPONENT_TARGETS: dict[str, float] = {"linked-list": 1.15, "heapsort": 1.25}
TARGET_N = 400_000
DENSITY_ROWS = ("density (sph)", "  sph sum given geometry")

#: The paper's list is O(N^1.5) on a square domain; skip it above this size.
PAPER_LIST_MAX_N = 400_000


def reference_pairs(p: np.ndarray) -> np.ndarray:
    """The reference: build a cKDTree and query its pairs (construction included)."""
    return cKDTree(p).query_pairs(RADIUS, output_type="ndarray")


def density_pass(p: np.ndarray, pairs, kernel) -> np.ndarray:
    """Mass density (eq. 18) the simulator's way: ``riverice.sph`` pair geometry + sum.

    ``pair_geometry`` also evaluates the kernel gradient, which the other SPH
    sums reuse; unit masses, kg.
    """
    from riverice.sph import mass_density, pair_geometry

    geometry = pair_geometry(p, SMOOTHING_LENGTH, pairs, kernel)
    return mass_density(np.ones(p.shape[0]), geometry)


#: Clocks the timings can use: wall time (the default, what the targets mean) or
#: the process's CPU time (less sensitive to other jobs on a shared machine;
#: every timed code path here runs on one thread).
CLOCKS: dict[str, Callable[[], float]] = {"wall": time.perf_counter, "cpu": time.process_time}
_clock = CLOCKS["wall"]


def timed(fn: Callable[[], object]) -> tuple[float, object]:
    """Time of one call, s (on the selected clock), and its result."""
    t0 = _clock()
    out = fn()
    return _clock() - t0, out


def canonical(i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Pairs as one sorted int64 key array (i < j enforced)."""
    lo, hi = np.minimum(i, j).astype(np.int64), np.maximum(i, j).astype(np.int64)
    return np.sort(lo * (1 << 31) + hi)


def bench_size(n: int, repeats: int, methods: list[tuple[str, str, dict]]) -> dict:
    """Best times, s, of the reference, each method and the density pass at size n."""
    from riverice.kernels import get as get_kernel
    from riverice.sph import mass_density, pair_geometry

    p = jittered_lattice(n, seed=n)
    searches = {label: NEIGHBOUR_SEARCHES.create(name, **params) for label, name, params in methods}
    if n > PAPER_LIST_MAX_N:
        searches.pop("heapsort (paper list)", None)
    kernel = get_kernel("gaussian")(truncation=2.0, window="circle")
    best: dict[str, float] = {k: np.inf for k in ("cKDTree", *DENSITY_ROWS)}
    agree: dict[str, bool] = {}
    ref_key = None
    found = None
    for _ in range(repeats):
        t, ref = timed(lambda: reference_pairs(p))
        best["cKDTree"] = min(best["cKDTree"], t)
        if ref_key is None:
            ref_key = canonical(ref[:, 0], ref[:, 1])
        for label, search in searches.items():
            t, found_now = timed(lambda s=search: s.pairs(p, RADIUS))
            best[label] = min(best.get(label, np.inf), t)
            if label not in agree:
                agree[label] = bool(np.array_equal(canonical(found_now.i, found_now.j), ref_key))
            if label == "linked-list":
                found = found_now
        pairs = found
        t, _ = timed(lambda q=pairs: density_pass(p, q, kernel))
        best["density (sph)"] = min(best["density (sph)"], t)
        geometry = pair_geometry(p, SMOOTHING_LENGTH, pairs, kernel)
        t, _ = timed(lambda g=geometry: mass_density(np.ones(n), g))
        best["  sph sum given geometry"] = min(best["  sph sum given geometry"], t)
    return {"n": n, "pairs": int(ref_key.size), "best": best, "agree": agree}


def verdict(ok: bool) -> str:
    """PASS or MISS."""
    return "PASS" if ok else "MISS"


def print_table(results: list[dict]) -> None:
    """Times (ms) and ratios to cKDTree for every size."""
    labels = [label for label, _, _ in METHODS] + list(DENSITY_ROWS)
    head = f"{'method':<24}" + "".join(f"{'N=' + format(r['n'], '.0e'):>24}" for r in results)
    print(head)
    print("-" * len(head))
    row = f"{'cKDTree (reference)':<24}"
    for r in results:
        row += f"{r['best']['cKDTree'] * 1e3:>14.1f} ms  1.00x"
    print(row)
    for label in labels:
        row = f"{label:<24}"
        for r in results:
            t = r["best"].get(label)
            if t is None:
                row += f"{'(skipped)':>24}"
            else:
                ok = r["agree"].get(label, True)
                flag = "" if ok else "!"
                row += f"{t * 1e3:>12.1f} ms {t / r['best']['cKDTree']:>6.2f}x{flag:1}"
        print(row)
    print("pairs per size: " + ", ".join(f"{r['n']:.0e}: {r['pairs']}" for r in results))
    bad = [(r["n"], k) for r in results for k, v in r["agree"].items() if not v]
    if bad:
        print(f"!! pair sets DIFFER from cKDTree's for {bad}")
    else:
        print("every method's pair set equals cKDTree's at every size (canonical comparison)")


def print_targets(results: list[dict]) -> None:
    """PASS/MISS of the ratio targets at N = 4e5."""
    at = [r for r in results if r["n"] == TARGET_N]
    if not at:
        print(f"(N = {TARGET_N} not run: no target verdicts)")
        return
    r = at[0]
    ref = r["best"]["cKDTree"]
    print(f"\nTargets at N = {TARGET_N:.0e} (cKDTree incl. construction: {ref * 1e3:.1f} ms)")
    methods = [label for label, name, _ in METHODS if name != "kdtree" and label in r["best"]]
    fastest = min(methods, key=lambda k: r["best"][k])
    ratio = r["best"][fastest] / ref
    print(
        f"  fastest ({fastest}) <= {FASTEST_TARGET:.2f}x: {ratio:.2f}x  "
        f"{verdict(ratio <= FASTEST_TARGET)}"
    )
    for label, target in TARGETS.items():
        ratio = r["best"][label] / ref
        print(f"  {label} <= {target:.2f}x: {ratio:.2f}x  {verdict(ratio <= target)}")
    ratio = r["best"]["density (sph)"] / ref
    print(
        "  density pass (eq. 18; riverice.sph pair_geometry, W and grad W, + mass_density) "
        f"<= {DENSITY_TARGET:.2f}x: {ratio:.2f}x  {verdict(ratio <= DENSITY_TARGET)}"
    )
    sum_only = r["best"]["  sph sum given geometry"] / ref
    print(f"    (riverice.sph.mass_density alone, geometry given: {sum_only:.2f}x)")


def scaling(repeats: int) -> None:
    """Fitted exponent of time against N over 1e5 .. 1e6 (least squares in log-log)."""
    sizes = [100_000, 200_000, 400_000, 1_000_000]
    print(f"\nScaling: best of {repeats}, N = {sizes}")
    for label, name, params in METHODS:
        if name == "heapsort" and params.get("strips") is False:
            continue
        search = NEIGHBOUR_SEARCHES.create(name, **params)
        times = []
        for n in sizes:
            p = jittered_lattice(n, seed=n)
            times.append(
                min(timed(lambda s=search, q=p: s.pairs(q, RADIUS))[0] for _ in range(repeats))
            )
        slope = float(np.polyfit(np.log(sizes), np.log(times), 1)[0])
        target = EXPONENT_TARGETS.get(label)
        tail = f"<= {target:.2f}  {verdict(slope <= target)}" if target else "(no target)"
        ms = ", ".join(f"{t * 1e3:.0f}" for t in times)
        print(f"  {label:<16} exponent {slope:.3f} {tail}   times ms: {ms}")
    ref = []
    for n in sizes:
        p = jittered_lattice(n, seed=n)
        ref.append(min(timed(lambda q=p: reference_pairs(q))[0] for _ in range(repeats)))
    slope = float(np.polyfit(np.log(sizes), np.log(ref), 1)[0])
    print(f"  {'cKDTree':<16} exponent {slope:.3f} (reference)")


# Peak resident memory of a fresh process (benchmarks/_peak_memory.py).
_MEMORY_SCRIPT = """
import json, sys
from riverice.neighbours import NEIGHBOUR_SEARCHES, jittered_lattice
from benchmarks._peak_memory import status

name, params, n = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3])
search = NEIGHBOUR_SEARCHES.create(name, **params)
search.pairs(jittered_lattice(1000), 2.0)   # compile (or load the cache) first
base = status("VmRSS")
p = jittered_lattice(n, seed=1)
found = search.pairs(p, 2.0)
print(json.dumps({"base": base, "peak": status("VmHWM"), "pairs": len(found)}))
"""


def memory(n: int = 1_000_000) -> None:
    """Peak resident memory of a fresh process searching n lattice points."""
    print(f"\nPeak memory of an N = {n:.0e} search (fresh process; peak RSS, whole process)")
    if not Path("/proc/self/status").exists():
        print("  (skipped: needs Linux /proc/self/status)")
        return
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    for label, name, params in METHODS:
        if name == "heapsort" and params.get("strips") is False:
            continue
        proc = subprocess.run(
            [sys.executable, "-c", _MEMORY_SCRIPT, name, json.dumps(params), str(n)],
            capture_output=True, text=True, env=env,
        )  # fmt: skip
        if proc.returncode != 0:
            print(f"  {label:<16} failed: {proc.stderr.strip().splitlines()[-1:]}")
            continue
        m = json.loads(proc.stdout)
        peak = m["peak"] / GIB
        grow = (m["peak"] - m["base"]) / GIB
        print(
            f"  {label:<16} peak {peak:.3f} GiB <= 1 GiB  {verdict(peak <= 1.0)}  "
            f"(+{grow:.3f} GiB over the warmed-up interpreter; {m['pairs']} pairs)"
        )


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the tables; always returns 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--large", action="store_true", help="also time N = 1e6")
    parser.add_argument("--scaling", action="store_true", help="fit the cost exponent 1e5..1e6")
    parser.add_argument("--no-memory", action="store_true", help="skip the 1e6 memory check")
    parser.add_argument("--repeats", type=int, default=5, help="repeats per timing (best taken)")
    parser.add_argument(
        "--clock",
        choices=sorted(CLOCKS),
        default="wall",
        help="wall time (default) or process CPU time (steadier on a busy machine)",
    )
    args = parser.parse_args(argv)
    global _clock
    _clock = CLOCKS[args.clock]
    repeats = max(1, args.repeats)

    print("Warming up (numba compilation or cache load)...")
    warm = jittered_lattice(2000)
    for _, name, params in METHODS:
        NEIGHBOUR_SEARCHES.create(name, **params).pairs(warm, RADIUS)
    sizes = [10_000, 100_000, 400_000] + ([1_000_000] if args.large else [])
    import numba

    print(
        f"numpy {np.__version__}, numba {numba.__version__}, one thread per method; "
        f"cores visible: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}"
    )
    print(f"Workload: jittered lattice (spacing 1 m, jitter ±0.25 m), radius {RADIUS} m, circle")
    print(
        f"Time = best of {repeats} on the {args.clock} clock; "
        "ratio = time / cKDTree (construction + query_pairs)\n"
    )
    results = [bench_size(n, repeats, METHODS) for n in sizes]
    print_table(results)
    print_targets(results)
    if args.scaling:
        scaling(max(1, min(repeats, 3)))
    if not args.no_memory:
        memory()
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
