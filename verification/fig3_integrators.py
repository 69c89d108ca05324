"""Explicit (paper) against implicit velocity step on the Fig. 3 jam: same answer, speed-up.

The explicit leapfrog + RK4 scheme has to resolve the viscous time scale
``dt ~ 0.1 l^2 M / ((zeta + eta) N t)`` (pitfall 5), the implicit one only
eq. 36. Both start from the same mid-jam state of the Fig. 3 case (taken
from an implicit run at ``t_start``), with the viscous-plastic law at
Delta_min = 1e-4 1/s (at which the explicit step is still affordable for a
short window; at the Fig. 3 case's 1e-7 1/s it is ~1e-5 s) and the Fig. 3
case's 6l x 6l kernel window, and run for the same simulated window; the
implicit step at the Courant numbers 1, 1/2, 1/4 and 1/8. Measured: the
largest velocity difference relative to the largest speed, the largest
position difference (positions of both land on the same end time), the
observed order of the difference in the implicit time step, and the wall
time per simulated second of each (their ratio is the speed-up).

What the difference is: the implicit step is first order (backward Euler
on the viscous stress and the drag, one Picard iteration) and the window is
in the transient (the ice still drifts at 0.57 m/s, the jam is forming), so
the two differ by the implicit step's O(dt) error: at Courant 1 (dt = 6-12 s)
by 8-11 % in velocity and 0.25-1.3 m in position, shrinking in proportion to
dt (observed order ~1 in the position) to ~1 % at Courant 1/8. It is not a
different rest state: a state with V^(n+1/2) = V^(n-1/2) solves the same
equations a^n = 0 in both schemes (the implicit correction is proportional to
the velocity change); and the stopped parcels of a jam at rest are held at 0
by both. Not measured: a run of the explicit scheme to rest (unaffordable).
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
from riverice.kernels.gaussian import Gaussian
from riverice.laws import ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels
from riverice.verify.case import Case, CaseResult, Metric


def _sim(parcels, integrator, delta_min, kernel_truncation):
    channel = Channel.straight(5000.0, 500.0, booms_at=(4500.0,))
    return Simulation(parcels, channel, integrator=integrator,
                      kernel=Gaussian(truncation=kernel_truncation),
                      law=ViscousPlasticLaw(delta_min=delta_min, stoppage="isotropic",
                                            release="never"),
                      boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0),
                      hydrodynamics=UniformCurrent((0.6, 0.0)),
                      forces=ExternalForces(water_drag_coefficient=0.02))


def compare(t_start: float = 1500.0, window: float = 30.0, delta_min: float = 1e-4,
            implicit_dt: float = 60.0, courants: tuple[float, ...] = (1.0, 0.5, 0.25, 0.125),
            kernel_truncation: float = 3.0) -> dict:
    """Run both integrators over ``window`` s from the state at ``t_start`` s; SI units.

    The implicit step is run at each Courant number of ``courants`` (the first
    is the one whose speed-up is reported), so that its difference from the
    explicit run can be seen to shrink with its time step. ``kernel_truncation``:
    half-width of the Gaussian's square window in units of l (3, as in the
    Fig. 3 case; 2 is the paper's 4l x 4l window, whose force jumps at the
    window edge, see verification/fig3_static_jam.py, pitfall 7).
    """
    p0 = lattice_parcels(0.0, 4500.0, 0.0, 500.0, 50.0, 0.2, 0.6)
    warm = _sim(p0, "leapfrog-implicit", delta_min, kernel_truncation)
    warm.run(t_start)
    start = warm.state.copy()
    out = {}
    integrators = [("explicit", INTEGRATORS.create("leapfrog-rk4"))]
    integrators += [(f"implicit C={c:g}", INTEGRATORS.create("leapfrog-implicit", courant=c,
                                                             max_time_step=implicit_dt))
                    for c in courants]
    for name, integ in integrators:
        sim = _sim(start.parcels.copy(), integ, delta_min, kernel_truncation)
        sim.state = start.copy()
        sim.hydrodynamics.time = start.time
        t0 = time.perf_counter()
        sim.run(start.time + window)
        wall = time.perf_counter() - t0
        out[name] = dict(velocity=sim.parcels.velocity.copy(), position=sim.parcels.position.copy(),
                         wall=wall, steps=sim.step_count - start.step_count)
    e = out["explicit"]
    vmax = np.hypot(*e["velocity"].T).max()
    res = dict(max_speed=float(vmax), t_start=t_start, window=window,
               kernel_truncation=kernel_truncation, explicit_steps=e["steps"],
               explicit_wall_per_s=e["wall"] / window)
    for c in courants:
        i = out[f"implicit C={c:g}"]
        res[f"C={c:g}"] = dict(
            rel_velocity_difference=float(np.abs(e["velocity"] - i["velocity"]).max() / vmax),
            max_position_difference=float(np.abs(e["position"] - i["position"]).max()),
            steps=i["steps"], mean_dt=window / i["steps"], wall_per_s=i["wall"] / window,
            speed_up=float(e["wall"] / i["wall"]))
    first = res[f"C={courants[0]:g}"]
    res.update(rel_velocity_difference=first["rel_velocity_difference"],
               max_position_difference=first["max_position_difference"],
               implicit_steps=first["steps"], implicit_wall_per_s=first["wall_per_s"],
               speed_up=first["speed_up"])
    if len(courants) > 1:  # least-squares slope of log(difference) against log(mean dt)
        dts = np.log([res[f"C={c:g}"]["mean_dt"] for c in courants])
        for key, name in (("max_position_difference", "observed_order_position"),
                          ("rel_velocity_difference", "observed_order_velocity")):
            diff = np.log([res[f"C={c:g}"][key] for c in courants])
            res[name] = float(np.polyfit(dts, diff, 1)[0])
    return res


def run(out_dir: Path, quick: bool = False) -> CaseResult:
    """Verification-runner entry: metrics on the same-answer test and the speed-up."""
    r = compare(t_start=900.0 if quick else 1500.0, window=60.0 if quick else 30.0)
    finest = r["C=0.125"]
    metrics = [
        Metric("max |V_explicit - V_implicit| / max |V| (implicit at Courant 1)",
               r["rel_velocity_difference"], 0.05,
               "same equations, different stress integration: differences of the order of the "
               "implicit scheme's O(dt) splitting error over the window"),
        Metric("max position difference (implicit at Courant 1)", r["max_position_difference"],
               0.1, "a tenth of a metre over the window, against a 50 m parcel", unit="m"),
        Metric("observed order of the position difference in the implicit dt (Courant 1 to "
               "1/8)", r["observed_order_position"], 0.8,
               "the implicit step is first order: a difference that is its error shrinks like "
               "dt (order 1); positions are compared at the same time", comparison=">="),
        Metric("max |V_explicit - V_implicit| / max |V| (implicit at Courant 1/8)",
               finest["rel_velocity_difference"], 0.05,
               "the 5 % bound at an eighth of the step: the two schemes converge"),
        Metric("speed-up (explicit wall time / implicit wall time, Courant 1)", r["speed_up"],
               10.0, "the point of the implicit step (pitfall 5)", comparison=">="),
    ]
    notes = [f"{k} = {v}" for k, v in r.items()]
    return CaseResult(metrics=metrics, notes=notes, data=r)


CASE = Case(
    name="fig3_integrators",
    expected_failure=True,
    xfail_reason=(
        "measured in the transient (ice drifting at 0.57 m/s, jam forming), 6l x 6l window: "
        "the difference is the implicit step's first-order error, not a different answer: "
        "quick (60 s from t = 900 s): velocity difference 11.1 / 3.2 / 2.1 / 2.1 % and position "
        "difference 1.34 / 0.86 / 0.46 / 0.24 m at Courant 1 / 1/2 / 1/4 / 1/8 (dt 12 / 6.7 / "
        "3.5 / 1.8 s; observed order 0.92 in the position); full (30 s from t = 1500 s): 7.8 / "
        "2.2 / 1.9 / 0.75 % and 0.25 / 0.23 / 0.16 / 0.086 m. So at Courant 1 the 5 % / 0.1 m "
        "bounds fail. Speed-up at Courant 1 (a wall-time ratio on a shared machine): 15.7x and "
        "23.9x in two quick runs with the faster implicit assembly of main; before it 7-10x "
        "quick and 5.5x full "
        "(the 6l x 6l window makes the implicit solve dearer; the paper's 4l x 4l window gave "
        "23x full). That the jam at rest is the same is argued (a steady state solves a^n = 0 "
        "in both schemes; stopped parcels are held by both), not measured: the explicit run to "
        "rest is unaffordable"),
    description="Fig. 3 jam, same mid-jam state: explicit leapfrog-RK4 against the implicit "
                "velocity step over the same window; same answer and the speed-up.",
    function=run,
)

if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(compare(), indent=1))
