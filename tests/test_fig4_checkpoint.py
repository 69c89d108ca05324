"""The Fig. 4 checkpoint: a run stopped and continued gives the uninterrupted run's numbers."""

from __future__ import annotations

import numpy as np
import pytest

from verification import fig4_bank_friction as f4

# a 100 m wide channel, 4 parcels of 25 m across (144 parcels): a few seconds for 40 steps
SMALL = dict(f4.PAPER, length=1000.0, width=100.0, boom_from_end=100.0, fill_from=100.0,
             parcel_size=25.0, t_max=1e5)


def test_a_run_continued_from_its_checkpoint_equals_an_uninterrupted_run(tmp_path):
    whole = f4.simulate_bank_jam(**SMALL, max_steps=40)
    ckpt = tmp_path / "fig4.pkl"
    first = f4.simulate_bank_jam(**SMALL, max_steps=25, checkpoint=ckpt)
    assert ckpt.exists() and first["steps"] == 25 and first["resumed_from_step"] == 0
    rest = f4.simulate_bank_jam(**SMALL, max_steps=15, checkpoint=ckpt)
    assert rest["resumed_from_step"] == 25 and rest["steps"] == 40
    for key in ("x", "y", "vx", "vy", "thickness", "stopped"):
        np.testing.assert_array_equal(rest[key], whole[key], err_msg=key)
    # the records kept across the interruption: the step history and the run's totals
    np.testing.assert_array_equal(rest["history"], whole["history"])
    for key in ("l2", "max_speed", "sim_time", "releases", "outside_max", "guard_actions"):
        assert rest[key] == whole[key], key
    assert rest["cpu_time"] >= first["cpu_time"]


def test_a_checkpoint_of_other_arguments_is_refused_and_kept(tmp_path):
    ckpt = tmp_path / "fig4.pkl"
    f4.simulate_bank_jam(**SMALL, max_steps=2, checkpoint=ckpt)
    before = ckpt.read_bytes()
    with pytest.raises(ValueError, match="other arguments"):
        f4.simulate_bank_jam(**dict(SMALL, current=0.8), max_steps=2, checkpoint=ckpt)
    assert ckpt.read_bytes() == before  # nothing lost


def test_checkpoint_every_must_be_positive():
    with pytest.raises(ValueError, match="checkpoint_every = 0"):
        f4.simulate_bank_jam(**SMALL, max_steps=1, checkpoint_every=0)


def test_the_full_mode_checkpoints_its_two_full_size_runs_and_resumes_them(tmp_path,
                                                                            monkeypatch):
    """``run(out_dir)`` (full): the paper and other sets checkpoint into ``out_dir`` and print
    progress; run again into the same folder they continue; the mechanism check and the
    quick mode do neither. (Small stand-ins for the configurations, 3 steps a run.)"""
    calls = []
    real = f4.simulate_bank_jam

    def short(**kwargs):
        calls.append(kwargs)
        return real(**dict(kwargs, max_steps=3))

    for name in ("PAPER", "OTHER", "QUICK", "QUICK_OTHER"):
        monkeypatch.setattr(f4, name, dict(SMALL))
    monkeypatch.setattr(f4, "simulate_bank_jam", short)
    monkeypatch.setattr(f4, "evaluate",
                        lambda out_dir, main, alt, mech, quick, threshold: (main, alt, mech))
    main, alt, mech = f4.run(tmp_path, quick=False)
    assert [c.get("checkpoint") for c in calls] == [tmp_path / "fig4_paper.pkl",
                                                    tmp_path / "fig4_other.pkl", None, None]
    assert callable(calls[0]["progress"]) and "progress" not in calls[2]
    # the threshold check: the quick paper set with every rest-state threshold halved
    check = calls[3]
    assert check["law_options"] == dict(critical_speed=5e-4, critical_strain_rate=5e-5)
    assert (check["stop_speed"], check["rest_speed"], check["delta_min"]) == (2.5e-4, 2.5e-4,
                                                                              5e-8)
    assert check["damping_time"] == 2 * f4.CASE_METHOD["damping_time"]
    assert check["courant"] == f4.CASE_METHOD["courant"] and "lateral_stress_ratio" not in check
    assert calls[0]["t_max"] == f4.FULL_T_MAX
    assert (tmp_path / "fig4_paper.pkl").exists() and (tmp_path / "fig4_other.pkl").exists()
    assert main["resumed_from_step"] == alt["resumed_from_step"] == 0
    main, alt, _ = f4.run(tmp_path, quick=False)  # into the same folder: continued
    assert main["resumed_from_step"] == alt["resumed_from_step"] == 3
    assert main["steps"] == alt["steps"] == 6
    calls.clear()
    f4.run(tmp_path / "quick", quick=True)
    assert all("checkpoint" not in c for c in calls)
    assert not (tmp_path / "quick").exists() or not list((tmp_path / "quick").glob("*.pkl"))


def test_the_threshold_check_is_a_metric_with_its_figure_and_note(tmp_path):
    """``evaluate`` turns the threshold-check run into an L2 metric against the same 5 %
    target, a figure and a note (3 steps of a small run stand in for every run)."""
    r = f4.simulate_bank_jam(**dict(SMALL, max_steps=3))
    r["params"] = dict(SMALL)
    result = f4.evaluate(tmp_path, r, r, r, quick=True, threshold=r)
    check = [m for m in result.metrics if m.name.startswith("threshold check")]
    assert len(check) == 1 and check[0].value == r["l2"] and check[0].tolerance == 0.05
    assert f"x {f4.THRESHOLD_CHECK:g}" in check[0].name
    assert (tmp_path / "fig4_threshold_check.png").stat().st_size > 10_000
    assert any(note.startswith("threshold check: ") for note in result.notes)
    without = f4.evaluate(tmp_path / "none", r, r, r, quick=True)
    assert len(without.metrics) == len(result.metrics) - 1
