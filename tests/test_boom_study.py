"""The boom study's runs go through the scenario runner's loop (verification/boom_study.py).

A tiny configuration of the reconstructed reach (300 m cells, 4 across, a few
minutes of model time) so that the test runs in seconds: the member writes the
runner's outputs (time series, checkpoints, the resolved scenario), a run
resumed from its checkpoint ends exactly where the uninterrupted run ends, and
a run that fails inside the loop leaves the runner's diagnosis.
"""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

_PATH = Path(__file__).resolve().parents[1] / "verification" / "boom_study.py"
_spec = importlib.util.spec_from_file_location("boom_study", _PATH)
boom_study = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(boom_study)

TINY = dict(spacing=400.0, n_across=3, spin_up_hours=0.02)
HOURS = 0.05


def test_member_goes_through_the_runner_loop_and_resumes_exactly(tmp_path):
    """A sweep member writes the runner's outputs; a member stopped part-way and run
    again resumes from its checkpoint and ends exactly where the uninterrupted one ends."""
    from riverice.io.checkpoint import latest_checkpoint, load_checkpoint
    from riverice.sweep import COMPLETE_MARKER, run_member, sweep_members
    from riverice.sweep.plan import parse_vary

    member = sweep_members([parse_vary("processes.entrainment=true")])[0]
    fn = boom_study.BoomStudyMember(HOURS, figures=False, **TINY)
    res = run_member(fn, member, tmp_path / "fresh")
    folder = tmp_path / "fresh"
    assert res.status == "complete", res.error
    assert (folder / COMPLETE_MARKER).is_file()
    assert (folder / "timeseries.nc").is_file()
    assert (folder / "scenario.toml").is_file()
    assert list((folder / "checkpoints").glob("checkpoint_*.pkl"))
    fresh = json.loads((folder / "results.json").read_text())
    assert fresh["what_ran"]["processes"]["entrainment"] is True
    assert fresh["simulated_time_s"] == pytest.approx(HOURS * 3600.0)  # lands on time.end
    assert "entrainment" in fresh["process_removed_volume_m3"]

    part = boom_study.run_case(None, HOURS, tmp_path / "part", figures=False,
                               overrides=[*member.overrides, "time.max_steps=2"], **TINY)
    assert part["steps"] == 2 and part["simulated_time_s"] < HOURS * 3600.0
    again = run_member(fn, member, tmp_path / "part")  # the member finds the checkpoint
    assert again.status == "complete", again.error
    done = json.loads((tmp_path / "part" / "results.json").read_text())
    assert done["what_ran"]["resumed"] is True
    assert done["steps"] == fresh["steps"]
    assert again.metrics["max_thickness"] == res.metrics["max_thickness"]
    a = load_checkpoint(latest_checkpoint(tmp_path / "fresh" / "checkpoints"))["simulation"]
    b = load_checkpoint(latest_checkpoint(tmp_path / "part" / "checkpoints"))["simulation"]
    np.testing.assert_array_equal(a.parcels.position, b.parcels.position)
    np.testing.assert_array_equal(a.hydrodynamics.eta, b.hydrodynamics.eta)


def test_failure_inside_the_loop_is_diagnosed(tmp_path, monkeypatch):
    class Fails:
        def __call__(self, sim):
            if sim.state.step_count >= 2:
                raise FloatingPointError("injected failure")

    from riverice.scenario import build as scenario_build

    real = scenario_build.build_processes
    monkeypatch.setattr(scenario_build, "build_processes", lambda data: [*real(data), Fails()])
    from riverice.sweep import FAILED_MARKER, SweepMember, run_member

    fn = boom_study.BoomStudyMember(HOURS, figures=False, **TINY)
    res = run_member(fn, SweepMember(0, ()), tmp_path / "bad")
    assert res.status == "failed"
    assert "run failed at step 2" in res.error
    assert "injected failure" in (tmp_path / "bad" / "FAILED.txt").read_text()
    assert (tmp_path / "bad" / FAILED_MARKER).is_file()
    results = json.loads((tmp_path / "bad" / "results.json").read_text())
    assert results["error"].startswith("SimulationFailure: run failed at step 2")


