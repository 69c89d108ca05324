"""The implicit step on a compacted Fig. 3 jam: block-tridiagonal LU against SuperLU.

The state: the Fig. 3 case of ``verification/fig3_static_jam.py`` (the
paper's set-up; ``--parcel-size 25`` for 4x the parcels), its parcels packed in
rows against the boom so that their areal density follows the eq. 47 jam
(row spacing ``size t_io / t_47(x)``, 3.1 m at the toe for 25 m parcels), the
whole ice field moving towards the boom at up to 2 cm/s, then ``--settle``
implicit steps so that the law's state (critical and stopped parcels) is the
simulation's own. Or ``--state FILE``: a pickled ``SimulationState`` of a run
of the same case (e.g. saved by an observer).

Timed on copies of one state, by :func:`time.process_time` (CPU of this
process; the machine is shared): one whole ``Simulation.step()`` with each
solver (``LeapfrogImplicit(solver=...)``), and its parts: the linearisation
(law viscosities, Jacobian assembly, ``(A + Z) u0``), the system assembly and
the solve. Printed: parcels, pairs per parcel (ghost pairs included), held
parcels, unknowns, non-zeros of the system, the blocks of the block solve,
the CPU times and their ratio, and the largest difference of the new
velocities between the solvers relative to the largest velocity.

Usage: ``PYTHONPATH=. python benchmarks/bench_implicit_solve.py [--parcel-size 25]
[--settle 3] [--repeat 2] [--state FILE]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import pickle
import sys
import time
from pathlib import Path

import numpy as np

from riverice import analytic
from riverice.integrators.implicit import _system_compiled, drag_jacobian
from riverice.parcels import Parcels
from riverice.simulation import Simulation, SimulationState

_PATH = Path(__file__).resolve().parents[1] / "verification" / "fig3_static_jam.py"
_spec = importlib.util.spec_from_file_location("fig3_static_jam", _PATH)
fig3 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fig3)


def case_simulation(params: dict) -> Simulation:
    """The Simulation of ``fig3.simulate_jam(**params)`` after its first step."""
    box = []
    fig3.simulate_jam(**dict(params, max_steps=1), observers=[box.append])
    return box[0]


def packed_state(params: dict, sim: Simulation, speed: float = 0.02) -> SimulationState:
    """The case's parcels packed in rows at the eq. 47 jam's density against the boom.

    Rows of ``round(W / size)`` parcels; row r sits where the eq. 47 ice volume
    from the head reaches ``(r + 1/2)`` rows' worth, so the density follows
    eq. 47; velocity ``speed (x_boom - x) / L_47`` along the channel, m/s.
    """
    size, width, t_io = params["parcel_size"], params["width"], params["t_io"]
    conc, nmax = params["concentration"], params["max_concentration"]
    x_boom = params["length"] - params["boom_from_end"]
    fill = x_boom - params.get("fill_from", 0.0)
    nx, ny = int(round(fill / size)), int(round(width / size))
    kw = dict(t_io=t_io, v_water=params["current"], c_w=params["c_w"],
              friction_angle_deg=params["friction_angle_deg"])
    length, _ = analytic.jam_length_eq47(conc * t_io * fill, max_concentration=nmax, **kw)
    xs = np.linspace(0.0, length, 20001)
    t47 = analytic.jam_thickness_eq47(xs, **kw)
    volume = np.concatenate([[0.0], np.cumsum(0.5 * (t47[1:] + t47[:-1]) * np.diff(xs))]) * nmax
    row_volume = conc * t_io * fill / nx
    x_rows = np.interp((np.arange(nx) + 0.5) * row_volume, volume, xs) + (x_boom - length)
    gx, gy = np.meshgrid(x_rows, (np.arange(ny) + 0.5) * width / ny, indexing="ij")
    pos = np.column_stack([gx.ravel(), gy.ravel()])
    p0 = sim.parcels
    u = speed * (x_boom - pos[:, 0]) / length
    vel = np.column_stack([u, np.zeros_like(u)])
    q = Parcels.from_arrays(pos, np.full(pos.shape[0], p0.mass[0]),
                            p0.initial_smoothing_length[0], t_io, conc, velocity=vel)
    q.density[:] = p0.initial_density[0]
    q.initial_density[:] = p0.initial_density[0]
    q.prev_speed[:] = np.hypot(u, 0.0)
    return SimulationState(parcels=q, time=1000.0)


def time_parts(sim: Simulation, state: SimulationState, solver: str) -> dict:
    """CPU times of one step from ``state`` with ``solver``, and its parts, s."""
    integ = sim.integrator
    integ.solver = solver
    sim.state = state.copy()
    c0 = time.process_time()
    sim.step()
    whole = time.process_time() - c0
    v_new = sim.parcels.velocity.copy()
    sim.state = state.copy()
    prob = sim.evaluate()
    c0 = time.process_time()
    dt = integ.time_step(prob)  # builds the linearisation
    c1 = time.process_time()
    parts = integ.linear_parts(prob)
    n = prob.parcels.n
    jxx, jxy, jyy = drag_jacobian(prob)
    a0 = prob.frozen_acceleration() + prob.drag_acceleration(prob.parcels.velocity)
    free = np.ones(2 * n, dtype=bool)
    if prob.held.any():
        free[np.concatenate([prob.held, prob.held])] = False
    system, rhs = _system_compiled(parts, n, dt, jxx, jxy, jyy, a0, free)
    c2 = time.process_time()
    idx = np.flatnonzero(free)
    integ.solve(system, rhs[idx], prob, idx)
    c3 = time.process_time()
    extra = dict(integ.last_solve) if solver != "superlu" else {}
    g = prob.geometry
    return dict(whole=whole, linearisation=c1 - c0, system=c2 - c1, solve=c3 - c2,
                velocity=v_new, unknowns=idx.size, nnz=system.nnz, parcels=n,
                pairs_per_parcel=len(g) / n, held=int(prob.held.sum()), **extra)


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(
        description="The implicit step on a compacted Fig. 3 jam: block solve against SuperLU.")
    parser.add_argument("--parcel-size", type=float, default=50.0,
                        help="parcel size of the Fig. 3 set-up, m (default 50; 25: 4x parcels)")
    parser.add_argument("--settle", type=int, default=3,
                        help="implicit steps taken on the packed state before timing (default 3)")
    parser.add_argument("--repeat", type=int, default=2,
                        help="timing rounds; the best is kept (default 2)")
    parser.add_argument("--state", default=None,
                        help="a pickled SimulationState of the same case instead of the packed one")
    args = parser.parse_args(argv)
    for name in ("parcel_size", "settle", "repeat"):
        value = getattr(args, name)
        if not value > (0 if name != "settle" else -1):
            parser.error(f"--{name.replace('_', '-')} = {value}; allowed: "
                         f"{'>= 0' if name == 'settle' else '> 0'}")
    return args


def main(argv: list[str]) -> int:
    args = parse_args(argv[1:])
    size, settle, repeat, state_file = args.parcel_size, args.settle, args.repeat, args.state
    params = dict(fig3.PAPER, parcel_size=size)
    print(f"load average: {os.getloadavg()[0]:.2f} (1 min); parcel size {size} m")
    sim = case_simulation(params)
    if state_file:
        with open(state_file, "rb") as f:
            state = pickle.load(f)
        print(f"state: {state_file} (t = {state.time:.0f} s)")
    else:
        sim.state = packed_state(params, sim)
        for _ in range(settle):
            sim.step()
        state = sim.state.copy()
        print(f"state: packed eq. 47 jam after {settle} steps")
    best = {}
    for _ in range(repeat):
        for solver in ("superlu", "block-tridiagonal"):
            r = time_parts(sim, state, solver)
            if solver not in best or r["whole"] < best[solver]["whole"]:
                best[solver] = r
    r = best["block-tridiagonal"]
    print(f"parcels {r['parcels']}, pairs per parcel {r['pairs_per_parcel']:.1f}, held "
          f"{r['held']}, unknowns {r['unknowns']}, system non-zeros {r['nnz']} "
          f"({r['nnz'] / max(r['unknowns'], 1):.0f} per row)")
    print(f"block solve: {r['blocks']} blocks ({r['order']} order), largest {r['largest']}, "
          f"~{r['work'] / 1e9:.1f} GFLOP")
    for solver, t in best.items():
        print(f"{solver:18s}: step {t['whole']:.3f} s CPU; linearisation {t['linearisation']:.3f}"
              f" s, system {t['system']:.3f} s, solve {t['solve']:.3f} s")
    a, b = best["superlu"], best["block-tridiagonal"]
    diff = np.abs(a["velocity"] - b["velocity"]).max() / np.abs(a["velocity"]).max()
    print(f"step superlu / block-tridiagonal = {a['whole'] / b['whole']:.2f}; solve "
          f"{a['solve'] / b['solve']:.1f}x; new velocities differ by {diff:.1e} (relative)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
