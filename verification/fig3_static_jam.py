"""Fig. 3 of the paper: a static jam at a boom without bank friction, against eq. 47.

Set-up (section 4): channel 5000 m x 500 m, uniform current 0.6 m/s, no wind,
no slope, a boom 500 m from the downstream end holding all ice; 900 parcels of
50 m x 50 m, t_io = 0.2 m, N = 0.6, fill the channel from the upstream end to
the boom; C_w = 0.02; no bank friction (free-slip images). Every physical
parameter is an argument of :func:`simulate_jam`.

Method choices (documented in the simulator): viscous-plastic law with
Delta_min = 1e-7 1/s and the stoppage freezing the isotropic plastic state
-P I, never released (pitfall 1: the rest stress eq. 47 needs), zig-zag
damping tau = 20 s (pitfall 2), smoothing-length floor l_0 (pitfall 3),
images kept at least l/2 behind the wall (the boundary treatment's remedy
for pitfall 4; the simulator's wall stand-off is the alternative, off here:
with exact mirrors plus the stand-off the toe kept rattling at 2-10 cm/s in
the quick configuration), the implicit velocity step (pitfall 5), and the
paper's Gaussian (eq. 17) truncated by a 6l x 6l square window (truncation
T = 3) instead of the paper's 4l x 4l (T = 2): the window-edge force jump
below (pitfall 7).

Pitfall 7, the window edge (found here; not in the reading notes). The
Gaussian's gradient is cut to zero outside the square window
``|dx|, |dy| <= T l``. At the edge of the paper's window (T = 2) a pair's
force is still ``2 T e^(-T^2) / (sqrt(2) e^(-1/2))`` ~ 9 % of its largest
value (the gradient of exp(-r^2/l^2) at r = 2l against r = l/sqrt 2), so the
internal force on a parcel *jumps* whenever a neighbour crosses the window
edge. In the jam the parcels keep their cross-channel lattice (spacing
``W / round(W / size)``, equal to l = l_0 at the smoothing-length floor) and
near the boom they gather in clumps a spacing l apart along the flow as
well, so many neighbours sit exactly on the edge ``|dy| = 2l`` of each other
(and of the bank images). Measured on one frozen parcel 10 m from the boom
and 37 m from the bank (QUICK configuration, t = 3000 s): moving it 0.4 m
across the channel changes its cross-channel internal acceleration in steps,
from +6.6e-3 to -7.5e-3 m/s^2, in jumps of 1.4e-3 to 7e-3 m/s^2 where the
images of a clump at 2l cross the edge; with T = 3 it is a smooth line from
+5e-4 to -1.1e-3 m/s^2. A relay force of jump ``Delta a`` under an explicit
force evaluation keeps a parcel oscillating at ``~ Delta a dt`` (1.4e-2 m/s^2
x 3.6 s ~ 5 cm/s, the speeds measured), never slow enough (0.5 mm/s) to be
stopped, and each stop at the end of a swing ratchets the jam denser. With
T = 3 the edge force is ``3 e^(-9) / (2 e^(-4))`` ~ 1 % of T = 2's (~ 1e-3
of the largest pair force), and the jam comes to rest. The wider window keeps
eq. 17 and eq. 45's normalisation (the lattice sum is 1.0000 instead of
0.999928) and costs about twice the pairs. ``kernel_truncation=2`` gives the
paper's window (the report runs it beside, on the quick geometry).

Rest criterion (pitfall 6): the run stops when the largest parcel speed is
below the stop speed (0.5 mm/s) or at ``t_max`` (default 6 h), whichever
comes first; the report says which. As stopped parcels are held at V = 0 by
the stoppage, "at rest" alone does not prove equilibrium: the case also
reports the force residual, ``|a_internal + a_drag + a_other|`` at the final
state divided by the drag acceleration on a parcel at rest (the load each
parcel carries), over the jam body (rms and largest).

Measures: jam head ``x_h`` = mean x of the upstream-most row minus half the
distance to the second row (rows = groups of ``round(W / size)`` parcels in
x order); jam length L = x_boom - x_h; thickness of every parcel against eq. 47
at ``x_j = x - x_h``; relative L2 and L-infinity errors over the jam body
``size <= x_j <= L - size`` (one parcel size off the head, where SPH sums
see an edge, and off the boom); toe thickness = mean of the downstream-most row
against eq. 47 at L_theory; mass change (must be round-off).

Convergence with the parcel size: the jam head. Eq. 47 starts the jam at
``t = t_io`` with N = N_max, so its head already carries the stress
``P N_max t_io`` (eq. 7) with no ice upstream to balance it. The simulated
head is stress-free: eq. 7's ``(N/N_max)^j`` lets the front parcels stay one
layer thick below the cap. Eq. 46 solved that way
(:func:`riverice.analytic.jam_free_head_eq47`) has a head zone of length
``x_c = (j + 1) t_io^2 / (j a)`` (13.5 m for V = 0.6 m/s, C_w = 0.02,
t_io = 0.2 m; 22.9 m for :data:`NON_PAPER`) with ``t = t_io``, N < N_max, and
beyond it eq. 47 shifted by x_c. That zone is physical, so it does not
shrink with the parcels, and it is not small on the QUICK geometry: the free
head is 5.1 % longer than eq. 47 there (217.3 m against 206.9 m), and 6.9 %
for NON_PAPER, but 1.5 % on the paper's 822 m jam. Measured on QUICK
(192 / 432 / 768 parcels of 25 / 16.7 / 12.5 m; 48 of 50 m came to rest only
at 5632 s): L2 against eq. 47 2.10 / 3.13 / 3.65 % (50 m: 4.6 %), length
-0.1 / +1.5 / +2.2 % (-9.8 %); against the free head L2 3.96 / 3.24 / 2.72 %
(12.2 %), length -4.9 / -3.4 / -2.7 % (-14.2 %). The length falls short of
the free head by 10.7 / 7.4 / 5.8 m, about 0.45 l (the head smeared over a
smoothing length): first order in l, and extrapolated to l = 0 it gives
216.1-216.3 m, within 0.6 % of the free head and 4.5 % above eq. 47. In mass
coordinates (the distance from the boom of the row that holds a given
volume, which needs no head position) the 12.5 m rows lie within 0.2-0.9 m
of the free head's over the body (the head row 3.4 m, the toe rows 1.3-3.3 m),
while their offset from eq. 47's grows from 0 mid-jam to +3.7 m near the
head and +5.8 m at the head row. At 25 m the smeared head (0.43 l = 10.7 m
short) cancels the free head's extra length over eq. 47 (10.5 m): the good
25 m numbers against eq. 47 are that cancellation, not accuracy, and they
fade as l drops below x_c. The same on :data:`NON_PAPER` (x_c = 22.9 m), 25 /
12.5 m parcels: L2 against eq. 47 4.67 / 6.10 % (over the 5 % target at
12.5 m; L-inf 5.6 / 9.6 %), length +2.3 / +4.5 %; against the free head L2
4.20 / 2.02 %, length -4.4 / -2.2 % (11.3 / 5.8 m short, again 0.45 l).
Eq. 47 is therefore not the l -> 0 limit of this simulation (nor of the
model it discretises) wherever x_c / L is not small. Parcels placed exactly
on the free-head solution and measured as here read, against eq. 47,
L2 5.05 / 5.48 / 5.63 / 5.67 % and length +3.2 / +4.2 / +4.6 / +4.9 % at
25 / 16.7 / 12.5 / 6.25 m (the body window ``size <= x_j`` moves with the
size; against the free head itself they read 1.4 / 0.8 / 0.7 / 0.4 %): a
converged QUICK run would miss the 5 % L2 target by about 0.7 %, NON_PAPER
by about 2.7 % (7.7 %, length +6.6 % at 12.5 m), the paper's geometry would
not (placed parcels: L2 1.0 / 1.4 %, length +0.3 / +1.0 % at 50 / 25 m).
On the paper's geometry itself, run to rest (:data:`MEASURED`): 900 / 3600
parcels of 50 / 25 m give L2 against eq. 47 1.90 / 0.41 %, length -2.5 / -0.08
%; against the free head L2 1.54 % at 25 m, length -3.9 / -1.5 %. The
shortfall against the free head, 33.0 / 12.7 m (0.66 / 0.51 l), is the
smeared head again, so that at 25 m it cancels the free head's extra 12.0 m
over eq. 47, as on QUICK at 25 m: the paper-size refinement is within every
target against both references, and does not tell them apart.
Not the cause: the stoppage's path. Releasing the 12.5 m stopped state (no
parcel held, -P I kept) and letting it relax for 743 s moves it to L2 3.83 %,
length +2.44 %, residual rms 0.3-1.1 %; at 25 m a relaxation from parcels
placed on eq. 47 (none held) ends at L2 2.12 %, length -0.06 % (the case's
run: 2.10 %, -0.09 %). The stoppage can hold a state that is not in balance,
though: started at rest on eq. 47's profile (12.5 m) the parcels freeze within
50 steps and stay there (L2 0.58 %, length -0.5 %), but with a force residual
of 10.8 % rms (42 % largest) against 3.5 % for the run from the open ice
field; hence the residual beside the errors. Nor is the balanced state
unique: rows solved for zero force from eq. 47's placement (25 m) settle in
clumps about l apart, L2 2.6 %, length +0.5 %. Also not the cause: the toe.
The toe row sits 8.0 / 6.1 / 4.8 m off the boom (the image depth l/2 and the
clumping there, first order in l), and the toe error -2.8 / -1.9 / -1.8 %
tends to the free head's -0.7 %.

The pitfalls of the reading notes (and pitfall 7 above), where each is shown,
remedied and tested:

1. Rest stress -P/2 vs -P: the capped law relaxes to -P/2 (the "plain VP law"
   run beside the stoppage, with the -P/2 theory line in the plot); remedy:
   ``ViscousPlasticLaw(stoppage="isotropic")`` freezes -P I; tested in
   tests/test_simulation.py (sigma_c/P_c = -1 in a simulated jam) and
   tests/test_fig3_static_jam.py. With the 6l x 6l window the plain law's
   run also meets the speed criterion (QUICK: at 1846 s, length +1.6 %): at
   0.5 mm/s its strain rates (~ v / L ~ 2e-6 1/s) are still far above
   Delta_min = 1e-7 1/s, so it is still plastic (stress near -P) and creeps;
   it relaxes towards the -P/2 jam only over times ~ 1 / Delta_min
   (pitfall 6). The speed criterion alone does not tell the two apart; the
   stoppage's frozen sigma/P = -1 does.
2. Zig-zag modes: invisible to eqs. 25-28 (tests/test_forces.py shows the
   gradient vanishing on a lattice); remedy :func:`riverice.forces.zigzag_damping`.
3. l below the cross-channel spacing: eq. 42 gives a 1-D chain density 13 %
   high at l = l_0/2; remedy: the floor of
   :func:`riverice.integrators.update_smoothing_length` (tested).
4. Parcels on their own image at the boom: remedy images >= l/2 deep (the
   boundary treatment) or the simulator's wall stand-off (tested: without it
   the parcel reaches its image).
5. Millisecond explicit step: the implicit velocity step
   (verification/fig3_integrators.py measures the speed-up and the difference).
6. Long creep: the stated rest criterion above.
7. Window-edge force jump: the 6l x 6l window (T = 3); shown by the T = 2 run
   in the report and tested in tests/test_fig3_static_jam.py (the jump of the
   pair force at the edge, and the quick jam coming to rest with T = 3).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from riverice import analytic
from riverice.boundaries.images import ImageBoundary
from riverice.forces import ExternalForces
from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.io.atomic import atomic_write_bytes
from riverice.kernels.gaussian import Gaussian
from riverice.laws import LinearViscousLaw, ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels
from riverice.verify.case import Case, CaseResult, Metric

PAPER = dict(length=5000.0, width=500.0, boom_from_end=500.0, current=0.6, c_w=0.02,
             t_io=0.2, concentration=0.6, max_concentration=0.6, friction_angle_deg=46.0,
             parcel_size=50.0)


def simulate_jam(*, length=5000.0, width=500.0, boom_from_end=500.0, current=0.6, c_w=0.02,
                 t_io=0.2, concentration=0.6, max_concentration=0.6, friction_angle_deg=46.0,
                 parcel_size=50.0, fill_length=None, law="stoppage", delta_min=1e-7,
                 integrator="leapfrog-implicit", t_max=6 * 3600.0, rest_speed=5e-4,
                 damping_time=20.0, max_steps=None, release="never",
                 courant=0.3, min_image_depth=0.5, wall_standoff=0.0, fill_from=0.0,
                 kernel_truncation=3.0, observers=(), initial_state=None,
                 law_options=None) -> dict:
    """Run the static-jam case and measure it against eq. 47 (SI units throughout).

    ``law``: "stoppage" (VP + eq. 50 freezing -P I), "paper-stoppage" (eq. 50 as
    literally specified), "plain" (VP, no stoppage) or "linear-viscous".
    ``integrator``: a registered name (made with ``courant``) or an
    :class:`~riverice.integrators.base.Integrator` instance (used as it is).
    ``fill_length``: length of the initial ice field from the upstream end
    (default: up to the boom). ``kernel_truncation``: half-width T of the
    square window of the Gaussian (eq. 17), in units of l (the paper: 2; here
    3, pitfall 7 of the module docstring). ``initial_state``: a
    :class:`~riverice.simulation.SimulationState` of an earlier run of the same
    set-up (e.g. a pickled checkpoint) to continue from instead of the initial
    lattice (a copy is used; the returned CPU and wall times, and ``history``,
    cover only this call). ``law_options``: further keyword arguments of
    :class:`~riverice.laws.ViscousPlasticLaw` for the stoppage laws (e.g. its
    ``critical_speed`` in m/s, ``critical_strain_rate`` in 1/s and ``stop_speed`` in m/s;
    a threshold study). Returns a dict of measured numbers and arrays.
    """
    x_boom = length - boom_from_end
    fill = x_boom if fill_length is None else fill_length
    channel = Channel.straight(length, width, booms_at=(x_boom,))
    parcels = lattice_parcels(fill_from, fill, 0.0, width, parcel_size, t_io, concentration)
    common = dict(friction_angle_deg=friction_angle_deg, max_concentration=max_concentration)
    stopping = dict(common, delta_min=delta_min, release=release, **(law_options or {}))
    if law_options and law not in ("stoppage", "plastic-stoppage", "paper-stoppage"):
        raise ValueError(f"law_options = {law_options!r} apply to the stoppage laws only; "
                         f"law = {law!r}")
    if law == "stoppage":
        the_law = ViscousPlasticLaw(stoppage="isotropic", **stopping)
    elif law == "plastic-stoppage":
        the_law = ViscousPlasticLaw(stoppage="plastic", **stopping)
    elif law == "paper-stoppage":
        the_law = ViscousPlasticLaw(stoppage="paper", **stopping)
    elif law == "plain":
        the_law = ViscousPlasticLaw(delta_min=delta_min, stoppage="off", **common)
    elif law == "linear-viscous":
        the_law = LinearViscousLaw(zeta=1e9, **common)
    else:
        raise ValueError(f"law = {law!r}; known: stoppage, plastic-stoppage, paper-stoppage, "
                         "plain, linear-viscous")
    from riverice.integrators import INTEGRATORS, Integrator

    if not isinstance(integrator, Integrator):
        integrator = INTEGRATORS.create(integrator, courant=courant)
    sim = Simulation(
        parcels, channel, law=the_law, kernel=Gaussian(truncation=kernel_truncation),
        integrator=integrator,
        boundary=ImageBoundary(friction_coefficient=0.0, min_image_depth=min_image_depth),
        hydrodynamics=UniformCurrent((current, 0.0)), wall_standoff=wall_standoff,
        forces=ExternalForces(water_drag_coefficient=c_w), damping_time=damping_time,
    )
    m0 = sim.total_mass()
    if initial_state is not None:
        sim.state = initial_state.copy()
        sim.hydrodynamics.time = sim.time
    wall0, cpu0 = time.perf_counter(), time.process_time()
    history = []

    def at_rest(s: Simulation) -> bool:
        v = s.parcels.velocity
        vmax = float(np.hypot(v[:, 0], v[:, 1]).max())
        history.append((s.time, vmax))
        return s.time > 600.0 and vmax < rest_speed

    sim.run(t_max, stop_when=at_rest, max_steps=max_steps, observers=observers)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    out = measure_jam(sim, width=width, parcel_size=parcel_size, x_boom=x_boom, t_io=t_io,
                      current=current, c_w=c_w, friction_angle_deg=friction_angle_deg,
                      concentration=concentration, max_concentration=max_concentration,
                      fill_length=fill - fill_from, rest_speed=rest_speed)
    out.update(force_residual(sim, out["x_head"], out["length_sim"], parcel_size))
    out.update(mass_change=float(sim.total_mass() / m0 - 1.0), wall_time=wall,
               cpu_time=cpu, history=np.asarray(history))
    return out


def final_state_accelerations(sim: Simulation) -> tuple:
    """Accelerations of every parcel at the final state, m/s^2, without changing the run.

    Evaluates the forces once more at the final positions and velocities on a copy of
    the state: ``a = a_internal + a_other + a_drag(V)`` (eqs. 20-21, 31-32), and the drag
    on each parcel at rest, ``|a_drag(0)|`` = N rho C_w |V_w|^2 / M, the load a parcel of
    the jam carries. Returns ``(problem, a, load)``: the evaluated problem (its parcels,
    wall contacts), ``a`` (n x 2) and ``load`` (n). Shared by :func:`force_residual` and
    the Fig. 4 case's ``force_balance``.
    """
    saved = sim.state.copy()
    try:
        prob = sim.evaluate()
        p = prob.parcels
        a = prob.frozen_acceleration() + prob.drag_acceleration(p.velocity)
        load = np.hypot(*prob.drag_acceleration(np.zeros_like(p.velocity)).T)
    finally:
        sim.state = saved
    return prob, a, load


def force_residual(sim: Simulation, x_head: float, length: float, parcel_size: float) -> dict:
    """Unbalanced force at the final state, relative to the drag on a parcel at rest.

    ``|a| / |a_drag(0)|`` per parcel from :func:`final_state_accelerations` (the run is
    not changed). Near 0 means the jam is in equilibrium, not only held at V = 0 by the
    stoppage. Returns the rms and the largest value over the jam body (as for the L2
    error) and the largest over all parcels, dimensionless.
    """
    prob, a, load = final_state_accelerations(sim)
    rel = np.hypot(a[:, 0], a[:, 1]) / load
    xj = prob.parcels.position[:, 0] - x_head
    body = (xj >= parcel_size) & (xj <= length - parcel_size)
    return dict(residual_rms=float(np.sqrt(np.mean(rel[body] ** 2))),
                residual_max_body=float(rel[body].max()), residual_max=float(rel.max()))


def measure_jam(sim: Simulation, *, width: float, parcel_size: float, x_boom: float,
                t_io: float, current: float, c_w: float, friction_angle_deg: float,
                concentration: float, max_concentration: float, fill_length: float,
                rest_speed: float = 5e-4) -> dict:
    """Jam head, length, profile errors against eq. 47 (module docstring), SI units."""
    channel = sim.channel
    p = sim.parcels
    vmax = float(np.hypot(p.velocity[:, 0], p.velocity[:, 1]).max())
    n_across = max(1, int(round(width / parcel_size)))
    order = np.argsort(p.position[:, 0])
    x_sorted = p.position[order, 0]
    row1 = x_sorted[:n_across].mean()
    row2 = x_sorted[n_across:2 * n_across].mean()
    x_head = row1 - 0.5 * (row2 - row1)
    length_sim = x_boom - x_head
    ice_per_width = concentration * t_io * fill_length
    params = dict(t_io=t_io, v_water=current, c_w=c_w, friction_angle_deg=friction_angle_deg)
    length_th, toe_th = analytic.jam_length_eq47(ice_per_width, max_concentration=max_concentration,
                                                 **params)
    xj = p.position[:, 0] - x_head
    t_th = analytic.jam_thickness_eq47(np.clip(xj, 0, None), **params)
    body = (xj >= parcel_size) & (xj <= length_sim - parcel_size)
    err = p.thickness[body] - t_th[body]
    l2 = float(np.sqrt(np.sum(err**2) / np.sum(t_th[body] ** 2)))
    linf = float(np.max(np.abs(err)) / np.max(t_th[body]))
    toe_sim = float(p.thickness[order[-n_across:]].mean())
    half = analytic.jam_length_eq47(ice_per_width, max_concentration=max_concentration,
                                    rest_stress_factor=0.5, **params)
    t_half = analytic.jam_thickness_eq47(np.clip(xj, 0, None), rest_stress_factor=0.5, **params)
    l2_half = float(np.sqrt(np.sum((p.thickness[body] - t_half[body]) ** 2)
                            / np.sum(t_half[body] ** 2)))
    # eq. 46 with a stress-free head (module docstring, "Convergence with the parcel size")
    free = analytic.jam_free_head_eq47(ice_per_width, max_concentration=max_concentration, **params)
    t_free = free.thickness(xj)
    l2_free = float(np.sqrt(np.sum((p.thickness[body] - t_free[body]) ** 2)
                            / np.sum(t_free[body] ** 2)))
    crit = p.critical
    ratio = p.sxx_c[crit] / p.pressure_c[crit] if crit.any() else np.zeros(0)
    return dict(
        l2=l2, linf=linf, length_sim=float(length_sim), length_theory=float(length_th),
        length_error=float(length_sim / length_th - 1.0), toe_sim=toe_sim, toe_theory=float(toe_th),
        toe_error=float(toe_sim / toe_th - 1.0), length_half=float(half[0]), l2_vs_half=l2_half,
        length_free_head=float(free.length), l2_vs_free_head=l2_free,
        length_error_free_head=float(length_sim / free.length - 1.0),
        toe_error_free_head=float(toe_sim / free.toe_thickness - 1.0),
        at_rest=vmax < rest_speed,
        max_speed=vmax, sim_time=float(sim.time), steps=int(sim.step_count),
        frozen_sxx_over_p=float(np.mean(ratio)) if ratio.size else float("nan"),
        n_parcels=int(p.n), x=p.position[:, 0].copy(), y=p.position[:, 1].copy(),
        thickness=p.thickness.copy(), x_head=float(x_head), x_boom=float(x_boom),
        boom_load=float(channel.booms[0].load_history[-1].mean()) if channel.booms[0].times
        else float("nan"),
    )


def simulate_jam_resumable(config: dict, checkpoint: str | Path | None, *,
                           resume: str | Path | None = "auto", checkpoint_every: float = 300.0,
                           progress: bool = True, observers=()) -> dict:
    """:func:`simulate_jam` with a pickled checkpoint, for runs of hours.

    Parameters
    ----------
    config : dict
        Arguments of :func:`simulate_jam` (e.g. ``dict(PAPER, parcel_size=25.0)``).
    checkpoint : path or None
        The state (``sim.state``) is pickled there every ``checkpoint_every`` s of
        CPU time and at the end (None: never). CPU and wall time spent so far go
        with the state, in ``state.extra["cpu_time"]`` and ``["wall_time"]``, s.
    resume : "auto", path or None
        The pickled state to continue from (it must come from the same
        ``config``): ``"auto"`` (default) the ``checkpoint`` file if it exists,
        None a fresh run. The resumed run's CPU and wall times are added to the
        result's.
    checkpoint_every : float
        CPU time between checkpoints, s.
    progress : bool
        Show a progress bar over simulated time (stderr) with the step and dt.
    observers : iterable of callables
        Further ``obs(sim)`` called after every step.

    Returns
    -------
    dict
        The :func:`simulate_jam` result; ``resumed_from_step`` is the step the
        run continued from (0 for a fresh run).
    """
    import pickle

    from riverice.observers import ProgressObserver

    if checkpoint_every <= 0:
        raise ValueError(f"checkpoint_every = {checkpoint_every!r} s; allowed: > 0")
    checkpoint = None if checkpoint is None else Path(checkpoint)
    if isinstance(resume, str) and resume == "auto":
        resume = checkpoint if checkpoint is not None and checkpoint.exists() else None
    state = None
    if resume is not None:
        with open(resume, "rb") as fh:
            state = pickle.load(fh)
    prior_cpu = state.extra.get("cpu_time", 0.0) if state is not None else 0.0
    prior_wall = state.extra.get("wall_time", 0.0) if state is not None else 0.0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    last = dict(saved=cpu0)
    box: dict = {}

    def save(sim: Simulation) -> None:
        snapshot = sim.state.copy()
        snapshot.extra.update(cpu_time=prior_cpu + time.process_time() - cpu0,
                              wall_time=prior_wall + time.perf_counter() - wall0)
        atomic_write_bytes(checkpoint, pickle.dumps(snapshot))  # a kill keeps the previous one

    def observe(sim: Simulation) -> None:
        box["sim"] = sim
        now = time.process_time()
        if checkpoint is not None and now - last["saved"] >= checkpoint_every:
            save(sim)
            last["saved"] = now

    bar = ProgressObserver(config.get("t_max", 6 * 3600.0), disable=not progress)

    def show(sim: Simulation) -> None:
        # simulate_jam builds the Simulation, so the bar starts at its first step
        if "bar" not in box:
            bar.start(sim)
            box["bar"] = bar
        bar(sim)

    r = simulate_jam(**config, observers=[observe, show, *observers], initial_state=state)
    if "sim" in box:
        if checkpoint is not None:
            save(box["sim"])
        if "bar" in box:
            bar.finish(box["sim"])
    r["cpu_time"] += prior_cpu
    r["wall_time"] += prior_wall
    r["resumed_from_step"] = state.step_count if state is not None else 0
    return r


def _plot(out_dir: Path, runs: dict, params: dict) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, r in runs.items():
        xj = r["x"] - r["x_head"]
        bins = np.arange(0.0, r["length_sim"] + 25.0, 25.0)
        k = np.digitize(xj, bins)
        centres, means = [], []
        for b in np.unique(k):
            sel = k == b
            centres.append(xj[sel].mean())
            means.append(r["thickness"][sel].mean())
        ax.plot(centres, means, "o-", ms=3, label=f"SPH, {name} (L = {r['length_sim']:.0f} m)")
    ref = next(iter(runs.values()))
    xs = np.linspace(0, ref["length_theory"], 200)
    kw = dict(t_io=params["t_io"], v_water=params["current"], c_w=params["c_w"],
              friction_angle_deg=params["friction_angle_deg"])
    ax.plot(xs, analytic.jam_thickness_eq47(xs, **kw), "k-", lw=2,
            label=f"eq. 47 (L = {ref['length_theory']:.0f} m)")
    xs2 = np.linspace(0, ref["length_half"], 200)
    ax.plot(xs2, analytic.jam_thickness_eq47(xs2, rest_stress_factor=0.5, **kw), "k--",
            label="rest stress -P/2 (plain capped law)")
    free = analytic.jam_free_head_eq47(
        params["concentration"] * params["t_io"] * (ref["x_boom"] - params.get("fill_from", 0.0)),
        max_concentration=params["max_concentration"], **kw)
    xs3 = np.linspace(0, free.length, 400)
    ax.plot(xs3, free.thickness(xs3), "k:",
            label=f"eq. 46, stress-free head (L = {free.length:.0f} m)")
    ax.set(xlabel="distance from jam head x_j (m)", ylabel="width-averaged thickness (m)",
           title="Static jam without bank friction (Fig. 3)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out_dir / "fig3_static_jam.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


QUICK = dict(PAPER, length=1000.0, width=200.0, boom_from_end=100.0, parcel_size=25.0,
             fill_from=300.0, t_max=4000.0, courant=0.3)
"""A configuration small enough for the test suite (192 parcels, ~900 steps, ~40 s).

