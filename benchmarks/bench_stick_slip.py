"""The implicit step with bank friction (Fig. 4): Schur-complement against bordered solves.

The state: the Fig. 4 case of ``verification/fig4_bank_friction.py`` (the
method of images with Coulomb stick-slip bank friction, tan(phi_B) = 1.04, and
the case's numerical choices ``CASE_METHOD``), on the quick geometry (B = 150 m,
288 parcels; default) or the paper's (``--geometry paper``: B = 500 m, 900
parcels), its parcels packed in rows against the boom at the eq. 47 jam's
density and moving towards it at up to 2 cm/s (``packed_state`` of
``bench_implicit_solve.py``), then ``--settle`` steps so that the law's state
(critical and stopped parcels) and the wall contacts are the simulation's own.

Timed by :func:`time.process_time` (CPU of this process; the machine is
shared): ``--steps`` whole ``Simulation.step()`` calls from copies of that
state with each ``LeapfrogImplicit(stick_slip_solve=...)``, best of
``--repeat`` rounds. Printed: parcels, held parcels, unknowns, wall contacts,
CPU per step of each solve, their ratio to the bordered (reference) solve, and
the largest difference of the velocities after the first step relative to
the largest velocity.

Usage: ``PYTHONPATH=. python benchmarks/bench_stick_slip.py [--geometry quick|paper]
[--settle 3] [--steps 5] [--repeat 2]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
from pathlib import Path

import numpy as np

_ROOT = Path(__file__).resolve().parents[1]


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


fig4 = _load("fig4_bank_friction", _ROOT / "verification" / "fig4_bank_friction.py")
packing = _load("bench_implicit_solve", _ROOT / "benchmarks" / "bench_implicit_solve.py")

SOLVES = ("bordered", "schur", "auto")
"""The choices of ``LeapfrogImplicit(stick_slip_solve=...)``; the first is the reference."""


def case_simulation(params: dict):
    """The Simulation of ``fig4.simulate_bank_jam(**params)`` after its first step."""
    box = []
    fig4.simulate_bank_jam(**params, max_steps=1, on_simulation=box.append)
    return box[0]


def time_steps(sim, state, solve: str, steps: int) -> dict:
    """CPU per step of ``steps`` steps from ``state`` with ``solve``, s; first-step velocities."""
    sim.integrator.stick_slip_solve = solve
    sim.integrator._stick_memory = {}  # the same first guess for every solve
    sim.state = state.copy()
    c0 = time.process_time()
    sim.step()
    first = time.process_time() - c0
    velocity = sim.parcels.velocity.copy()
    for _ in range(steps - 1):
        sim.step()
    per_step = (time.process_time() - c0) / steps
    return dict(per_step=per_step, first=first, velocity=velocity)


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(
        description="The Fig. 4 implicit step with bank friction: Schur against bordered.")
    parser.add_argument("--geometry", choices=("quick", "paper"), default="quick",
                        help="quick: B = 150 m, 288 parcels (default); paper: B = 500 m, 900")
    parser.add_argument("--settle", type=int, default=3,
                        help="steps taken on the packed state before timing (default 3)")
    parser.add_argument("--steps", type=int, default=5,
                        help="steps timed per round (default 5)")
    parser.add_argument("--repeat", type=int, default=2,
                        help="timing rounds; the best is kept (default 2)")
    args = parser.parse_args(argv)
    for name, low in (("settle", 0), ("steps", 1), ("repeat", 1)):
        value = getattr(args, name)
        if value < low:
            parser.error(f"--{name} = {value}; allowed: >= {low}")
    return args


def main(argv: list[str]) -> int:
    args = parse_args(argv[1:])
    base = fig4.QUICK if args.geometry == "quick" else fig4.PAPER
    params = dict(base, **fig4.CASE_METHOD)
    print(f"load average: {os.getloadavg()[0]:.2f} (1 min); geometry {args.geometry}")
    sim = case_simulation(params)
    sim.state = packing.packed_state(params, sim)
    for _ in range(args.settle):
        sim.step()
    state = sim.state.copy()
    prob = sim.evaluate()
    contacts = len(prob.wall_contacts[0]) if prob.wall_contacts is not None else 0
    held = int(prob.held.sum()) if prob.held.size else 0
    print(f"state: packed eq. 47 jam after {args.settle} steps; parcels {prob.parcels.n}, "
          f"held {held}, unknowns {2 * (prob.parcels.n - held)}, wall contacts {contacts}")
    best: dict = {}
    for _ in range(args.repeat):
        for solve in SOLVES:
            r = time_steps(sim, state, solve, args.steps)
            if solve not in best or r["per_step"] < best[solve]["per_step"]:
                best[solve] = r
    ref = best[SOLVES[0]]
    scale = np.abs(ref["velocity"]).max()
    for solve, r in best.items():
        diff = np.abs(r["velocity"] - ref["velocity"]).max() / scale
        print(f"{solve:9s}: {1000 * r['per_step']:8.1f} ms CPU per step (first step "
              f"{1000 * r['first']:.1f} ms); bordered / this = "
              f"{ref['per_step'] / r['per_step']:.2f}; first-step velocities differ by "
              f"{diff:.1e} (relative)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
