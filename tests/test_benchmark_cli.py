"""The benchmark scripts' command lines: documented forms parse, bad values are refused.

Timings are never judged here (benchmarks print ratios; see benchmarks/README.md).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bench_ice_step_parses_its_documented_command_lines():
    bench = _load("bench_ice_step")
    a = bench.parse_args([])
    assert (a.n_parcels, a.integrator, a.search, a.clock, a.implicit_parcels) == (
        100_000, "leapfrog-rk4", "linked-list", "wall", 2000)
    a = bench.parse_args(["1e4", "leapfrog-implicit", "sorted-list", "--clock", "cpu",
                          "--implicit-parcels", "0"])
    assert (a.n_parcels, a.integrator, a.search, a.clock, a.implicit_parcels) == (
        10_000, "leapfrog-implicit", "sorted-list", "cpu", 0)
    assert a.memory == 0  # no memory run unless asked
    assert bench.parse_args(["--memory"]).memory == 1_000_000
    assert bench.parse_args(["--memory", "2e5"]).memory == 200_000


@pytest.mark.parametrize("argv", [["--clock", "sundial"], ["many"], ["--implicit-parcels"]])
def test_bench_ice_step_refuses_bad_input(argv, capsys):
    bench = _load("bench_ice_step")
    with pytest.raises(SystemExit) as exc:
        bench.parse_args(argv)
    assert exc.value.code == 2
    assert "error" in capsys.readouterr().err


def test_bench_ice_step_runs_on_a_small_state(capsys):
    bench = _load("bench_ice_step")
    assert bench.main(["bench_ice_step.py", "2000", "--clock", "cpu",
                       "--implicit-parcels", "0"]) == 0
    out = capsys.readouterr().out
    assert "parcels: 2000" in out and "ratio step / query_pairs" in out


def test_bench_implicit_solve_parses_and_refuses(capsys):
    bench = _load("bench_implicit_solve")
    a = bench.parse_args(["--parcel-size", "25", "--settle", "0"])
    assert (a.parcel_size, a.settle, a.repeat, a.state) == (25.0, 0, 2, None)
    for argv in (["--repeat", "0"], ["--parcel-size", "-50"], ["--settle", "-1"]):
        with pytest.raises(SystemExit) as exc:
            bench.parse_args(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert argv[0] in err and argv[1] in err


def test_bench_stick_slip_parses_and_refuses(capsys):
    bench = _load("bench_stick_slip")
    a = bench.parse_args(["--geometry", "paper", "--steps", "1"])
    assert (a.geometry, a.settle, a.steps, a.repeat) == ("paper", 3, 1, 2)
    for argv in (["--steps", "0"], ["--repeat", "0"], ["--settle", "-1"]):
        with pytest.raises(SystemExit) as exc:
            bench.parse_args(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert argv[0] in err and argv[1] in err
    with pytest.raises(SystemExit):
        bench.parse_args(["--geometry", "wide"])


def test_bench_stick_slip_runs_one_step_of_each_solve(capsys):
    bench = _load("bench_stick_slip")
    assert bench.main(["bench_stick_slip.py", "--settle", "1", "--steps", "1",
                       "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    assert "wall contacts" in out
    for solve in bench.SOLVES:
        assert f"{solve:9s}:" in out
    # the solves agree: every printed difference is round-off
    diffs = [float(line.rsplit("differ by ", 1)[1].split()[0])
             for line in out.splitlines() if "differ by" in line]
    assert len(diffs) == len(bench.SOLVES) and max(diffs) < 1e-9


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc (Linux)")
def test_bench_ice_step_memory_run_on_a_small_state(capsys):
    bench = _load("bench_ice_step")
    bench.report_memory(2000)
    out = capsys.readouterr().out
    assert "two full steps" in out and "bytes a pair" in out
    assert "ratio step / query_pairs" in out