The Courant number of eq. 36 is 0.3 (here and in :func:`simulate_jam`), not
the paper's 1.0: with the paper's 4l x 4l window, at 1.0 the parcels near the
boom rattled at 2-10 cm/s, at 0.3 at 4-5 cm/s (the relay speed ``Delta a dt``
of pitfall 7 falls with dt). With the 6l x 6l window the jam comes to rest
(numbers in :data:`MEASURED`)."""

MEASURED = (
    "paper set-up (900 parcels of 50 m, Courant 0.3, 6l x 6l window): at rest (max speed 0.49"
    " mm/s) at t = 14736 s, 2996 steps, 3067 s wall on a shared, heavily loaded machine (~22 "
    "min CPU); L2 1.90 %, L-inf 2.81 %, length 801.1 m against 821.8 m (-2.5 %), toe 1.605 m "
    "against 1.621 m (-1.0 %), frozen sxx/P = -1, boom load 3.62 kN/m, force residual rms 2.7"
    " % (largest 8.6 %) of the drag load over the jam body, 898 of 900 parcels stopped. With "
    "the paper's 4l x 4l window (same set-up, 6 h): L2 5.1 %, length -5.6 % (776 m), toe -2.0"
    " %, not at rest (max 4.9 cm/s), 4339 steps, 471 s wall. 4x the parcels on the paper "
    "set-up (3600 parcels of 25 m, same method, run 2026-12-15..17 in three resumed pieces, "
    "docs/measured/fig3_paper_4x_parcels.json): at rest (0.495 mm/s) at t = 14680 s, 6003 "
    "steps; L2 0.41 % (1.90 % at 50 m), L-inf 1.33 % (2.81 %), length 821.1 m against 821.8 m"
    " (-0.08 %; -2.5 % at 50 m), toe 1.615 m (-0.35 %; -1.0 %), boom load 3.61 kN/m, force "
    "residual rms 5.1 % (largest over the body 19 %), mass change 0; against the stress-free "
    "head (833.8 m): length -1.5 % (-3.9 % at 50 m), L2 1.54 %. CPU: 6280 s for steps "
    "1000-4200 (block-tridiagonal solve, 1.6-2.7 s per step while the jam compacts), 914 s "
    "for steps 4200-6003 (block-banded solve with the reused Jacobian workspace), steps "
    "0-1000 (drift) timed in an earlier session. On the QUICK geometry (768 parcels of 12.5 m"
    " against 192 of 25 m): at rest at t = 2894 s, 1821 steps, 697 s wall; L2 3.65 % (2.10 % "
    "at 25 m), L-inf 5.3 % (2.8 %), length +2.2 % (-0.1 %), toe -1.8 % (-2.8 %), force "
    "residual rms 3.5 % (2.4 %): within the targets, but the error against eq. 47 grows with "
    "refinement (16.7 m: L2 3.13 %, length +1.5 %): the run converges to eq. 46 with a "
    "stress-free head (analytic.jam_free_head_eq47, 5.1 % longer than eq. 47 here), L2 "
    "against it 3.96 / 3.24 / 2.72 % at 25 / 16.7 / 12.5 m, length -4.9 / -3.4 / -2.7 % "
    "(module docstring, 'Convergence with the parcel size')."
)
"""Measured results of the full (paper) case, for the record (the quick report reruns QUICK)."""

REFINED = dict(PAPER, parcel_size=25.0)
"""The paper's set-up with 4x the parcels (3600 of 25 m): ``riverice verify --refine``."""

