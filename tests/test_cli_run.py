"""The command line: run, resume, plot, list, and the errors a user sees."""

import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from _riverice_toy import TINY_SCENARIO as TINY

from riverice.cli import main
from riverice.io import read_snapshot, snapshot_files


def needs_simulation():
    pytest.importorskip("riverice.simulation", reason="the coupled Simulation is not merged yet")
    from riverice.hydro import HYDRODYNAMICS

    if "uniform" not in HYDRODYNAMICS:
        pytest.skip("the prescribed currents are not merged yet")


@pytest.fixture
def tiny(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    return path


def test_list_shows_builtin_scenarios_and_methods(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in ("default", "fig3", "fig4"):
        assert f"  {name} " in out
    assert "kernels:" in out and "gaussian" in out


def test_a_closed_pipe_is_not_an_error():
    """``riverice list | head -1``: the reader goes away; no traceback, exit status 0."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "riverice.cli", "list"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # before the command has written anything (it is still starting)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert "Traceback" not in err and "BrokenPipeError" not in err, err


def test_malformed_toml(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[ice\nthickness = 0.2\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "riverice run: error:" in err and "bad.toml is not valid TOML" in err and "line 1" in err
    assert not (tmp_path / "out").exists()


def test_unknown_key_from_the_command_line(tiny, capsys):
    assert main(["run", str(tiny), "--set", "ice.thicknes=0.3"]) == 1
    assert "unknown key 'ice.thicknes'. Did you mean 'thickness'?" in capsys.readouterr().err


def test_value_out_of_range(tiny, capsys):
    assert main(["run", str(tiny), "--set", "ice.concentration=1.5"]) == 1
    err = capsys.readouterr().err
    assert "ice.concentration = 1.5 is out of range; allowed: a number in (0.0, 1.0]" in err


def test_unknown_method_lists_the_known_ones(tiny, capsys):
    assert main(["run", str(tiny), "--set", "methods.neighbour_search=heap"]) == 1
    err = capsys.readouterr().err
    assert "methods.neighbour_search: unknown neighbour search 'heap'; known:" in err
    assert "heapsort" in err and "linked-list" in err


def test_missing_bathymetry_file(tiny, capsys):
    code = main(
        [
            "run",
            str(tiny),
            "--set",
            "methods.hydrodynamics=finite-element",
            "--set",
            "hydraulics.bathymetry=missing.npz",
        ]
    )
    assert code == 1
    err = capsys.readouterr().err
    assert "hydraulics.bathymetry = " in err and "missing.npz': file not found" in err
    # typed on the command line: relative to the current directory, not to the file's
    assert str(Path.cwd() / "missing.npz") in err and str(tiny.parent / "missing.npz") not in err


def test_unknown_scenario_name(capsys):
    assert main(["run", "fig5"]) == 1
    err = capsys.readouterr().err
    assert "Built-in scenarios: " in err
    assert all(name in err for name in ("backwater", "default", "fig3", "fig4"))


def test_resume_without_checkpoint(tmp_path, capsys):
    assert main(["resume", str(tmp_path), "--no-progress"]) == 1
    assert "no checkpoint" in capsys.readouterr().err


def test_output_folder_not_writable(tiny, tmp_path, capsys):
    needs_simulation()
    blocker = tmp_path / "file"
    blocker.write_text("a regular file, not a folder")
    assert main(["run", str(tiny), "--out", str(blocker / "out"), "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "is not writable" in err and "--out DIR" in err


def test_run_plot_and_resume_a_real_simulation(tiny, tmp_path, capsys):
    needs_simulation()
    out = tmp_path / "out"
    assert (
        main(["run", str(tiny), "--out", str(out), "--no-progress", "--set", "time.max_steps=6"])
        == 0
    )
    text = capsys.readouterr().out
    assert "finished" in text and str(out.resolve()) in text and "figures/thickness.png" in text
    assert "stopped because the step limit time.max_steps = 6 was reached at " in text
    for name in ("thickness", "concentration", "velocity", "profile", "boom_load"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000
    with xr.open_dataset(snapshot_files(out)[-1]) as ds:
        assert ds.attrs["step"] == 6 and ds.sizes["parcel"] > 0
        for name in (
            "x",
            "y",
            "u",
            "v",
            "mass",
            "thickness",
            "concentration",
            "smoothing_length",
            "sxx",
            "syy",
            "sxy",
            "pressure",
            "stopped",
        ):
            assert name in ds
    with xr.open_dataset(out / "timeseries.nc") as ts:
        assert "boom0_load" in ts and ts["boom0_load"].attrs["units"] == "N m-1"
    (out / "figures" / "thickness.png").unlink()
    assert main(["plot", str(out)]) == 0
    assert (out / "figures" / "thickness.png").is_file()
    # continue to step 12 and compare with a straight 12-step run, bit for bit
    assert main(["resume", str(out), "--max-steps", "12", "--no-progress", "--no-figures"]) == 0
    straight = tmp_path / "straight"
    assert (
        main(
            [
                "run",
                str(tiny),
                "--out",
                str(straight),
                "--no-progress",
                "--no-figures",
                "--set",
                "time.max_steps=12",
            ]
        )
        == 0
    )
    a, b = read_snapshot(snapshot_files(out)[-1]), read_snapshot(snapshot_files(straight)[-1])
    assert a.attrs["step"] == b.attrs["step"] == 12
    for name in a.data_vars:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


FE_SETTINGS = [
    "methods.hydrodynamics=finite-element",
    "hydraulics.discharge=40.0",
    "hydraulics.depth=2.0",
    "hydraulics.mesh_spacing=20.0",
    "hydraulics.spin_up=20.0",
    "output.vtk=true",
]


@pytest.mark.parametrize(
    ("settings", "reason"),
    [
        ([], r"stopped because the end time 40 s was reached"),
        (["time.rest_speed=100.0", "time.rest_after=5.0"],
         r"stopped because the ice came to rest \(every parcel slower than 100 m/s\) at "
         r"[0-9.]+ s, before the end time 40 s"),
    ],
)
def test_summary_says_why_the_run_stopped(tiny, tmp_path, capsys, settings, reason):
    needs_simulation()
    out = tmp_path / "out"
    sets = [a for kv in settings for a in ("--set", kv)]
    assert main(["run", str(tiny), "--out", str(out), "--no-progress", "--no-figures", *sets]) == 0
    text = capsys.readouterr().out
    assert re.search(reason, text), text
    assert re.search(reason, (out / "summary.txt").read_text())


def test_finite_element_run_resumes_bit_for_bit(tiny, tmp_path):
    needs_simulation()
    sets = [a for s in FE_SETTINGS for a in ("--set", s)]
    out, straight = tmp_path / "out", tmp_path / "straight"
    common = ["--no-progress", "--no-figures"]
    assert (
        main(["run", str(tiny), "--out", str(out), *common, *sets, "--set", "time.max_steps=3"])
        == 0
    )
    assert main(["resume", str(out), "--max-steps", "6", *common]) == 0
    assert (
        main(
            ["run", str(tiny), "--out", str(straight), *common, *sets, "--set", "time.max_steps=6"]
        )
        == 0
    )
    a, b = read_snapshot(snapshot_files(out)[-1]), read_snapshot(snapshot_files(straight)[-1])
    assert a.attrs["step"] == b.attrs["step"] == 6
    assert "UGRID-1.0" in a.attrs["Conventions"]
    for name in (
        "node_depth",
        "node_surface_elevation",
        "node_discharge_x",
        "node_under_ice_depth",
        "node_grounded",
    ):
        assert name in a, name
    assert a["node_surface_elevation"].attrs["standard_name"] == (
        "water_surface_height_above_reference_datum"
    )
    for name in a.data_vars:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
    assert (out / "vtk" / "mesh.pvd").is_file() and (out / "vtk" / "parcels.pvd").is_file()


def test_two_real_runs_are_identical(tiny, tmp_path):
    needs_simulation()
    for name in ("a", "b"):
        assert (
            main(
                [
                    "run",
                    str(tiny),
                    "--out",
                    str(tmp_path / name),
                    "--no-progress",
                    "--no-figures",
                    "--set",
                    "time.max_steps=4",
                ]
            )
            == 0
        )
    fa, fb = snapshot_files(tmp_path / "a"), snapshot_files(tmp_path / "b")
    assert [f.name for f in fa] == [f.name for f in fb]
    for x, y in zip(fa, fb, strict=True):
        da, db = read_snapshot(x), read_snapshot(y)
        for name in da.data_vars:
            assert np.array_equal(da[name].values, db[name].values, equal_nan=True), name


def test_failing_real_run_names_step_time_parcel_and_cause(tiny, tmp_path, capsys):
    needs_simulation()
    out = tmp_path / "out"
    code = main(
        [
            "run",
            str(tiny),
            "--out",
            str(out),
            "--no-progress",
            "--no-figures",
            "--set",
            "options.simulation.max_speed=0.01",
        ]
    )
    assert code == 3
    err = capsys.readouterr().err
    assert "run failed at step 0, simulated time t = 0 s" in err
    assert "speed of parcel" in err and "exceeds max_speed" in err
    assert "Likely cause: the time step" in err and "Last state written to" in err
    assert (out / "FAILED.txt").is_file() and list((out / "snapshots").glob("failure_*.nc"))


def test_processes_are_built_applied_and_checkpointed(tiny, tmp_path):
    needs_simulation()
    from riverice.io import latest_checkpoint, load_checkpoint

    out = tmp_path / "out"
    assert (
        main(
            [
                "run",
                str(tiny),
                "--out",
                str(out),
                "--no-progress",
                "--no-figures",
                "--set",
                "processes.entrainment=true",
                "--set",
                "processes.boom_limit=5000",
                "--set",
                "options.entrainment.boom_distance=2.0",
                "--set",
                "time.max_steps=3",
            ]
        )
        == 0
    )
    sim = load_checkpoint(latest_checkpoint(out / "checkpoints"))["simulation"]
    names = [type(p).__name__ for p in sim.processes]
    assert names == ["Entrainment", "BoomLimit"]
    assert sim.processes[0].boom_distance == 2.0 and sim.processes[1].design_load == 5000.0


def test_a_second_run_into_the_same_folder_is_refused_unless_overwrite(tiny, tmp_path, capsys):
    out = tmp_path / "out"
    args = ["run", str(tiny), "--out", str(out), "--no-progress", "--no-figures"]
    assert main(args) == 0
    capsys.readouterr()
    assert main(args + ["--set", "ice.thickness=0.5"]) == 1
    err = capsys.readouterr().err
    assert "already holds a run" in err and "riverice resume" in err and "--overwrite" in err
    assert "\nthickness = 0.2\n" in (out / "scenario.toml").read_text()  # the first run's
    assert main(args + ["--set", "ice.thickness=0.5", "--overwrite"]) == 0
    assert "\nthickness = 0.5\n" in (out / "scenario.toml").read_text()


def test_an_empty_out_is_refused(tiny, capsys):
    assert main(["run", str(tiny), "--out", "", "--no-progress"]) == 1
    assert "--out is empty" in capsys.readouterr().err


def test_file_system_errors_are_messages_not_tracebacks(tiny, tmp_path, capsys, monkeypatch):
    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device", str(tmp_path / "out" / "x.pkl"))

    monkeypatch.setattr("riverice.scenario.runner.run_scenario", full_disk)
    assert main(["run", str(tiny), "--out", str(tmp_path / "out"), "--no-progress"]) == 1
    assert "error: [Errno 28] No space left on device" in capsys.readouterr().err


def test_a_run_without_snapshots_still_draws_its_time_series(tiny, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(tiny), "--out", str(out), "--no-progress",
                 "--set", "output.snapshots=false"]) == 0
    captured = capsys.readouterr()
    assert "warning: no snapshots" in captured.err and "finished" in captured.out
    assert sorted(p.name for p in (out / "figures").glob("*.png")) == ["boom_load.png",
                                                                      "ice_volume.png"]
    assert (out / "summary.txt").is_file()
    assert main(["plot", str(tmp_path / "nowhere")]) == 1
    assert "does not exist" in capsys.readouterr().err


def test_ice_let_through_a_boom_or_a_bank_is_counted_and_warned(tmp_path, capsys):
    """Fixed particles at a large Courant number let ice through: measured, not hidden."""
    out = tmp_path / "leaky"
    assert main(["run", "--out", str(out), "--no-progress", "--no-figures",
                 "--set", "time.end=600", "--set", "time.courant=10",
                 "--set", "methods.boundary=fixed"]) == 0
    text = capsys.readouterr().out
    assert re.search(r"ice out +\d+(\.\d+)? m\^3 left the channel \(.*\d+(\.\d+)? through "
                     r"a bank", text)
    assert re.search(r"WARNING +parcels went through a boom \d+ times", text)
    assert "FixedParticleBoundary let them cross" in text
    assert main(["run", "--out", str(tmp_path / "tight"), "--no-progress", "--no-figures",
                 "--set", "time.end=600"]) == 0
    assert "WARNING" not in capsys.readouterr().out  # the paper's images hold it


def test_small_command_line_mistakes_get_plain_messages(tmp_path, capsys):
    folder = tmp_path / "a_folder"
    folder.mkdir()
    assert main(["run", str(folder)]) == 1
    assert "is a folder, not a scenario file" in capsys.readouterr().err
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["run", "--out", str(afile), "--no-progress"]) == 1
    assert "is a file, not a folder" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.startswith("riverice ")
    with pytest.raises(SystemExit):
        main(["compare-searches", "--max-n", "2.5"])
    assert "a whole number >= 1, e.g. 3e5" in capsys.readouterr().err


@pytest.mark.parametrize("argv, voice", [(["run", "default", "extra"], "riverice run"),
                                         (["list", "--bogus"], "riverice list"),
                                         (["--bogus"], "riverice"),
                                         (["--bogus", "list"], "riverice")])
def test_an_unknown_argument_is_refused_with_the_subcommands_usage(argv, voice, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"{voice}: error: unrecognized arguments: --bogus" in err or (
        f"{voice}: error: unrecognized arguments: {argv[-1]}" in err)
    assert err.startswith(f"usage: {voice} ")


def test_the_figure_list_is_what_plot_draws(tiny, tmp_path):
    from riverice.plotting import STANDARD_FIGURES

    out = tmp_path / "out"
    assert main(["run", str(tiny), "--out", str(out), "--no-progress"]) == 0
    drawn = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert drawn == sorted(STANDARD_FIGURES)


def test_snapshot_files_of_a_missing_folder_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"output folder .*nowhere.* does not exist"):
        snapshot_files(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    assert snapshot_files(tmp_path / "empty") == []
