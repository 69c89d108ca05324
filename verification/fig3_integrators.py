"""Explicit (paper) against implicit velocity step on the Fig. 3 jam: the jam at rest, speed-up.

Issue 3, section 4: the faster stress integration (the implicit velocity step,
pitfall 5) must give the same answer as the paper's explicit leapfrog + RK4,
and its speed-up is measured on the Fig. 3 case. "The answer" of the Fig. 3
case is the jam at rest against eq. 47, so that is what is compared: both
integrators run :func:`fig3_static_jam.simulate_jam` (same channel, parcels,
law, kernel, boundary, rest criterion) from the same initial lattice to rest,
and the two rest states are measured against each other and against eq. 47.

The explicit scheme's step is its viscous limit
``0.1 l^2 M / ((zeta + eta) N t) ~ 0.16 l^2 rho_i Delta_min / P`` (pitfall 5).
At the Fig. 3 case's Delta_min = 1e-7 1/s that is 2e-5 s on the quick
geometry (5.9e-6 s the smallest met; measured), ~1.1e8 steps to rest: not
runnable. On the quick geometry the implicit run gives the case's answer
up to :data:`COMPARISON_DELTA_MIN` = 1e-5 1/s (measured: L2 2.09 % against
2.10 % at 1e-7, length -0.07 % against -0.09 %; that is a metric of this
case, same tolerances as below; at 2e-5 and 3e-5 the QUICK jam still creeps
at 3.5-5 mm/s at t_max = 4000 s, at the law's default 1e-4 at 2.2 cm/s with
L2 9.3 % and the length 7 % short), but there the explicit run still needs
~2e6 steps (counted): one was stopped at 573k steps, t = 1389 s, 2918 s
CPU (5.1 ms per step), not at rest.

The explicit step's cost is Python overhead, not arithmetic: 3.2-5.3 ms of
CPU per step (load-dependent) for 48, 96 or 192 parcels alike. Profiled
(192 parcels, 1000 steps, 4.7 s): ~1850 function calls per step; the image
boundary's ghosts (wall frames and projections recomputed every step) 32 %,
the boom-load record 13 %, pairs and pair geometry 12 %, the stress, forces
and time step the rest. Caching the wall frames of a fixed channel and
recording the boom load less often would save at most 1.8x (if both cost
nothing); that cannot bring the 1e8 steps at 1e-7 within reach and was not
done. What makes an explicit run
to rest affordable is fewer steps, i.e. a shorter run with a larger step:
:data:`EXPLICIT_REST`, the QUICK set-up with half the width (100 m) and half
the ice field (300 m up to the boom), 48 parcels of 25 m. Implicit runs
there, with the counter (explicit steps counted to rest): 2.4e7 at 1e-7,
7.9e5 at 1e-5, 6.5e5 at 1.5e-5, 4.4e5 at 2e-5, 1.15e6 at 3e-5 (that jam
comes to rest only at 3101 s against ~1450 s). (On QUICK's 600 m field at
100 m width, 96 parcels: 2.1e6 at 1e-5, 6.5e5 at 3e-5, not at rest at 4000 s
at 5e-5 and 1e-4, 10 and 20 mm/s, profile 1.1 and 3.9 % off the 1e-7 one.)
The comparison to rest is made on EXPLICIT_REST at
:data:`EXPLICIT_REST_DELTA_MIN` = 2e-5 1/s, where the implicit rest state is
the 1e-7 one (profile L2 0.11 %, L-inf 0.15 %, length 0.10 %, toe 0.02 %;
a metric in both modes). The explicit run is the full mode's (:func:`run_to_rest`
checkpoints and resumes it): the counter predicted 4.4e5 steps, but the
explicit step stayed at 1.25 ms late in the run and its trajectory came to rest
later: at t = 2301 s, after 1.32e6 steps and 88 min of CPU, the last 500 s spent by
two boom-row parcels creeping along the boom into the bank corner just above the
stop speed. At rest it is within 0.13 % (profile L2) of the implicit rest state;
its numbers are in :data:`MEASURED`. EXPLICIT_REST's jam
is shorter (125 m, 5 parcel rows) and its L2 against eq. 47 is 3.1 % (QUICK
2.1 %): it is the comparison's configuration, not a better answer of the case.

The speed-up at the case's own 1e-7 is estimated: the implicit run carries a
counter (:class:`ExplicitStepCounter`) that evaluates the explicit scheme's
time step on every state of its trajectory, which gives the number of
explicit steps the run would need; times the explicit CPU time per step
(measured on the same configuration; it does not depend on Delta_min). The
counter is checked against explicit runs over their first 2000 steps (both
modes; a metric, within 5 %). Over the whole run to rest (full mode; reported
in the notes, not a metric) it fell 3.0x short on EXPLICIT_REST: the explicit
trajectory differs from the implicit one late in the run and came to rest
862 s later, so that the counted estimate is low rather than high.

Both modes also continue the case's rest state (1e-7) with the explicit
scheme for 200 s: a rest state of the implicit step must stay at rest under
the explicit one. (At rest 190 of the 192 parcels are stopped, i.e. held by
the stoppage in both schemes, and all are critical, with zero viscosity, so
the explicit step there is eq. 36's, seconds; what this checks is that the
free parcels and the held ones' forces leave the state at rest.)

Measures of the rest states (explicit = reference):

- width-averaged thickness profile of each run: parcels sorted by x and
  grouped into rows of ``round(W / size)`` (the case's row rule for the head),
  row-mean x and thickness; the two profiles are interpolated on one grid over
  the common jam body (one parcel size off the later head and off the boom)
  and compared: relative L2 ``sqrt(sum (t_i - t_e)^2 / sum t_e^2)`` and L-inf
  ``max |t_i - t_e| / max t_e``;
- jam length and toe thickness differences, relative to eq. 47's;
- each run's own errors against eq. 47 (L2, L-inf, length, toe), its rest
  time, steps, wall and CPU time.

Tolerances, chosen before the runs and why: the profile L2 difference and the
length and toe differences at most 1 %: a fifth of the 5 % target, and below
the case's own discretisation error (quick geometry: L2 2.1 % against eq. 47,
changing by 1.5 points, and the length by 2.3 %, with 4x the parcels,
fig3_static_jam.MEASURED): a difference of that size could not be told from
the method's error. L-inf difference at most 3 %: the case's own local error
against eq. 47 (L-inf 2.8 %, quick and paper). Both runs must be at rest by
the case's criterion and within its 5 % L2 target against eq. 47.

The transient (the former pass criterion of this case) is kept as a measured
note: over a short window of the drifting ice the two schemes differ by the
implicit step's first-order time error, which shrinks in proportion to the
step (:func:`transient_comparison`; its observed order is a metric). That is
the step's accuracy in the transient, not a different answer.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from riverice import analytic
from riverice.boundaries.images import ImageBoundary
from riverice.forces import ExternalForces
from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.integrators import INTEGRATORS, LeapfrogImplicit, LeapfrogRK4
from riverice.integrators.base import StepProblem
from riverice.kernels.gaussian import Gaussian
from riverice.laws import ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels
from riverice.verify.case import Case, CaseResult, Metric

_ROOT = str(Path(__file__).resolve().parents[1])
if _ROOT not in sys.path:  # the runner loads this file by path; the Fig. 3 case sits beside it
    sys.path.insert(0, _ROOT)

from verification.fig3_static_jam import (  # noqa: E402
    QUICK,
    simulate_jam,
    simulate_jam_resumable,
)


class ExplicitStepCounter(LeapfrogImplicit):
    """The implicit integrator, counting the steps the explicit scheme would take.

    On every step it also evaluates :meth:`LeapfrogRK4.time_step` (eq. 36 and
    the explicit viscous limit) on the same state, and adds ``dt / dt_explicit``
    to :attr:`explicit_steps`: the number of explicit steps that would cover
    the implicit run's trajectory. The run itself is the implicit one
    (identical numbers).

    Parameters
    ----------
    courant : float
        beta of eq. 36, for both schemes.
    **kwargs
        Passed on to :class:`~riverice.integrators.implicit.LeapfrogImplicit`.

    Attributes
    ----------
    explicit_steps : float
        Sum over the steps of ``dt / dt_explicit``.
    smallest_explicit_step : float
        Smallest explicit step met, s.
    steps : list of tuple
        ``(dt, dt_explicit)`` of every step, s.
    """

    def __init__(self, courant: float = 1.0, **kwargs) -> None:
        super().__init__(courant, **kwargs)
        self._explicit = LeapfrogRK4(courant=courant, max_time_step=self.max_time_step,
                                     max_growth=self.max_growth)
        self.explicit_steps = 0.0
        self.smallest_explicit_step = float("inf")
        self.steps: list[tuple[float, float]] = []

    def time_step(self, problem: StepProblem) -> float:
        """The implicit step (eq. 36 without the viscous part), s; counts the explicit one."""
        dt = super().time_step(problem)
        dt_explicit = self._explicit.time_step(problem)
        self.explicit_steps += dt / dt_explicit
        self.smallest_explicit_step = min(self.smallest_explicit_step, dt_explicit)
        self.steps.append((dt, dt_explicit))
        return dt

    def explicit_steps_until(self, duration: float) -> float:
        """Explicit steps counted over the first ``duration`` s of the run."""
        a = np.asarray(self.steps, dtype=np.float64).reshape(-1, 2)
        t_end = np.cumsum(a[:, 0])
        t_begin = t_end - a[:, 0]
        covered = np.clip(np.minimum(t_end, duration) - t_begin, 0.0, None)
        return float(np.sum(covered / a[:, 1]))


def row_profile(x: np.ndarray, thickness: np.ndarray, n_across: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """Width-averaged thickness profile: rows of ``n_across`` parcels in x order.

    Parameters
    ----------
    x : ndarray, (n,)
        Along-channel positions, m.
    thickness : ndarray, (n,)
        Parcel thickness, m.
    n_across : int
        Parcels per row (``round(W / size)``); a remainder joins the last row.

    Returns
    -------
    (x_row, t_row) : tuple of ndarray
        Row-mean position (m, increasing) and row-mean thickness (m).
    """
    if n_across < 1:
        raise ValueError(f"n_across = {n_across!r}; must be >= 1")
    order = np.argsort(x)
    n_rows = max(1, x.size // n_across)
    bounds = [k * n_across for k in range(n_rows)] + [x.size]
    rows = [order[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    return (np.array([x[r].mean() for r in rows]), np.array([thickness[r].mean() for r in rows]))


def rest_state_difference(ref: dict, other: dict, *, width: float, parcel_size: float) -> dict:
    """Difference of two jams at rest (:func:`simulate_jam` results); ``ref`` is the reference.

    Returns the relative L2 and L-inf differences of the width-averaged
    thickness profiles (:func:`row_profile`) over the common jam body, and
    the jam length and toe differences relative to eq. 47's (dimensionless).
    """
    n_across = max(1, int(round(width / parcel_size)))
    xa, ta = row_profile(ref["x"], ref["thickness"], n_across)
    xb, tb = row_profile(other["x"], other["thickness"], n_across)
    start = max(ref["x_head"], other["x_head"]) + parcel_size
    end = ref["x_boom"] - parcel_size
    grid = np.linspace(start, end, max(2, int(np.ceil((end - start) / (0.1 * parcel_size))) + 1))
    pa, pb = np.interp(grid, xa, ta), np.interp(grid, xb, tb)
    return dict(
        profile_l2=float(np.sqrt(np.sum((pb - pa) ** 2) / np.sum(pa ** 2))),
        profile_linf=float(np.max(np.abs(pb - pa)) / np.max(pa)),
        length_difference=float((other["length_sim"] - ref["length_sim"]) / ref["length_theory"]),
        toe_difference=float((other["toe_sim"] - ref["toe_sim"]) / ref["toe_theory"]),
        l2_difference=float(other["l2"] - ref["l2"]),
        profile_x=grid, profile_ref=pa, profile_other=pb,
    )


def implicit_run(config: dict, delta_min: float, keep_simulation: bool = False) -> dict:
    """:func:`simulate_jam` with the implicit step and an :class:`ExplicitStepCounter`.

    Adds to the result: ``counter`` (the integrator) and, with
    ``keep_simulation``, ``simulation`` (the final :class:`Simulation`).
    """
    counter = ExplicitStepCounter(courant=config.get("courant", 0.3))
    box: dict = {}
    observers = (lambda sim: box.__setitem__("sim", sim),) if keep_simulation else ()
    r = simulate_jam(**dict(config, delta_min=delta_min, integrator=counter),
                     observers=observers)
    r["counter"] = counter
    if keep_simulation:
        r["simulation"] = box["sim"]
    return r


def explicit_run(config: dict, delta_min: float, **kwargs) -> dict:
    """:func:`simulate_jam` with the paper's explicit scheme (``leapfrog-rk4``), same set-up.

    ``kwargs`` go to :func:`simulate_jam` (e.g. ``t_max``, ``max_steps``).
    """
    explicit = LeapfrogRK4(courant=config.get("courant", 0.3))
    return simulate_jam(**dict(config, delta_min=delta_min, integrator=explicit, **kwargs))


def run_to_rest(config: dict, delta_min: float, integrator: str = "explicit", *,
                checkpoint: str | Path | None = None, resume: str | Path | None = None,
                checkpoint_every: float = 300.0, progress_every: int = 0,
                max_steps: int | None = None, log=print) -> dict:
    """:func:`simulate_jam` to rest with either integrator, resumable from a checkpoint.

    Parameters
    ----------
    config : dict
        Arguments of :func:`simulate_jam` (e.g. :data:`EXPLICIT_REST`).
    delta_min : float
        Delta_min of the law, 1/s.
    integrator : {"explicit", "implicit"}
        ``leapfrog-rk4`` or the implicit step with an :class:`ExplicitStepCounter`.
    checkpoint : path, optional
        Where to pickle ``sim.state`` every ``checkpoint_every`` s of CPU time and
        at the end. The CPU and wall time spent so far go with it, in
        ``state.extra["cpu_time"]`` and ``["wall_time"]`` (s).
    resume : path, optional
        A pickled state written by an earlier call on the same set-up: the run
        continues from it (``sim.state = pickle.load(...)`` before ``sim.run``)
        and its CPU and wall times are added.
    progress_every : int
        Print (through ``log``) step, time, largest speed and CPU per step every
        so many steps (0: never).
    max_steps : int, optional
        Stop after so many steps of this call.

    Returns
    -------
    dict
        The :func:`simulate_jam` result; ``cpu_time`` and ``wall_time`` include
        the resumed run's, s; ``resumed_from_step`` is the step it started at.
    """
    import time

    if integrator not in ("explicit", "implicit"):
        raise ValueError(f"integrator = {integrator!r}; allowed: 'explicit', 'implicit'")
    courant = config.get("courant", 0.3)
    integ = (LeapfrogRK4(courant=courant) if integrator == "explicit"
             else ExplicitStepCounter(courant=courant))
    last: dict = {}

    def log_progress(sim: Simulation) -> None:
        now = time.process_time()
        if not last:  # the CPU time of a resumed run travels with its state
            last.update(cpu=now, step=sim.step_count - 1,
                        prior=sim.state.extra.get("cpu_time", 0.0) - now)
        if progress_every and sim.step_count % progress_every == 0:
            v = sim.parcels.velocity
            per = (now - last["cpu"]) / max(1, sim.step_count - last["step"])
            log(f"{integrator} step {sim.step_count}: t = {sim.time:.2f} s, dt = "
                f"{sim.state.dt_previous:.3g} s, max speed {1000 * np.hypot(*v.T).max():.3f} "
                f"mm/s, CPU {last['prior'] + now:.0f} s ({1000 * per:.2f} ms/step)")
            last.update(cpu=now, step=sim.step_count)

    r = simulate_jam_resumable(
        dict(config, delta_min=delta_min, integrator=integ, max_steps=max_steps),
        checkpoint, resume=resume, checkpoint_every=checkpoint_every, progress=False,
        observers=(log_progress,))
    if integrator == "implicit":
        r["counter"] = integ
    return r


def continue_explicitly(simulation: Simulation, window: float = 200.0,
                        max_steps: int = 5000) -> dict:
    """Run the explicit scheme for ``window`` s from a state at rest of the implicit one.

    A rest state of the implicit step (``a^n = 0`` with V = 0) is a rest state
    of the explicit one if it stays at rest under it. Runs on a copy of the
    state (the given simulation is restored). Returns the largest speed at
    the end (m/s), the largest displacement (m), the largest change of
    thickness (m), the simulated time covered (s) and the steps.
    """
    saved = simulation.state.copy()
    integrator = simulation.integrator
    x0 = simulation.parcels.position.copy()
    t0 = simulation.parcels.thickness.copy()
    start, steps0 = simulation.time, simulation.step_count
    try:
        simulation.integrator = LeapfrogRK4(courant=integrator.courant)
        simulation.run(start + window, max_steps=max_steps)
        p = simulation.parcels
        out = dict(max_speed=float(np.hypot(*p.velocity.T).max()),
                   max_displacement=float(np.hypot(*(p.position - x0).T).max()),
                   max_thickness_change=float(np.abs(p.thickness - t0).max()),
                   window=float(simulation.time - start),
                   steps=int(simulation.step_count - steps0))
    finally:
        simulation.integrator = integrator
        simulation.state = saved
    return out


def _cpu_per_step(config: dict, delta_min: float, steps: int) -> tuple[float, int, float]:
    """Explicit run of ``steps`` steps from the initial state: CPU per step (s), steps, time."""
    r = explicit_run(config, delta_min, max_steps=steps)
    return r["cpu_time"] / r["steps"], r["steps"], r["sim_time"]


def _scalars(r: dict) -> dict:
    return {k: (bool(v) if isinstance(v, np.bool_) else v) for k, v in r.items()
            if np.isscalar(v)}

def _sim(parcels, integrator, delta_min, kernel_truncation):
    channel = Channel.straight(5000.0, 500.0, booms_at=(4500.0,))
    return Simulation(parcels, channel, integrator=integrator,
                      kernel=Gaussian(truncation=kernel_truncation),
                      law=ViscousPlasticLaw(delta_min=delta_min, stoppage="isotropic",
                                            release="never"),
                      boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=0.0),
                      hydrodynamics=UniformCurrent((0.6, 0.0)),
                      forces=ExternalForces(water_drag_coefficient=0.02))


def transient_comparison(t_start: float = 1500.0, window: float = 30.0, delta_min: float = 1e-4,
                         implicit_dt: float = 60.0,
                         courants: tuple[float, ...] = (1.0, 0.5, 0.25, 0.125),
                         kernel_truncation: float = 3.0) -> dict:
    """Both integrators over ``window`` s of the transient from the state at ``t_start`` s; SI.

    The paper's set-up, its state at ``t_start`` from an implicit run (the ice
    still drifting, the jam forming). The implicit step is run at each Courant
    number of ``courants`` so that its difference from the explicit run can be
    seen to shrink with its time step (first order). Returns the largest
    velocity difference relative to the largest speed, the largest position
    difference (m), steps, and the observed orders (least-squares slopes of
    log difference against log mean dt).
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
        sim.run(start.time + window)
        out[name] = dict(velocity=sim.parcels.velocity.copy(), position=sim.parcels.position.copy(),
                         steps=sim.step_count - start.step_count)
    e = out["explicit"]
    vmax = np.hypot(*e["velocity"].T).max()
    res = dict(max_speed=float(vmax), t_start=t_start, window=window, explicit_steps=e["steps"])
    for c in courants:
        i = out[f"implicit C={c:g}"]
        res[f"C={c:g}"] = dict(
            rel_velocity_difference=float(np.abs(e["velocity"] - i["velocity"]).max() / vmax),
            max_position_difference=float(np.abs(e["position"] - i["position"]).max()),
            steps=i["steps"], mean_dt=window / i["steps"])
    if len(courants) > 1:
        dts = np.log([res[f"C={c:g}"]["mean_dt"] for c in courants])
        for key, name in (("max_position_difference", "observed_order_position"),
                          ("rel_velocity_difference", "observed_order_velocity")):
            diff = np.log([res[f"C={c:g}"][key] for c in courants])
            res[name] = float(np.polyfit(dts, diff, 1)[0])
    return res


