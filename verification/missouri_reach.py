"""A Missouri-like reach, RM 13-20, with a boom at RM 16: a RECONSTRUCTION.

The paper's bathymetry (its Figs. 5-6) is not in the text. This module builds a
plausible reach from what the text gives and from stated assumptions; it is not
the Missouri River's surveyed geometry and no result obtained on it is a
statement about the real river.

From the paper (section 5)
    * reach between river miles 13 and 20: 7 miles = 11 265 m along the channel;
    * boom at RM 16: 3 miles = 4828 m upstream of the downstream end;
    * steady ice-free initial flow of 566 m^3/s;
    * downstream stage 123.6 m at RM 13;
    * upstream inflow 566 m^3/s of water and 11.3 m^3/s of ice;
    * n_i = 0.02-0.06 (Table I); N_max 0.6, phi 46 deg, tan phi_B 1.04, j 15.

Assumptions (each a plain assumption unless a source is given)
    * top width B = 330 m, constant. The lower Missouri's regulated channel is of
      the order of 300-400 m wide between its dike fields (reading of public maps;
      the USACE Bank Stabilization and Navigation Project specifies a navigation
      channel of 300 ft x 9 ft (91 m x 2.7 m) *inside* that width, which is why the
      cross-section below has a deeper thalweg). Not a survey value.
    * valley/bed slope S = 1.6e-4 (about 0.85 ft per mile), within the range of
      roughly 1.5-2e-4 usually quoted for the lower Missouri; an assumption.
    * bed Manning n_b = 0.025 s/m^(1/3), a typical value for a large sand-bed
      river; the paper calibrated n_b on September 1994 data but does not give it.
    * cross-section: parabolic, the bank depth 30 % of the centre depth; the bed
      level at the centre follows the slope S from the downstream stage minus the
      normal depth for 566 m^3/s (so the initial flow is close to uniform).
    * a bend: the centreline turns left by 35 degrees with radius 2000 m, the arc
      ending 300 m upstream of the boom (the paper's Fig. 6 shows "the vicinity of
      the boom" with bars; their shape is not in the text).
    * a point bar on the inside (left) of the bend just upstream of the boom: a
      Gaussian hump of height 1.2 m, half-lengths 400 m along and 60 m across,
      centred 350 m upstream of the boom and 0.3 B left of the centreline, with a
      compensating scour of the same shape (0.8 m) at 0.3 B on the outside.
    * ice: inflow single-layer thickness t_io = 0.3 m at N = 0.6 (floes of a
      winter ice run; not in the paper); C_w = 0.02 (the paper's section 4 value).

Coordinates: x along the valley from the upstream end (RM 20) towards the
downstream end (RM 13), y across (left bank at larger y in the straight
upstream part); elevations in m above the paper's datum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from riverice.constants import GRAVITY

MILE = 1609.344
"""One statute mile, m."""


@dataclass(frozen=True)
class ReachParameters:
    """The reach's numbers (SI units); see the module docstring for their sources.

    Attributes
    ----------
    length : float
        Channel length RM 20 -> RM 13, m.
    boom_from_downstream : float
        Distance of the boom (RM 16) from the downstream end (RM 13), m.
    width : float
        Top width B, m.
    slope : float
        Bed slope S.
    manning_bed : float
        n_b, s/m^(1/3).
    manning_ice : float
        n_i, s/m^(1/3).
    discharge : float
        Water discharge, m^3/s.
    downstream_stage : float
        Water-surface elevation at RM 13 at ``bed_discharge``, m (the paper's
        123.6 m at 566 m^3/s).
    bed_discharge : float
        The discharge whose normal depth under ``downstream_stage`` fixes the
        bed, m^3/s. The bed is the same for every ``discharge`` (before this
        field it was rebuilt from ``discharge``, so the 850 m^3/s runs had a
        deeper channel); see :func:`outflow_stage` for the stage at RM 13.
    ice_discharge : float
        Ice inflow, m^3/s of solid ice.
    bank_depth_ratio : float
        Bank depth over centre depth of the parabolic section.
    bend_angle_deg, bend_radius, bend_end_upstream_of_boom : float
        The bend: deflection (deg, to the left), radius (m), and where its arc
        ends, m upstream of the boom.
    bar_height, bar_half_length, bar_half_width, bar_upstream_of_boom, bar_offset : float
        The point bar (m; offset in units of B, positive = left).
    scour_depth : float
        The compensating scour on the outside, m.
    """

    length: float = 7.0 * MILE
    boom_from_downstream: float = 3.0 * MILE
    width: float = 330.0
    slope: float = 1.6e-4
    manning_bed: float = 0.025
    manning_ice: float = 0.02
    discharge: float = 566.0
    downstream_stage: float = 123.6
    bed_discharge: float = 566.0
    ice_discharge: float = 11.3
    bank_depth_ratio: float = 0.3
    bend_angle_deg: float = 35.0
    bend_radius: float = 2000.0
    bend_end_upstream_of_boom: float = 300.0
    bar_height: float = 1.2
    bar_half_length: float = 400.0
    bar_half_width: float = 60.0
    bar_upstream_of_boom: float = 350.0
    bar_offset: float = 0.3
    scour_depth: float = 0.8
    extra: dict = field(default_factory=dict)

    @property
    def boom_station(self) -> float:
        """Arclength of the boom from the upstream end, m."""
        return self.length - self.boom_from_downstream


def cross_section_shape(n_over_b: np.ndarray, bank_ratio: float) -> np.ndarray:
    """Depth below the centre-line water level in units of the centre depth (parabola).

    ``d(n) / d_c = 1 - (1 - r) (2 n / B)^2``, r = ``bank_ratio`` at the banks.
    """
    e = 2.0 * np.asarray(n_over_b, dtype=np.float64)
    return 1.0 - (1.0 - bank_ratio) * e * e


def bed_parameters(p: ReachParameters) -> ReachParameters:
    """``p`` at its ``bed_discharge``: the parameters that fix the bed."""
    from dataclasses import replace

    return replace(p, discharge=p.bed_discharge)


def outflow_stage(p: ReachParameters) -> float:
    """Water-surface elevation at RM 13 for ``p.discharge``, m.

    The paper gives 123.6 m for 566 m^3/s only. For another discharge the stage
    is the normal-flow stage on the same bed: ``downstream_stage`` plus the
    difference of the normal centre depths at ``discharge`` and at
    ``bed_discharge`` (an assumption; 0 at 566 m^3/s).
    """
    return p.downstream_stage + normal_centre_depth(p) - normal_centre_depth(bed_parameters(p))


def normal_centre_depth(p: ReachParameters, samples: int = 201) -> float:
    """Centre depth d_c (m) at which the section carries ``p.discharge`` in uniform flow.

    Manning per strip: ``Q = sum (1/n_b) d^(5/3) S^(1/2) dy`` (wide-section, strip
    form), solved by bisection.
    """
    y = np.linspace(-0.5, 0.5, samples)
    shape = cross_section_shape(y, p.bank_depth_ratio)
    dy = p.width / (samples - 1)

    def flow(dc: float) -> float:
        d = dc * shape
        w = np.full(samples, dy)
        w[[0, -1]] *= 0.5
        return float(np.sum(w * d ** (5.0 / 3.0)) * math.sqrt(p.slope) / p.manning_bed)

    lo, hi = 1e-3, 50.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if flow(mid) < p.discharge:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def centreline(p: ReachParameters, n: int = 2001) -> np.ndarray:
    """Centreline points (n, 2) from the upstream end: straight, a left bend, straight, m."""
    s = np.linspace(0.0, p.length, n)
    theta_total = math.radians(p.bend_angle_deg)
    arc = p.bend_radius * theta_total
    s1 = p.boom_station - p.bend_end_upstream_of_boom
    s0 = s1 - arc
    heading = np.where(s <= s0, 0.0, np.where(s >= s1, theta_total, (s - s0) / p.bend_radius))
    ds = np.diff(s)
    mid_heading = 0.5 * (heading[:-1] + heading[1:])
    x = np.concatenate([[0.0], np.cumsum(ds * np.cos(mid_heading))])
    y = np.concatenate([[0.0], np.cumsum(ds * np.sin(mid_heading))])
    return np.column_stack([x, y + 0.5 * p.width])


def bed_elevation(p: ReachParameters, s: np.ndarray, n: np.ndarray,
                  centre_depth: float | None = None) -> np.ndarray:
    """Bed elevation z_b(s, n), m: sloping parabolic section, point bar and scour.

    ``s``: arclength from the upstream end, m; ``n``: offset from the centreline,
    positive to the left, m.
    """
    dc = normal_centre_depth(bed_parameters(p)) if centre_depth is None else centre_depth
    s = np.asarray(s, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    surface = p.downstream_stage + p.slope * (p.length - s)
    z = surface - dc * cross_section_shape(n / p.width, p.bank_depth_ratio)
    sb = p.boom_station - p.bar_upstream_of_boom
    along = np.exp(-(((s - sb) / p.bar_half_length) ** 2))
    bar = p.bar_height * along * np.exp(-(((n - p.bar_offset * p.width) / p.bar_half_width) ** 2))
    scour = p.scour_depth * along * np.exp(
        -(((n + p.bar_offset * p.width) / p.bar_half_width) ** 2))
    return z + bar - scour


def banks_and_boom(p: ReachParameters, stations: int = 226):
    """``(left_bank, right_bank, boom)`` vertices (k, 2), m, offset from the centreline.

    The banks are the centreline offset by +-B/2 along its normal at ``stations``
    equally spaced arclength stations (the same construction as
    :func:`riverice.hydro.generators.channel_mesh`, so the banks coincide with the
    mesh boundary when ``stations = n_along + 1``); the boom is the straight
    cross-section at RM 16.
    """
    c = centreline(p)
    seg = np.hypot(*np.diff(c, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = np.linspace(0.0, cum[-1], stations)
    cx, cy = np.interp(s, cum, c[:, 0]), np.interp(s, cum, c[:, 1])
    fine = np.linspace(0.0, cum[-1], max(4 * (stations - 1) + 1, 9))
    fx, fy = np.interp(fine, cum, c[:, 0]), np.interp(fine, cum, c[:, 1])
    tx, ty = np.interp(s, fine, np.gradient(fx, fine)), np.interp(s, fine, np.gradient(fy, fine))
    tn = np.hypot(tx, ty)
    nx, ny = -ty / tn, tx / tn
    half = 0.5 * p.width
    left = np.column_stack([cx + half * nx, cy + half * ny])
    right = np.column_stack([cx - half * nx, cy - half * ny])
    sb = p.boom_station
    bx, by = np.interp(sb, cum, c[:, 0]), np.interp(sb, cum, c[:, 1])
    k = np.searchsorted(fine, sb)
    t = np.array([fx[k + 1] - fx[k - 1], fy[k + 1] - fy[k - 1]])
    t /= np.hypot(*t)
    nrm = np.array([-t[1], t[0]])
    # slightly inside the banks so the boom's ends lie within the channel polygon
    boom = np.array([[bx, by] - 0.999 * half * nrm, [bx, by] + 0.999 * half * nrm])
    return left, right, boom


def reach_mesh(p: ReachParameters, spacing: float = 50.0, n_across: int = 8):
    """The finite-element mesh of the reach (:func:`riverice.hydro.channel_mesh`).

    ``spacing``: target node spacing along the channel, m; ``n_across`` cells across.
    Returns ``(mesh, n_along)``.
    """
    from riverice.hydro.generators import channel_mesh

    dc = normal_centre_depth(bed_parameters(p))  # the bed does not change with the discharge
    n_along = max(4, int(round(p.length / spacing)))
    c = centreline(p)

    def bed(s, n):
        return bed_elevation(p, s, n, dc)

    return channel_mesh(c, p.width, n_along, n_across, bed), n_along


def open_water_model(p: ReachParameters, mesh, **kwargs):
    """A FE shallow-water model of the reach started near uniform flow (not yet steady).

    Initial stage: the sloping plane through the downstream stage; initial unit
    discharge: Q/B along the local channel direction. ``kwargs`` go to
    :class:`riverice.hydro.fem.FiniteElementShallowWater`.
    """
    from riverice.hydro.fem import FiniteElementShallowWater

    c = centreline(p)
    seg = np.hypot(*np.diff(c, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    proj_s = station_of(p, mesh.nodes)
    stage = outflow_stage(p)
    eta0 = stage + p.slope * (p.length - proj_s)
    eta0 = np.maximum(eta0, mesh.bed + 0.05)
    tx = np.interp(proj_s, cum[1:], np.diff(c[:, 0]) / seg)
    ty = np.interp(proj_s, cum[1:], np.diff(c[:, 1]) / seg)
    depth = eta0 - mesh.bed
    # unit discharge in proportion to the strip conveyance d^(5/3), summing to Q/B on average
    k = depth ** (5.0 / 3.0)
    q = p.discharge / p.width * k / np.mean(k)
    params = dict(manning_bed=p.manning_bed, manning_ice=p.manning_ice,
                  inflow_discharge=p.discharge, outflow_stage=stage,
                  eddy_viscosity=1.0)
    params.update(kwargs)
    return FiniteElementShallowWater(mesh, eta0, initial_discharge=np.column_stack(
        [q * tx, q * ty]), **params)


def station_of(p: ReachParameters, points: np.ndarray) -> np.ndarray:
    """Arclength of the centreline foot of each point (k, 2), m."""
    from riverice.geometry.polyline import Polyline

    return Polyline(centreline(p)).project(np.asarray(points, dtype=np.float64)).arclength


def spin_up(model, max_time: float = 6 * 3600.0, tol: float = 2e-6, check_every: int = 50):
    """Step ``model`` until max |d eta / dt| < ``tol`` (m/s) or ``max_time`` (s) passes.

    Returns ``(converged, steps, residual)``.
    """
    start, end = model.steps, model.time + max_time
    while model.time < end:
        for _ in range(check_every):
            model.step()
        if model.last_rate < tol:
            return True, model.steps - start, model.last_rate
    return False, model.steps - start, model.last_rate


def froude(depth, speed) -> np.ndarray:
    """Flow Froude number V / sqrt(g H)."""
    return np.asarray(speed) / np.sqrt(GRAVITY * np.asarray(depth))


def scenario_toml(p: ReachParameters | None = None, stations: int = 46) -> str:
    """The built-in scenario ``missouri`` as TOML text (banks, boom and flow of the reach).

    The scenario schema has no key for a cross-sectional bed shape, so the TOML
    carries the bed as ``bed_elevation`` (at the upstream end, centre line) and
    ``bed_slope``; the thalweg, bar and scour exist only in the Python builder of
    this module (:func:`reach_mesh`), which the study script uses.
    """
    p = p or ReachParameters()
    left, right, boom = banks_and_boom(p, stations=stations)
    dc = normal_centre_depth(bed_parameters(p))

    def poly(a):
        return "[" + ", ".join(f"[{x:.1f}, {y:.1f}]" for x, y in a) + "]"

    z_up = p.downstream_stage + p.slope * p.length - dc
    return f"""# Missouri-like reach, RM 13-20, boom at RM 16 (Shen, Su & Liu 2000, section 5).
