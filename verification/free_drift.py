"""Verification case: one ice parcel drifting freely in a uniform current.

Compared: the simulator (:class:`riverice.simulation.Simulation` with the
``"leapfrog-rk4"`` integrator: eq. 19 with the water drag of eqs. 31-32, no ice
stress, wind or slope) against the closed form of
``dV/dt = k |V_w - V| (V_w - V)``, ``k = rho C_w / (rho_i t)``
(:func:`riverice.analytic.free_drift_velocity` and
:func:`~riverice.analytic.free_drift_position`).

The paper's scheme: the velocity under drag advances by one fourth-order
Runge-Kutta step per time step (section 3.1), the position by eq. 35,
``r^{n+1} = r^n + dt (V^{n-1/2} + V^{n+1/2}) / 2``. The case also carries that
method written out for one parcel (:func:`integrate_eq35_rk4`, a few lines) and
checks that the simulator reproduces it to round-off, so a failure tells
whether the method or its implementation is at fault.

Starting value: the initial velocity V_0 is the first velocity of the
staggered sequence. Eq. 35 then is the trapezoidal rule on the RK4 velocities,
second-order in the position (a leapfrog with ``r^{n+1} = r^n + dt V^{n+1/2}``
and the same start would be first-order); the velocity after n steps is
compared with V(t^n).

Runs: a parcel starting at rest (V_0 < V_w), one faster than the current
(V_0 > V_w, braked by the drag) and one moving across the current (2-D), each
at fixed time steps (``max_dt``) so that the observed convergence orders are
measured, and once with the integrator's own time step (eq. 36) for the record.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from riverice import analytic
from riverice.constants import RHO_ICE, RHO_WATER
from riverice.verify import Case, CaseResult, Metric, observed_order

# Set-up (section 4 parameters): a 0.2 m thick parcel, C_w = 0.02, current 0.6 m/s.
THICKNESS = 0.2  # m
C_W = 0.02
CURRENT = np.array([0.6, 0.0])  # m/s
CHANNEL_LENGTH, CHANNEL_WIDTH = 20000.0, 4000.0  # m: far walls, no images reach the parcel
START = (1000.0, 2000.0)  # m
PARCEL_SIZE, CONCENTRATION = 50.0, 0.6  # m, -
RUNS = {
    "from rest": np.array([0.0, 0.0]),
    "faster than the current": np.array([1.2, 0.0]),
    "across the current": np.array([0.1, 0.4]),
}


def drag_acceleration(v: np.ndarray, v_water: np.ndarray, k: float) -> np.ndarray:
    """Acceleration of a free parcel, m/s^2: eq. 19 with eqs. 31-32, ``k |V_w - V| (V_w - V)``."""
    u = v_water - v
    return k * math.hypot(u[0], u[1]) * u


def rk4_velocity_step(v: np.ndarray, dt: float, v_water: np.ndarray, k: float) -> np.ndarray:
    """One classical RK4 step of the drag equation over dt (section 3.1), m/s."""
    a1 = drag_acceleration(v, v_water, k)
    a2 = drag_acceleration(v + 0.5 * dt * a1, v_water, k)
    a3 = drag_acceleration(v + 0.5 * dt * a2, v_water, k)
    a4 = drag_acceleration(v + dt * a3, v_water, k)
    return v + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)


def integrate_eq35_rk4(v0: np.ndarray, v_water: np.ndarray, k: float, dt: float,
                       n_steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 35 with RK4 velocities for one parcel from x = 0.

    Returns times (s), positions (m) and velocities (m/s) at the n_steps + 1
    time levels (the velocity sequence starts with V_0).
    """
    x = np.zeros((n_steps + 1, 2))
    v = np.zeros((n_steps + 1, 2))
    v[0] = v0
    for n in range(n_steps):
        v[n + 1] = rk4_velocity_step(v[n], dt, v_water, k)
        x[n + 1] = x[n] + dt * 0.5 * (v[n] + v[n + 1])  # eq. 35
    return dt * np.arange(n_steps + 1), x, v


