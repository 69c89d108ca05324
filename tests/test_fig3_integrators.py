"""The explicit/implicit comparison of the Fig. 3 jam (verification/fig3_integrators.py).

The verification case's full mode runs the paper's explicit scheme to rest
(EXPLICIT_REST, more than 40 min of CPU; its numbers are in the case's MEASURED).
Here, within the suite's budget: the rest-state measures on known profiles,
the explicit-step counter against an explicit run, the Fig. 3 case's rest
state (QUICK, implicit, Delta_min = 1e-7 1/s) continued with the explicit
scheme, which must keep it at rest, and the driver's checkpoint and resume.
"""

import numpy as np
import pytest

from verification import fig3_integrators as fi
from verification.fig3_static_jam import QUICK


def _jam(x, thickness, x_head, **kw):
    base = dict(x=np.asarray(x, float), thickness=np.asarray(thickness, float), x_head=x_head,
                x_boom=900.0, length_sim=900.0 - x_head, length_theory=200.0, toe_sim=0.8,
                toe_theory=0.8, l2=0.02)
    return dict(base, **kw)


def test_row_profile_groups_parcels_into_rows_in_x_order():
    x = np.array([30.0, 10.0, 20.0, 10.0, 30.0, 20.0, 40.0])
    t = np.array([3.0, 1.0, 2.0, 1.0, 3.0, 2.0, 5.0])
    xr, tr = fi.row_profile(x, t, 2)
    np.testing.assert_allclose(xr, [10.0, 20.0, (30.0 + 30.0 + 40.0) / 3])  # remainder: last row
    np.testing.assert_allclose(tr, [1.0, 2.0, 11.0 / 3])
    with pytest.raises(ValueError, match="n_across = 0"):
        fi.row_profile(x, t, 0)


def test_rest_state_difference_measures_known_differences():
    rows = np.repeat(np.arange(700.0, 900.0, 25.0), 4)
    t = 0.2 + 0.003 * (rows - 700.0)
    ref = _jam(rows, t, 690.0)
    same = fi.rest_state_difference(ref, _jam(rows, t, 690.0), width=100.0, parcel_size=25.0)
    assert same["profile_l2"] == 0.0 and same["profile_linf"] == 0.0
    assert same["length_difference"] == 0.0 and same["toe_difference"] == 0.0
    thicker = _jam(rows, 1.02 * t, 686.0, length_sim=214.0, toe_sim=0.808)
    d = fi.rest_state_difference(ref, thicker, width=100.0, parcel_size=25.0)
    np.testing.assert_allclose(d["profile_l2"], 0.02, rtol=1e-12)
    np.testing.assert_allclose(d["profile_linf"], 0.02, rtol=1e-12)
    np.testing.assert_allclose(d["length_difference"], 4.0 / 200.0)
    np.testing.assert_allclose(d["toe_difference"], 0.01)


@pytest.mark.slow
def test_explicit_step_counter_counts_the_steps_of_an_explicit_run():
    """Over 20 s of the quick case at Delta_min = 1e-4 1/s (~1000 explicit steps)."""
    config = dict(QUICK, t_max=20.0)
    explicit = fi.explicit_run(config, 1e-4)
    implicit = fi.implicit_run(config, 1e-4)
    assert explicit["sim_time"] == pytest.approx(20.0)
    assert explicit["steps"] > 100 * implicit["steps"]
    counted = implicit["counter"].explicit_steps
    assert counted == pytest.approx(explicit["steps"], rel=0.05)
    assert implicit["counter"].explicit_steps_until(10.0) == pytest.approx(counted / 2, rel=0.05)


@pytest.mark.slow
def test_the_fig3_rest_state_is_a_rest_state_of_the_explicit_scheme():
    case = fi.implicit_run(QUICK, fi.CASE_DELTA_MIN, keep_simulation=True)
    assert case["at_rest"] and case["l2"] <= 0.05
    # the paper's scheme would need ~1e8 steps to get there (explicit viscous limit ~1e-5 s)
    assert case["counter"].explicit_steps > 1e4 * case["steps"]
    cont = fi.continue_explicitly(case["simulation"], window=200.0)
    assert cont["window"] == pytest.approx(200.0)
    assert cont["max_speed"] < 5e-4
    assert cont["max_displacement"] < 0.1
    assert cont["max_thickness_change"] < 1e-3
    # the simulation given is left as it was
    assert case["simulation"].time == pytest.approx(case["sim_time"])


def test_run_to_rest_resumed_from_its_checkpoint_continues_the_same_run(tmp_path):
    """150 + 150 explicit steps through a pickled state = 300 steps in one go (EXPLICIT_REST)."""
    config, dm = fi.EXPLICIT_REST, fi.EXPLICIT_REST_DELTA_MIN
    whole = fi.run_to_rest(config, dm, "explicit", max_steps=300)
    ckpt = tmp_path / "state.pkl"
    first = fi.run_to_rest(config, dm, "explicit", checkpoint=ckpt, max_steps=150)
    assert first["steps"] == 150 and ckpt.exists()
    second = fi.run_to_rest(config, dm, "explicit", resume=ckpt, max_steps=150)
    assert second["resumed_from_step"] == 150 and second["steps"] == 300
    assert second["sim_time"] == whole["sim_time"]
    np.testing.assert_array_equal(second["x"], whole["x"])
    np.testing.assert_array_equal(second["thickness"], whole["thickness"])
    # the CPU time of the first part is carried over
    assert second["cpu_time"] > first["cpu_time"]
    with pytest.raises(ValueError, match="integrator = 'rk4'"):
        fi.run_to_rest(config, dm, "rk4")
