"""The sweep engine: members, Dask runs, summary, failures kept, skip on re-run."""

from __future__ import annotations

import csv
import json
import pickle

import numpy as np
import pytest

from riverice.analytic import jam_length_eq48
from riverice.processes.static_jam import static_boom_load
from riverice.sweep import (
    COMPLETE_MARKER,
    FAILED_MARKER,
    StaticJamMember,
    SweepMember,
    parse_vary,
    read_marker,
    run_member,
    run_sweep,
    sweep_members,
)

TOY = """
[scenario]
name = "toy"
[geometry]
length = 5000.0
width = 500.0
booms = [[[4500.0, 0.0], [4500.0, 500.0]]]
[hydraulics]
current_u = 0.6
depth = 10.0
[ice]
thickness = 0.2
concentration = 0.6
extent = [0.0, 4500.0]
bank_friction = 1.04
[methods]
hydrodynamics = "finite-element"
[time]
end = 3600.0
"""


@pytest.fixture
def toy(tmp_path):
    path = tmp_path / "toy.toml"
    path.write_text(TOY)
    return path


def test_cartesian_product_names_and_overrides():
    members = sweep_members([parse_vary("flow.discharge=400,566,850"),
                             parse_vary("ice.manning=0.02,0.06")])
    assert len(members) == 6
    assert members[0].parameters == (("hydraulics.discharge", 400),
                                      ("hydraulics.manning_ice", 0.02))
    assert members[-1].name == "discharge=850__manning_ice=0.06"
    assert members[1].overrides == ["hydraulics.discharge=400", "hydraulics.manning_ice=0.06"]
    assert len({m.name for m in members}) == 6
    assert sweep_members([])[0].name == "base"


@pytest.mark.parametrize("bad", ["flow.discharge", "discharge=1,2", "a.b=1,,2", "a.b=1,1"])
def test_bad_vary_items_are_named(bad):
    with pytest.raises(ValueError, match="vary"):
        parse_vary(bad)


def test_repeated_key_rejected():
    with pytest.raises(ValueError, match="more than once"):
        sweep_members([parse_vary("ice.manning=0.02"), parse_vary("hydraulics.manning_ice=0.03")])


def test_static_jam_member_matches_theory(toy, tmp_path):
    member = SweepMember(0, (("hydraulics.current_u", 0.6),))
    metrics = StaticJamMember(toy)(member, tmp_path)
    length, toe = jam_length_eq48(0.6 * 0.2 * 4500.0, width=500.0, v_water=0.6, c_w=0.02)
    assert metrics["max_thickness"] == pytest.approx(toe)
    assert metrics["jam_length"] == pytest.approx(length)
    assert metrics["max_boom_load"] == pytest.approx(static_boom_load(toe))
    assert metrics["retained"] is True
    # a design load below the static load: the boom cannot hold the jam
    assert StaticJamMember(toy, design_load=0.5 * metrics["max_boom_load"])(
        member, tmp_path)["retained"] is False


def test_static_boom_load_formula():
    # 1/2 K_p (1 - s) rho_i g N_max t^2 with K_p = tan^2(45 + 23 deg) = 6.1261
    load = static_boom_load(2.0)
    assert load == pytest.approx(0.5 * 6.1261 * (1 - 0.917) * 917 * 9.81 * 0.6 * 4.0, rel=1e-3)


def test_member_function_is_picklable(toy):
    fn = pickle.loads(pickle.dumps(StaticJamMember(toy, ["ice.thickness=0.3"])))
    assert fn.overrides == ["ice.thickness=0.3"]


