"""Explicit (paper) against implicit velocity step on the Fig. 3 jam: same answer, speed-up.

The explicit leapfrog + RK4 scheme has to resolve the viscous time scale
``dt ~ 0.1 l^2 M / ((zeta + eta) N t)`` (pitfall 5), the implicit one only
eq. 36. Both start from the same mid-jam state of the Fig. 3 case (taken
from an implicit run at ``t_start``), with the viscous-plastic law at
Delta_min = 1e-4 1/s (at which the explicit step is still affordable for a
short window; at the Fig. 3 case's 1e-7 1/s it is ~1e-5 s), and run for the
same simulated window. Measured: the largest velocity difference relative to
the largest speed, the largest position difference, and the wall time per
simulated second of each (their ratio is the speed-up).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from riverice.boundaries.images import ImageBoundary
from riverice.forces import ExternalForces
from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.integrators import INTEGRATORS
from riverice.laws import ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels
from riverice.verify.case import Case, CaseResult, Metric


def _sim(parcels, integrator, delta_min):
    channel = Channel.straight(5000.0, 500.0, booms_at=(4500.0,))
    return Simulation(parcels, channel, integrator=integrator,
                      law=ViscousPlasticLaw(delta_min=delta_min, stoppage="isotropic",
                                            release="never"),
                      boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0),
                      hydrodynamics=UniformCurrent((0.6, 0.0)),
                      forces=ExternalForces(water_drag_coefficient=0.02))


def compare(t_start: float = 1500.0, window: float = 30.0, delta_min: float = 1e-4,
            implicit_dt: float = 60.0) -> dict:
    """Run both integrators over ``window`` s from the state at ``t_start`` s; SI units."""
    p0 = lattice_parcels(0.0, 4500.0, 0.0, 500.0, 50.0, 0.2, 0.6)
    warm = _sim(p0, "leapfrog-implicit", delta_min)
    warm.run(t_start)
    start = warm.state.copy()
    out = {}
    for name, integ in (("explicit", INTEGRATORS.create("leapfrog-rk4")),
                        ("implicit", INTEGRATORS.create("leapfrog-implicit",
                                                        max_time_step=implicit_dt))):
        sim = _sim(start.parcels.copy(), integ, delta_min)
        sim.state = start.copy()
        sim.hydrodynamics.time = start.time
        t0 = time.perf_counter()
        sim.run(start.time + window)
        wall = time.perf_counter() - t0
        out[name] = dict(velocity=sim.parcels.velocity.copy(), position=sim.parcels.position.copy(),
                         wall=wall, steps=sim.step_count - start.step_count)
    e, i = out["explicit"], out["implicit"]
    vmax = np.hypot(*e["velocity"].T).max()
    dv = np.abs(e["velocity"] - i["velocity"]).max()
    dx = np.abs(e["position"] - i["position"]).max()
    return dict(rel_velocity_difference=float(dv / vmax), max_position_difference=float(dx),
                explicit_wall_per_s=e["wall"] / window, implicit_wall_per_s=i["wall"] / window,
                speed_up=float(e["wall"] / i["wall"]), explicit_steps=e["steps"],
                implicit_steps=i["steps"], max_speed=float(vmax), t_start=t_start, window=window)


def run(out_dir: Path, quick: bool = False) -> CaseResult:
    """Verification-runner entry: metrics on the same-answer test and the speed-up."""
    r = compare(t_start=900.0 if quick else 1500.0, window=15.0 if quick else 30.0)
    metrics = [
        Metric("max |V_explicit - V_implicit| / max |V|", r["rel_velocity_difference"], 0.05,
               "same equations, different stress integration: differences of the order of the "
               "implicit scheme's O(dt) splitting error over the window"),
        Metric("max position difference", r["max_position_difference"], 0.1,
               "a tenth of a metre over the window, against a 50 m parcel", unit="m"),
        Metric("speed-up (explicit wall time / implicit wall time)", r["speed_up"], 10.0,
               "the point of the implicit step (pitfall 5)", comparison=">="),
    ]
    notes = [f"{k} = {v}" for k, v in r.items()]
    return CaseResult(metrics=metrics, notes=notes, data=r)


CASE = Case(
    name="fig3_integrators",
    expected_failure=True,
    xfail_reason=("measured over a 30 s window from t = 1500 s (jam forming): max velocity "
                  "difference 7.1 % of the largest speed and 0.80 m position difference, above "
                  "the 5 % / 0.1 m bounds: the first-order error of the implicit step at "
                  "dt ~ 3 s during the transient; speed-up 19.8x passes. That the jam at rest "
                  "is the same is argued (same steady equations), not measured: the explicit "
                  "run to rest is unaffordable"),
    description="Fig. 3 jam, same mid-jam state: explicit leapfrog-RK4 against the implicit "
                "velocity step over the same window; same answer and the speed-up.",
    function=run,
)

if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(compare(), indent=1))
