"""netCDF snapshots and time series, VTK files, atomic writes, checkpoints."""

import os
import pickle
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import xarray as xr
from _riverice_toy import NO_REGISTRIES, ToySimulation, toy_scenario_dict

from riverice.io import (
    TimeSeries,
    atomic_write,
    atomic_write_text,
    latest_checkpoint,
    load_checkpoint,
    read_snapshot,
    read_timeseries,
    save_checkpoint,
    snapshot_files,
    write_snapshot,
)
from riverice.io.vtk import write_pvd, write_vtp, write_vtu
from riverice.scenario import from_dict


@pytest.fixture
def sim():
    s = ToySimulation()
    for _ in range(5):
        s.step()
    return s


@pytest.fixture
def scenario():
    return from_dict(toy_scenario_dict(), registries=NO_REGISTRIES).data


def test_snapshot_holds_the_parcel_state_exactly(tmp_path, sim, scenario):
    path = write_snapshot(tmp_path / "s.nc", sim, scenario)
    with xr.open_dataset(path) as ds:
        p = sim.parcels
        assert ds.sizes["parcel"] == p.n and ds.sizes["time"] == 1
        assert float(ds["time"].values[0]) == sim.time
        assert ds["time"].attrs["units"] == "s"
        exact = {
            "x": p.position[:, 0],
            "y": p.position[:, 1],
            "u": p.velocity[:, 0],
            "v": p.velocity[:, 1],
            "mass": p.mass,
            "thickness": p.thickness,
            "concentration": p.concentration,
            "smoothing_length": p.smoothing_length,
            "sxx": p.sxx,
            "syy": p.syy,
            "sxy": p.sxy,
            "pressure": p.pressure,
            "parcel_id": p.ids,
        }
        for name, arr in exact.items():
            assert np.array_equal(ds[name].values[0], arr), name
        assert np.array_equal(ds["stopped"].values[0].astype(bool), p.stopped)
        assert ds["stopped"].attrs["flag_meanings"] == "moving stopped"
        units = {
            "x": "m",
            "u": "m s-1",
            "mass": "kg",
            "thickness": "m",
            "pressure": "Pa",
            "concentration": "1",
        }
        for name, unit in units.items():
            assert ds[name].attrs["units"] == unit
        assert ds.attrs["step"] == 5 and ds.attrs["scenario_name"] == "toy"


def test_snapshot_mesh_is_ugrid(tmp_path, sim, scenario):
    with xr.open_dataset(write_snapshot(tmp_path / "s.nc", sim, scenario)) as ds:
        assert "UGRID-1.0" in ds.attrs["Conventions"]
        topo = ds["mesh"].attrs
        assert topo["cf_role"] == "mesh_topology" and topo["topology_dimension"] == 2
        assert topo["node_coordinates"] == "mesh_node_x mesh_node_y"
        faces = ds[topo["face_node_connectivity"]]
        assert np.array_equal(faces.values, sim.hydro.mesh.triangles)
        assert faces.attrs["start_index"] == 0
        assert np.array_equal(ds["mesh_node_x"].values, sim.hydro.mesh.nodes[:, 0])
        eta = ds["node_surface_elevation"]
        assert eta.attrs["standard_name"] == "water_surface_height_above_reference_datum"
        assert eta.attrs["mesh"] == "mesh" and eta.attrs["location"] == "node"
        assert np.array_equal(eta.values[0], sim.hydro.eta)
        assert np.array_equal(ds["node_depth"].values[0], sim.hydro.depth)
        assert ds["node_discharge_x"].attrs["units"] == "m2 s-1"
        assert ds["node_grounded"].dtype == np.int8


def test_snapshot_profiles(tmp_path, sim, scenario):
    ds = read_snapshot(write_snapshot(tmp_path / "s.nc", sim, scenario))
    x = ds["profile_x"].values
    assert x.size == scenario["output"]["profile_points"] == 20
    # ice bins are no narrower than two parcel sizes (10 m): 200 m / 20 m = 10 bins
    assert ds["ice_profile_x"].values.size == 10
    # ice volume is conserved by the binning: sum(N t * dx * width) = sum(m) / rho_i
    vpa = ds["ice_profile_volume_per_area"].values[0]
    assert np.isclose(np.nansum(vpa) * 20.0 * 40.0, sim.parcels.mass.sum() / 917.0, rtol=1e-12)
    expected_eta = sim.hydro.sample(np.column_stack([x, np.full(x.size, 20.0)])).eta
    assert np.array_equal(ds["profile_eta"].values[0], expected_eta)