# A RECONSTRUCTION: the paper's bathymetry (Figs. 5-6) is not in its text. Reach
# length, boom position, flows, stage and Table I values are the paper's; width
# ({p.width:g} m), slope ({p.slope:g}), bed roughness ({p.manning_bed:g}), the bend and
# the bar are assumptions (see verification/missouri_reach.py for each value and
# its source). Generated by verification/missouri_reach.py (scenario_toml).
# The bed here is a plane (bed_elevation, bed_slope); the parabolic section,
# thalweg, point bar and scour near the boom are built by missouri_reach.reach_mesh.

[scenario]
name = "missouri"
description = "Paper section 5: ice run against a boom at RM 16, reconstructed Missouri-like \
reach (~30 min)."

[geometry]
left_bank = {poly(left)}
right_bank = {poly(right)}
booms = [{poly(boom)}]
# bins no narrower than the 50 m parcels (the rows across keep that spacing in a jam)
boom_bins = 6

[hydraulics]
discharge = {p.discharge:g}
downstream_stage = {p.downstream_stage:g}
bed_elevation = {z_up:.3f}
bed_slope = {p.slope:g}
manning_bed = {p.manning_bed:g}
manning_ice = {p.manning_ice:g}
mesh_spacing = 50.0
# mean depth of the parabolic section at 566 m^3/s (for the static-jam quick look)
depth = {dc * (1.0 - (1.0 - p.bank_depth_ratio) / 3.0):.3f}

