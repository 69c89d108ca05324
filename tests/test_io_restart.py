"""Runs into an output folder: determinism, checkpoint/restart bit for bit, failures, errors."""

import os
import signal
import subprocess
import sys
import time
from functools import partial
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from _riverice_toy import NO_REGISTRIES, ToySimulation, toy_build, toy_scenario_dict

from riverice.io import read_snapshot, read_timeseries, snapshot_files
from riverice.scenario import from_dict
from riverice.scenario.runner import SimulationFailure, resume_run, run_scenario

ROOT = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent


def scenario(**time_keys):
    return from_dict(toy_scenario_dict(**time_keys), registries=NO_REGISTRIES)


def run(folder, build=toy_build, **time_keys):
    return run_scenario(scenario(**time_keys), folder, progress=False, figures=False, build=build)


def assert_same_state(a, b):
    for name in a.parcels.array_fields():
        assert np.array_equal(getattr(a.parcels, name), getattr(b.parcels, name), equal_nan=True), (
            name
        )
    assert a.time == b.time and a.step_count == b.step_count
    assert np.array_equal(a.hydro.eta, b.hydro.eta)


def assert_same_snapshots(folder_a, folder_b, extra_in_b=()):
    fa, fb = snapshot_files(folder_a), snapshot_files(folder_b)
    assert [f.name for f in fa] == [f.name for f in fb if f.name not in extra_in_b] and fa
    fb = [f for f in fb if f.name not in extra_in_b]
    for a, b in zip(fa, fb, strict=True):
        da, db = read_snapshot(a), read_snapshot(b)
        assert set(da.data_vars) == set(db.data_vars)
        for name in da.data_vars:
            assert np.array_equal(da[name].values, db[name].values, equal_nan=True), (a, name)


def test_run_writes_the_output_folder(tmp_path):
    result = run(tmp_path / "out")
    out = tmp_path / "out"
    assert result.time >= 60.0 and result.steps == result.simulation.step_count
    assert (out / "scenario.toml").is_file() and (out / "summary.txt").is_file()
    names = [f.name for f in snapshot_files(out)]
    assert names[0] == "snapshot_000000000.nc" and len(names) == 4  # t = 0, 20, 40, 60
    times = [float(read_snapshot(f)["time"].values[0]) for f in snapshot_files(out)]
    assert times[0] == 0.0 and all(t >= k * 20.0 for k, t in enumerate(times))
    ts = read_timeseries(out / "timeseries.nc")
    assert ts["time"].values[-1] == result.time
    assert list(out.glob("checkpoints/checkpoint_*.pkl"))
    assert not list(out.rglob("*.tmp"))
    summary = (out / "summary.txt").read_text()
    assert str(out.resolve()) in summary and "snapshots/" in summary


def test_two_runs_give_identical_results(tmp_path):
    a = run(tmp_path / "a")
    b = run(tmp_path / "b")
    assert_same_state(a.simulation, b.simulation)
    assert_same_snapshots(tmp_path / "a", tmp_path / "b")


def test_resume_equals_uninterrupted_run(tmp_path):
    straight = run(tmp_path / "straight", end=120.0)
    first = run(tmp_path / "split", end=50.0)
    assert first.time < straight.time
    resumed = resume_run(tmp_path / "split", end=120.0, progress=False, figures=False)
    assert resumed.simulation is not first.simulation
    assert_same_state(straight.simulation, resumed.simulation)
    # the first leg also wrote its final state (step 10, t = 50 s), off the 20 s schedule
    assert_same_snapshots(
        tmp_path / "straight", tmp_path / "split", extra_in_b={f"snapshot_{first.steps:09d}.nc"}
    )
    ta, tb = (
        read_timeseries(tmp_path / "straight/timeseries.nc"),
        read_timeseries(tmp_path / "split/timeseries.nc"),
    )
    tb = tb.sel(time=ta["time"].values)
    assert tb.sizes["time"] == ta.sizes["time"]
    for name in ta.data_vars:
        assert np.array_equal(ta[name].values, tb[name].values, equal_nan=True), name