def test_snapshot_without_a_mesh(tmp_path, sim):
    sim.hydro = None
    ds = read_snapshot(write_snapshot(tmp_path / "s.nc", sim))
    assert "mesh" not in ds and "profile_eta" not in ds
    assert ds.attrs["Conventions"] == "CF-1.8"


def test_atomic_write_leaves_nothing_half_written(tmp_path):
    final = tmp_path / "out.nc"
    atomic_write_text(final, "old")

    def broken(tmp):
        tmp.write_text("half")
        raise RuntimeError("killed mid-write")

    with pytest.raises(RuntimeError):
        atomic_write(final, broken)
    assert final.read_text() == "old"
    assert sorted(os.listdir(tmp_path)) == ["out.nc"]


def test_timeseries(tmp_path, scenario):
    sim = ToySimulation()
    series = TimeSeries()
    volumes = []
    for _ in range(6):
        sim.step()
        series.sample(sim)
        volumes.append(sim.parcels.mass.sum() / 917.0)
    ds = read_timeseries(series.write(tmp_path / "ts.nc"))
    assert ds.sizes["time"] == 6
    assert np.array_equal(ds["ice_volume_domain"].values, np.array(volumes))
    assert ds["ice_volume_domain"].attrs["units"] == "m3"
    load = sim.boom_loads()[0]
    assert np.array_equal(ds["boom0_load"].values[-1], load["load"])
    assert np.array_equal(ds["boom0_station"].values, load["station"])
    total = np.sum(0.5 * (load["load"][1:] + load["load"][:-1]) * np.diff(load["station"]))
    assert ds["boom0_total_load"].values[-1] == pytest.approx(total)
    assert ds["boom0_max_load_per_length"].values[-1] == np.max(np.abs(load["load"]))
    assert ds["boom0_total_load"].attrs["units"] == "N"


def test_vtk_files_are_well_formed(tmp_path, sim):
    p = sim.parcels
    vtp = write_vtp(
        tmp_path / "p.vtp",
        p.position,
        {"velocity": p.velocity, "thickness": p.thickness, "stopped": p.stopped},
    )
    root = ET.parse(vtp).getroot()
    piece = root.find("PolyData/Piece")
    assert root.attrib["type"] == "PolyData" and int(piece.attrib["NumberOfPoints"]) == p.n
    arrays = {a.attrib["Name"]: a for a in piece.iter("DataArray")}
    thick = np.array(arrays["thickness"].text.split(), float)
    assert np.array_equal(thick, p.thickness)
    vel = np.array(arrays["velocity"].text.split(), float).reshape(-1, 3)
    assert (
        np.array_equal(vel[:, :2], p.velocity)
        and arrays["velocity"].attrib["NumberOfComponents"] == "3"
    )
    mesh = sim.hydro.mesh
    vtu = write_vtu(tmp_path / "m.vtu", mesh.nodes, mesh.triangles, {"eta": sim.hydro.eta})
    piece = ET.parse(vtu).getroot().find("UnstructuredGrid/Piece")
    assert int(piece.attrib["NumberOfCells"]) == len(mesh.triangles)
    arrays = {a.attrib["Name"]: a for a in piece.iter("DataArray")}
    assert set(arrays["types"].text.split()) == {"5"}
    conn = np.array(arrays["connectivity"].text.split(), int).reshape(-1, 3)
    assert np.array_equal(conn, mesh.triangles)
    pvd = write_pvd(tmp_path / "c.pvd", [(0.0, "p.vtp"), (1.5, "q.vtp")])
    sets = ET.parse(pvd).getroot().findall("Collection/DataSet")
    assert [d.attrib["timestep"] for d in sets] == ["0.0", "1.5"]


def test_checkpoint_round_trip_and_pruning(tmp_path, scenario):
    sim = ToySimulation()
    for _ in range(3):
        sim.step()
        save_checkpoint(tmp_path, sim, {"0": {"next_index": 4}}, scenario, keep=2)
    assert len(list(tmp_path.glob("checkpoint_*.pkl"))) == 2
    payload = load_checkpoint(latest_checkpoint(tmp_path))
    restored = payload["simulation"]
    assert payload["step"] == 3 and payload["time"] == sim.time
    assert payload["observers"] == {"0": {"next_index": 4}}
    for name in sim.parcels.array_fields():
        assert np.array_equal(
            getattr(restored.parcels, name), getattr(sim.parcels, name), equal_nan=True
        ), name
    assert restored is not sim


