"""The block-tridiagonal direct solve of the implicit step against SuperLU.

:mod:`riverice.integrators.block_solve` numbers the unknowns along the
channel, cuts the numbering into blocks that couple only with their
neighbours and eliminates block by block with dense LU. It solves the same
system as ``scipy.sparse.linalg.spsolve`` (the reference path,
``LeapfrogImplicit(solver="superlu")``), so the two answers must agree to
round-off; its compiled kernels must give the numbers of their plain
references.
"""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from test_implicit_jacobian import random_problem

from riverice.integrators import LeapfrogImplicit
from riverice.integrators import block_solve as bs
from riverice.integrators.implicit import _system_compiled, drag_jacobian


def strip_system(seed: int, n: int = 300, reach: float = 3.0):
    """A random non-symmetric system of n parcels in a strip, coupled within ``reach``.

    Parcels scattered in a 60 x 4 strip, unknowns ``[u; v]`` in a random
    parcel numbering; entries between parcels closer than ``reach``, a
    diagonal that makes the symmetric part positive definite.
    """
    rng = np.random.default_rng(seed)
    pos = np.column_stack([rng.uniform(0, 60, n), rng.uniform(0, 4, n)])
    dist = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    near = dist < reach
    blocks = [[rng.normal(size=(n, n)) * near for _ in range(2)] for _ in range(2)]
    dense = np.block(blocks)
    dense += np.diag(np.abs(dense).sum(axis=1) + 1.0)
    return sp.csr_matrix(dense), pos, rng.normal(size=2 * n)


def unknowns(n):
    dof = np.arange(2 * n)
    return np.where(dof < n, dof, dof - n), (dof >= n).astype(np.int64)


@pytest.mark.parametrize("seed", [0, 1])
def test_block_solve_equals_superlu_on_a_strip(seed):
    a, pos, b = strip_system(seed)
    parcel, comp = unknowns(pos.shape[0])
    perm, starts, work, _ = bs.strip_order(a, pos, parcel, comp)
    assert starts.size > 4  # a real block structure, not one dense block
    x = bs.BlockBandedLU.factor(a, perm, starts).solve(b)
    ref = spla.spsolve(a.tocsc(), b)
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-11 * np.abs(ref).max())
    assert np.linalg.norm(a @ x - b) < 1e-11 * np.linalg.norm(b)


@pytest.mark.parametrize("seed", [0, 2])
def test_compiled_kernels_equal_their_references(seed):
    a, pos, _ = strip_system(seed)
    parcel, comp = unknowns(pos.shape[0])
    perm = bs.unknown_permutation(bs.principal_axis_order(pos), parcel, comp, pos.shape[0])
    starts = bs.block_partition(a, perm, "numba")
    np.testing.assert_array_equal(starts, bs.block_partition(a, perm, "numpy"))
    last = bs.band_extent(bs.coupling_reach(a, perm, "numba"), starts)
    compiled = bs.dense_band(a, perm, starts, last, "numba")
    reference = bs.dense_band(a, perm, starts, last, "numpy")
    for got, want in zip(compiled, reference, strict=True):
        assert len(got) == len(want)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_array_equal(g, w)
    # and the blocks hold the whole matrix
    total = sum(np.abs(blk).sum() for part in compiled for blk in part)
    assert total == pytest.approx(np.abs(a.data).sum(), rel=1e-12)


