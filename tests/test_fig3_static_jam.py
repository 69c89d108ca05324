"""Quick configuration of the Fig. 3 static-jam case (eq. 47); the full case is in verification/.

The case's QUICK configuration (1000 m x 200 m, boom 100 m from the end, 25 m
parcels filling x = 300-900 m, Courant number 0.3, the Gaussian in a 6l x 6l
window) so that the test runs in under a minute. The same physics and the same
measures as ``verification/fig3_static_jam.py``; its module docstring explains
pitfall 7 (the force jump at the edge of the paper's 4l x 4l window), which the
first test pins down on a single pair.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from riverice.kernels.gaussian import Gaussian
from riverice.sph import internal_acceleration, pair_geometry

_PATH = Path(__file__).resolve().parents[1] / "verification" / "fig3_static_jam.py"
_spec = importlib.util.spec_from_file_location("fig3_static_jam", _PATH)
fig3 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fig3)

QUICK = fig3.QUICK


pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def quick_jam():
    return fig3.simulate_jam(**QUICK)


def test_quick_jam_conserves_mass_and_forms_near_eq47(quick_jam):
    r = quick_jam
    assert abs(r["mass_change"]) < 1e-12
    assert abs(r["length_error"]) < 0.15
    assert abs(r["toe_error"]) < 0.15
    assert r["l2"] < 0.10
    # the stoppage froze the isotropic plastic state -P I (pitfall 1)
    np.testing.assert_allclose(r["frozen_sxx_over_p"], -1.0)


def test_quick_jam_meets_the_issue_tolerances_at_rest(quick_jam):
    r = quick_jam
    assert r["l2"] <= 0.05
    assert abs(r["length_error"]) <= 0.05
    # at rest by the stated criterion before t_max ...
    assert r["at_rest"] and r["sim_time"] < QUICK["t_max"]
    # ... and in equilibrium, not only held at V = 0 by the stoppage: the unbalanced
    # force over the jam body is a small fraction of the drag each parcel carries
    assert r["residual_rms"] < 0.1


def test_quick_jam_falls_short_of_the_stress_free_head_by_about_half_a_smoothing_length(
        quick_jam):
    """The simulated head is stress-free (analytic.jam_free_head_eq47), smeared over ~l.

    Against the free head the jam is short by 0.43-0.47 l at 25, 16.7 and 12.5 m
    parcels (the case's module docstring, "Convergence with the parcel size"); at
    25 m that nearly cancels the free head's extra length over eq. 47.
    """
    from riverice import analytic

    r = quick_jam
    volume = QUICK["concentration"] * QUICK["t_io"] * (r["x_boom"] - QUICK["fill_from"])
    free = analytic.jam_free_head_eq47(volume, t_io=QUICK["t_io"], v_water=QUICK["current"],
                                       c_w=QUICK["c_w"])
    assert r["length_free_head"] == pytest.approx(free.length)
    assert free.length > r["length_theory"]
    short = (r["length_free_head"] - r["length_sim"]) / QUICK["parcel_size"]
    assert 0.3 < short < 0.6


def _pair_acceleration(separation: float, truncation: float, l: float = 25.0) -> float:
    """Cross-channel internal acceleration of parcel 0 from parcel 1 at ``separation`` (m)."""
    pos = np.array([[0.0, 0.0], [0.0, separation]])
    geom = pair_geometry(pos, np.full(2, l), (np.array([0]), np.array([1])),
                         Gaussian(truncation=truncation))
    stress = np.full(2, -1000.0)  # -P I with P = 1 kPa
    return float(internal_acceleration(stress, stress, np.zeros(2), np.full(2, 0.6),
                                       np.full(2, 1.0), np.full(2, 1e5), np.full(2, 550.0),
                                       geom)[0, 1])


def test_paper_window_edge_makes_the_pair_force_jump_and_the_wider_window_does_not():
    """Pitfall 7: at the edge of the 4l x 4l window the pair force drops from 8.5 % of its
    peak to zero; with the 6l x 6l window it is continuous there and jumps by 0.09 % at 3l."""
    l = 25.0
    peak = _pair_acceleration(l / np.sqrt(2.0), 2.0)  # largest pair force, at r = l/sqrt 2
    eps = 1e-6
    inside, outside = (_pair_acceleration(2 * l * (1 + s), 2.0) / peak for s in (-eps, eps))
    np.testing.assert_allclose(inside, 4 * np.exp(-4) / (np.sqrt(2) * np.exp(-0.5)), rtol=1e-4)
    assert outside == 0.0
    inside3, outside3 = (_pair_acceleration(2 * l * (1 + s), 3.0) / peak for s in (-eps, eps))
    np.testing.assert_allclose(inside3, outside3, rtol=1e-4)
    edge3 = _pair_acceleration(3 * l * (1 - eps), 3.0) / peak
    np.testing.assert_allclose(edge3, 6 * np.exp(-9) / (np.sqrt(2) * np.exp(-0.5)), rtol=1e-4)
    assert _pair_acceleration(3 * l * (1 + eps), 3.0) == 0.0
    assert edge3 < 0.011 * inside


def test_jam_case_rejects_unknown_law():
    with pytest.raises(ValueError, match="law = 'hibler'; known: stoppage"):
        fig3.simulate_jam(law="hibler")


def test_resumable_run_continues_where_the_checkpoint_left_off(tmp_path):
    """Two pieces of 15 steps through the checkpoint equal one run of 30 steps."""
    config = dict(QUICK, max_steps=15)
    checkpoint = tmp_path / "state.pkl"
    first = fig3.simulate_jam_resumable(config, checkpoint, progress=False)
    assert checkpoint.exists() and first["resumed_from_step"] == 0
    second = fig3.simulate_jam_resumable(config, checkpoint, progress=False)
    assert second["resumed_from_step"] == 15 and second["cpu_time"] >= first["cpu_time"]
    whole = fig3.simulate_jam(**dict(QUICK, max_steps=30))
    assert np.array_equal(second["x"], whole["x"]) and np.array_equal(second["y"], whole["y"])
    assert np.array_equal(second["thickness"], whole["thickness"])
    with pytest.raises(ValueError, match="checkpoint_every"):
        fig3.simulate_jam_resumable(config, checkpoint, checkpoint_every=0.0)