CASE_DELTA_MIN = 1e-7
"""Delta_min of the Fig. 3 case (verification/fig3_static_jam.py), 1/s."""

COMPARISON_DELTA_MIN = 1e-5
"""Delta_min of the explicit/implicit comparison to rest, 1/s (module docstring)."""

EXPLICIT_REST = dict(QUICK, width=100.0, fill_from=600.0)
"""Configuration of the explicit run to rest: QUICK with half the width and half the ice field.

48 parcels of 25 m (4 across a 100 m channel, 12 rows over 300 m up to the
boom), the same boom, current, C_w, t_io, N, law, kernel, Courant number and
rest criterion as :data:`fig3_static_jam.QUICK`. Chosen (module docstring)
because there an explicit run to rest was expected (counted steps) to take
~30 min of CPU; measured: more than 38 min (:data:`MEASURED`).
"""

EXPLICIT_REST_DELTA_MIN = 2e-5
"""Delta_min of the explicit/implicit comparison to rest on :data:`EXPLICIT_REST`, 1/s."""

MEASURED = (
    "explicit run to rest on EXPLICIT_REST at Delta_min 2e-5 1/s (run_to_rest, resumed four "
    "times over three sessions): AT REST (largest speed 0.39 mm/s, the criterion 0.5 mm/s) at"
    " t = 2301 s after 1 317 606 steps and 5257 s of CPU (88 min; 2.5-5.9 ms/step under "
    "varying load, 3.99 ms on average). The speed fell to 3.44 mm/s at 1357 s and 1.13 mm/s "
    "at 1780 s, then only by 0.03 mm/s per 100 s: from about 1800 s on 46 of the 48 parcels "
    "were stopped and two boom-row parcels, 2-4.5 m from the frictionless boom, slid along it"
    " towards the bank at y = 0 at 0.8-1.1 mm/s, one of them into the corner (y = 6.9 -> 6.6 "
    "m); the explicit run had broken the jam's left-right symmetry there (the implicit rest "
    "state has these rows mirror-symmetric; the explicit run's other two boom parcels stopped"
    " at the mirror images of the implicit ones), and the slow viscous creep at the capped "
    "viscosity P/(2 Delta_min) kept them just above the stop speed until both fell below it. "
    "The implicit run (same set-up and Delta_min): at rest at 1439 s, 411 steps, 2.3 s CPU. "
    "Explicit against implicit at rest: profile L2 0.13 %, L-inf 0.17 %, length -0.18 %, toe "
    "+0.33 % (tolerances 1 / 3 / 1 / 1 %, set before any run); against eq. 47: explicit L2 "
    "3.21 %, length -1.28 %, toe -3.37 %; implicit 3.26 %, -1.10 %, -3.71 %. Measured "
    "speed-up to rest: 2284x in CPU time. The explicit-step counter on the implicit "
    "trajectory predicted 4.43e5 steps; the explicit run took 1.32e6 (3.0x as many), because "
    "its own trajectory came to rest 862 s later and its step stayed at 1.25 ms from t ~ 900 "
    "s on: the speed-ups estimated from the counter at Delta_min 1e-7 (2.4e7 steps counted x "
    "3.99 ms = 9.6e4 s CPU against 2.0 s implicit, ~4.7e4 on EXPLICIT_REST; ~2.9e4 on QUICK) "
    "are, on this evidence, low rather than high. The full mode of the case, rerun with this "
    "rest state as its checkpoint (riverice verify fig3_integrators; the explicit run resumes"
    " from it and is at rest at once): 23 of 23 metrics pass, report in "
    "docs/measured/fig3_integrators_full/."
)
"""Measured results of the full comparison (the explicit run to rest), for the record."""