def test_a_rerun_with_other_hours_is_refused_not_skipped(tmp_path):
    """The member says what it runs (settings): a finished member is skipped only if unchanged."""
    from riverice.sweep import SweepFolderConflict, run_sweep, sweep_members
    from riverice.sweep.plan import parse_vary

    members = sweep_members([parse_vary("processes.entrainment=false")])
    fn = boom_study.BoomStudyMember(HOURS, figures=False, **TINY)
    assert fn.settings(members[0])["hours"] == HOURS
    out = tmp_path / "study"
    first = run_sweep(members, fn, out, processes=False, summary=False)
    assert [r.status for r in first.results] == ["complete"]
    again = run_sweep(members, boom_study.BoomStudyMember(HOURS, figures=False, **TINY), out,
                      processes=False, summary=False)
    assert [r.status for r in again.results] == ["skipped"]
    with pytest.raises(SweepFolderConflict, match="hours"):
        run_sweep(members, boom_study.BoomStudyMember(2 * HOURS, figures=False, **TINY), out,
                  processes=False, summary=False)


def test_the_section_5_boom_reaches_both_banks():
    """The reconstructed boom stopped 0.165 m short of each bank; a parcel went round its
    end and left the reach (2026-12-24). The channel now closes such a gap."""
    from riverice.scenario import load_scenario
    from riverice.scenario.build import build_channel

    channel = build_channel(load_scenario("missouri").data)
    (boom,) = channel.booms
    for end in boom.line.vertices[[0, -1]]:
        gap = min(float(b.project(end[None]).distance[0]) for b in channel.banks)
        assert gap < 1e-9, gap


@pytest.mark.parametrize("argv, words", [
    (["base", "--hours", "-1"], "argument --hours: '-1'; allowed: simulated hours > 0"),
    (["base", "--spacing", "-5"], "argument --spacing: '-5'; allowed: a mesh spacing > 0"),
    (["feasibility", "--discharges", "abc"], "'abc' is not a number; allowed: discharges"),
    (["feasibility", "--boom-limits", "0,-5"], "'-5'; allowed: design loads >= 0, N/m"),
    (["compare"], "compare needs --reference"),
])
def test_bad_study_arguments_get_one_line(argv, words, capsys):
    with pytest.raises(SystemExit) as exc:
        boom_study.main(argv)
    assert exc.value.code == 2 and words in capsys.readouterr().err


def test_bad_study_input_found_later_is_one_line_too(tmp_path, capsys):
    assert boom_study.main(["evidence", "--out", str(tmp_path)]) == 1
    assert "no feasibility sweep members" in capsys.readouterr().err
    assert boom_study.main(["base", "--hours", "0.01", "--set", "ice.thicknes=0.3",
                            "--out", str(tmp_path / "b")]) == 1
    assert "unknown key 'ice.thicknes'" in capsys.readouterr().err


def test_the_base_run_states_its_answer_in_words():
    res = {"simulated_time_s": 7200.0, "max_boom_load_bin_N_per_m": 30882.0,
           "final_mean_boom_load_N_per_m": 20671.0, "static_load_at_toe_N_per_m": 16495.0,
           "what_ran": {"processes": {"boom_limit": 25000.0}}, "error": "",
           "metrics": {"retained": False, "passed_ice_volume": 424.3, "max_thickness": 4.27,
                       "stage_rise": 1.09}}
    text = boom_study.verdict(res)
    assert "after 2 simulated hours, with a boom failing above 25000 N/m" in text
    assert "424.3 m^3 of ice passed the boom" in text
    assert "largest boom load 30.9 kN/m" in text and "late in the run 20.7 kN/m" in text
    res["metrics"]["retained"] = True
    res["what_ran"]["processes"]["boom_limit"] = 0.0
    assert "the boom held all the ice" in boom_study.verdict(res)
    assert "100 % effective boom" in boom_study.verdict(res)
    res["error"] = "FloatingPointError: boom"
    assert boom_study.verdict(res).startswith("no answer: the run failed after 2 simulated")
