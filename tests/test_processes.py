"""The switchable processes: criteria, switches, mass accounting, boom submergence.

The processes act on any object with the Simulation's public surface
(``parcels``, ``state``, ``channel``, ``hydrodynamics.sample``, ``time``,
``rho_ice``, ``last_problem``); most tests use a small stand-in built from real
Parcels and Polylines so they run without the coupled model. The last test runs
them on the real Simulation when it is available.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from riverice.geometry.polyline import Polyline
from riverice.hydro.base import WaterSample
from riverice.parcels import Parcels
from riverice.processes import (
    PROCESSES,
    BoomLimit,
    Entrainment,
    UnderIceErosion,
    critical_entrainment_velocity,
    critical_froude_ashton,
    erosion_rate,
)

RHO_I = 917.0


class Current:
    """Uniform water: speed u (m/s) along +x, depth h (m)."""

    def __init__(self, u, h=5.0):
        self.u, self.h = u, h

    def sample(self, points, time=None):
        n = len(points)
        u = np.broadcast_to(np.asarray(self.u, dtype=float), (n,)).copy()
        return WaterSample(u, np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n),
                           np.full(n, self.h))


@dataclass
class FakeBoom:
    line: Polyline
    name: str = "boom"
    load_history: list = field(default_factory=list)

    def load_series(self):
        return np.arange(len(self.load_history)), np.array(self.load_history)


def fake_sim(positions, velocity, water, thickness=0.3, booms=()):
    pos = np.asarray(positions, dtype=float)
    n = len(pos)
    p = Parcels.from_arrays(pos, np.full(n, RHO_I * 0.6 * thickness * 2500.0), np.full(n, 50.0),
                            np.full(n, thickness), np.full(n, 0.6),
                            velocity=np.asarray(velocity, dtype=float).reshape(n, 2))
    p.density[:] = RHO_I * 0.6 * thickness
    channel = SimpleNamespace(left_bank=Polyline(np.array([[0.0, 500.0], [5000.0, 500.0]])),
                              booms=list(booms))
    state = SimpleNamespace(parcels=p, dt_previous=10.0, mass_out=0.0)
    sim = SimpleNamespace(state=state, channel=channel, hydrodynamics=water, time=100.0,
                          rho_ice=RHO_I, last_problem=None)
    sim.parcels = p  # the stand-in's parcels; the processes re-read sim.state.parcels
    return sim


def refresh(sim):
    sim.parcels = sim.state.parcels


# ---------------------------------------------------------------- entrainment criterion
def test_ashton_limits_and_value():
    assert critical_froude_ashton(0.0) == pytest.approx(math.sqrt(2.0))
    assert critical_froude_ashton(0.999999) == pytest.approx(0.0, abs=1e-5)
    # t = 0.3 m on deep water: V_c = sqrt(2 g t (1 - s)) ~ 0.70 m/s
    vc = critical_entrainment_velocity(0.3, np.inf)
    assert vc == pytest.approx(math.sqrt(2 * 9.81 * 0.3 * (1 - 0.917)), rel=1e-12)
    assert 0.65 < vc < 0.75


@given(st.floats(0.05, 2.0), st.floats(0.5, 20.0))
def test_critical_velocity_falls_as_the_block_fills_the_depth(t, h):
    deep = critical_entrainment_velocity(t, np.inf)
    shallow = critical_entrainment_velocity(t, max(h, 1.01 * t))
    assert shallow <= deep * (1 + 1e-12)


def test_entrainment_at_boom_needs_fast_water():
    boom = FakeBoom(Polyline(np.array([[4500.0, 0.0], [4500.0, 500.0]])))
    pos = [[4480.0, 250.0], [3000.0, 250.0], [4520.0, 250.0]]  # at boom, far, downstream
    slow = fake_sim(pos, np.zeros((3, 2)), Current(0.5), booms=[boom])
    Entrainment()(slow)
    assert slow.state.parcels.n == 3 and slow.state.mass_out == 0.0
    fast = fake_sim(pos, np.zeros((3, 2)), Current(1.0), booms=[boom])
    m0 = fast.state.parcels.mass.sum()
    proc = Entrainment(at_leading_edge=False)
    proc(fast)
    left = fast.state.parcels
    assert left.n == 2 and 3000.0 in left.position[:, 0] and 4520.0 in left.position[:, 0]
    # mass accounting: removed mass is in mass_out and in the process's own books
    assert fast.state.mass_out == pytest.approx(m0 / 3)
    assert proc.removed_mass == pytest.approx(m0 / 3)
    assert proc.events[0]["what"] == "entrained at boom"


def test_entrainment_thicker_floes_survive():
    boom = FakeBoom(Polyline(np.array([[4500.0, 0.0], [4500.0, 500.0]])))
    sim = fake_sim([[4480.0, 250.0]], np.zeros((1, 2)), Current(1.0, h=20.0), thickness=2.0,
                   booms=[boom])
    Entrainment()(sim)  # V_c(t = 2 m, H = 20 m) = 1.43 m/s > 1 m/s
    assert critical_entrainment_velocity(2.0, 20.0) == pytest.approx(1.433, abs=2e-3)
    assert sim.state.parcels.n == 1


def test_entrainment_over_dry_ground_is_none_and_does_not_stop_the_run():
    """Depth <= 0 under a parcel (a dry bank of a user current): nothing to pass under."""
    boom = FakeBoom(Polyline(np.array([[4500.0, 0.0], [4500.0, 500.0]])))
    pos = [[4480.0, 250.0], [4480.0, 450.0]]
    sim = fake_sim(pos, np.zeros((2, 2)), Current(3.0, h=np.array([5.0, 0.0])), booms=[boom])
    Entrainment(at_leading_edge=False)(sim)
    left = sim.state.parcels
    assert left.n == 1 and left.position[0, 1] == 450.0  # the wet one went under the boom


def test_entrainment_at_leading_edge_uses_pairs():
    # parcel 0 arrested with a moving neighbour upstream (parcel 1, smaller x): leading edge
    pos = np.array([[2000.0, 250.0], [1950.0, 250.0], [2050.0, 250.0]])
    vel = np.array([[0.0, 0.0], [0.9, 0.0], [0.0, 0.0]])
    sim = fake_sim(pos, vel, Current(1.0))
    sim.last_problem = SimpleNamespace(
        parcels=sim.state.parcels,
        geometry=SimpleNamespace(i=np.array([0, 0]), j=np.array([1, 2])))
    Entrainment()(sim)
    x = sorted(sim.state.parcels.position[:, 0])
    assert x == [1950.0, 2050.0]  # only the edge parcel went; 2 is arrested behind it


def test_switched_off_processes_do_nothing():
    boom = FakeBoom(Polyline(np.array([[4500.0, 0.0], [4500.0, 500.0]])), load_history=[[1e6]])
    sim = fake_sim([[4480.0, 250.0]], np.zeros((1, 2)), Current(3.0), booms=[boom])
    sim.state.parcels.thickness[:] = 3.0
    for proc in (Entrainment(enabled=False), UnderIceErosion(enabled=False),
                 BoomLimit(enabled=False, design_load=1.0)):
        proc(sim)
        assert proc.events == [] and proc.removed_mass == 0.0
    assert sim.state.parcels.n == 1 and sim.channel.booms == [boom]
    assert sim.state.parcels.thickness[0] == 3.0


# ---------------------------------------------------------------------- erosion
def test_erosion_rate_threshold():
    assert erosion_rate([1.0, 1.2, 1.7], 1.2, 1e-4) == pytest.approx([0.0, 0.0, 0.5e-4])


def test_erosion_thins_only_thickened_ice_under_fast_water():
    sim = fake_sim([[100.0, 100.0], [200.0, 100.0]], np.zeros((2, 2)), Current([1.0, 2.2]))
    p = sim.state.parcels
    p.single_layer_thickness = np.full(2, 0.3)
    p.thickness[:] = [2.0, 2.0]
    m0 = p.mass.copy()
    proc = UnderIceErosion(critical_velocity=1.2, coefficient=1e-3)
    proc(sim)  # parcel 1: rate 1e-3 * 1.0 = 1 mm/s over dt = 10 s -> 1 cm
    assert p.thickness[0] == 2.0 and p.mass[0] == m0[0]
    assert p.thickness[1] == pytest.approx(1.99)
    assert p.mass[1] == pytest.approx(m0[1] * 1.99 / 2.0)
    assert sim.state.mass_out == pytest.approx(m0[1] * 0.01 / 2.0)
    # never below the single-layer thickness
    proc2 = UnderIceErosion(critical_velocity=0.1, coefficient=1.0)
    for _ in range(5):
        proc2(sim)
    assert p.thickness[1] == pytest.approx(0.3)
    assert p.mass.sum() + sim.state.mass_out == pytest.approx(m0.sum())


# ------------------------------------------------------------------- boom limit
def test_boom_submerges_above_design_load_and_resurfaces():
    boom = FakeBoom(Polyline(np.array([[4500.0, 0.0], [4500.0, 500.0]])),
                    load_history=[np.array([5e3, 12e3])])
    sim = fake_sim([[100.0, 100.0]], np.zeros((1, 2)), Current(0.5), booms=[boom])
    BoomLimit(design_load=15e3)(sim)  # max bin 12 kN/m < 15 kN/m: holds
    assert sim.channel.booms == [boom]
    BoomLimit(design_load=9e3, measure="mean")(sim)  # mean 8.5 kN/m < 9 kN/m: holds
    assert sim.channel.booms == [boom]
    limit = BoomLimit(design_load=10e3, resurface_time=600.0)  # max 12 > 10: submerges
    limit(sim)
    assert sim.channel.booms == [] and limit.removed_booms == [boom]
    assert limit.events[0]["what"] == "boom 'boom' submerged"
    assert limit.events[0]["load"] == 12e3
    sim.time += 599.0
    limit(sim)
    assert sim.channel.booms == []
    sim.time += 1.0
    boom.load_history.append(np.array([0.0, 0.0]))
    limit(sim)
    assert sim.channel.booms == [boom] and limit.removed_booms == []


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="design_load"):
        BoomLimit(design_load=-1.0)
    with pytest.raises(ValueError, match="measure"):
        BoomLimit(measure="median")
    with pytest.raises(ValueError, match="critical_velocity"):
        UnderIceErosion(critical_velocity=0.0)
    assert sorted(PROCESSES.available()) == ["boom-limit", "entrainment", "erosion"]


# ------------------------------------------------------------- on the real simulator
def test_processes_on_the_simulation():
    """Boom limit and entrainment as observers of the real Simulation (when available)."""
    simulation = pytest.importorskip("riverice.simulation")
    channel_mod = pytest.importorskip("riverice.geometry.channel")
    from riverice.hydro.prescribed import UniformCurrent

    def make(current):
        channel = channel_mod.Channel.straight(1000.0, 200.0, booms_at=(800.0,))
        parcels = simulation.lattice_parcels(500.0, 780.0, 0.0, 200.0, 40.0, 0.3, 0.6)
        sim = simulation.Simulation(parcels, channel, hydrodynamics=UniformCurrent((current, 0.0)))
        return sim, sim.total_mass()

    # fast water (1 m/s > V_c(0.3 m) ~ 0.7 m/s): parcels at the boom are entrained
    sim, m0 = make(1.0)
    ent = Entrainment(at_leading_edge=False)
    sim.run(120.0, observers=[ent])
    assert ent.removed_mass > 0
    assert sim.mass_balance_error(m0) == pytest.approx(0.0, abs=1e-12)
    # slow water: nothing is entrained
    sim, m0 = make(0.5)
    ent = Entrainment()
    sim.run(120.0, observers=[ent])
    assert ent.removed_mass == 0.0
    # a boom with a tiny design load submerges at the first load record; ice then passes it
    sim, m0 = make(0.5)
    limit = BoomLimit(design_load=1e-3)
    sim.run(600.0, observers=[limit])
    assert sim.channel.booms == [] and len(limit.removed_booms) == 1
    assert (sim.parcels.position[:, 0] > 800.0).any()
