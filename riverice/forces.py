"""External forces on the ice parcels (section 2.1 and 3.1-3.2), per unit area.

Every function returns a force per unit area of ice cover (N/m^2, i.e. the
momentum-equation terms of eq. 1); multiply by the parcel area ``m/M`` to get a
force in N, or divide by ``M`` (kg/m^2) to get an acceleration (m/s^2).

- water drag, eqs. 31-32 (``F_w = N rho C_w |V_w - V| (V_w - V)``);
- wind drag, eqs. 29-30 (``F_a = N rho_a C_a |W| W``);
- gravity from the water-surface slope, eqs. 33-34 (eq. 34 corrected: the
  second line is ``G_y = -M g d(eta)/dy``, see the errata);
- bed friction of grounded parcels, eqs. 37-39, applied with the
  local-coordinate rule of section 3.2 so that it never reverses a motion
  (errata to eq. 39: the comparison is between magnitudes).

The water-drag coefficient is either a constant ``C_w`` or derived from
Manning's coefficient of the ice underside ``n_i``. The derivation used here is
the usual one for a rough boundary under a depth-averaged current: the Manning
shear stress ``tau = rho g n^2 V^2 / R^(1/3)`` with the hydraulic radius of the
ice-covered half of the flow depth, ``R = H/2`` (the under-ice layer of an
ice-covered channel), gives

    C_w = g n_i^2 / (H/2)^(1/3),

(:func:`drag_coefficient_from_manning`). With ``n_i = 0.02-0.06`` (Table I) and
H = 2-5 m this gives C_w ~ 0.004-0.03, the range the paper's C_w = 0.02 lies in.
Where the depth is infinite (a prescribed current on deep water) the formula is
meaningless and a constant C_w must be given.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from riverice.constants import GRAVITY, RHO_AIR, RHO_ICE, RHO_WATER
from riverice.sph.pair_geometry import PairGeometry
from riverice.validation import check_positive


def drag_coefficient_from_manning(manning_n: float, depth: np.ndarray) -> np.ndarray:
    """Water-drag coefficient from Manning's n of the ice underside (used in eqs. 31-32).

    ``C_w = g n_i^2 / (H/2)^(1/3)``: the Manning stress of the under-ice half of
    the flow depth written as ``rho C_w V^2`` (see the module docstring).

    Parameters
    ----------
    manning_n : float
        Manning's coefficient of the ice underside, s/m^(1/3) (> 0; Table I: 0.02-0.06).
    depth : ndarray
        Total water depth H, m (> 0 and finite).

    Returns
    -------
    ndarray
        C_w, dimensionless.
    """
    check_positive("manning_n", manning_n)
    h = np.asarray(depth, dtype=np.float64)
    if np.any(~np.isfinite(h)) or np.any(h <= 0):
        bad = np.flatnonzero(~(np.isfinite(h) & (h > 0)))[0]
        raise ValueError(
            f"depth[{bad}] = {h.ravel()[bad]!r}; a Manning drag coefficient needs a finite "
            "depth > 0 (give a constant water_drag_coefficient for deep water)"
        )
    return GRAVITY * manning_n**2 / np.cbrt(0.5 * h)


def water_drag(
    concentration: np.ndarray,
    ice_velocity: np.ndarray,
    water_velocity: np.ndarray,
    drag_coefficient: float | np.ndarray,
    rho_water: float = RHO_WATER,
) -> np.ndarray:
    """Water drag per unit area, eqs. 31-32: ``N rho C_w |V_w - V| (V_w - V)``.

    Parameters
    ----------
    concentration : ndarray, shape (n,)
        Ice concentration N.
    ice_velocity, water_velocity : ndarray, shape (n, 2)
        Ice velocity V and depth-averaged current V_w, m/s.
    drag_coefficient : float or ndarray, shape (n,)
        C_w, dimensionless.
    rho_water : float
        Water density, kg/m^3.

    Returns
    -------
    ndarray, shape (n, 2)
        Force per unit area, N/m^2.
    """
    rel = np.asarray(water_velocity) - np.asarray(ice_velocity)
    mag = np.hypot(rel[:, 0], rel[:, 1])
    coef = np.asarray(concentration) * rho_water * np.asarray(drag_coefficient) * mag
    return coef[:, None] * rel


def wind_drag(
    concentration: np.ndarray,
    wind_velocity: np.ndarray,
    drag_coefficient: float,
    rho_air: float = RHO_AIR,
) -> np.ndarray:
    """Wind drag per unit area, eqs. 29-30: ``N rho_a C_a |W| W``.

    Parameters
    ----------
    concentration : ndarray, shape (n,)
        Ice concentration N.
    wind_velocity : ndarray, shape (n, 2)
        Wind velocity W at 10 m, m/s.
    drag_coefficient : float
        Wind drag coefficient C_a, dimensionless.
    rho_air : float
        Air density, kg/m^3.

    Returns
    -------
    ndarray, shape (n, 2)
        Force per unit area, N/m^2.
    """
    w = np.asarray(wind_velocity, dtype=np.float64)
    mag = np.hypot(w[:, 0], w[:, 1])
    return (np.asarray(concentration) * rho_air * drag_coefficient * mag)[:, None] * w


def gravity(density: np.ndarray, deta_dx: np.ndarray, deta_dy: np.ndarray,
            g: float = GRAVITY) -> np.ndarray:
    """Gravity along the water-surface slope per unit area, eqs. 33-34 (eq. 34 corrected).

    ``G_x = -M g d(eta)/dx`` (eq. 33) and ``G_y = -M g d(eta)/dy`` (eq. 34 as
    meant; the printed eq. 34 repeats the x-line, see the errata).

    Parameters
    ----------
    density : ndarray, shape (n,)
        Ice mass per unit area M, kg/m^2.
    deta_dx, deta_dy : ndarray, shape (n,)
        Water-surface slope components, dimensionless.
    g : float
        Gravitational acceleration, m/s^2.

    Returns
    -------
    ndarray, shape (n, 2)
        Force per unit area, N/m^2.
    """
    m = np.asarray(density)
    return np.column_stack([-m * g * np.asarray(deta_dx), -m * g * np.asarray(deta_dy)])


def bed_friction_magnitude(
    concentration: np.ndarray,
    thickness: np.ndarray,
    water_depth: np.ndarray,
    friction_coefficient: float,
    rho_ice: float = RHO_ICE,
    rho_water: float = RHO_WATER,
    g: float = GRAVITY,
) -> np.ndarray:
    """Largest bed friction per unit area on grounded ice, eq. 37.

    ``|F_G| = N [rho_i t - rho (eta + h)] g tan(phi_b)`` with ``eta + h`` the
    water depth H under the ice; the submerged weight is clipped at zero (a
    parcel that floats has no bed friction).

    Parameters
    ----------
    concentration, thickness : ndarray, shape (n,)
        N and t, (-) and m.
    water_depth : ndarray, shape (n,)
        Depth of water from the bed to the water surface, m (``inf`` = deep).
    friction_coefficient : float
        tan(phi_b), bed-to-ice friction coefficient (>= 0).

    Returns
    -------
    ndarray, shape (n,)
        |F_G|, N/m^2 (>= 0).
    """
    h = np.asarray(water_depth, dtype=np.float64)
    weight = rho_ice * np.asarray(thickness) - rho_water * np.where(np.isfinite(h), h, 1e300)
    return np.asarray(concentration) * np.maximum(weight, 0.0) * g * friction_coefficient


def grounded(thickness: np.ndarray, water_depth: np.ndarray, rho_ice: float = RHO_ICE,
             rho_water: float = RHO_WATER) -> np.ndarray:
    """Whether a parcel rests on the bed: its draft ``rho_i t / rho`` reaches the depth.

    This is the condition under which eq. 37 gives a positive friction.
    """
    h = np.asarray(water_depth, dtype=np.float64)
    return rho_ice * np.asarray(thickness) > rho_water * np.where(np.isfinite(h), h, np.inf)


def apply_bed_friction(
    velocity: np.ndarray,
    acceleration: np.ndarray,
    friction: np.ndarray,
    dt: float,
) -> np.ndarray:
    """Velocity after one step under a Coulomb bed friction, eqs. 38-39 (section 3.2 rule).

    The step is taken in a local frame per parcel: x along the velocity ``V^n``
    (the global frame if ``V^n = 0``). Along local x (eq. 38) friction opposes
    the motion, ``du/dt = F_t,x - |F_G,x|``, but may at most bring the parcel
    to rest within the step. Across (eq. 39, and both axes for a parcel at
    rest), friction acts only if the driving force exceeds it; otherwise the
    component stays at rest. The comparison is between magnitudes (errata to
    eq. 39), so friction never reverses a motion. ``|F_G|`` is split between
    the local axes in proportion to the driving force as in eq. 39.

    Parameters
    ----------
    velocity : ndarray, shape (n, 2)
        V^n, m/s.
    acceleration : ndarray, shape (n, 2)
        F_t / M: every acceleration except bed friction, m/s^2.
    friction : ndarray, shape (n,)
        |F_G| / M, the largest friction deceleration, m/s^2 (0 = not grounded).
    dt : float
        Time step, s.

    Returns
    -------
    ndarray, shape (n, 2)
        V^(n+1), m/s.
    """
    v = np.asarray(velocity, dtype=np.float64)
    a = np.asarray(acceleration, dtype=np.float64)
    f = np.asarray(friction, dtype=np.float64)
    speed = np.hypot(v[:, 0], v[:, 1])
    # The unit direction of V^n from V scaled by its largest component first, so
    # that a subnormal speed (hypot rounded in the last bit) still gives |e_x| = 1.
    scale = np.maximum(np.abs(v[:, 0]), np.abs(v[:, 1]))
    moving = scale > 0
    w = v / np.where(moving, scale, 1.0)[:, None]
    w_norm = np.hypot(w[:, 0], w[:, 1])
    ex = np.where(moving[:, None], w / np.where(moving, w_norm, 1.0)[:, None], [1.0, 0.0])
    ey = np.column_stack([-ex[:, 1], ex[:, 0]])
    u_loc = np.where(moving, speed, 0.0)
    ax = np.sum(a * ex, axis=1)
    ay = np.sum(a * ey, axis=1)
    # Moving parcels: eq. 38 along the motion, eq. 39 across it. At rest: eq. 39 for both.
    # Along the motion the whole |F_G| opposes; never past zero speed.
    u_free = u_loc + dt * ax
    u_new_moving = np.where(u_free > 0, np.maximum(u_free - dt * f, 0.0), u_free)
    # eq. 39 on a component: act only if |F_t| > |F_G| in that direction, and oppose it.
    def static(comp_a: np.ndarray, share: np.ndarray) -> np.ndarray:
        excess = np.maximum(np.abs(comp_a) - share, 0.0)
        return dt * np.sign(comp_a) * excess

    amag = np.hypot(ax, ay)
    with np.errstate(invalid="ignore", divide="ignore"):
        fx_share = np.where(amag > 0, f * np.abs(ax) / amag, f)
        fy_share = np.where(amag > 0, f * np.abs(ay) / amag, f)
    u_new_rest = static(ax, fx_share)
    v_new = static(ay, np.where(moving, 0.0, fy_share) + np.where(moving, 0.0, 0.0))
    # across a moving parcel's path: eq. 39 with the friction share 0 of the along-path
    # friction (the whole |F_G| is used up along the motion)
    u_new = np.where(moving, u_new_moving, u_new_rest)
    v_new = np.where(moving, dt * ay, v_new)
    return u_new[:, None] * ex + v_new[:, None] * ey


@dataclass
class ExternalForces:
    """Parameters of the external forces on the ice (per unit area, N/m^2).

    Parameters
    ----------
    water_drag_coefficient : float or None
        Constant C_w of eqs. 31-32 (paper's Fig. 3 case: 0.02). ``None`` to
        derive it from ``manning_n`` and the local depth.
    manning_n : float or None
        Manning's n of the ice underside, s/m^(1/3) (Table I: 0.02-0.06).
    wind_velocity : tuple of float
        Uniform wind (W_x, W_y) at 10 m, m/s (eqs. 29-30).
    wind_drag_coefficient : float
        C_a, dimensionless (typical 0.001-0.002).
    bed_friction_coefficient : float
        tan(phi_b) of eq. 37 (>= 0).
    rho_water, rho_air, rho_ice, g : float
        Densities (kg/m^3) and gravity (m/s^2).
    """

    water_drag_coefficient: float | None = 0.02
    manning_n: float | None = None
    wind_velocity: tuple[float, float] = (0.0, 0.0)
    wind_drag_coefficient: float = 0.0015
    bed_friction_coefficient: float = 0.0
    rho_water: float = RHO_WATER
    rho_air: float = RHO_AIR
    rho_ice: float = RHO_ICE
    g: float = GRAVITY

    def __post_init__(self) -> None:
        if self.water_drag_coefficient is None and self.manning_n is None:
            raise ValueError(
                "water_drag_coefficient = None and manning_n = None; give one of them "
                "(a constant C_w > 0, or Manning's n_i > 0)"
            )
        if self.water_drag_coefficient is not None:
            check_positive("water_drag_coefficient", self.water_drag_coefficient, allow_zero=True)
        if self.manning_n is not None:
            check_positive("manning_n", self.manning_n)
        check_positive("wind_drag_coefficient", self.wind_drag_coefficient, allow_zero=True)
        check_positive("bed_friction_coefficient", self.bed_friction_coefficient, allow_zero=True)
        for name in ("rho_water", "rho_air", "rho_ice", "g"):
            check_positive(name, getattr(self, name))
        w = tuple(float(c) for c in self.wind_velocity)
        if len(w) != 2 or not all(np.isfinite(w)):
            raise ValueError(f"wind_velocity = {self.wind_velocity!r}; must be two finite numbers")
        self.wind_velocity = w

    def drag_coefficient(self, depth: np.ndarray) -> np.ndarray:
        """C_w at each parcel: the constant, or from Manning's n and the depth."""
        depth = np.asarray(depth, dtype=np.float64)
        if self.water_drag_coefficient is not None:
            return np.full(depth.shape, float(self.water_drag_coefficient))
        return drag_coefficient_from_manning(self.manning_n, depth)

    def non_drag(self, density: np.ndarray, concentration: np.ndarray, deta_dx: np.ndarray,
                 deta_dy: np.ndarray) -> np.ndarray:
        """Wind drag plus gravity per unit area (eqs. 29-30, 33-34), N/m^2, shape (n, 2)."""
        n = np.asarray(density).shape[0]
        wind = np.broadcast_to(np.asarray(self.wind_velocity), (n, 2))
        f = gravity(density, deta_dx, deta_dy, self.g)
        if self.wind_drag_coefficient > 0 and any(self.wind_velocity):
            f = f + wind_drag(concentration, wind, self.wind_drag_coefficient, self.rho_air)
        return f


def zigzag_damping(velocity_all: np.ndarray, mass_all: np.ndarray, density_all: np.ndarray,
                   geometry: PairGeometry, rate: float) -> np.ndarray:
    """Damping of parcel-to-parcel velocity modes (reading notes, pitfall 2), m/s^2.

    ``a_k = rate * sum_j (m_j W_kj / M_k) (V_j - V_k)`` over the pairs (ghosts
    included). Eqs. 25-28 cannot see a velocity that alternates from parcel to
    parcel (the differences of the two neighbours on either side cancel), so
    the viscous stress never damps it. This term relaxes each velocity towards
    the kernel average of its neighbours at ``rate`` (1/s). It is pairwise
    symmetric (conserves momentum without ghosts), vanishes for a uniform
    velocity and at rest (it does not change a static jam), and on a smooth
    field acts as a diffusivity of about ``rate l^2 / 4`` (10 m^2/s for
    l = 50 m, rate = 1/60 s), small beside the ice viscosity. Not in the paper.

    Parameters
    ----------
    velocity_all : ndarray, (n_total, 2)
        Velocities of real parcels and ghosts, m/s.
    mass_all, density_all : ndarray, (n_total,)
        m (kg) and M (kg/m^2).
    geometry : PairGeometry
        Pairs with the symmetrised kernel.
    rate : float
        1/tau, 1/s (0 = off).
    """
    n = geometry.n_real
    if rate == 0 or len(geometry) == 0:
        return np.zeros((n, 2))
    g = geometry
    rho = density_all[:n]
    v = np.asarray(velocity_all, dtype=np.float64)
    m = np.asarray(mass_all, dtype=np.float64)
    if getattr(g, "backend", "numpy") == "numba":
        from riverice.sph import _compiled

        weight, mvx, mvy = _compiled.scatter_weighted_vector(
            g.i, g.j, g.w, m, m * v[:, 0], m * v[:, 1], g.n_total)
        out = np.empty((n, 2))
        for c, mv in enumerate((mvx, mvy)):
            out[:, c] = mv[:n] - v[:n, c] * weight[:n]
    else:  # numpy reference path
        i, j = g.i, g.j
        dv = v[j] - v[i]
        out = np.empty((n, 2))
        for c in range(2):
            t = dv[:, c] * g.w
            out[:, c] = g.scatter(m[j] * t, -m[i] * t)
    return rate * out / rho[:, None]
