"""A small SPH test bench for boundary treatments: a block of ice pushed against a wall.

It measures whether a treatment keeps parcels on the ice side of a wall when
the wall is *active*, i.e. carries a load (section 3.3: fixed particles and
repulsive forces "may be pushed across the boundary due to the unbalanced ice
force"), without the whole simulator:

* a lattice of ``columns x rows`` parcels of spacing ``s`` sits in a box open at
  the top: a bottom wall (the one under test, tilted by ``angle``) and two side
  walls, all handled by the treatment;
* every parcel is pushed towards the bottom wall by a body force ``push``
  (m/s^2, like the water drag pushing a jam onto a boom) and damped with
  time scale ``damping_time``;
* the ice has an isotropic stress sigma = -P I with a stiff equation of state
  ``P = P0 (M / M0)^gamma`` (gamma = 7, P0 chosen for a sound speed c0), so it
  compresses until its pressure carries the push;
* the SPH sums are the project's (:func:`riverice.sph.pair_geometry`,
  :func:`~riverice.sph.mass_density`, :func:`~riverice.sph.internal_force`)
  over parcels + ghosts, ghosts refreshed with :meth:`Ghosts.refreshed`.

The load is stated as the dimensionless ratio
``Pi = rows * s * M0 * push / (P0 N t)``: the weight per unit wall length that
the wall must carry over the ice's pressure capacity per unit length at the
rest density. Units SI throughout.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from riverice.boundaries.base import BoundaryTreatment, Ghosts
from riverice.boundaries.guard import crossing_mask
from riverice.constants import RHO_ICE
from riverice.geometry import Polyline
from riverice.parcels import Parcels


@dataclass
class ProbeResult:
    """Outcome of :func:`wall_push_probe`.

    Attributes
    ----------
    load_ratio : float
        Pi of the module docstring.
    crossings : int
        Moves that crossed a wall (counted before any guard acted).
    crossed : int
        Parcels that ended a step on the far side of a wall at least once.
    guard_actions : int
        Corrections by the treatment's crossing guard (0 if it has none).
    outside_at_end : int
        Parcels outside the box at the end.
    min_distance : float
        Smallest distance of a parcel (inside the box) to the bottom wall at the end, m.
    wall_load : float
        Push carried per unit length of the bottom wall, N/m (rows * s * M0 * push).
    """

    load_ratio: float
    crossings: int
    crossed: int
    guard_actions: int
    outside_at_end: int
    min_distance: float
    wall_load: float


def _box(width: float, height: float, angle: float) -> list[Polyline]:
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    bottom = np.array([[-width / 2, 0.0], [width / 2, 0.0]])
    left = np.array([[-width / 2, height], [-width / 2, 0.0]])
    right = np.array([[width / 2, 0.0], [width / 2, height]])
    return [Polyline(w @ rot.T) for w in (bottom, left, right)]


def wall_push_probe(
    treatment: BoundaryTreatment,
    load_ratio: float,
    *,
    spacing: float = 10.0,
    rows: int = 4,
    columns: int = 8,
    angle: float = 0.0,
    sound_speed: float = 1.0,
    courant: float = 0.25,
    steps: int = 400,
    damping_time: float = 20.0,
    thickness: float = 1.0,
    concentration: float = 0.6,
) -> ProbeResult:
    """Push a block of ice against a wall with ``treatment`` and count crossings.

    Parameters
    ----------
    treatment : BoundaryTreatment
        The treatment under test (its counters are reset first).
    load_ratio : float
        Pi: carried weight over pressure capacity (module docstring).
    spacing : float
        Lattice spacing s = smoothing length, m.
    rows, columns : int
        Lattice size.
    angle : float
        Tilt of the box, rad.
    sound_speed : float
        c0 at the rest density, m/s (sets P0).
    courant : float
        dt = courant * s / c0.
    steps : int
        Time steps.
    damping_time : float
        Velocity damping time scale, s.
    thickness, concentration : float
        t (m) and N of the ice.
    """
    from riverice.kernels import get as get_kernel
    from riverice.neighbours import get as get_search
    from riverice.sph import internal_force, mass_density, pair_geometry

    kernel = get_kernel("gaussian")()
    search = get_search("kdtree")()
    gamma = 7.0
    m0 = RHO_ICE * concentration * thickness
    p0 = m0 * sound_speed**2 / (gamma * concentration * thickness)
    push = load_ratio * p0 * concentration * thickness / (rows * spacing * m0)
    dt = courant * spacing / sound_speed
    width = columns * spacing
    walls = _box(width, 4.0 * rows * spacing, angle)
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    xs = (np.arange(columns) + 0.5) * spacing - width / 2
    ys = (np.arange(rows) + 0.5) * spacing
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pos = np.column_stack([gx.ravel(), gy.ravel()]) @ rot.T
    p = Parcels.from_arrays(pos, m0 * spacing**2, spacing, thickness, concentration)
    down = -np.array([-s, c])  # towards the bottom wall
    if hasattr(treatment, "reset_counters"):
        treatment.reset_counters()
    crossed: set[int] = set()
    crossings = 0
    for _ in range(steps):
        g: Ghosts = treatment.ghosts(p, walls)
        pos_all = np.vstack([p.position, g.position])
        l_all = np.concatenate([p.smoothing_length, g.smoothing_length])
        pairs = search.pairs(pos_all, kernel.search_radius(l_all), window=kernel.window)
        geom = pair_geometry(pos_all, l_all, pairs, kernel, n_real=p.n)
        m_all = np.concatenate([p.mass, g.mass])
        p.density = mass_density(m_all, geom)
        pressure = p0 * (p.density / m0) ** gamma
        p.pressure = pressure
        p.sxx, p.syy, p.sxy = -pressure, -pressure.copy(), np.zeros(p.n)
        g = g.refreshed(p)

        def cat(name: str, g: Ghosts = g) -> np.ndarray:
            return np.concatenate([getattr(p, name), getattr(g, name)])

        f_int = internal_force(
            cat("sxx"),
            cat("syy"),
            cat("sxy"),
            cat("concentration"),
            cat("thickness"),
            m_all,
            cat("density"),
            geom,
        )
        f_body = (
            p.mass[:, None] * push * down[None, :] - p.mass[:, None] * p.velocity / damping_time
        )
        f_wall = treatment.forces(p, walls, f_int, f_body, dt=dt)
        p.velocity += dt * (f_int + f_body + f_wall) / p.mass[:, None]
        old = p.position.copy()
        p.position += dt * p.velocity
        hit = crossing_mask(old, p.position, walls)
        crossings += int(hit.sum())
        treatment.constrain(p, old, walls)
        outside = _outside(p.position, walls, width)
        crossed.update(np.flatnonzero(outside | hit).tolist())
    outside = _outside(p.position, walls, width)
    d = walls[0].project(p.position[~outside]).distance
    return ProbeResult(
        load_ratio=float(load_ratio),
        crossings=crossings,
        crossed=len(crossed),
        guard_actions=int(getattr(treatment, "guard_actions", 0)),
        outside_at_end=int(outside.sum()),
        min_distance=float(d.min()) if d.size else np.nan,
        wall_load=float(rows * spacing * m0 * push),
    )


def _outside(points: np.ndarray, walls: list[Polyline], width: float) -> np.ndarray:
    bottom, left, right = walls
    a = bottom.project(points)
    # the box interior is on the left of the bottom wall's direction (+normal)
    out = a.signed_distance < 0
    out |= left.project(points).signed_distance < 0
    out |= right.project(points).signed_distance < 0
    return out