def test_partition_is_block_tridiagonal_and_bad_starts_are_refused():
    a, pos, _ = strip_system(3)
    parcel, comp = unknowns(pos.shape[0])
    perm = bs.unknown_permutation(bs.principal_axis_order(pos), parcel, comp, pos.shape[0])
    starts = bs.block_partition(a, perm)
    pa = a[perm][:, perm].tocoo()
    block = np.searchsorted(starts, np.arange(a.shape[0]), side="right") - 1
    assert np.abs(block[pa.row] - block[pa.col]).max() == 1
    # one block of the partition cut in two: entries fall outside the three diagonals
    bad = np.sort(np.concatenate([starts, [(starts[1] + starts[2]) // 2 + 1,
                                           (starts[2] + starts[3]) // 2]]))
    for backend in ("numba", "numpy"):
        with pytest.raises(ValueError, match="outside the block-banded pattern"):
            bs.dense_band(a, perm, bad, np.minimum(np.arange(bad.size - 1) + 1, bad.size - 2),
                          backend)


@pytest.mark.filterwarnings("ignore::scipy.linalg.LinAlgWarning")
def test_a_singular_block_raises():
    a = sp.csr_matrix(np.array([[1.0, 2.0], [2.0, 4.0]]))
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        bs.BlockBandedLU.factor(a, np.arange(2), np.array([0, 2]))


def test_workspace_is_reused_and_grows():
    work = bs.BlockWorkspace()
    a, pos, b = strip_system(4, n=120)
    parcel, comp = unknowns(pos.shape[0])
    perm, starts, _, _ = bs.strip_order(a, pos, parcel, comp)
    first = bs.BlockBandedLU.factor(a, perm, starts, workspace=work).solve(b)
    held = work.buffers(0, 0)[0]
    again = bs.BlockBandedLU.factor(a, perm, starts, workspace=work).solve(b)
    assert work.buffers(0, 0)[0] is held
    np.testing.assert_array_equal(first, again)
    big, pos2, b2 = strip_system(5, n=300)
    p2, c2 = unknowns(pos2.shape[0])
    perm2, starts2, _, _ = bs.strip_order(big, pos2, p2, c2)
    x = bs.BlockBandedLU.factor(big, perm2, starts2, workspace=work).solve(b2)
    np.testing.assert_allclose(big @ x, b2, atol=1e-10 * np.abs(b2).max())


@pytest.mark.parametrize("seed", [0, 4])
def test_implicit_system_block_solve_equals_superlu(seed):
    """The step's own system (held parcels dropped, ghosts, oblique walls)."""
    problem = random_problem(seed)
    integ = LeapfrogImplicit(courant=0.3, solver="block-tridiagonal")
    dt = integ.time_step(problem)
    parts = integ.linear_parts(problem)
    n = problem.parcels.n
    jxx, jxy, jyy = drag_jacobian(problem)
    a0 = problem.frozen_acceleration() + problem.drag_acceleration(problem.parcels.velocity)
    free = np.ones(2 * n, dtype=bool)
    free[np.concatenate([problem.held, problem.held])] = False
    system, rhs = _system_compiled(parts, n, dt, jxx, jxy, jyy, a0, free)
    idx = np.flatnonzero(free)
    x = integ.solve(system, rhs[idx], problem, idx)
    ref = spla.spsolve(system, rhs[idx])
    assert integ.last_solve["blocks"] >= 2
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-11 * np.abs(ref).max())


@pytest.mark.parametrize("seed", [0, 4])
def test_implicit_step_gives_the_same_velocities_with_either_solver(seed):
    problem = random_problem(seed)
    block = LeapfrogImplicit(courant=0.3, solver="block-tridiagonal")
    superlu = LeapfrogImplicit(courant=0.3, solver="superlu")
    v_b = block.new_velocity(problem, block.time_step(problem))
    problem._implicit_parts = None
    v_s = superlu.new_velocity(problem, superlu.time_step(problem))
    assert np.abs(v_s).max() > 1e-3
    np.testing.assert_allclose(v_b, v_s, rtol=0, atol=1e-11 * np.abs(v_s).max())


def test_solver_choice_is_checked_and_auto_picks_by_size(monkeypatch):
    from riverice.integrators import implicit

    assert LeapfrogImplicit().solver == "auto"
    with pytest.raises(ValueError, match="solver = 'cg' is not one of"):
        LeapfrogImplicit(solver="cg")
    problem = random_problem(6)
    integ = LeapfrogImplicit()
    integ.new_velocity(problem, integ.time_step(problem))
    assert integ.last_solve == {"solver": "superlu"}  # 2n < AUTO_BLOCK_UNKNOWNS
    monkeypatch.setattr(implicit, "AUTO_BLOCK_UNKNOWNS", 10)
    v_block = integ.new_velocity(problem, integ.time_step(problem))
    assert integ.last_solve["solver"] == "block-tridiagonal"
    monkeypatch.setattr(implicit, "AUTO_BLOCK_MEMORY", 1.0)  # blocks too large: SuperLU
    v_superlu = integ.new_velocity(problem, integ.time_step(problem))
    assert integ.last_solve["solver"] == "superlu" and integ.last_solve["block_memory"] > 1
    np.testing.assert_allclose(v_block, v_superlu, rtol=0, atol=1e-11 * np.abs(v_superlu).max())


def test_blas_threads_is_checked_and_limits_the_block_solve():
    from threadpoolctl import threadpool_info

    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="blas_threads = "):
            LeapfrogImplicit(blas_threads=bad)
    seen = []
    import riverice.integrators.block_solve as module

    original = module.BlockBandedLU.factor.__func__

    def spy(cls, *args, **kwargs):
        seen.append({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})
        return original(cls, *args, **kwargs)

    problem = random_problem(0)
    integ = LeapfrogImplicit(solver="block-tridiagonal")
    try:
        module.BlockBandedLU.factor = classmethod(spy)
        integ.new_velocity(problem, integ.time_step(problem))
    finally:
        module.BlockBandedLU.factor = classmethod(original)
    assert seen == [{1}]
    assert LeapfrogImplicit(blas_threads=None).blas_threads is None


@pytest.mark.parametrize("seed", [0, 1])
def test_banded_partition_of_depth_one_is_block_tridiagonal(seed):
    """Depth 1: band_partition is block_partition and each tile couples with the next only."""
    a, pos, _ = strip_system(seed)
    parcel, comp = unknowns(pos.shape[0])
    perm, starts, _, _ = bs.strip_order(a, pos, parcel, comp)
    np.testing.assert_array_equal(bs.band_partition(a, perm, 1), starts)
    banded = bs.BlockBandedLU.factor(a, perm, starts)
    assert np.all(banded.last == np.minimum(np.arange(starts.size - 1) + 1, starts.size - 2))


@pytest.mark.parametrize("depth", [2, 3, 5])
@pytest.mark.parametrize("seed", [0, 2])
def test_banded_lu_equals_superlu(seed, depth):
    a, pos, b = strip_system(seed)
    parcel, comp = unknowns(pos.shape[0])
    perm, starts, work, _ = bs.strip_order(a, pos, parcel, comp, depth=depth)
    lu = bs.BlockBandedLU.factor(a, perm, starts)
    # tiles about 1/depth of the coupling range: each couples with up to `depth` tiles ahead
    ahead = lu.last - np.arange(lu.last.size)
    assert ahead.max() == depth and starts.size > 3 * depth
    assert work < bs.band_work(*_tridiagonal(a, perm))
    ref = spla.spsolve(a.tocsc(), b)
    x = lu.solve(b)
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-11 * np.abs(ref).max())
    assert np.linalg.norm(a @ x - b) < 1e-11 * np.linalg.norm(b)


def _tridiagonal(a, perm):
    starts = bs.block_partition(a, perm)
    return starts, bs.band_extent(bs.coupling_reach(a, perm, "numba"), starts)


@pytest.mark.parametrize("seed", [0, 2])
def test_banded_kernels_equal_their_references(seed):
    a, pos, _ = strip_system(seed)
    parcel, comp = unknowns(pos.shape[0])
    perm = bs.unknown_permutation(bs.principal_axis_order(pos), parcel, comp, pos.shape[0])
    np.testing.assert_array_equal(bs.coupling_reach(a, perm, "numba"),
                                  bs.coupling_reach(a, perm, "numpy"))
    starts = bs.band_partition(a, perm, 3, "numba")
    np.testing.assert_array_equal(starts, bs.band_partition(a, perm, 3, "numpy"))
    last = bs.band_extent(bs.coupling_reach(a, perm, "numba"), starts)
    compiled = bs.dense_band(a, perm, starts, last, "numba")
    reference = bs.dense_band(a, perm, starts, last, "numpy")
    for got, want in zip(compiled, reference, strict=True):
        assert len(got) == len(want)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_array_equal(g, w)
    # the upper panels are Fortran-ordered (the LAPACK solves work in place)
    assert all(u.flags.f_contiguous for u in compiled[1])
    total = sum(np.abs(blk).sum() for part in compiled for blk in part)
    assert total == pytest.approx(np.abs(a.data).sum(), rel=1e-12)


def test_band_partition_refuses_a_bad_depth_and_bad_tiles():
    a, pos, _ = strip_system(3)
    parcel, comp = unknowns(pos.shape[0])
    perm = bs.unknown_permutation(bs.principal_axis_order(pos), parcel, comp, pos.shape[0])
    for depth in (0, 1.5, True):
        with pytest.raises(ValueError, match="depth"):
            bs.band_partition(a, perm, depth)
    starts = bs.band_partition(a, perm, 3)
    last = bs.band_extent(bs.coupling_reach(a, perm, "numba"), starts)
    for backend in ("numba", "numpy"):
        with pytest.raises(ValueError, match="outside the block-banded pattern"):
            bs.dense_band(a, perm, starts, np.maximum(last - 1, np.arange(last.size)), backend)
    with pytest.raises(ValueError, match="block_depth"):
        LeapfrogImplicit(block_depth=0)


@pytest.mark.parametrize("depth", [1, 4])
def test_implicit_step_with_banded_tiles_equals_superlu(depth):
    problem = random_problem(4)
    block = LeapfrogImplicit(courant=0.3, solver="block-tridiagonal", block_depth=depth)
    superlu = LeapfrogImplicit(courant=0.3, solver="superlu")
    v_b = block.new_velocity(problem, block.time_step(problem))
    v_s = superlu.new_velocity(problem, superlu.time_step(problem))
    assert block.last_solve["depth"] == depth and block.last_solve["blocks"] >= 2
    np.testing.assert_allclose(v_b, v_s, rtol=0, atol=1e-11 * np.abs(v_s).max())