def test_sweep_on_dask_reports_failures_and_skips_complete(toy, tmp_path):
    out = tmp_path / "sweep"
    members = sweep_members([parse_vary("hydraulics.current_u=0.4,0.6"),
                             parse_vary("ice.thickness=0.2,-1")])
    fn = StaticJamMember(toy)
    first = run_sweep(members, fn, out, workers=2, processes=False)
    status = {r.member.name: r.status for r in first.results}
    assert status == {"current_u=0.4__thickness=0.2": "complete",
                      "current_u=0.4__thickness=-1": "failed",
                      "current_u=0.6__thickness=0.2": "complete",
                      "current_u=0.6__thickness=-1": "failed"}
    # one folder per member; markers; failure kept with its error
    for m in members:
        assert (out / m.name).is_dir()
    bad = out / "current_u=0.4__thickness=-1"
    assert (bad / FAILED_MARKER).is_file() and not (bad / COMPLETE_MARKER).exists()
    assert "ice.thickness" in json.loads((bad / FAILED_MARKER).read_text())["error"]
    rows = list(csv.DictReader(open(first.summary_csv)))
    assert [r["status"] for r in rows] == ["complete", "failed", "complete", "failed"]
    assert "out of range" in rows[1]["error"] and rows[0]["error"] == ""
    assert float(rows[2]["max_boom_load"]) > float(rows[0]["max_boom_load"]) > 0
    assert first.summary_png.stat().st_size > 1000
    # faster current -> thicker jam (eq. 49: t_eq ~ V)
    assert float(rows[2]["max_thickness"]) > float(rows[0]["max_thickness"])

    # re-run: the complete members are skipped (not re-run), the failed ones retried
    good = out / "current_u=0.6__thickness=0.2"
    stamp = (good / COMPLETE_MARKER).stat().st_mtime_ns
    log = tmp_path / "calls.txt"  # a file: Dask serialises the function, a list would be copied

    class Counting(StaticJamMember):
        def __call__(self, member, folder):
            with open(log, "a") as fh:
                fh.write(member.name + "\n")
            return super().__call__(member, folder)

    second = run_sweep(members, Counting(toy), out, workers=1, processes=False)
    assert sorted(log.read_text().split()) == ["current_u=0.4__thickness=-1",
                                               "current_u=0.6__thickness=-1"]
    assert [r.status for r in second.results] == ["skipped", "failed", "skipped", "failed"]
    assert (good / COMPLETE_MARKER).stat().st_mtime_ns == stamp
    assert {k: repr(v) for k, v in second.results[2].metrics.items()} == {
        k: repr(v) for k, v in first.results[2].metrics.items()}  # repr: nan == nan


def test_run_member_marker_roundtrip(tmp_path):
    member = SweepMember(3, (("a.b", 1.5), ("c.d", "x")))
    res = run_member(lambda m, f: {"max_boom_load": float("nan"), "retained": True}, member,
                     tmp_path / "m")
    assert res.status == "complete"
    back = read_marker(tmp_path / "m")
    assert back.status == "skipped" and back.member == member
    assert back.metrics["retained"] is True and back.metrics["max_boom_load"] != 0.0


def test_interrupted_member_is_not_complete(tmp_path):
    """A member that dies before the marker (no marker written) runs again."""
    member = SweepMember(0, (("a.b", 1),))

    def boom(m, f):
        (f / "partial.nc").write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_member(boom, member, tmp_path / "m")
    assert read_marker(tmp_path / "m") is None
    assert run_member(lambda m, f: {}, member, tmp_path / "m").status == "complete"


def test_workers_validated(tmp_path):
    with pytest.raises(ValueError, match="workers"):
        run_sweep([], StaticJamMember("x"), tmp_path, workers=0)


def test_cli_sweep(toy, tmp_path, capsys):
    from riverice.cli import main

    out = tmp_path / "cli"
    code = main(["sweep", str(toy), "--member", "static-jam", "--threads", "--vary",
                 "hydraulics.current_u=0.5,0.7", "--out", str(out)])
    assert code == 0, capsys.readouterr()
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert [r["member"] for r in rows] == ["current_u=0.5", "current_u=0.7"]
    assert all(r["status"] == "complete" for r in rows)