def _profile(r: dict, n_across: int) -> tuple[np.ndarray, np.ndarray]:
    x, t = row_profile(r["x"], r["thickness"], n_across)
    return r["x_boom"] - x, t


def _plot(out_dir: Path, panels: list[tuple[str, dict, dict]]) -> Path:
    """One panel per configuration: ``(title, config, runs)``; profiles and eq. 47."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.5), squeeze=False)
    for ax, (title, config, runs) in zip(axes[0], panels, strict=True):
        n_across = max(1, int(round(config["width"] / config["parcel_size"])))
        for (name, r), marker in zip(runs.items(), "os^v", strict=False):
            d, t = _profile(r, n_across)
            ax.plot(d, t, marker + "-", ms=4, mfc="none",
                    label=f"{name}: L = {r['length_sim']:.1f} m, L2 = {100 * r['l2']:.2f} %")
        ref = next(iter(runs.values()))
        kw = dict(t_io=config["t_io"], v_water=config["current"], c_w=config["c_w"],
                  friction_angle_deg=config["friction_angle_deg"])
        d = np.linspace(0.0, ref["length_theory"], 200)
        ax.plot(d, analytic.jam_thickness_eq47(ref["length_theory"] - d, **kw), "k-", lw=1.5,
                label=f"eq. 47 (L = {ref['length_theory']:.1f} m)")
        ax.set(xlabel="distance upstream of the boom (m)",
               ylabel="width-averaged thickness, rows (m)", title=title)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = out_dir / "fig3_integrators.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _difference_metrics(label: str, d: dict) -> list[Metric]:
    why = ("a fifth of the 5 % target and below the case's own discretisation error (quick "
           "geometry, 4x the parcels: L2 changes by 1.5 points, the length by 2.3 %)")
    return [
        Metric(f"{label}: relative L2 difference of the width-averaged thickness profiles",
               d["profile_l2"], 0.01, why),
        Metric(f"{label}: relative L-inf difference of the profiles", d["profile_linf"], 0.03,
               "the case's own local error against eq. 47 (L-inf 2.8 %)"),
        Metric(f"{label}: jam length difference / L_47", abs(d["length_difference"]), 0.01, why),
        Metric(f"{label}: toe thickness difference / toe_47", abs(d["toe_difference"]), 0.01,
               why),
    ]


def _run_note(name: str, r: dict) -> str:
    return (f"{name}: at rest {r['at_rest']} (max speed {1000 * r['max_speed']:.2f} mm/s at "
            f"t = {r['sim_time']:.0f} s), {r['steps']} steps, {r['cpu_time']:.1f} s CPU, "
            f"{r['wall_time']:.1f} s wall; L = {r['length_sim']:.2f} m "
            f"({100 * r['length_error']:+.2f} % vs eq. 47), L2 {100 * r['l2']:.2f} %, Linf "
            f"{100 * r['linf']:.2f} %, toe "
            f"{r['toe_sim']:.4f} m ({100 * r['toe_error']:+.2f} %), force residual rms "
            f"{r['residual_rms']:.3f}")


CHECKPOINT_NAME = "fig3_integrators_explicit_state.pkl"
"""File in the output folder where the full mode's explicit run pickles its state."""