def test_bad_checkpoints(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        latest_checkpoint(tmp_path)
    bad = tmp_path / "checkpoint_000000001.pkl"
    bad.write_bytes(b"not a pickle")
    with pytest.raises(ValueError, match="not a readable riverice checkpoint"):
        load_checkpoint(bad)
    bad.write_bytes(pickle.dumps({"format": 99}))
    with pytest.raises(ValueError, match="format 1"):
        load_checkpoint(bad)


def test_unreadable_files_are_named_with_what_they_should_be(tmp_path):
    from riverice.io.checkpoint import load_checkpoint
    from riverice.io.snapshot import read_snapshot
    from riverice.io.timeseries import read_timeseries

    bad = tmp_path / "bad.nc"
    bad.write_text("garbage\n")
    with pytest.raises(ValueError, match=r"bad.nc' is not a readable riverice snapshot"):
        read_snapshot(bad)
    with pytest.raises(ValueError, match=r"is not a readable riverice time series"):
        read_timeseries(bad)
    with pytest.raises(FileNotFoundError, match=r"no snapshot file at"):
        read_snapshot(tmp_path / "none.nc")
    with pytest.raises(ValueError, match=r"bad.nc is not a readable riverice checkpoint"):
        load_checkpoint(bad)
    with pytest.raises(FileNotFoundError):
        load_checkpoint(tmp_path / "none.pkl")


def test_the_ice_profile_follows_a_bend_past_ninety_degrees():
    """A uniform cover N t in a 135-degree bend reads N t in every strip along the channel
    (binned along x, the bend folded back on itself and the profile spiked), and the
    strips hold all the ice."""
    from riverice.io.snapshot import channel_strips, ice_profile_bins, ice_volume_profile
    from riverice.scenario import load_scenario
    from riverice.scenario.build import build_channel, build_parcels

    def arc(r):
        a = np.linspace(0.0, np.radians(135.0), 28)
        return [[float(1000 + r * np.sin(t)), float(600 - r * np.cos(t))] for t in a]

    left, right = [[0.0, 100.0], *arc(500.0)], [[0.0, 0.0], *arc(600.0)]
    scenario = load_scenario("default", [
        f"geometry.left_bank={left}", f"geometry.right_bank={right}",
        f"geometry.booms=[[{right[-1]}, {left[-1]}]]", "ice.parcel_size=10",
        "ice.extent=[0, 1300]"])
    geometry = scenario["geometry"]
    parcels = build_parcels(scenario.data, build_channel(scenario.data))
    n = ice_profile_bins(geometry, 200, 10.0)
    centres, per_area = ice_volume_profile(parcels, geometry, n)
    nt = 0.6 * 0.2
    strips = channel_strips(geometry, n)
    assert np.nansum(per_area * strips["area"]) == pytest.approx(parcels.mass.sum() / 917.0,
                                                                 rel=1e-12)
    straight = centres < 990.0
    bend = (centres > 1010.0) & (centres < 1250.0)  # covered: x <= 1300 on both banks
    assert straight.sum() > 20 and bend.sum() > 5
    np.testing.assert_allclose(per_area[straight], nt, rtol=0.03)
    np.testing.assert_allclose(per_area[bend], nt, rtol=0.10)
    assert np.all(np.diff(centres) > 0) and centres[-1] > 1000.0 + 550.0 * np.radians(130)


def test_banks_no_strips_follow_give_a_run_without_profiles(tmp_path):
    """A sharp turn a Channel accepts but no strips across follow (found by a review):
    the run finishes, its snapshots carry empty profiles, and a warning says why."""
    from riverice.scenario import load_scenario
    from riverice.scenario.runner import run_scenario

    left = [[24.639, 54.777], [137.118, 14.316], [274.78, -19.22], [385.947, -80.51],
            [367.606, -159.348]]
    right = [[-24.639, -54.777], [114.3, -127.405], [267.622, -68.111], [352.038, -103.814],
             [311.264, -126.56]]
    scenario = load_scenario("default", [f"geometry.left_bank={left}",
                                         f"geometry.right_bank={right}", "geometry.booms=[]",
                                         "time.end=30", "hydraulics.current_u=0.5"])
    import riverice.io.snapshot as snapshot

    snapshot._said_no_profile = False
    with pytest.warns(UserWarning, match="carry no along-channel profiles"):
        result = run_scenario(scenario, tmp_path / "sharp", progress=False)
    assert result.time == pytest.approx(30.0)
    last = read_snapshot(snapshot_files(tmp_path / "sharp")[-1])
    assert last.sizes["ice_profile"] == 0 and last.sizes["profile"] == 0
