"""A small stand-in for the coupled Simulation, used by the IO/CLI/restart tests.

It follows the protocol of :mod:`riverice.io.state`: ``parcels``, ``time``,
``step_count``, ``dt``, ``step()``, ``hydro`` (with a triangle mesh and node
fields) and ``boom_loads()``. Its dynamics are a deliberately simple free
drift with quadratic water drag (eq. 31's form) and parcels held by a boom at
``x_boom``; it has an adaptive time step, so restart tests exercise state
that depends on the whole history.
"""

from __future__ import annotations

import time

import numpy as np

from riverice.hydro.base import Hydrodynamics, WaterSample
from riverice.parcels import Parcels


class ToyMesh:
    """A structured triangle mesh of the channel."""

    def __init__(self, length: float, width: float, nx: int = 6, ny: int = 3) -> None:
        xs, ys = np.linspace(0, length, nx), np.linspace(0, width, ny)
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        self.nodes = np.column_stack([X.ravel(), Y.ravel()])
        tris = []
        for i in range(nx - 1):
            for j in range(ny - 1):
                a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
                tris += [[a, b, c], [a, c, d]]
        self.triangles = np.array(tris)


class ToyHydro(Hydrodynamics):
    """A uniform current on a mesh whose water level evolves in time."""

    def __init__(self, u: float, length: float, width: float) -> None:
        self.u = u
        self.time = 0.0
        self.mesh = ToyMesh(length, width)
        n = self.mesh.nodes.shape[0]
        self.depth = np.full(n, 5.0)
        self.eta = np.zeros(n)
        self.qx = self.u * self.depth
        self.qy = np.zeros(n)
        self.grounded = np.zeros(n, dtype=bool)

    def sample(self, points, time=None):
        n = len(points)
        eta = np.interp(points[:, 0], self.mesh.nodes[:, 0], self.eta)
        return WaterSample(
            np.full(n, self.u), np.zeros(n), eta, np.zeros(n), np.zeros(n), np.full(n, 5.0)
        )

    def advance(self, dt, parcels=None):
        self.time += dt
        self.eta = 1e-3 * np.sin(self.time / 100.0 + self.mesh.nodes[:, 0] / 50.0)


class ToySimulation:
    """Drift of a parcel lattice onto a boom under quadratic drag."""

    def __init__(
        self,
        length=200.0,
        width=40.0,
        x_boom=180.0,
        size=10.0,
        u=0.6,
        cw=0.02,
        fail_at_step=None,
        escape_at_step=None,
        delay=0.0,
    ) -> None:
        xs = np.arange(size / 2, x_boom - size / 2, size)
        ys = np.arange(size / 2, width, size)
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        pos = np.column_stack([X.ravel(), Y.ravel()])
        pos = pos + 0.1 * np.sin(np.arange(pos.size).reshape(pos.shape))  # fixed jitter
        t, N = 0.2, 0.6
        mass = np.full(len(pos), size**2 * 917.0 * N * t)
        self.parcels = Parcels.from_arrays(pos, mass, size, t, N)
        self.hydro = ToyHydro(u, length, width)
        self.x_boom, self.width, self.cw, self.size = x_boom, width, cw, size
        self.time, self.step_count, self.dt = 0.0, 0, 0.0
        self.fail_at_step = fail_at_step
        self.escape_at_step = escape_at_step
        self.delay = delay
        self.ice_volume_in, self.ice_volume_out = 0.0, 0.0
        self._load = np.zeros(4)

    def step(self) -> None:
        if self.delay:
            time.sleep(self.delay)
        p = self.parcels
        speed = np.hypot(p.velocity[:, 0], p.velocity[:, 1]).max(initial=0.0)
        dt = min(5.0, 0.3 * self.size / max(speed, 1e-3))
        if self.fail_at_step is not None and self.step_count + 1 >= self.fail_at_step:
            dt = 1e308
        rel = self.hydro.u - p.velocity[:, 0]
        m_area = p.mass / self.size**2
        acc = 1000.0 * self.cw * rel * np.abs(rel) / m_area
        p.velocity[:, 0] += dt * acc
        p.velocity[:, 1] *= 0.9
        with np.errstate(over="ignore"):  # the deliberate blow-up of fail_at_step
            p.position += dt * p.velocity
        held = p.position[:, 0] > self.x_boom - self.size / 2
        force = np.zeros(len(p.mass))
        force[held] = p.mass[held] * acc[held]
        p.position[held, 0] = self.x_boom - self.size / 2
        p.velocity[held, 0] = 0.0
        p.stopped[:] = held
        p.thickness[:] = 0.2 * (1.0 + 0.5 * held)
        bins = np.clip((p.position[:, 1] / self.width * 4).astype(int), 0, 3)
        self._load = np.bincount(bins, weights=force, minlength=4) / (self.width / 4)
        if dt == 1e308:
            p.velocity[5, 1] = dt * dt  # the blow-up a too-large step causes: inf
        if self.escape_at_step is not None and self.step_count + 1 >= self.escape_at_step:
            p.position[3, 1] = -5.0
        self.hydro.advance(dt, p)
        self.dt = dt
        self.time += dt
        self.step_count += 1

    def boom_loads(self):
        station = (np.arange(4) + 0.5) * self.width / 4
        return [{"station": station, "load": self._load.copy()}]


def toy_scenario_dict(**time):
    """A scenario matching the toy's channel."""
    t = {"end": 60.0, "output_interval": 20.0, "checkpoint_interval": 15.0}
    t.update(time)
    return {
        "scenario": {"name": "toy"},
        "geometry": {"length": 200.0, "width": 40.0, "booms": [[[180.0, 0.0], [180.0, 40.0]]]},
        "ice": {"parcel_size": 10.0},
        "time": t,
        "output": {"figures": False, "profile_points": 20},
    }


NO_REGISTRIES = {
    k: None
    for k in ("kernel", "neighbour_search", "law", "boundary", "hydrodynamics", "integrator")
}


def toy_build(scenario, **kw):
    """build(scenario) -> ToySimulation for the runner."""
    return ToySimulation(**kw)


#: A small scenario of the coupled simulator (seconds to run), for the CLI, runner and
#: plug-in tests; tests vary it with overrides.
TINY_SCENARIO = """
[scenario]
name = "tiny"
[geometry]
length = 200.0
width = 40.0
booms = [[[160.0, 0.0], [160.0, 40.0]]]
[ice]
parcel_size = 10.0
extent = [0.0, 160.0]
[methods]
neighbour_search = "linked-list"
[time]
end = 40.0
output_interval = 20.0
checkpoint_interval = 10.0
[output]
profile_points = 20
"""
