"""The finite-element hydrodynamics as the scenario layer builds it (open-water reaches)."""

import numpy as np
import pytest

from riverice.scenario import load_scenario
from riverice.scenario.build import build_hydrodynamics

REACH = [
    "methods.hydrodynamics=finite-element",
    "hydraulics.bed_slope=1e-3",
    "hydraulics.discharge=500.0",
    "hydraulics.depth=10.0",
    "geometry.length=5000.0",
    "geometry.width=500.0",
]


def test_sloping_reach_starts_near_steady_and_keeps_its_time_step():
    """The bug report's reach (5 km, slope 1e-3), coarser: advanced in short coupling steps.

    Before the fixes the initial depth was 10 m parallel to the bed (normal depth 0.97 m),
    which drained as a seiche with outflows of +-16000 m^3/s for 500 m^3/s in, and the
    sub-steps fell below 0.1 s.
    """
    scenario = load_scenario("default", [*REACH, "hydraulics.mesh_spacing=250.0"])
    model = build_hydrodynamics(scenario.data)
    outflow = []
    for _ in range(60):
        model.advance(7.0)
        outflow.append(model.boundary_discharge()["outflow"])
    assert model._dt_prev > 0.5 * model.stable_time_step()
    assert np.max(np.abs(np.array(outflow) - 500.0)) < 0.1 * 500.0


def test_supercritical_normal_flow_warns():
    sets = [*REACH, "hydraulics.bed_slope=0.05", "hydraulics.mesh_spacing=250.0"]
    with pytest.warns(UserWarning, match="supercritical"):
        build_hydrodynamics(load_scenario("default", sets).data)
