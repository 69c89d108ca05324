"""The run summary gives the boom's load, the processes' events and what the end state warns of."""

import re

import numpy as np
import pytest
from _riverice_toy import TINY_SCENARIO

from riverice.scenario import load_scenario
from riverice.scenario.runner import run_scenario, summary_text


def run(tmp_path, name, overrides=(), inflow=0.0, end=600.0):
    """The tiny scenario with its boom at 120 m and ice up to 110 m, run for ``end`` s."""
    path = tmp_path / f"{name}.toml"
    path.write_text(TINY_SCENARIO)
    scenario = load_scenario(path, ["geometry.booms=[[[120.0, 0.0], [120.0, 40.0]]]",
                                    "ice.extent=[0.0, 110.0]", f"ice.inflow_discharge={inflow}",
                                    f"time.end={end}", "time.output_interval=300.0",
                                    "time.checkpoint_interval=300.0", *overrides])
    result = run_scenario(scenario, tmp_path / name, progress=False, figures=False)
    return result, summary_text(result, scenario.data)


def test_the_summary_states_the_boom_load_the_run_recorded(tmp_path):
    result, text = run(tmp_path, "load")
    times, loads = result.simulation.channel.booms[0].load_series()
    found = re.search(r"boom load +'boom0': at its last record \(t = ([\d.]+) s\) the largest "
                      r"bin takes ([\d.]+) kN/m \(mean over the boom ([\d.]+) kN/m\); the most "
                      r"in the run ([\d.]+) kN/m at t = ([\d.]+) s", text)
    assert found, text
    last, largest, mean, peak, when = map(float, found.groups())
    assert last == pytest.approx(times[-1], rel=1e-5)
    assert largest == pytest.approx(loads[-1].max() / 1e3, rel=1e-3)
    assert mean == pytest.approx(loads[-1].mean() / 1e3, rel=1e-3)
    assert peak == pytest.approx(loads.max() / 1e3, rel=1e-3) and peak > 0
    assert when == pytest.approx(times[np.argmax(loads.max(axis=1))], rel=1e-5)
    assert "WARNING" not in text and "note " not in text


def test_a_submerged_boom_is_an_event_of_the_summary(tmp_path):
    result, text = run(tmp_path, "limit", ["processes.boom_limit=100"])
    (proc,) = [p for p in result.simulation.processes if hasattr(p, "submerged_booms")]
    t = proc.events[0]["time"]
    assert re.search(rf"event +t = {t:.6g} s: boom 'boom0' submerged \(load [\d.]+ kN/m\)",
                     text), text
    assert "boom load       'boom0'" in text  # its record up to then


def test_ice_on_the_bed_without_bed_friction_is_noted(tmp_path):
    """The flag is 'held by the bed' (eq. 37 > 0, which the water model's eqs. 12-13 read):
    with ice.bed_friction = 0 it stays False, and the note says that ice reaches the bed
    unheld; with bed friction the flag is the draft reaching the bed."""
    result, text = run(tmp_path, "shallow", ["hydraulics.depth=0.25"])
    p = result.simulation.parcels
    on_bed = 917.0 * p.thickness > 1000.0 * 0.25
    assert on_bed.any() and not p.grounded.any()
    assert f"{int(on_bed.sum())} parcel(s) reach the bed" in text
    assert "ice.bed_friction = 0" in text
    held, text = run(tmp_path, "held", ["hydraulics.depth=0.25", "ice.bed_friction=1.04"])
    p = held.simulation.parcels
    np.testing.assert_array_equal(p.grounded, 917.0 * p.thickness > 1000.0 * 0.25)
    assert p.grounded.any() and "reach the bed" not in text


def test_a_jam_that_reaches_the_inflow_is_warned_about(tmp_path):
    _, text = run(tmp_path, "short", inflow=3.0)
    assert re.search(r"WARNING +the jam reaches the inflow section: the ice there moves at "
                     r"[\d.]+ m/s in a 0.6 m/s current", text), text
    _, text = run(tmp_path, "long", inflow=0.3, end=300.0)
    assert "inflow section" not in text


def test_an_inflow_faster_than_the_current_can_carry_is_warned_about(tmp_path):
    from riverice.scenario.build import build_simulation

    with pytest.warns(UserWarning, match=r"ice.inflow_discharge = 20.0 m\^3/s needs the ice to "
                                         r"enter at 2.78 m/s .* but the current there is 0.6 "
                                         r"m/s"):
        build_simulation(load_scenario("default", ["ice.inflow_discharge=20"]))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        build_simulation(load_scenario("default", ["ice.inflow_discharge=2"]))  # 0.28 m/s


def test_a_friction_angle_in_radians_is_warned_about():
    with pytest.warns(UserWarning, match=r"ice.friction_angle = 0.8 degrees .* not radians "
                                         r"\(0.8 rad = 45.8 degrees\)"):
        load_scenario("default", ["ice.friction_angle=0.8"])
