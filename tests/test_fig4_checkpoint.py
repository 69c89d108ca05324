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
