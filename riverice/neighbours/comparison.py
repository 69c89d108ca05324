"""Time every neighbour search over a range of sizes and check that they agree.

Used by ``verification/compare_neighbour_searches.py`` and by the
``riverice compare-searches`` command. Workload: the jittered lattice of
:func:`riverice.neighbours.jittered_lattice` (spacing 1 m, jitter ±0.25 m),
search radius 2 m, circular window.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from riverice.neighbours.base import NEIGHBOUR_SEARCHES, Pairs
from riverice.neighbours.workload import jittered_lattice

#: Sizes timed by default (about a minute on a busy two-core machine).
DEFAULT_SIZES: tuple[int, ...] = (1_000, 3_000, 10_000, 30_000, 100_000, 300_000)
#: Sizes timed in quick mode (a few seconds; the documentation gallery).
QUICK_SIZES: tuple[int, ...] = (1_000, 3_000, 10_000, 30_000)
#: Sizes timed with ``full=True``.
FULL_SIZES: tuple[int, ...] = DEFAULT_SIZES + (1_000_000,)
#: Brute force is O(N^2): only up to this size.
BRUTE_FORCE_MAX_N = 3_000
#: The paper's single sorted list is O(N^1.5) on a square domain.
PAPER_LIST_MAX_N = 300_000
RADIUS = 2.0  # m


@dataclass(frozen=True)
class Variant:
    """One method with its parameters, as timed and plotted."""

    label: str
    name: str
    params: dict = field(default_factory=dict)
    max_n: int | None = None


VARIANTS: tuple[Variant, ...] = (
    Variant("brute-force", "brute-force", max_n=BRUTE_FORCE_MAX_N),
    Variant("heapsort (paper list)", "heapsort", {"strips": False}, max_n=PAPER_LIST_MAX_N),
    Variant("heapsort", "heapsort"),
    Variant("linked-list", "linked-list"),
    Variant("quadtree", "quadtree"),
    Variant("kdtree", "kdtree"),
)


@dataclass
class SizeResult:
    """Times, s, and agreement of every method at one size."""

    n: int
    pairs: int
    times: dict[str, float]
    agree: bool
    disagreeing: list[str]


def canonical_key(pairs: Pairs) -> np.ndarray:
    """The pair set as one sorted int64 array (``i * 2**31 + j``), for comparisons."""
    return np.sort(pairs.i.astype(np.int64) * (1 << 31) + pairs.j.astype(np.int64))


def compare_at(n: int, variants: tuple[Variant, ...], repeats: int = 3,
               seed: int = 0) -> SizeResult:
    """Time each variant at size ``n`` (best of ``repeats``) and compare their pair sets.

    The pair sets are compared exactly (canonical sorted keys) against the
    first variant run at this size (brute force where it runs).
    """
    p = jittered_lattice(n, seed=seed + n)
    times: dict[str, float] = {}
    reference = None
    disagreeing: list[str] = []
    for v in variants:
        if v.max_n is not None and n > v.max_n:
            continue
        search = NEIGHBOUR_SEARCHES.create(v.name, **v.params)
        best = np.inf
        found = None
        for _ in range(max(1, repeats)):
            t0 = time.perf_counter()
            found = search.pairs(p, RADIUS)
            best = min(best, time.perf_counter() - t0)
        times[v.label] = best
        key = canonical_key(found)
        if reference is None:
            reference = key
        elif not np.array_equal(key, reference):
            disagreeing.append(v.label)
    return SizeResult(n, int(reference.size), times, not disagreeing, disagreeing)


def warm_up(variants: tuple[Variant, ...]) -> None:
    """Compile (or load from numba's cache) every method before timing."""
    p = jittered_lattice(500)
    for v in variants:
        NEIGHBOUR_SEARCHES.create(v.name, **v.params).pairs(p, RADIUS)


def run_comparison(
    sizes: tuple[int, ...] = DEFAULT_SIZES,
    repeats: int = 3,
    variants: tuple[Variant, ...] = VARIANTS,
    progress: Callable[[SizeResult], None] | None = None,
) -> list[SizeResult]:
    """Time and compare every variant at every size; see :func:`compare_at`."""
    warm_up(variants)
    results = []
    for n in sizes:
        results.append(compare_at(n, variants, repeats))
        if progress is not None:
            progress(results[-1])
    return results


def format_table(results: list[SizeResult], variants: tuple[Variant, ...] = VARIANTS) -> str:
    """Times in ms, one row per size, one column per variant."""
    labels = [v.label for v in variants]
    widths = [max(12, len(x) + 2) for x in labels]
    head = "".join(f"{x:>{w}}" for x, w in zip(labels, widths, strict=True))
    lines = [f"{'N':>9} {'pairs':>10}{head}  agree"]
    for r in results:
        cells = "".join(
            f"{r.times[x] * 1e3:>{w - 3}.2f} ms" if x in r.times else f"{'-':>{w}}"
            for x, w in zip(labels, widths, strict=True)
        )
        mark = "yes" if r.agree else "NO: " + ", ".join(r.disagreeing)
        lines.append(f"{r.n:>9} {r.pairs:>10} {cells}  {mark}")
    return "\n".join(lines)


def format_markdown(results: list[SizeResult], variants: tuple[Variant, ...] = VARIANTS) -> str:
    """The table of :func:`format_table` as Markdown (times in ms)."""
    labels = [v.label for v in variants]
    lines = [
        "| N | pairs | " + " | ".join(labels) + " | agree |",
        "|---:|---:|" + "---:|" * len(labels) + ":---|",
    ]
    for r in results:
        cells = " | ".join(f"{r.times[x] * 1e3:.2f}" if x in r.times else "–" for x in labels)
        mark = "yes" if r.agree else "**NO**: " + ", ".join(r.disagreeing)
        lines.append(f"| {r.n} | {r.pairs} | {cells} | {mark} |")
    return (
        "Search time in ms (best of the repeats) on a jittered lattice, radius 2 m; "
        "*agree*: every method returned the identical pair set.\n\n" + "\n".join(lines)
    )


def plot_times(
    results: list[SizeResult], path: Path | str, variants: tuple[Variant, ...] = VARIANTS
) -> Path:
    """Time against N on log-log axes, one line per variant, written as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    for v in variants:
        ns = [r.n for r in results if v.label in r.times]
        ts = [r.times[v.label] for r in results if v.label in r.times]
        if ns:
            ax.loglog(ns, ts, marker="o", label=v.label)
    ns = np.array([r.n for r in results], dtype=float)
    if ns.size:
        ref = min(r.times.get("linked-list", np.inf) for r in results[:1])
        if np.isfinite(ref):
            ax.loglog(ns, ref * ns / ns[0], "k:", lw=1, label="∝ N")
    ax.set_xlabel("number of parcels N")
    ax.set_ylabel("search time, s (best of repeats)")
    ax.set_title("Neighbour searches: jittered lattice, radius 2 m, circle")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


__all__ = [
    "DEFAULT_SIZES",
    "FULL_SIZES",
    "QUICK_SIZES",
    "SizeResult",
    "VARIANTS",
    "Variant",
    "canonical_key",
    "compare_at",
    "format_markdown",
    "format_table",
    "plot_times",
    "run_comparison",
]