def run(out_dir: Path, quick: bool = False) -> CaseResult:
    """Verification-runner entry (module docstring).

    Both modes: on the Fig. 3 case's QUICK configuration, the case at its
    Delta_min = 1e-7 1/s (implicit, with the explicit-step counter), its rest
    state continued with the explicit scheme, the implicit run at 1e-5 1/s
    against it, the counter checked against a short explicit run, and the
    transient note; on :data:`EXPLICIT_REST`, the implicit runs at 1e-7 and at
    :data:`EXPLICIT_REST_DELTA_MIN` against each other, and the explicit CPU
    per step. Not ``quick``: also the explicit run to rest on
    :data:`EXPLICIT_REST` (more than 40 min of CPU) and the rest-state comparison. It
    pickles its state to ``out_dir /`` :data:`CHECKPOINT_NAME` every 5 min of
    CPU and at the end, and continues from that file if it is there (delete it
    to start afresh); the numbers of the last such run are in :data:`MEASURED`.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    config = QUICK
    width, size = config["width"], config["parcel_size"]
    case = implicit_run(config, CASE_DELTA_MIN, keep_simulation=True)
    cont = continue_explicitly(case["simulation"])
    comp = implicit_run(config, COMPARISON_DELTA_MIN)
    dmin = rest_state_difference(case, comp, width=width, parcel_size=size)
    cpu_step, check_steps, check_time = _cpu_per_step(config, COMPARISON_DELTA_MIN, 2000)
    counted = comp["counter"].explicit_steps_until(check_time)
    est_cpu = case["counter"].explicit_steps * cpu_step
    transient = (transient_comparison(t_start=900.0, window=60.0) if quick
                 else transient_comparison())
    small = EXPLICIT_REST
    dm = EXPLICIT_REST_DELTA_MIN
    s_case = run_to_rest(small, CASE_DELTA_MIN, "implicit")
    s_imp = run_to_rest(small, dm, "implicit")
    s_dmin = rest_state_difference(s_case, s_imp, width=small["width"],
                                   parcel_size=small["parcel_size"])
    if quick:
        s_cpu_step, s_check, _ = _cpu_per_step(small, dm, 1000)
    else:
        checkpoint = out_dir / CHECKPOINT_NAME
        s_exp = run_to_rest(small, dm, "explicit", checkpoint=checkpoint,
                            resume=checkpoint if checkpoint.exists() else None,
                            checkpoint_every=300.0)
        s_cpu_step, s_check = s_exp["cpu_time"] / s_exp["steps"], s_exp["steps"]
    s_est_cpu = s_case["counter"].explicit_steps * s_cpu_step
    metrics = _difference_metrics(f"QUICK: Delta_min {COMPARISON_DELTA_MIN:g} against the "
                                  f"case's {CASE_DELTA_MIN:g} (implicit)", dmin)
    metrics += _difference_metrics(f"EXPLICIT_REST: Delta_min {dm:g} against "
                                   f"{CASE_DELTA_MIN:g} (implicit)", s_dmin)
    metrics += [
        Metric("case's rest state continued 200 s with the explicit scheme: largest speed",
               cont["max_speed"] if cont["window"] >= 200.0 - 1e-6 else np.inf, 5e-4,
               "a rest state of the implicit step must be one of the explicit scheme: the "
               "case's rest criterion (0.5 mm/s)", unit="m/s"),
        Metric("case's rest state continued 200 s explicitly: largest displacement",
               cont["max_displacement"], 0.1,
               "the rest speed 0.5 mm/s over the 200 s window", unit="m"),
        Metric(f"explicit-step counter against an explicit run ({check_steps} steps from the "
               "initial state): |counted / taken - 1|", abs(counted / check_steps - 1.0), 0.05,
               "the counter evaluates the explicit scheme's own time step on a trajectory "
               "that, over the first seconds, is the explicit one's to well within this"),
        Metric(f"QUICK: estimated speed-up to rest at the case's Delta_min {CASE_DELTA_MIN:g} "
               "(explicit CPU: counted steps x measured CPU per step; implicit: measured)",
               est_cpu / case["cpu_time"], 10.0, "the point of the implicit step (pitfall 5)",
               comparison=">="),
        Metric(f"EXPLICIT_REST: estimated speed-up to rest at Delta_min {CASE_DELTA_MIN:g} "
               "(same estimate)", s_est_cpu / s_case["cpu_time"], 10.0,
               "the point of the implicit step (pitfall 5)", comparison=">="),
        Metric("transient: observed order of the position difference in the implicit dt "
               "(Courant 1 to 1/8)", transient["observed_order_position"], 0.8,
               "the implicit step is first order: over a window of the transient the two "
               "schemes differ by its O(dt) error, which must shrink like dt", comparison=">="),
    ]
    quick_runs = {f"implicit, Delta_min {CASE_DELTA_MIN:g} (the case)": case,
                  f"implicit, Delta_min {COMPARISON_DELTA_MIN:g}": comp}
    small_runs = {f"implicit, Delta_min {dm:g}": s_imp,
                  f"implicit, Delta_min {CASE_DELTA_MIN:g}": s_case}
    data = dict(delta_min_difference={k: v for k, v in dmin.items() if np.isscalar(v)},
                explicit_rest_delta_min_difference={k: v for k, v in s_dmin.items()
                                                    if np.isscalar(v)},
                continuation=cont, counter_check=dict(explicit_steps=check_steps,
                                                      window=check_time, counted=counted),
                explicit_cpu_per_step=cpu_step, case_counted_explicit_steps=(
                    case["counter"].explicit_steps),
                case_estimated_explicit_cpu=est_cpu, transient=transient,
                explicit_rest=dict(explicit_cpu_per_step=s_cpu_step,
                                   counted_explicit_steps_case_delta_min=(
                                       s_case["counter"].explicit_steps),
                                   counted_explicit_steps=s_imp["counter"].explicit_steps,
                                   estimated_explicit_cpu_case_delta_min=s_est_cpu))
    notes = [
        f"configuration: QUICK {config}; EXPLICIT_REST {small}",
        f"explicit CPU per step (QUICK, first {check_steps} steps): {1000 * cpu_step:.2f} ms; "
        f"EXPLICIT_REST ({s_check} steps): {1000 * s_cpu_step:.2f} ms",
        f"the case (Delta_min {CASE_DELTA_MIN:g}), implicit: {case['steps']} steps, "
        f"{case['cpu_time']:.1f} s CPU, {case['wall_time']:.1f} s wall; explicit steps counted "
        f"on its trajectory: {case['counter'].explicit_steps:.3g} (smallest explicit step "
        f"{case['counter'].smallest_explicit_step:.2g} s), i.e. ~{est_cpu:.3g} s CPU "
        "explicitly",
        f"EXPLICIT_REST at Delta_min {CASE_DELTA_MIN:g}, implicit: explicit steps counted "
        f"{s_case['counter'].explicit_steps:.3g}, i.e. ~{s_est_cpu:.3g} s CPU explicitly; at "
        f"{dm:g}: {s_imp['counter'].explicit_steps:.3g} counted",
        f"its rest state continued explicitly: {cont}",
        f"transient (former pass criterion; first-order difference): {transient}",
    ]
    if not quick:
        diff = rest_state_difference(s_exp, s_imp, width=small["width"],
                                     parcel_size=small["parcel_size"])
        label = f"EXPLICIT_REST: explicit vs implicit at rest (Delta_min {dm:g})"
        metrics += [
            Metric("EXPLICIT_REST explicit run: largest speed at the end (rest criterion)",
                   s_exp["max_speed"], 5e-4, "the case's rest criterion, before t_max",
                   unit="m/s"),
            Metric("EXPLICIT_REST implicit run: largest speed at the end (rest criterion)",
                   s_imp["max_speed"], 5e-4, "the case's rest criterion, before t_max",
                   unit="m/s"),
            *_difference_metrics(label, diff),
            Metric("EXPLICIT_REST explicit run: relative L2 error against eq. 47", s_exp["l2"],
                   0.05, "the case's target"),
            Metric("EXPLICIT_REST implicit run: relative L2 error against eq. 47", s_imp["l2"],
                   0.05, "the case's target"),
            Metric(f"EXPLICIT_REST: speed-up to rest at Delta_min {dm:g} (explicit CPU / "
                   "implicit CPU)", s_exp["cpu_time"] / s_imp["cpu_time"], 10.0,
                   "the point of the implicit step (pitfall 5)", comparison=">="),
        ]
        small_runs = {f"explicit, Delta_min {dm:g}": s_exp, **small_runs}
        data.update(rest_difference={k: v for k, v in diff.items() if np.isscalar(v)})
        notes.append(f"EXPLICIT_REST explicit run to rest: {s_exp['steps']} steps taken "
                     f"(resumed from step {s_exp['resumed_from_step']}); counted on the "
                     f"implicit trajectory: {s_imp['counter'].explicit_steps:.4g}")
    else:
        notes.append(f"not rerun in quick mode, the explicit run to rest (MEASURED): {MEASURED}")
    for name, r in quick_runs.items():
        notes.append(_run_note(f"QUICK {name}", r))
    for name, r in small_runs.items():
        notes.append(_run_note(f"EXPLICIT_REST {name}", r))
    data["runs"] = {f"QUICK {name}": _scalars(r) for name, r in quick_runs.items()}
    data["runs"].update({f"EXPLICIT_REST {name}": _scalars(r) for name, r in small_runs.items()})
    fig = _plot(out_dir, [("Fig. 3 case, QUICK (implicit)", config, quick_runs),
                          ("EXPLICIT_REST: explicit and implicit to rest", small, small_runs)])
    return CaseResult(metrics=metrics, figures=[fig], notes=notes, data=data)


CASE = Case(
    name="fig3_integrators",
    description="Fig. 3 jam: the explicit leapfrog-RK4 and the implicit velocity step run to "
                "rest from the same initial state (EXPLICIT_REST, 48 parcels); the rest "
                "states against each other and eq. 47, the speed-up to rest, and the "
                "Delta_min of the comparison against the case's.",
    function=run,
)

if __name__ == "__main__":  # pragma: no cover
    import json

    res = CASE.run(Path(sys.argv[1] if len(sys.argv) > 1 else "fig3_integrators_out"),
                   quick="--quick" in sys.argv)
    for note in res.notes:
        print(note)
    for m in res.metrics:
        print(f"{m.name}: {m.value:.4g} (tol {m.tolerance:g}) {'PASS' if m.passed else 'FAIL'}")
    print(json.dumps(res.data, indent=1, default=str))