def test_cli_static_jam_sweep_judges_retained_against_a_design_load(toy, tmp_path, capsys):
    from riverice.cli import main

    common = ["sweep", str(toy), "--member", "static-jam", "--threads", "--vary",
              "hydraulics.current_u=0.5,0.7"]
    assert main([*common, "--out", str(tmp_path / "any")]) == 0
    assert "no --design-load: 'retained' says only" in capsys.readouterr().out
    rows = list(csv.DictReader(open(tmp_path / "any" / "summary.csv")))
    loads = [float(r["max_boom_load"]) for r in rows]
    assert [r["retained"] for r in rows] == ["True", "True"]
    # a design load between the two members' static loads: only the lighter one is held
    limit = 0.5 * (loads[0] + loads[1])
    assert main([*common, "--design-load", str(limit), "--out", str(tmp_path / "held")]) == 0
    rows = list(csv.DictReader(open(tmp_path / "held" / "summary.csv")))
    assert [r["retained"] for r in rows] == [str(x <= limit) for x in loads]
    assert sorted(r["retained"] for r in rows) == ["False", "True"]
    assert main(["sweep", str(toy), "--design-load", "100", "--threads", "--vary",
                 "hydraulics.current_u=0.5", "--out", str(tmp_path / "x")]) == 1
    assert "--design-load is for --member static-jam" in capsys.readouterr().err


def test_cli_sweep_of_a_key_the_hydrodynamics_ignores_is_refused(toy, tmp_path, capsys):
    """flow.discharge on a uniform current: every member would be the same run."""
    from riverice.cli import main

    out = tmp_path / "noop"
    code = main(["sweep", "default", "--threads", "--vary", "flow.discharge=400,566",
                 "--out", str(out)])
    assert code == 1 and not out.exists()
    err = capsys.readouterr().err
    assert "--vary hydraulics.discharge" in err and "does not read it" in err
    # with the hydrodynamics varied too, the finite-element members read it: the sweep runs
    code = main(["sweep", "default", "--threads", "--vary",
                 "methods.hydrodynamics=uniform,finite-element", "--vary",
                 "flow.discharge=400,566", "--set", "time.end=1", "--out", str(out)])
    assert code == 0 and "does not read it" not in capsys.readouterr().err


def test_a_hydraulics_key_the_method_ignores_is_warned_about():
    from riverice.scenario import load_scenario

    with pytest.warns(UserWarning, match=r"hydraulics.discharge = 400 has no effect with "
                                         r"methods.hydrodynamics = 'uniform'"):
        load_scenario("default", ["hydraulics.discharge=400"])


