"""The Fig. 3 threshold study: its configurations and the case's ``law_options``."""

from __future__ import annotations

import inspect

import pytest

from riverice.laws import ViscousPlasticLaw
from verification import fig3_static_jam as f3
from verification import fig3_thresholds as study


def test_every_threshold_is_scaled_by_the_factor_and_the_damping_time_divided():
    one, two = study.config(1.0), study.config(2.0)
    assert one["law_options"] == dict(stop_speed=5e-4, critical_speed=1e-3,
                                      critical_strain_rate=1e-4)
    for key in ("rest_speed", "delta_min"):
        assert two[key] == pytest.approx(2 * one[key])
    for key, value in one["law_options"].items():
        assert two["law_options"][key] == pytest.approx(2 * value)
    assert two["damping_time"] == pytest.approx(one["damping_time"] / 2)
    assert set(one) <= set(inspect.signature(f3.simulate_jam).parameters)
    assert set(one["law_options"]) <= set(inspect.signature(ViscousPlasticLaw).parameters)
    assert 1.0 in study.FACTORS and min(study.FACTORS) < 1 < max(study.FACTORS)


def test_law_options_reach_the_law_and_are_refused_for_a_law_without_stoppage():
    # the law's own check names the bad threshold: the options are passed through
    with pytest.raises(ValueError, match="critical_speed"):
        f3.simulate_jam(**dict(f3.QUICK, max_steps=1), law_options=dict(critical_speed=-1.0))
    with pytest.raises(ValueError, match="law_options .* stoppage laws only; law = 'plain'"):
        f3.simulate_jam(**dict(f3.QUICK, max_steps=1), law="plain",
                        law_options=dict(critical_speed=2e-3))
