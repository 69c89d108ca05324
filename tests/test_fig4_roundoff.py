"""The round-off ensemble of the Fig. 4 case (verification/fig4_roundoff.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from verification import fig4_bank_friction as f4
from verification import fig4_roundoff as study


def test_the_ensemble_is_the_case_its_reference_solve_and_perturbed_runs():
    assert study.run_names(2) == ["schur-0", "bordered-0", "schur-1", "schur-2"]
    assert [study.parse_name(n) for n in study.run_names(1)] == [
        ("schur", 0), ("bordered", 0), ("schur", 1)]


@pytest.mark.parametrize("seeds", [-1, 1.5, True])
def test_a_bad_seed_count_is_refused(seeds):
    with pytest.raises(ValueError, match="seeds"):
        study.run_names(seeds)


@pytest.mark.parametrize("name", ["explicit-1", "schur", "schur-x", "bordered--1"])
def test_a_bad_run_name_is_refused(name):
    with pytest.raises(ValueError, match="run name"):
        study.parse_name(name)


def _case_simulation():
    box = []
    f4.simulate_bank_jam(**dict(f4.QUICK, **f4.CASE_METHOD), max_steps=0,
                         on_simulation=box.append)
    return box[0]


def test_the_perturbation_is_a_few_ulp_of_the_lateral_positions_only():
    sim = _case_simulation()
    x0, y0 = sim.parcels.position[:, 0].copy(), sim.parcels.position[:, 1].copy()
    study.perturb_lateral_positions(sim, 0)
    np.testing.assert_array_equal(sim.parcels.position[:, 1], y0)
    study.perturb_lateral_positions(sim, 3)
    y = sim.parcels.position[:, 1]
    np.testing.assert_array_equal(sim.parcels.position[:, 0], x0)
    change = np.abs(y - y0)
    assert change.max() > 0  # it does move them ...
    assert np.all(change <= 8 * study.PERTURBATION * np.abs(y0))  # ... by round-off only
    # a different seed, a different perturbation
    sim2 = _case_simulation()
    study.perturb_lateral_positions(sim2, 4)
    assert not np.array_equal(sim2.parcels.position[:, 1], y)


def test_the_summary_and_the_figure(tmp_path):
    records = []
    for k, (l2, mu, t) in enumerate([(0.036, 0.28, 8466.0), (0.043, 0.27, 6802.0),
                                     (0.052, 0.26, 5784.0)]):
        records.append(dict(name=f"schur-{k}", l2=l2, linf=0.1, length_error=-0.04,
                            near_boom_error=-0.01 * k, mu_fit=mu, sim_time=t,
                            steps=2000 + k))
    s = study.summary(records)
    assert s["runs"] == 3 and s["within_l2_target"] == 2
    assert s["l2"]["min"] == 0.036 and s["l2"]["max"] == 0.052
    assert s["mu_fit"]["mean"] == pytest.approx(0.27)
    assert s["sim_time"]["std"] == pytest.approx(np.std([8466.0, 6802.0, 5784.0], ddof=1))
    path = study.plot(records, tmp_path / "roundoff.png")
    assert path.stat().st_size > 10_000
    json.dumps(s)  # the record is plain JSON