[ice]
thickness = 0.3
concentration = 0.6
parcel_size = 50.0
# The paper starts ice-free; the study's runs start from a 1 m strip at the inflow
# (negligible beside the run; ice.initial_cover = false would start with none).
extent = [0.0, 1.0]
max_concentration = 0.6
friction_angle = 46.0
drag_coefficient = 0.02
bank_friction = 1.04
# grounded ice on the bed (eq. 37; the paper gives no value): off here. With the study's
# 1.04 the grounded parcels also reach the water model's grounded flow (eqs. 12-13), and
# on this scenario's 50 m mesh its depth below the boom turned negative at 4.6 h
# (2026-12-24); boom_study.py runs 1.04 on its own mesh of the reach.
bed_friction = 0.0
inflow_discharge = {p.ice_discharge:g}
inflow_concentration = 0.6
inflow_thickness = 0.3

[processes]
# the paper's base run: no entrainment, no erosion, the boom holds any load
entrainment = false
erosion = false
boom_limit = 0.0

[methods]
kernel = "gaussian"
neighbour_search = "linked-list"
law = "viscous-plastic"
boundary = "images"
hydrodynamics = "finite-element"
integrator = "leapfrog-implicit"

[time]
end = {14 * 3600.0:.1f}
output_interval = 1800.0
checkpoint_interval = 3600.0
"""


if __name__ == "__main__":  # write the built-in scenario
    import pathlib

    target = (pathlib.Path(__file__).resolve().parents[1] / "riverice" / "scenario" / "builtin"
              / "missouri.toml")
    target.write_text(scenario_toml())
    print(f"wrote {target}")
