"""The built-in ``backwater`` scenario: runs through the CLI and matches the GVF ODE."""

import numpy as np
import xarray as xr
from scipy.integrate import solve_ivp

from riverice.cli import main
from riverice.io import snapshot_files
from riverice.scenario import builtin_names, load_scenario


def gvf_depth(x_eval, length, slope, unit_q, n_bed, depth_out, g=9.81):
    """Depth of the M1 curve, dh/dx = (S_0 - S_f) / (1 - Fr^2), integrated upstream, m."""

    def rhs(_x, h):
        sf = n_bed**2 * unit_q**2 / h ** (10.0 / 3.0)
        return (slope - sf) / (1.0 - unit_q**2 / (g * h**3))

    xs = np.unique(x_eval)[::-1]
    sol = solve_ivp(rhs, (length, 0.0), [depth_out], t_eval=xs, rtol=1e-10, atol=1e-12)
    return np.interp(x_eval, xs[::-1], sol.y[0][::-1])


def test_backwater_is_builtin_and_validates():
    assert "backwater" in builtin_names()
    s = load_scenario("backwater")
    assert s.get("methods.hydrodynamics") == "finite-element"


def test_backwater_runs_and_matches_the_gvf_ode(tmp_path, capsys):
    out = tmp_path / "bw"
    assert main(["run", "backwater", "--out", str(out), "--no-progress", "--no-figures"]) == 0
    s = load_scenario("backwater")
    hyd, geo = s.data["hydraulics"], s.data["geometry"]
    with xr.open_dataset(snapshot_files(out)[-1]) as ds:
        x = ds["mesh_node_x"].values
        depth = ds["node_depth"].values[0]
        bed = ds["node_bed_elevation"].values[0]
    length, slope = geo["length"], hyd["bed_slope"]
    depth_out = hyd["downstream_stage"] - (hyd["bed_elevation"] - slope * length)
    ref = gvf_depth(
        x, length, slope, hyd["discharge"] / geo["width"], hyd["manning_bed"], depth_out
    )
    stage_error = np.sum(np.abs(depth - ref)) / np.sum(np.abs(ref + bed))
    depth_error = np.mean(np.abs(depth - ref)) / np.mean(ref)
    # normal depth 1.19 m upstream, 3 m at the outflow: an M1 curve over the whole reach
    assert ref.min() > 1.19 and abs(ref.max() - depth_out) < 1e-9
    print(f"backwater: relative L1 error of stage {stage_error:.2e}, of depth {depth_error:.2e}")
    assert stage_error < 0.01, stage_error
    assert depth_error < 0.01, depth_error
