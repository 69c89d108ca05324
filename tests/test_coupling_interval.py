"""The ice-water coupling interval (issue 6 §1): water advanced every step or every interval."""

import pytest

from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.simulation import Simulation, lattice_parcels


class RecordingCurrent(UniformCurrent):
    """A uniform current that records every advance it is asked for."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.calls: list[float] = []

    def advance(self, dt, parcels=None):
        self.calls.append(dt)
        super().advance(dt, parcels)


def run(interval, steps=12):
    ch = Channel.straight(600, 100, booms_at=(500,))
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    water = RecordingCurrent((0.6, 0.0))
    sim = Simulation(p, ch, hydrodynamics=water, coupling_interval=interval)
    for _ in range(steps):
        sim.step(max_dt=2.0)
    return sim, water


def test_default_couples_after_every_ice_step():
    sim, water = run(None)
    assert len(water.calls) == sim.step_count
    assert sum(water.calls) == pytest.approx(sim.time)


def test_interval_couples_less_often_and_loses_no_time():
    sim, water = run(7.0)
    assert 0 < len(water.calls) < sim.step_count
    assert all(dt >= 7.0 * (1 - 1e-12) for dt in water.calls)
    # time not yet handed over is kept in the state (so checkpoints carry it)
    assert sum(water.calls) + sim.state.water_lag == pytest.approx(sim.time, rel=1e-12)
    assert sim.state.water_lag < 7.0


def test_bad_interval_is_named():
    ch = Channel.straight(600, 100)
    p = lattice_parcels(0, 300, 0, 100, 20, 0.2, 0.6)
    with pytest.raises(ValueError, match="coupling_interval = -1"):
        Simulation(p, ch, coupling_interval=-1)