REFINED_CHECKPOINT = "fig3_static_jam_4x_state.pkl"
"""Checkpoint of the :data:`REFINED` run in the case's output folder (resumed if present)."""

NON_PAPER = dict(current=0.8, t_io=0.3, c_w=0.015)
"""Parameters off the paper's values for the second check against eq. 47."""


def run(out_dir: Path, quick: bool = False, refine: bool = False) -> CaseResult:
    """The verification case for ``riverice verify``.

    ``quick``: the :data:`QUICK` configuration; otherwise the paper's set-up
    (:data:`PAPER`). ``refine`` (``riverice verify --refine``): also the
    paper's set-up with 4x the parcels (:data:`REFINED`; about 2 h of CPU,
    checkpointed and resumed by :func:`simulate_jam_resumable`), with the
    case's targets as metrics and the change of the errors in the notes. The
    non-paper check (:data:`NON_PAPER`) and the run with the paper's 4l x 4l
    window (pitfall 7) use the quick geometry in both modes.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    base = QUICK if quick else PAPER
    runs = {"stoppage (-P I)": simulate_jam(**base)}
    main = runs["stoppage (-P I)"]
    runs["plain VP law"] = simulate_jam(**dict(base, law="plain"))
    alt = simulate_jam(**dict(QUICK, **NON_PAPER))
    window2 = simulate_jam(**dict(QUICK, kernel_truncation=2.0))
    metrics = [
        Metric("relative L2 error of thickness over the jam body", main["l2"], 0.05,
               "issue 3 target (trial outside the project: ~2 %)"),
        Metric("jam length error |L/L_47 - 1|", abs(main["length_error"]), 0.05,
               "issue 3 target (trial: 2.5 %)"),
        Metric("largest parcel speed at the end (rest criterion)", main["max_speed"], 5e-4,
               "at rest: below the stop speed 0.5 mm/s of section 4 before t_max", unit="m/s"),
        Metric("relative L-infinity error of thickness over the body", main["linf"], 0.15,
               "local error near head/toe of an SPH profile with l = parcel size"),
        Metric("relative mass change", abs(main["mass_change"]), 1e-12,
               "parcel masses are constant; only round-off"),
        Metric("non-paper parameters (V = 0.8 m/s, t_io = 0.3 m, C_w = 0.015): L2", alt["l2"],
               0.05, "same target for other parameters"),
        Metric("non-paper parameters: jam length error", abs(alt["length_error"]), 0.05,
               "same target for other parameters"),
        Metric("non-paper parameters: largest speed at the end", alt["max_speed"], 5e-4,
               "same rest criterion", unit="m/s"),
    ]
    runs_for_plot = dict(runs)
    if refine:
        fine = simulate_jam_resumable(REFINED, out_dir / REFINED_CHECKPOINT)
        runs_for_plot["4x parcels"] = fine
        metrics += [
            Metric("4x the parcels (paper set-up, 25 m): L2", fine["l2"], 0.05,
                   "issue 3 target, same as the case's"),
            Metric("4x the parcels: jam length error", abs(fine["length_error"]), 0.05,
                   "issue 3 target, same as the case's"),
            Metric("4x the parcels: largest speed at the end", fine["max_speed"], 5e-4,
                   "same rest criterion", unit="m/s"),
            Metric("4x the parcels: relative mass change", abs(fine["mass_change"]), 1e-12,
                   "parcel masses are constant; only round-off"),
        ]
    fig = _plot(out_dir, runs_for_plot, base)
    notes = [f"configuration: {'QUICK' if quick else 'PAPER'} {base}",
             "rest criterion: max speed < 0.5 mm/s, else the stated time t_max",
             "force residual: |a_internal + a_drag + a_other| at the final state over the drag "
             "on a parcel at rest (rms over the jam body / largest over the body / largest)"]
    extra = [("non-paper set", alt), ("paper's 4l x 4l window (T = 2), quick geometry", window2)]
    for name, r in list(runs_for_plot.items()) + extra:
        notes.append(
            f"{name}: n = {r['n_parcels']}, L = {r['length_sim']:.1f} m (eq. 47: "
            f"{r['length_theory']:.1f} m, {100 * r['length_error']:+.1f} %; -P/2 theory "
            f"{r['length_half']:.1f} m), L2 = {100 * r['l2']:.2f} %, Linf = {100 * r['linf']:.2f}"
            f" %, toe {r['toe_sim']:.3f} m vs {r['toe_theory']:.3f} m, at rest: {r['at_rest']} "
            f"(max speed {1000 * r['max_speed']:.2f} mm/s at t = {r['sim_time']:.0f} s, "
            f"{r['steps']} steps, {r['wall_time']:.0f} s wall), force residual "
            f"{r['residual_rms']:.3f} / {r['residual_max_body']:.3f} / {r['residual_max']:.3f}, "
            f"frozen sxx/P = {r['frozen_sxx_over_p']:.3f}, boom load "
            f"{r['boom_load'] / 1000:.2f} kN/m; against the stress-free head "
            f"(L = {r['length_free_head']:.1f} m): length {100 * r['length_error_free_head']:+.1f}"
            f" %, L2 = {100 * r['l2_vs_free_head']:.2f} %")
    if refine:
        notes.append(
            f"refinement (issue 3: how the error changes with 4x the parcels, paper set-up"
            f"{'' if not quick else '; the base run is QUICK, so compare with MEASURED'}): L2 "
            f"{100 * main['l2']:.2f} % -> {100 * fine['l2']:.2f} %, length "
            f"{100 * main['length_error']:+.2f} % -> {100 * fine['length_error']:+.2f} %, toe "
            f"{100 * main['toe_error']:+.2f} % -> {100 * fine['toe_error']:+.2f} %; the 4x run "
            f"took {fine['cpu_time']:.0f} s CPU (resumed from step {fine['resumed_from_step']})")
    data = {name: {k: v for k, v in r.items() if np.isscalar(v)} for name, r in
            list(runs_for_plot.items()) + extra}
    return CaseResult(metrics=metrics, figures=[fig], notes=notes, data=data)


CASE = Case(
    name="fig3_static_jam",
    description="Static jam at a boom without bank friction (Fig. 3, section 4) against eq. 47: "
                "width-averaged thickness profile, L2/Linf over the jam body, jam length, toe "
                "thickness, mass, rest and force residual; the plain capped law beside the "
                "stoppage; a non-paper set; the paper's 4l x 4l window beside the 6l x 6l one.",
    function=run,
)


if __name__ == "__main__":  # pragma: no cover
    import sys

    res = CASE.run(Path(sys.argv[1] if len(sys.argv) > 1 else "fig3_out"),
                   quick="--quick" in sys.argv)
    for note in res.notes:
        print(note)
    for m in res.metrics:
        print(f"{m.name}: {m.value:.4g} (tol {m.tolerance:g}) {'PASS' if m.passed else 'FAIL'}")