_RUNNER = """
import sys
from _riverice_toy import NO_REGISTRIES, ToySimulation, toy_scenario_dict
from riverice.scenario import from_dict
from riverice.scenario.runner import run_scenario
s = from_dict(toy_scenario_dict(end=150.0, checkpoint_interval=10.0), registries=NO_REGISTRIES)
run_scenario(s, sys.argv[1], progress=False, figures=False,
             build=lambda sc: ToySimulation(delay=float(sys.argv[2])))
"""


def test_killed_run_resumes_bit_for_bit_in_a_new_process(tmp_path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(TESTS)])}
    folder = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-c", _RUNNER, str(folder), "0.04"], env=env)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list(folder.glob("checkpoints/*.pkl"))) < 2:
        time.sleep(0.02)
    time.sleep(0.07)  # somewhere between two checkpoints
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run finished before it could be killed"
    assert not (folder / "summary.txt").exists()
    cmd = [
        sys.executable,
        "-m",
        "riverice.cli",
        "resume",
        str(folder),
        "--no-progress",
        "--no-figures",
    ]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "finished" in done.stdout
    straight = run_scenario(
        scenario(end=150.0, checkpoint_interval=10.0),
        tmp_path / "straight",
        progress=False,
        figures=False,
        build=toy_build,
    )
    assert_same_snapshots(tmp_path / "straight", folder)
    last = read_snapshot(snapshot_files(folder)[-1])
    assert np.array_equal(last["x"].values[0], straight.simulation.parcels.position[:, 0])
    assert not list(folder.rglob("*.tmp"))


def test_unwritable_output_folder_is_refused_before_running(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    built = []

    def build(sc):
        built.append(sc)
        return ToySimulation()

    with pytest.raises(PermissionError, match=r"output folder .*a_file/out.* is not writable"):
        run_scenario(scenario(), blocker / "out", progress=False, build=build)
    assert built == []


def test_failing_run_writes_a_diagnosis_and_a_last_snapshot(tmp_path):
    with pytest.raises(SimulationFailure) as e:
        run(tmp_path / "out", build=partial(toy_build, fail_at_step=4))
    msg = str(e.value)
    assert "run failed at step 4" in msg and "simulated time t = " in msg
    assert "parcel 5 (id 5) has velocity = [" in msg and "inf]" in msg
    assert "time step (last dt = 1e+308 s) is above the stability limit" in msg
    assert e.value.step == 4
    with xr.open_dataset(e.value.snapshot) as ds:
        assert msg.startswith(ds.attrs["error"]) and ds.attrs["step"] == 4
    assert (tmp_path / "out" / "FAILED.txt").read_text().strip() == msg


def test_parcel_leaving_through_a_bank_is_diagnosed(tmp_path):
    with pytest.raises(
        SimulationFailure,
        match=r"step 3.*parcel 3 \(id 3\) is at y = -5 m, "
        r"outside the banks.*leaving through a bank",
    ):
        run(tmp_path / "out", build=partial(toy_build, escape_at_step=3))


def test_exception_inside_a_step_is_wrapped_with_step_and_time(tmp_path):
    class Broken(ToySimulation):
        def step(self):
            if self.step_count == 2:
                raise ValueError("velocity[7] = nan is not finite")
            super().step()

    with pytest.raises(
        SimulationFailure,
        match=r"step 2, simulated time t = 10 s: ValueError: "
        r"velocity\[7\] = nan is not finite",
    ):
        run(tmp_path / "out", build=lambda sc: Broken())


def test_resume_without_checkpoint(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        resume_run(tmp_path, progress=False)


class _CtrlCAtStep(ToySimulation):
    """Sends this process a SIGINT in the middle of one step, as a user's Ctrl-C would."""

    def __init__(self, at_step):
        super().__init__()
        self.at_step = at_step

    def step(self):
        if self.step_count + 1 == self.at_step:
            signal.raise_signal(signal.SIGINT)  # the handler only asks the loop to stop
        super().step()


def test_ctrl_c_stops_after_the_step_with_a_checkpoint_and_resumes_bit_for_bit(tmp_path):
    from riverice.scenario.runner import RunInterrupted

    keys = dict(end=150.0, checkpoint_interval=1000.0)  # no periodic checkpoint before it
    folder = tmp_path / "interrupted"
    with pytest.raises(RunInterrupted) as exc:
        run_scenario(scenario(**keys), folder, progress=False, figures=False,
                     build=lambda sc: _CtrlCAtStep(7))
    assert exc.value.step == 7 and exc.value.checkpoint.is_file()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handler restored
    resumed = resume_run(folder, progress=False, figures=False)
    straight = run(tmp_path / "straight", **keys)
    assert_same_state(resumed.simulation, straight.simulation)
    assert_same_snapshots(tmp_path / "straight", folder)


def test_ctrl_c_in_the_last_step_lets_the_run_finish(tmp_path):
    """Nothing is left to resume: the run ends as it would have, with its outputs."""
    keys = dict(end=150.0, checkpoint_interval=1000.0)
    straight = run(tmp_path / "straight", **keys)
    last = run_scenario(scenario(**keys), tmp_path / "last", progress=False, figures=False,
                        build=lambda sc: _CtrlCAtStep(straight.steps))
    assert last.steps == straight.steps and last.time == pytest.approx(150.0)
    assert (tmp_path / "last" / "summary.txt").is_file()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_cli_names_the_folder_and_checkpoint_after_ctrl_c(tmp_path, capsys, monkeypatch):
    from riverice.cli.run import report_outcome
    from riverice.scenario.runner import RunInterrupted

    folder = tmp_path / "my run"

    def interrupted():
        raise RunInterrupted(folder, 7, 35.0, folder / "checkpoints" / "checkpoint_000000007.pkl")

    assert report_outcome(interrupted, folder) == 130
    err = capsys.readouterr().err
    assert "interrupted after step 7 (t = 35 s)" in err and "checkpoint_000000007.pkl" in err
    assert f"riverice resume '{folder}'" in err

    def at_once():
        raise KeyboardInterrupt

    assert report_outcome(at_once, folder) == 130
    assert "No checkpoint had been written yet" in capsys.readouterr().err


def test_a_folder_holding_a_run_is_refused_or_replaced_keeping_other_files(tmp_path):
    from riverice.scenario.runner import OutputFolderInUse

    folder = tmp_path / "out"
    run(folder)
    mine = folder / "notes.txt"
    mine.write_text("my own notes")
    (folder / "figures").mkdir(exist_ok=True)
    my_figure = folder / "figures" / "my_sketch.png"
    my_figure.write_bytes(b"not the run's")
    old_figure = folder / "figures" / "thickness.png"
    old_figure.write_bytes(b"the old run's")
    before = sorted(p.name for p in folder.rglob("*"))
    with pytest.raises(OutputFolderInUse, match=r"already holds a run .*--overwrite"):
        run(folder, end=20.0)
    assert sorted(p.name for p in folder.rglob("*")) == before  # nothing written or removed
    result = run_scenario(scenario(end=20.0), folder, progress=False, figures=False,
                          build=toy_build, overwrite=True)
    assert mine.read_text() == "my own notes"
    assert my_figure.read_bytes() == b"not the run's"  # only the run's own figures go
    assert not old_figure.exists()
    assert result.time == pytest.approx(20.0, abs=5.0)
    times = [float(read_snapshot(f)["time"].values[0]) for f in snapshot_files(folder)]
    assert max(times) <= result.time  # no snapshot of the old, longer run is left


def test_resume_checks_its_folder_and_limits_before_touching_anything(tmp_path):
    stray = tmp_path / "userdata" / "sub" / ".notes.tmp"
    stray.parent.mkdir(parents=True)
    stray.write_text("important")
    with pytest.raises(FileNotFoundError, match=r"no checkpoint .* not the folder of a"):
        resume_run(tmp_path / "userdata", progress=False, figures=False)
    assert stray.read_text() == "important"
    with pytest.raises(FileNotFoundError, match=r"does not exist"):
        resume_run(tmp_path / "typo", progress=False, figures=False)
    assert not (tmp_path / "typo").exists()
    folder = tmp_path / "out"
    first = run(folder, end=100.0, checkpoint_interval=10.0)
    for kwargs, words in ((dict(end=50.0), r"end = 50.0 s; allowed: a finite time not before"),
                          (dict(end=float("nan")), r"end = nan s"),
                          (dict(max_steps=-3), r"max_steps = -3; allowed: 0 \(no limit\)"),
                          (dict(max_steps=first.steps - 1), r"not below the checkpoint's")):
        with pytest.raises(ValueError, match=words):
            resume_run(folder, progress=False, figures=False, **kwargs)
    # a damaged newest checkpoint: the one before it is used, with a warning
    newest = sorted((folder / "checkpoints").glob("checkpoint_*.pkl"))[-1]
    newest.write_bytes(newest.read_bytes()[:100])
    with pytest.warns(UserWarning, match=rf"skipping unreadable checkpoint {newest.name}"):
        more = resume_run(folder, end=150.0, progress=False, figures=False)
    assert more.time == pytest.approx(150.0) and more.resumed_from < first.steps
    record = (folder / "scenario.toml").read_text()
    assert "end = 150.0" in record  # the record says what ran, and that it is not exact
    assert "Not an exact record" in record and "Re-run exactly" not in record


def test_a_scenario_that_cannot_be_built_leaves_the_folder_as_it_was(tmp_path):
    """The folder check before the set-up removes nothing: the record of an earlier failed
    set-up (scenario.toml, FAILED.txt) stays until a run really starts."""
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "scenario.toml").write_text("# the earlier attempt\n")
    (folder / "FAILED.txt").write_text("the earlier failure\n")

    def broken(_scenario):
        raise ValueError("cannot build")

    with pytest.raises(ValueError, match="cannot build"):
        run(folder, build=broken)
    assert (folder / "scenario.toml").read_text() == "# the earlier attempt\n"
    assert (folder / "FAILED.txt").read_text() == "the earlier failure\n"
    run(folder)  # a run that starts takes the folder over
    assert "earlier" not in (folder / "scenario.toml").read_text()
    assert not (folder / "FAILED.txt").exists()


def test_resuming_a_finished_run_without_a_new_end_does_nothing(tmp_path, capsys):
    from riverice.cli import main
    from riverice.scenario.runner import RunAlreadyFinished

    folder = tmp_path / "done"
    first = run(folder, end=100.0, checkpoint_interval=10.0)
    summary = (folder / "summary.txt").read_text()
    with pytest.raises(RunAlreadyFinished, match=r"already reached its time.end = 100 s: nothing "
                                                 r"to resume; pass --end"):
        resume_run(folder, progress=False, figures=False)
    assert (folder / "summary.txt").read_text() == summary  # nothing rewritten
    assert resume_run(folder, end=100.0, progress=False, figures=False).steps == first.steps
    assert main(["resume", str(folder), "--no-progress", "--no-figures"]) == 0
    assert "nothing to resume; pass --end" in capsys.readouterr().out


def test_raising_one_limit_while_the_other_still_stops_the_run_is_refused(tmp_path):
    from riverice.scenario.runner import RunAlreadyFinished

    folder = tmp_path / "capped"
    first = run(folder, end=100.0, checkpoint_interval=10.0, max_steps=6)
    assert first.steps == 6
    summary = (folder / "summary.txt").read_text()
    with pytest.raises(RunAlreadyFinished, match=r"time.max_steps = 6 is still reached; pass "
                                                 r"--max-steps"):
        resume_run(folder, end=500.0, progress=False, figures=False)
    assert (folder / "summary.txt").read_text() == summary
    # the same limits again (as a sweep member passes them) finish it again; raising the
    # one that stopped it continues
    assert resume_run(folder, end=100.0, max_steps=6, progress=False,
                      figures=False).steps == 6
    more = resume_run(folder, max_steps=9, progress=False, figures=False)
    assert more.steps == 9