def test_cli_sweep_member_failure_exits_4(toy, tmp_path, capsys, monkeypatch):
    """A member that fails while running is listed and the exit status is 4."""
    from riverice.cli import main
    from riverice.sweep import members as member_kinds

    class FailsFast(StaticJamMember):
        def __call__(self, member, folder):
            if member.as_dict()["hydraulics.current_u"] == 0.7:
                raise FloatingPointError("injected failure")
            return super().__call__(member, folder)

    monkeypatch.setitem(member_kinds.MEMBER_KINDS, "static-jam", FailsFast)
    out = tmp_path / "bad"
    code = main(["sweep", str(toy), "--member", "static-jam", "--threads", "--vary",
                 "hydraulics.current_u=0.5,0.7", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 4, captured
    assert "1 of 2 member(s) failed" in captured.err
    assert "failed   current_u=0.7: FloatingPointError: injected failure" in captured.out
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert [r["status"] for r in rows] == ["complete", "failed"]


@pytest.mark.parametrize("vary, key", [("ice.thicknes=0.2,0.3", "'ice.thicknes'"),
                                       ("ice.thickness=0.2,-1", "ice.thickness = -1")])
def test_cli_sweep_validates_every_member_before_running(toy, tmp_path, capsys, vary, key):
    """A bad key or value in a member's scenario: status 1 naming it, nothing run or written
    (was: every member sent to the cluster and failed, status 4)."""
    from riverice.cli import main

    out = tmp_path / "out"
    code = main(["sweep", str(toy), "--member", "static-jam", "--threads", "--vary", vary,
                 "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 1, captured
    assert captured.err.startswith("riverice sweep: error: sweep member ")
    assert key in captured.err
    assert captured.out == ""  # refused before the banner
    assert not out.exists()


def test_cli_sweep_rejects_workers_below_one_before_printing(toy, tmp_path, capsys):
    from riverice.cli import main

    code = main(["sweep", str(toy), "--member", "static-jam", "--workers", "0", "--vary",
                 "ice.thickness=0.2", "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    assert code == 1
    assert captured.out == ""
    assert "--workers 0: must be an integer >= 1" in captured.err
    assert not (tmp_path / "out").exists()


def test_cli_sweep_banner_says_what_runs(toy, tmp_path, capsys):
    """--threads: threads in this process; else worker processes (the re-run skips every
    member, so no process cluster is started here)."""
    from riverice.cli import main

    args = ["sweep", str(toy), "--member", "static-jam", "--vary", "ice.thickness=0.2",
            "--out", str(tmp_path / "out")]
    assert main([*args, "--threads", "--workers", "2"]) == 0
    assert "on a local cluster of 2 thread(s) in this process into" in capsys.readouterr().out
    assert main([*args, "--workers", "3"]) == 0
    out = capsys.readouterr().out
    assert "on a local cluster of 3 worker process(es) into" in out
    assert "skipped  thickness=0.2" in out


def _snapshot(folder):
    """Every file under ``folder`` with its bytes."""
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def test_cli_rerun_with_other_settings_is_refused_then_overwritten(toy, tmp_path, capsys):
    """Re-running into a sweep folder with other --set values: refused (status 1, naming the
    folder and what differs) with nothing rewritten; --overwrite replaces the members; an
    identical re-run and an extended sweep still skip the finished members."""
    from riverice.cli import main

    out = tmp_path / "sw"
    common = ["sweep", str(toy), "--member", "static-jam", "--threads", "--out", str(out)]
    base = [*common, "--vary", "ice.thickness=0.2,0.3"]
    assert main([*base, "--set", "time.end=100"]) == 0
    capsys.readouterr()
    before = _snapshot(out)
    first = list(csv.DictReader(open(out / "summary.csv")))

    code = main([*base, "--set", "time.end=200", "--set", "ice.inflow_discharge=5"])
    captured = capsys.readouterr()
    assert code == 1, captured
    err = captured.err
    assert f"sweep folder {str(out)!r}" in err
    assert "thickness=0.2, thickness=0.3" in err
    assert "scenario.time.end: 100.0 -> 200.0" in err
    assert "scenario.ice.inflow_discharge: 0.0 -> 5.0" in err
    assert "--out" in err and "--overwrite" in err
    assert captured.out == ""
    assert _snapshot(out) == before  # sweep.json, summary and members untouched

    code = main([*base, "--set", "time.end=200", "--set", "ice.inflow_discharge=5",
                 "--overwrite"])
    captured = capsys.readouterr()
    assert code == 0, captured
    assert "replacing the outputs of 2 member(s)" in captured.out
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert [r["status"] for r in rows] == ["complete", "complete"]
    assert float(rows[0]["ice_per_width"]) > float(first[0]["ice_per_width"])  # the inflow
    plan = json.loads((out / "sweep.json").read_text())
    assert plan["overrides"] == ["time.end=200", "ice.inflow_discharge=5"]
    record = json.loads((out / "thickness=0.2" / "MEMBER.json").read_text())
    assert record["settings"]["scenario"]["time"]["end"] == 200.0

    # the same settings again, spelled differently (200.0), and one value more
    code = main([*common, "--vary", "ice.thickness=0.2,0.3,0.4",
                 "--set", "time.end=200.0", "--set", "ice.inflow_discharge=5"])
    captured = capsys.readouterr()
    assert code == 0, captured
    assert [r["status"] for r in csv.DictReader(open(out / "summary.csv"))] == [
        "skipped", "skipped", "complete"]


def test_rerun_check_on_folders_without_member_records(toy, tmp_path):
    """Folders of an older version (no MEMBER.json): the sweep.json plan is compared; for a
    scenario member its resolved scenario.toml, even where sweep.json was already
    rewritten with the new settings (as the old version did)."""
    from riverice.scenario import load_scenario
    from riverice.sweep import ScenarioMember, SweepFolderConflict, folder_conflicts

    out = tmp_path / "sw"
    members = sweep_members([parse_vary("ice.thickness=0.2,0.3")])
    run_sweep(members, StaticJamMember(toy, ["time.end=100"]), out, processes=False,
              plan={"overrides": ["time.end=100"]})
    for m in members:
        (out / m.name / "MEMBER.json").unlink()
    assert folder_conflicts(out, members, StaticJamMember(toy, ["time.end=100"]),
                            {"overrides": ["time.end=100"]}) == []
    plan_text = (out / "sweep.json").read_text()
    with pytest.raises(SweepFolderConflict, match="overrides: \\['time.end=100'\\] -> "
                       "\\['time.end=200'\\]") as info:
        run_sweep(members, StaticJamMember(toy, ["time.end=200"]), out, processes=False,
                  plan={"overrides": ["time.end=200"]})
    assert [c.name for c in info.value.conflicts] == [m.name for m in members]
    assert (out / "sweep.json").read_text() == plan_text  # not rewritten before the check

    # a finished scenario member of the old version: scenario.toml + COMPLETE.json
    legacy = tmp_path / "legacy"
    member = members[0]
    folder = legacy / member.name
    folder.mkdir(parents=True)
    load_scenario(toy, ["time.end=100", *member.overrides]).write(folder / "scenario.toml")
    run_member(lambda m, f: {"max_boom_load": 1.0}, member, folder)
    new = ScenarioMember(toy, ["time.end=200"])
    plan = {"overrides": ["time.end=200"]}
    (legacy / "sweep.json").write_text(json.dumps(
        {"function": f"riverice.sweep.members.{new!r}", "members": [], **plan}))
    conflicts = folder_conflicts(legacy, [member], new, plan)
    assert [c.name for c in conflicts] == [member.name]
    assert "scenario.time.end: 100.0 -> 200.0" in conflicts[0].differences
    assert folder_conflicts(legacy, [member], ScenarioMember(toy, ["time.end=100"]),
                            plan) == []


def test_overwrite_replaces_only_the_members_that_differ(toy, tmp_path):
    out = tmp_path / "sw"
    members = sweep_members([parse_vary("ice.thickness=0.2,0.3")])
    run_sweep(members, StaticJamMember(toy), out, processes=False)
    keep = out / members[0].name / COMPLETE_MARKER
    stamp = keep.stat().st_mtime_ns
    # the second member's folder holds outputs of another scenario
    record = out / members[1].name / "MEMBER.json"
    data = json.loads(record.read_text())
    data["settings"]["scenario"]["ice"]["density"] = 900.0
    record.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="scenario.ice.density: 900.0 -> 917.0"):
        run_sweep(members, StaticJamMember(toy), out, processes=False)
    result = run_sweep(members, StaticJamMember(toy), out, processes=False, overwrite=True)
    assert [r.status for r in result.results] == ["skipped", "complete"]
    assert keep.stat().st_mtime_ns == stamp
    assert json.loads(record.read_text())["settings"]["scenario"]["ice"]["density"] == 917.0


SMALL_RUN = """
[scenario]
name = "small"
[geometry]
length = 1000.0
width = 200.0
booms = [[[800.0, 0.0], [800.0, 200.0]]]
[hydraulics]
current_u = 0.5
depth = 10.0
[ice]
thickness = 0.3
concentration = 0.6
parcel_size = 40.0
extent = [560.0, 780.0]
[methods]
hydrodynamics = "uniform"
[time]
end = 240.0
output_interval = 240.0
checkpoint_interval = 240.0
[output]
snapshots = false
figures = false
"""


def test_scenario_member_runs_the_simulation(tmp_path):
    """Real coupled runs as sweep members: retained at 0.5 m/s, entrained at 1.0 m/s."""
    pytest.importorskip("riverice.simulation")
    from riverice.sweep import ScenarioMember

    path = tmp_path / "small.toml"
    path.write_text(SMALL_RUN)
    members = sweep_members([parse_vary("hydraulics.current_u=0.5,1.0"),
                             parse_vary("processes.entrainment=true")])
    result = run_sweep(members, ScenarioMember(path), tmp_path / "out", processes=False)
    assert [r.status for r in result.results] == ["complete", "complete"], result.results
    slow, fast = (r.metrics for r in result.results)
    assert slow["retained"] is True and slow["passed_ice_volume"] == 0.0
    assert slow["max_boom_load"] > 0.0  # the jam pushes on the boom
    assert fast["retained"] is False and fast["passed_ice_volume"] > 0.0
    assert (tmp_path / "out" / members[0].name / "timeseries.nc").is_file()


def _member_folder_run(path, member, folder, max_steps):
    """Run ``member``'s scenario through the runner for ``max_steps`` steps (a member
    stopped part-way)."""
    from riverice.scenario import load_scenario
    from riverice.scenario.runner import build_simulation, run_scenario
    from riverice.sweep.metrics import RunMetrics

    sc = load_scenario(path, [*member.overrides, f"time.max_steps={max_steps}"])
    recorder = RunMetrics()

    def build(scenario):
        sim = build_simulation(scenario)
        recorder.start(sim)
        sim.processes = [*getattr(sim, "processes", []), recorder]
        return sim

    return run_scenario(sc, folder, progress=False, figures=False, build=build)


def test_scenario_member_resumes_from_its_checkpoint(tmp_path):
    """A member stopped part-way is continued from its checkpoint by the runner's loop and
    ends exactly where an uninterrupted member ends (metrics and final state)."""
    pytest.importorskip("riverice.simulation")
    import numpy as np

    from riverice.sweep import ScenarioMember

    path = tmp_path / "small.toml"
    path.write_text(SMALL_RUN.replace("checkpoint_interval = 240.0", "checkpoint_interval = 60.0"))
    member = sweep_members([parse_vary("processes.entrainment=true")])[0]
    fresh_dir, resumed_dir = tmp_path / "fresh", tmp_path / "resumed"
    fresh_dir.mkdir()
    fresh = ScenarioMember(path)(member, fresh_dir)
    assert fresh["resumed_from_step"] == 0
    part = _member_folder_run(path, member, resumed_dir, 7)
    assert part.steps == 7 and part.time < 240.0
    resumed = ScenarioMember(path)(member, resumed_dir)
    assert resumed["resumed_from_step"] == part.steps
    for key in ("max_boom_load", "max_thickness", "passed_ice_volume", "retained"):
        assert repr(resumed[key]) == repr(fresh[key]), key
    from riverice.io.checkpoint import latest_checkpoint, load_checkpoint

    a = load_checkpoint(latest_checkpoint(fresh_dir / "checkpoints"))["simulation"]
    b = load_checkpoint(latest_checkpoint(resumed_dir / "checkpoints"))["simulation"]
    assert a.state.step_count == b.state.step_count
    np.testing.assert_array_equal(a.parcels.position, b.parcels.position)


def test_a_finished_member_without_its_marker_is_finished_again(tmp_path):
    """A member whose run reached its end but was killed before COMPLETE.json (or whose
    metrics raised) is taken up from its final checkpoint without a step, not refused."""
    pytest.importorskip("riverice.simulation")
    from riverice.sweep import ScenarioMember

    path = tmp_path / "small.toml"
    path.write_text(SMALL_RUN.replace("checkpoint_interval = 240.0", "checkpoint_interval = 60.0"))
    member = sweep_members([parse_vary("processes.entrainment=true")])[0]
    folder = tmp_path / "member"
    folder.mkdir()
    first = ScenarioMember(path)(member, folder)
    again = ScenarioMember(path)(member, folder)  # the runner's folder, no marker of the sweep
    assert again["resumed_from_step"] > 0
    for key in ("max_boom_load", "max_thickness", "passed_ice_volume", "retained"):
        assert repr(again[key]) == repr(first[key]), key


class _FailsAtStep:
    """A process that raises inside the runner's loop at a given step."""

    def __init__(self, step):
        self.step = step

    def __call__(self, sim):
        if sim.state.step_count >= self.step:
            raise FloatingPointError("injected failure")


def _failing_member(path):
    def run(member, folder):
        from riverice.scenario import load_scenario
        from riverice.scenario.runner import build_simulation, run_scenario

        def build(scenario):
            sim = build_simulation(scenario)
            sim.processes = [*getattr(sim, "processes", []), _FailsAtStep(3)]
            return sim

        run_scenario(load_scenario(path, member.overrides), folder, progress=False,
                     figures=False, build=build)
        return {}

    return run


def test_member_failure_inside_the_loop_is_diagnosed_in_its_folder(tmp_path):
    """A member whose run fails inside the runner's loop: the runner's diagnosis
    (FAILED.txt and a failure snapshot) and the sweep's FAILED.json in the member
    folder, the member reported as failed with that diagnosis in the summary."""
    pytest.importorskip("riverice.simulation")
    path = tmp_path / "small.toml"
    path.write_text(SMALL_RUN)
    members = sweep_members([parse_vary("hydraulics.current_u=0.5")])
    result = run_sweep(members, _failing_member(path), tmp_path / "out", processes=False)
    folder = tmp_path / "out" / members[0].name
    assert result.results[0].status == "failed"
    assert "run failed at step 3" in result.results[0].error
    assert "injected failure" in (folder / "FAILED.txt").read_text()
    assert list((folder / "snapshots").glob("failure_*.nc"))
    assert json.loads((folder / FAILED_MARKER).read_text())["error"].startswith(
        "SimulationFailure")
    rows = list(csv.DictReader(open(result.summary_csv)))
    assert rows[0]["status"] == "failed" and "run failed at step 3" in rows[0]["error"]


class _NoSettings:
    """A member function without ``settings`` and with the default repr (an address)."""

    def __call__(self, member, folder):
        (folder / "out.txt").write_text(repr(member.parameters))
        return {"max_boom_load": 1.0}


def test_rerun_of_a_member_function_without_settings(tmp_path):
    """Without ``settings`` the sweep.json plan decides: a new instance of the same class
    (another address in its repr, also in a sweep.json of an older version) is the same
    sweep and its finished members are skipped; another plan is refused."""
    from riverice.sweep import SweepFolderConflict

    out = tmp_path / "sw"
    members = sweep_members([parse_vary("a.b=1,2")])
    run_sweep(members, _NoSettings(), out, processes=False, plan={"kind": "x"})
    again = run_sweep(members, _NoSettings(), out, processes=False, plan={"kind": "x"})
    assert [r.status for r in again.results] == ["skipped", "skipped"]
    plan = json.loads((out / "sweep.json").read_text())
    assert " at 0x" not in plan["function"]
    plan["function"] = plan["function"].replace(" object>", " object at 0x7f00deadbeef>")
    (out / "sweep.json").write_text(json.dumps(plan))  # as an older version wrote it
    again = run_sweep(members, _NoSettings(), out, processes=False, plan={"kind": "x"})
    assert [r.status for r in again.results] == ["skipped", "skipped"]
    with pytest.raises(SweepFolderConflict, match="kind: 'x' -> 'y'"):
        run_sweep(members, _NoSettings(), out, processes=False, plan={"kind": "y"})


def test_the_static_jam_member_takes_a_finite_element_reachs_own_depth(toy, tmp_path):
    """Without hydraulics.depth a finite-element reach's depth is Manning's normal depth
    (or the stage over a flat bed), not the default 10 m; the text file says which."""
    from riverice.scenario import load_scenario
    from riverice.sweep.members import member_depth

    fe = ["hydraulics.depth=10", "hydraulics.discharge=600", "hydraulics.bed_slope=2e-4",
          "hydraulics.manning_bed=0.03"]
    data = load_scenario(toy, fe, warn_unused=False).data
    normal = (0.03 * (600 / 500) / 2e-4 ** 0.5) ** 0.6
    assert member_depth(data, 500.0) == pytest.approx((normal, "Manning's normal depth of "
                                                      "hydraulics.discharge on "
                                                      "hydraulics.bed_slope"))
    flat = load_scenario(toy, ["hydraulics.discharge=600", "hydraulics.bed_elevation=100",
                               "hydraulics.downstream_stage=102.5"], warn_unused=False).data
    assert member_depth(flat, 500.0)[0] == pytest.approx(2.5)
    given = load_scenario(toy, [*fe, "hydraulics.depth=3"], warn_unused=False).data
    assert member_depth(given, 500.0) == (3.0, "hydraulics.depth")
    member = SweepMember(0, (("hydraulics.current_u", 0.6),))
    metrics = StaticJamMember(toy, fe)(member, tmp_path)
    assert metrics["depth"] == pytest.approx(normal)
    assert metrics["mean_velocity"] == pytest.approx(600 / (500 * normal))
    assert "depth from: Manning's normal depth" in (tmp_path / "static_jam.txt").read_text()


def test_the_stage_rise_averages_the_last_tenth_of_the_run():
    """One sample at the end would report a wave crest (the inflow's rows make decimetre
    waves) as a rise; the average over the last tenth of the run does not."""
    from riverice.sweep.metrics import RunMetrics

    recorder = RunMetrics()
    t = np.linspace(0.0, 1012.5, 4051)  # ends on a crest of a 50 s wave
    recorder._stages = [(float(a), 1.0 + 0.1 * np.sin(2 * np.pi * a / 50.0)) for a in t]
    recorder.final_stage = recorder._stages[-1][1]
    assert recorder.final_stage == pytest.approx(1.1)
    assert recorder.late_stage() == pytest.approx(1.0, abs=0.005)
    ramp = RunMetrics()
    ramp._stages = [(float(a), 2.0 + 1e-3 * a) for a in t]  # a steady rise: its late mean
    assert ramp.late_stage() == pytest.approx(2.0 + 1e-3 * (1012.5 - 0.05 * 1012.5), rel=1e-9)


def test_a_key_added_by_a_later_version_at_its_default_is_not_a_change():
    from riverice.sweep.engine import _differences

    old = {"member": "static-jam", "scenario": {"ice": {"thickness": 0.2}}}
    new = {"member": "static-jam", "scenario": {"ice": {"thickness": 0.2, "bed_friction": 0.0},
                                                "scenario": {"plugins": []}}}
    assert _differences(old, new) == ()
    new["scenario"]["ice"]["bed_friction"] = 1.04
    assert _differences(old, new) == ("scenario.ice.bed_friction: (not set) -> 1.04",)


def test_a_recorder_pickled_before_the_stage_average_resumes(tmp_path):
    from riverice.geometry.channel import Channel
    from riverice.hydro.prescribed import UniformCurrent
    from riverice.simulation import Simulation, lattice_parcels
    from riverice.sweep.metrics import RunMetrics

    sim = Simulation(lattice_parcels(0.0, 50.0, 0.0, 20.0, 10.0, 0.2, 0.6),
                     Channel.straight(100.0, 20.0, booms_at=(80.0,)),
                     hydrodynamics=UniformCurrent((0.6, 0.0)))
    recorder = RunMetrics()
    recorder.start(sim)
    del recorder._stages  # as unpickled from a checkpoint of an older version
    sim.run(20.0, observers=[recorder])
    assert len(recorder._stages) == sim.step_count
    assert recorder.result(sim)["stage_rise"] == 0.0  # a level surface