def simulate(v0: np.ndarray, duration: float, dt: float | None,
             integrator: str = "leapfrog-rk4") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Drive the simulator with one parcel; times (s), displacements (m), velocities (m/s).

    ``dt`` is passed as ``max_dt`` to every step (None: the integrator's own
    eq. 36 step). The zig-zag damping is switched off (a single parcel has no
    neighbours anyway).
    """
    from riverice.forces import ExternalForces
    from riverice.geometry.channel import Channel
    from riverice.hydro.prescribed import UniformCurrent
    from riverice.simulation import Simulation, lattice_parcels

    half = 0.5 * PARCEL_SIZE
    parcels = lattice_parcels(START[0] - half, START[0] + half, START[1] - half,
                              START[1] + half, PARCEL_SIZE, THICKNESS, CONCENTRATION,
                              rho_ice=RHO_ICE, velocity=tuple(float(c) for c in v0))
    if parcels.n != 1:
        raise RuntimeError(f"expected one parcel, got {parcels.n}")
    sim = Simulation(parcels, Channel.straight(CHANNEL_LENGTH, CHANNEL_WIDTH),
                     integrator=integrator, law="viscous-plastic",
                     hydrodynamics=UniformCurrent(tuple(float(c) for c in CURRENT)),
                     forces=ExternalForces(water_drag_coefficient=C_W), damping_time=1e12)
    start = sim.parcels.position[0].copy()
    times, xs, vs = [0.0], [np.zeros(2)], [np.asarray(v0, dtype=float)]
    while sim.time < duration * (1 - 1e-12):
        left = duration - sim.time
        sim.step(max_dt=left if dt is None else min(dt, left))
        times.append(sim.time)
        xs.append(sim.parcels.position[0] - start)
        vs.append(sim.parcels.velocity[0].copy())
    return np.array(times), np.array(xs), np.array(vs)


def errors(t: np.ndarray, x: np.ndarray, v: np.ndarray, v0: np.ndarray, k: float) -> dict:
    """Largest velocity error (m/s) and final position error (m) against the closed form."""
    v_exact = analytic.free_drift_velocity(t, v0, CURRENT, k)
    x_exact = analytic.free_drift_position(t, v0, CURRENT, k)
    return {
        "velocity_error": float(np.max(np.linalg.norm(v - v_exact, axis=1))),
        "position_error": float(np.linalg.norm(x[-1] - x_exact[-1])),
        "distance": float(np.linalg.norm(x_exact[-1])),
        "steps": int(t.size - 1),
    }


def run(out_dir: Path, quick: bool) -> CaseResult:
    """Simulate each run at several time steps, measure errors and orders, plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = analytic.free_drift_coefficient(C_W, THICKNESS, RHO_WATER, RHO_ICE)
    duration = 300.0 if quick else 600.0
    steps = [10.0, 5.0] if quick else [10.0, 5.0, 2.5]
    metrics: list[Metric] = []
    data: dict[str, dict] = {}
    trajectories = {}
    for name, v0 in RUNS.items():
        sims = [simulate(v0, duration, dt) for dt in steps]
        trajectories[name] = sims[0]
        errs = [errors(*sim, v0, k) for sim in sims]
        # the simulator against the method written out (same dt = 5 s)
        t_ref, x_ref, v_ref = integrate_eq35_rk4(v0, CURRENT, k, steps[1], round(duration / 5.0))
        t_sim, x_sim, v_sim = sims[1]
        same_grid = t_sim.shape == t_ref.shape and np.allclose(t_sim, t_ref, rtol=0, atol=1e-9)
        gap = float(np.max(np.linalg.norm(x_sim - x_ref, axis=1))) if same_grid else math.inf
        own = simulate(v0, duration, None)
        own_err = errors(*own, v0, k)
        data[name] = {"v0_m_per_s": v0.tolist(), "dt_s": steps, "errors": errs,
                      "max_gap_to_written_out_method_m": gap,
                      "own_time_step": {"dt_s": np.diff(own[0]).tolist(), **own_err}}
        fine = errs[1]  # dt = 5 s
        du0 = float(np.linalg.norm(CURRENT - v0))
        z = k * du0 * steps[1]
        metrics.append(Metric(
            f"{name}: simulator vs eq. 35 + RK4 written out, max position gap (dt = 5 s)",
            gap, 1e-9, unit="m",
            reason="the same method, so only round-off differs: ~1e-13 m per step on ~400 m "
                   "positions; 1e-9 m catches any change of scheme",
        ))
        metrics.append(Metric(
            f"{name}: max velocity error at dt = 5 s / |V_w - V_0|",
            fine["velocity_error"] / du0, 2.0 * z**5 / 24.0, unit="1",
            reason=f"twice the leading RK4 local error of the first (largest) step: for "
                   f"du/dt = -k u^2 one RK4 step errs by z^5/24 + O(z^6), z = k|u_0| dt = "
                   f"{z:.3f}; a third-order scheme would err by ~z^4/8",
        ))
        metrics.append(Metric(
            f"{name}: final position error at dt = 5 s / distance",
            fine["position_error"] / fine["distance"], 1e-3, unit="1",
            reason="second-order trapezoid of eq. 35: error ~ dt^2 |dV/dt| T / 12, "
                   "about 2e-4 of the distance here; 1e-3 catches a first-order position update "
                   "(r += dt V^{n+1/2} with the same start measured 4e-3 at this step)",
        ))
        metrics.append(Metric(
            f"{name}: observed order of the velocity error (dt 10 -> 5 s)",
            observed_order(errs[0]["velocity_error"], errs[1]["velocity_error"]), 3.5, unit="1",
            comparison=">=", reason="RK4 is fourth order; 3.5 allows for the pre-asymptotic "
                                    "range at k|u|dt = 0.65",
        ))
        metrics.append(Metric(
            f"{name}: observed order of the position error (dt {steps[-2]:g} -> "
            f"{steps[-1]:g} s)",
            observed_order(errs[-2]["position_error"], errs[-1]["position_error"]), 1.8, unit="1",
            comparison=">=", reason="eq. 35 with V_0 as the first velocity is the "
                                    "trapezoidal rule: second order",
        ))

    # figure: trajectories and errors against dt
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for name, v0 in RUNS.items():
        t, x, v = trajectories[name]
        tt = np.linspace(0.0, duration, 400)
        vx = analytic.free_drift_velocity(tt, v0, CURRENT, k)
        line, = axes[0].plot(tt, np.linalg.norm(vx, axis=1), label=f"{name} (exact)")
        axes[0].plot(t, np.linalg.norm(v, axis=1), "o", ms=3, color=line.get_color())
        xe = analytic.free_drift_position(tt, v0, CURRENT, k)
        axes[1].plot(xe[:, 0], xe[:, 1], color=line.get_color())
        axes[1].plot(x[:, 0], x[:, 1], "o", ms=3, color=line.get_color())
        errs = data[name]["errors"]
        axes[2].loglog(steps, [e["position_error"] for e in errs], "o-", color=line.get_color(),
                       label=f"{name}: position")
        axes[2].loglog(steps, [e["velocity_error"] for e in errs], "s--",
                       color=line.get_color(), label=f"{name}: velocity")
    axes[0].set(xlabel="time (s)", ylabel="speed |V| (m/s)",
                title="free drift: exact (lines), simulator at dt = 10 s (dots)")
    axes[0].legend(fontsize=7)
    axes[1].set(xlabel="x - x0 (m)", ylabel="y - y0 (m)", title="trajectories")
    axes[2].set(xlabel="time step dt (s)", ylabel="error (m, m/s)", title="convergence")
    axes[2].legend(fontsize=6)
    fig.tight_layout()
    fig_path = out_dir / "free_drift.png"
    fig.savefig(fig_path, dpi=120)
    plt.close(fig)

    notes = [
        f"k = rho C_w / (rho_i t) = {k:.4g} 1/m (C_w = {C_W}, t = {THICKNESS} m); current "
        f"{CURRENT.tolist()} m/s; duration {duration:g} s; fixed time steps {steps} s; "
        "simulator: Simulation(integrator='leapfrog-rk4', law='viscous-plastic'), one "
        f"{PARCEL_SIZE:g} m parcel in a {CHANNEL_LENGTH:g} m x {CHANNEL_WIDTH:g} m channel.",
    ]
    for name in RUNS:
        own = data[name]["own_time_step"]
        dts = own["dt_s"]
        notes.append(
            f"{name}, with the integrator's own time step (eq. 36; first steps "
            f"{', '.join(f'{d:.1f}' for d in dts[:3])} s, {own['steps']} steps): final "
            f"position error {own['position_error']:.3g} m = "
            f"{own['position_error'] / own['distance']:.2%} of the distance, largest velocity "
            f"error {own['velocity_error']:.2g} m/s. Eq. 36 bounds stability, not the accuracy "
            "of the drag integration (k|V_w - V| dt > 1 on the first steps). Recorded, not "
            "held to a tolerance: the paper states none."
        )
    return CaseResult(metrics=metrics, figures=[fig_path], notes=notes, data=data)


CASE = Case(
    name="free_drift",
    description="One parcel in a uniform current (eqs. 19, 31-32) run by the simulator "
                "(leapfrog-rk4: eq. 35 + RK4) against the closed-form free-drift solution; "
                "errors and observed orders for V_0 < V_w, V_0 > V_w and a 2-D start.",
    function=run,
)
