"""Neighbour searches: every method returns exactly the brute-force pair set.

One contract class, :class:`NeighbourSearchContract`, holds the tests; each
method's test class subclasses it and names the method. Brute force itself is
checked against a plain double loop and hand-worked examples.
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from riverice.neighbours import (
    NEIGHBOUR_SEARCHES,
    NeighbourSearch,
    Pairs,
    heapsort,
    jittered_lattice,
    linked_list,
    quadtree,
    validate_search_input,
)
from riverice.neighbours.heapsort import heapsort_order, heapsort_segment

ROOT = Path(__file__).resolve().parents[1]
KINDS = (
    "random",
    "clustered",
    "collinear",
    "duplicated",
    "snapped",
    "far-offset",
    "sparse",
    "single",
    "empty",
)


def double_loop_pairs(positions, radius, window="circle") -> set[tuple[int, int]]:
    """Plain-Python reference: test every pair with the contract's rule.

    Uses the same shifted coordinates as the methods (validate_search_input),
    so decisions at the exact window edge are taken on the same numbers.
    """
    s = validate_search_input(positions, radius, window)
    x, y, r = s.positions[:, 0].tolist(), s.positions[:, 1].tolist(), s.radius.tolist()
    found = set()
    for i in range(s.n):
        for j in range(i + 1, s.n):
            dx, dy, big = x[j] - x[i], y[j] - y[i], max(r[i], r[j])
            hit = abs(dx) < big and abs(dy) < big if s.square else dx * dx + dy * dy < big * big
            if hit:
                found.add((i, j))
    return found


@st.composite
def point_sets(draw, max_n: int = 150):
    """(positions, radius, window) covering the point-set kinds of issue 2, part 3."""
    kind = draw(st.sampled_from(KINDS))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = {"single": 1, "empty": 0}.get(kind) or draw(st.integers(2, max_n))
    side = draw(st.floats(1.0, 30.0))
    if kind == "random":
        p = rng.uniform(0.0, side, (n, 2))
    elif kind == "clustered":  # jam-like: a dense band with 10x the density around it
        dense = n // 2
        p = rng.uniform(0.0, side, (n, 2))
        p[:dense] = rng.uniform(0.0, side / np.sqrt(10.0), (dense, 2)) + side / 3
    elif kind == "collinear":
        angle = draw(st.sampled_from([0.0, np.pi / 2, np.pi / 4, 0.3]))
        t = rng.uniform(0.0, side, n)
        p = np.stack([t * np.cos(angle), t * np.sin(angle)], axis=1)
    elif kind == "duplicated":
        unique = rng.uniform(0.0, side / 4, (max(1, n // 4), 2))
        p = unique[rng.integers(0, unique.shape[0], n)]
    elif kind == "snapped":  # exact ties r_ij == radius test the strict "<"
        p = rng.integers(0, 8, (n, 2)) * 0.5
    elif kind == "far-offset":
        p = rng.uniform(0.0, side, (n, 2)) + np.array([1.0e6, -1.0e6])
    elif kind == "sparse":  # few points far apart: the cell grid must not explode
        p = rng.uniform(0.0, 1.0e6, (n, 2))
    else:
        p = rng.uniform(0.0, side, (n, 2))
    if kind == "snapped":
        scale = draw(st.sampled_from([0.5, 1.0, 1.5]))
    else:
        scale = draw(st.floats(0.05, 3.0))
    if draw(st.booleans()):
        radius = scale
    else:
        radius = scale * rng.uniform(0.2, 1.0, n)
        if kind == "snapped":
            radius = scale * rng.integers(1, 3, n) * 0.5
    window = draw(st.sampled_from(["circle", "square"]))
    return p, radius, window


def plain_python(compiled):
    """The plain-Python function behind a numba dispatcher (itself under NUMBA_DISABLE_JIT)."""
    return getattr(compiled, "py_func", compiled)


def _lattice_case(n: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    p = jittered_lattice(n, seed=3)
    return p, np.random.default_rng(4).uniform(0.5, 2.5, p.shape[0])


@functools.cache
def _lattice_reference(window: str) -> frozenset[tuple[int, int]]:
    p, radius = _lattice_case()
    return frozenset(NEIGHBOUR_SEARCHES.create("brute-force").pairs(p, radius, window).as_set())


class NeighbourSearchContract:
    """Tests every registered method must pass; subclasses set ``name``/``params``."""

    name: str = ""
    params: dict = {}

    def make(self) -> NeighbourSearch:
        return NEIGHBOUR_SEARCHES.create(self.name, **self.params)

    def reference(self, positions, radius, window) -> set[tuple[int, int]]:
        return NEIGHBOUR_SEARCHES.create("brute-force").pairs(positions, radius, window).as_set()

    def check_pairs(self, pairs: Pairs) -> None:
        assert isinstance(pairs, Pairs)
        assert pairs.i.dtype == np.int64 and pairs.j.dtype == np.int64
        assert pairs.i.shape == pairs.j.shape
        assert np.all(pairs.i < pairs.j)
        assert len(pairs.as_set()) == len(pairs), "a pair was returned twice"

    def test_registered(self):
        assert self.name in NEIGHBOUR_SEARCHES.available()
        assert type(self.make()).registry_name == self.name

    # Each subclass runs this test with its own (constant) method: the
    # "differing executors" warning is expected for a shared contract class.
    @settings(suppress_health_check=[HealthCheck.differing_executors, HealthCheck.too_slow])
    @given(point_sets())
    def test_same_pairs_as_reference(self, case):
        positions, radius, window = case
        found = self.make().pairs(positions, radius, window)
        self.check_pairs(found)
        assert found.as_set() == self.reference(positions, radius, window)

    @pytest.mark.parametrize("window", ["circle", "square"])
    def test_jittered_lattice_variable_radius(self, window):
        if type(self) is TestBruteForce:  # against the (slow) plain double loop
            p, radius = _lattice_case(600)
            expected = self.reference(p, radius, window)
        else:
            p, radius = _lattice_case()
            expected = _lattice_reference(window)  # brute force, computed once
        found = self.make().pairs(p, radius, window)
        self.check_pairs(found)
        assert found.as_set() == expected

    @pytest.mark.parametrize("guess", [0.0, 0.5, 100.0])
    def test_output_buffer_guess_does_not_change_the_pairs(self, guess):
        """A too-small first buffer makes the compiled search run again, exactly."""
        p, radius = _lattice_case()
        search = self.make()
        if not hasattr(search, "_pairs_per_parcel"):
            pytest.skip("this method sizes its output itself")
        search._pairs_per_parcel = guess
        found = search.pairs(p, radius, "circle")
        self.check_pairs(found)
        assert found.as_set() == _lattice_reference("circle")
        assert search._pairs_per_parcel == pytest.approx(len(found) / p.shape[0])

    def test_hand_worked_examples(self):
        s = self.make()
        line = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
        assert s.pairs(line, 1.5).as_set() == {(0, 1)}
        assert s.pairs(line, 1.0).as_set() == set()  # r_ij == radius is not a pair
        assert s.pairs(line, 2.0000001).as_set() == {(0, 1), (1, 2)}
        # variable radius: the larger radius of the two decides
        assert s.pairs(line, np.array([2.5, 0.1, 0.1])).as_set() == {(0, 1)}
        assert s.pairs(line, np.array([0.1, 0.1, 3.5])).as_set() == {(0, 2), (1, 2)}
        diagonal = np.array([[0.0, 0.0], [0.9, 0.9]])
        assert s.pairs(diagonal, 1.0, "circle").as_set() == set()
        assert s.pairs(diagonal, 1.0, "square").as_set() == {(0, 1)}

    def test_empty_and_single(self):
        s = self.make()
        for p in (np.empty((0, 2)), np.array([[5.0, -2.0]])):
            found = s.pairs(p, 1.0)
            assert len(found) == 0 and found.i.dtype == np.int64

    def test_far_offset_matches_unshifted(self):
        p = jittered_lattice(500, seed=5)
        here = self.make().pairs(p, 1.3).as_set()
        far = self.make().pairs(p + np.array([1.0e6, 2.0e6]), 1.3)
        self.check_pairs(far)
        assert far.as_set() == self.reference(p + np.array([1.0e6, 2.0e6]), 1.3, "circle")
        # a shift can move exact-edge decisions only; this jittered set has none
        assert far.as_set() == here

    def test_all_duplicates(self):
        p = np.ones((40, 2)) * 7.0
        assert len(self.make().pairs(p, 0.1)) == 40 * 39 // 2

    def test_radius_larger_than_domain(self):
        p = np.random.default_rng(6).uniform(0.0, 1.0, (60, 2))
        assert len(self.make().pairs(p, 100.0)) == 60 * 59 // 2

    @pytest.mark.parametrize(
        ("positions", "radius", "message"),
        [
            ([[0.0, 0.0], [1.0, 2.0], [np.nan, 0.0]], 1.0, r"positions\[2\].*nan"),
            ([[0.0, 0.0], [1.0, np.inf]], 1.0, r"positions\[1\].*inf"),
            ([[0.0, 0.0], [1.0, -np.inf]], 1.0, r"positions\[1\].*-inf"),
            ([[0.0, 0.0], [1.0, 2.0]], 0.0, r"radius = 0\.0"),
            ([[0.0, 0.0], [1.0, 2.0]], -1.5, r"radius = -1\.5"),
            ([[0.0, 0.0], [1.0, 2.0]], np.nan, r"radius = nan"),
            ([[0.0, 0.0], [1.0, 2.0], [3.0, 3.0]], [1.0, 0.0, 1.0], r"radius\[1\] = 0\.0"),
            ([[0.0, 0.0], [1.0, 2.0], [3.0, 3.0]], [1.0, 1.0, -2.0], r"radius\[2\] = -2\.0"),
            ([[0.0, 0.0], [1.0, 2.0]], [np.nan, 1.0], r"radius\[0\] = nan"),
            ([[0.0, 0.0], [1.0, 2.0]], [1.0, 1.0, 1.0], r"radius.*shape \(2,\).*\(3,\)"),
            ([[0.0, 0.0, 0.0]], 1.0, r"positions must have shape \(n, 2\).*\(1, 3\)"),
            ([0.0, 1.0], 1.0, r"positions must have shape \(n, 2\).*\(2,\)"),
            (np.zeros((2, 2, 2)), 1.0, r"positions must have shape \(n, 2\)"),
        ],
    )
    def test_bad_input_names_index_and_value(self, positions, radius, message):
        with pytest.raises(ValueError, match=message):
            self.make().pairs(np.asarray(positions, dtype=float), radius)

    def test_unknown_window(self):
        with pytest.raises(ValueError, match="window.*'circle', 'square'"):
            self.make().pairs(np.zeros((3, 2)), 1.0, "hexagon")


class TestBruteForce(NeighbourSearchContract):
    name = "brute-force"

    def reference(self, positions, radius, window):
        return double_loop_pairs(positions, radius, window)

    def test_small_blocks_give_the_same_pairs(self):
        p = jittered_lattice(300, seed=8)
        whole = NEIGHBOUR_SEARCHES.create(self.name).pairs(p, 2.0).as_set()
        blocks = NEIGHBOUR_SEARCHES.create(self.name, block_entries=500).pairs(p, 2.0)
        assert blocks.as_set() == whole


class TestLinkedList(NeighbourSearchContract):
    name = "linked-list"


class TestHeapsortStrips(NeighbourSearchContract):
    name = "heapsort"


class TestHeapsortPaperList(NeighbourSearchContract):
    name = "heapsort"
    params = {"strips": False}


class TestQuadtree(NeighbourSearchContract):
    name = "quadtree"


class TestQuadtreeSmallLeaves(NeighbourSearchContract):
    name = "quadtree"
    params = {"leaf_size": 1}


class TestKDTree(NeighbourSearchContract):
    name = "kdtree"


def test_every_registered_method_is_tested():
    tested = {
        cls.name
        for cls in NeighbourSearchContract.__subclasses__()
        if cls.name  # type: ignore
    }
    assert tested == set(NEIGHBOUR_SEARCHES.available())


@given(st.lists(st.floats(-1e6, 1e6), max_size=200) | st.lists(st.sampled_from([0.0, 1.0, 2.0])))
def test_heapsort_sorts(values):
    keys = np.array(values, dtype=float)
    order = heapsort_order(keys)
    assert sorted(order.tolist()) == list(range(keys.size))
    np.testing.assert_array_equal(keys[order], np.sort(keys))
    # the plain-Python path (what NUMBA_DISABLE_JIT=1 runs) gives the same sort
    k2, items = keys.copy(), np.arange(keys.size)
    plain_python(heapsort_segment)(k2, items, 0, keys.size)
    np.testing.assert_array_equal(k2, np.sort(keys))
    np.testing.assert_array_equal(keys[items], k2)


def test_heapsort_segment_sorts_only_its_segment():
    keys = np.array([9.0, 8.0, 3.0, 1.0, 2.0, 0.0])
    items = np.arange(6)
    heapsort_segment(keys, items, 2, 5)
    np.testing.assert_array_equal(keys, [9.0, 8.0, 1.0, 2.0, 3.0, 0.0])
    np.testing.assert_array_equal(items, [0, 1, 3, 4, 2, 5])


@pytest.mark.parametrize("module", [heapsort, linked_list, quadtree])
def test_pair_rule_copies_agree(module):
    """Each compiled module keeps its own copy of the pair test; all must be the rule."""
    values = [0.0, 0.5, -0.5, 1.0, -1.0, 1.0 - 1e-16, 1.5, 2.0]
    radii = [0.5, 1.0, 1.5]
    for dx in values:
        for dy in values:
            for ra in radii:
                for rb in radii:
                    big = max(ra, rb)
                    circle = dx * dx + dy * dy < big * big
                    square = abs(dx) < big and abs(dy) < big
                    for fn in (module.in_window, plain_python(module.in_window)):
                        assert fn(dx, dy, ra, rb, False) == circle
                        assert fn(dx, dy, ra, rb, True) == square


def test_bad_method_options():
    with pytest.raises(ValueError, match="leaf_size"):
        NEIGHBOUR_SEARCHES.create("quadtree", leaf_size=0)
    with pytest.raises(ValueError, match="unknown neighbour search 'octree'; known: brute-force"):
        NEIGHBOUR_SEARCHES.get("octree")


_NO_JIT_SCRIPT = """
import json, sys
import numpy as np
from riverice.neighbours import NEIGHBOUR_SEARCHES
import numba
assert numba.config.DISABLE_JIT
cases = json.loads(sys.stdin.read())
out = []
for name, params, p, radius, window in cases:
    found = NEIGHBOUR_SEARCHES.create(name, **params).pairs(np.array(p), np.array(radius), window)
    out.append(sorted(map(list, found.as_set())))
print(json.dumps(out))
"""


def _no_jit_cases():
    rng = np.random.default_rng(11)
    cases = []
    methods = [
        ("linked-list", {}),
        ("heapsort", {}),
        ("heapsort", {"strips": False}),
        ("quadtree", {"leaf_size": 4}),
    ]
    for window in ("circle", "square"):
        p = jittered_lattice(90, seed=12)
        radius = rng.uniform(0.5, 2.0, p.shape[0])
        for name, params in methods:
            cases.append((name, params, p.tolist(), radius.tolist(), window))
    return cases


def test_numba_disabled_path_gives_the_same_pairs():
    """NUMBA_DISABLE_JIT=1 runs the plain-Python code; it must agree with the compiled."""
    cases = _no_jit_cases()
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-c", _NO_JIT_SCRIPT],
        input=json.dumps(cases),
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    plain = json.loads(proc.stdout)
    for (name, params, p, radius, window), expected in zip(cases, plain, strict=True):
        compiled = NEIGHBOUR_SEARCHES.create(name, **params).pairs(np.array(p), radius, window)
        assert sorted(map(list, compiled.as_set())) == expected, (name, params, window)
        assert len(expected) > 100  # the case is not trivially empty


def test_comparison_command_agrees_and_plots(tmp_path, capsys):
    """``riverice compare-searches --max-n 1000`` times, compares and plots."""
    from riverice.cli import main

    status = main(["compare-searches", "--max-n", "1000", "--repeats", "1", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert status == 0, out
    assert "identical pair set" in out
    assert (tmp_path / "neighbour_search_times.png").stat().st_size > 1000
    table = json.loads((tmp_path / "neighbour_search_times.json").read_text())
    assert table[0]["n"] == 1000 and table[0]["agree"] is True
    assert set(table[0]["seconds"]) >= {"brute-force", "heapsort", "linked-list", "quadtree"}


def test_comparison_detects_a_disagreeing_method(monkeypatch):
    """The agreement check is real: a search that drops a pair is reported."""
    from riverice.neighbours import comparison
    from riverice.neighbours.brute_force import BruteForceSearch

    class DropsOnePair(BruteForceSearch):
        def pairs(self, positions, radius, window="circle"):
            found = super().pairs(positions, radius, window)
            return Pairs(found.i[1:], found.j[1:])

    monkeypatch.setitem(NEIGHBOUR_SEARCHES._classes, "test-drops-one", DropsOnePair)
    variants = (comparison.Variant("brute-force", "brute-force"),
                comparison.Variant("drops", "test-drops-one"))  # fmt: skip
    result = comparison.compare_at(200, variants, repeats=1)
    assert not result.agree and result.disagreeing == ["drops"]


def test_benchmark_script_runs_on_a_small_size(capsys):
    """Smoke test of benchmarks/bench_neighbours.py (its timings are not judged here)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "bench_neighbours", ROOT / "benchmarks" / "bench_neighbours.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    result = bench.bench_size(3000, 1, bench.METHODS)
    assert result["agree"] and all(result["agree"].values())
    assert result["pairs"] > 3000
    bench.print_table([result])
    bench.print_targets([result])
    out = capsys.readouterr().out
    assert "every method's pair set equals cKDTree's" in out
    assert "not run: no target verdicts" in out
