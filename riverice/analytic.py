"""Closed-form solutions used to verify the simulator (SI units throughout).

* Free drift of one parcel in a uniform current: eq. 19 with the water drag of
  eqs. 31-32 (``k = rho C_w / (rho_i t)``), solved exactly.
* The static jam without bank friction: eq. 46 and its solution eq. 47, with
  the jam length and toe thickness fixed by ice-volume bookkeeping; and eq. 46
  solved with a stress-free head (:func:`jam_free_head_eq47`), which eq. 47's
  ``t(0) = t_io`` at N_max is not.
* The static jam with bank friction: eqs. 48-49 (Pariset & Hausser), again
  with the jam length from the ice volume.

Coordinates: the current flows towards +x; ``x_j`` is the distance from the jam
head (its upstream end, the "leading edge" of eq. 47 where ``t = t_io``)
towards the boom, where the jam's toe rests.

A note on eq. 46. As printed, ``F_wx = rho C_w V_wx^2`` has no concentration
factor, while the drag of eq. 1 is ``N rho C_w |V_w - V| (V_w - V)``. Eq. 47
follows from eq. 46 only with ``F_wx = N_max rho C_w V^2`` (the factor N_max
then cancels against ``R_x = -d(P N_max t)/dx``); with the printed ``F_wx`` the
slope of ``t^2`` would be larger by 1/N_max. The simulator uses the drag of
eq. 1, so eq. 47 as printed is the consistent target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from riverice.constants import GRAVITY, RHO_ICE, RHO_WATER
from riverice.laws.strength import passive_coefficient
from riverice.validation import check_choice, check_floating_ice, check_positive, check_range

# --------------------------------------------------------------------- free drift


def free_drift_coefficient(
    c_w: float, thickness: float, rho_water: float = RHO_WATER, rho_ice: float = RHO_ICE
) -> float:
    """Drag coefficient k of ``dV/dt = k |V_w - V| (V_w - V)``, 1/m.

    From eq. 19 with ``M = rho_i N t`` and the water drag of eqs. 31-32,
    ``F_w = N rho C_w |V_w - V| (V_w - V)``: the concentration cancels and
    ``k = rho C_w / (rho_i t)``.

    Parameters
    ----------
    c_w : float
        Water drag coefficient C_w, dimensionless.
    thickness : float
        Ice thickness t, m.
    rho_water, rho_ice : float
        rho and rho_i, kg/m^3.
    """
    c_w = check_positive("c_w", c_w)
    thickness = check_positive("thickness", thickness)
    rho_water, rho_ice, _ = check_floating_ice(rho_water, rho_ice)
    return rho_water * c_w / (rho_ice * thickness)


def _relative_velocity(v0, v_water):
    v0 = np.asarray(v0, dtype=np.float64)
    vw = np.asarray(v_water, dtype=np.float64)
    u0 = vw - v0
    mag = np.abs(u0) if u0.ndim == 0 else np.linalg.norm(u0, axis=-1)
    return vw, u0, mag


def free_drift_velocity(time: ArrayLike, v0: ArrayLike, v_water: ArrayLike,
                        k: float) -> np.ndarray:
    """Exact velocity of a free-drifting parcel, m/s (eqs. 19 and 31-32 without ice stress).

    With ``u = V_w - V``, ``du/dt = -k |u| u`` keeps the direction of u and
    gives ``|u|(t) = |u0| / (1 + k |u0| t)``, so

        V(t) = V_w - (V_w - V_0) / (1 + k |V_w - V_0| t).

    This holds for V_0 < V_w (the parcel is accelerated) and V_0 > V_w (it is
    braked) alike, and in 1-D or 2-D.

    Parameters
    ----------
    time : float or ndarray, shape (m,)
        Times since the start, s (>= 0).
    v0, v_water : float or ndarray, shape (d,)
        Initial parcel velocity and (uniform, steady) current velocity, m/s.
        Scalars give the 1-D solution.
    k : float
        Coefficient of :func:`free_drift_coefficient`, 1/m.

    Returns
    -------
    ndarray
        Shape ``time.shape + v0.shape``.
    """
    k = check_positive("k", k)
    t = np.asarray(time, dtype=np.float64)
    vw, u0, mag = _relative_velocity(v0, v_water)
    denom = 1.0 + k * np.multiply.outer(t, mag)
    if u0.ndim == 0:
        return vw - u0 / denom
    return vw - u0 / denom[..., None]


def free_drift_position(time: ArrayLike, v0: ArrayLike, v_water: ArrayLike, k: float,
                        x0: ArrayLike = 0.0) -> np.ndarray:
    """Exact position of a free-drifting parcel, m (time integral of :func:`free_drift_velocity`).

        x(t) = x_0 + V_w t - (u0 / |u0|) ln(1 + k |u0| t) / k,   u0 = V_w - V_0

    (``x_0 + V_w t`` when V_0 = V_w).

    Parameters
    ----------
    time : float or ndarray, shape (m,)
        Times since the start, s.
    v0, v_water : float or ndarray, shape (d,)
        Initial parcel velocity and current velocity, m/s.
    k : float
        Coefficient of :func:`free_drift_coefficient`, 1/m.
    x0 : float or ndarray, shape (d,)
        Initial position, m.
    """
    k = check_positive("k", k)
    t = np.asarray(time, dtype=np.float64)
    vw, u0, mag = _relative_velocity(v0, v_water)
    x0 = np.asarray(x0, dtype=np.float64)
    if u0.ndim == 0:
        unit = np.sign(u0)
    else:
        unit = np.divide(u0, mag[..., None], out=np.zeros_like(u0), where=mag[..., None] > 0)
    lag = np.log1p(k * np.multiply.outer(t, mag)) / k
    if u0.ndim == 0:
        return x0 + vw * t - unit * lag
    return x0 + np.multiply.outer(t, vw) - unit * lag[..., None]


# --------------------------------------------------------------------- ice volume


def ice_volume_per_width(concentration: float, thickness: float, length: float) -> float:
    """Ice volume per unit channel width, ``N t L``, m^2 (m^3 of solid ice per m of width).

    Mass conservation (eq. 2) keeps the integral of ``N t`` along a uniform
    channel constant: it is the same before the ice drifts and in the jam.
    """
    return (
        check_range("concentration", concentration, 0.0, 1.0, low_open=True)
        * check_positive("thickness", thickness)
        * check_positive("length", length)
    )


# --------------------------------------------------------------------- eq. 47


def eq47_slope(
    *,
    v_water: float,
    c_w: float,
    friction_angle_deg: float = 46.0,
    rest_stress_factor: float = 1.0,
    rho_water: float = RHO_WATER,
    rho_ice: float = RHO_ICE,
    gravity: float = GRAVITY,
) -> float:
    """Slope ``a = d(t^2)/dx_j`` of the static jam of eq. 47, m.

    ``a = 2 rho C_w V^2 / (c tan^2(pi/4 + phi/2) (1 - rho_i/rho) rho_i g)``.

    ``c`` (``rest_stress_factor``) is the rest stress in units of the ice
    strength, ``sigma_xx = -c P``: c = 1 is eq. 47 (the plastic rest stress);
    c = 1/2 is what Hibler's law with a viscosity cap relaxes to
    (``-P/2``, docs/theory.rst, "The factor of P"), giving ``t^2 = t_io^2 + 4 rho C_w V^2 x/K``.
    """
    v_water = check_positive("v_water", v_water, allow_zero=True)
    c_w = check_positive("c_w", c_w)
    c = check_positive("rest_stress_factor", rest_stress_factor)
    rho_water, rho_ice, gravity = check_floating_ice(rho_water, rho_ice, gravity)
    kp = passive_coefficient(
        check_range("friction_angle_deg", friction_angle_deg, 0, 90, low_open=True, high_open=True)
    )
    return (
        2.0
        * rho_water
        * c_w
        * v_water**2
        / (c * kp * (1.0 - rho_ice / rho_water) * rho_ice * gravity)
    )


def jam_thickness_eq47(x_j: ArrayLike, *, t_io: float, v_water: float, c_w: float,
                       **params) -> np.ndarray:
    """Static jam thickness of eq. 47, m.

    ``t(x_j) = (t_io^2 + a x_j)^(1/2)``, ``a`` from :func:`eq47_slope` (which
    takes the remaining keyword ``params``: friction_angle_deg,
    rest_stress_factor, rho_water, rho_ice, gravity).

    Parameters
    ----------
    x_j : float or ndarray
        Distance from the jam head (t = t_io) towards the boom, m (>= 0).
    t_io : float
        Single-layer ice thickness, m.
    v_water, c_w : float
        Current velocity (m/s) and water drag coefficient.
    """
    t_io = check_positive("t_io", t_io)
    a = eq47_slope(v_water=v_water, c_w=c_w, **params)
    x = np.asarray(x_j, dtype=np.float64)
    if np.any(~(x >= 0)):
        k = int(np.flatnonzero(~(np.atleast_1d(x) >= 0))[0])
        raise ValueError(f"x_j[{k}] = {np.atleast_1d(x)[k].item()!r} m; allowed: distances >= 0 "
                         "from the jam head towards the boom")
    return np.sqrt(t_io**2 + a * x)


def jam_length_eq47(
    ice_per_width: float,
    *,
    t_io: float,
    v_water: float,
    c_w: float,
    max_concentration: float = 0.6,
    **params,
) -> tuple[float, float]:
    """Length (m) and toe thickness (m) of the eq. 47 jam holding a given ice volume.

    The jam is at N = N_max, so ``N_max int_0^L t dx = ice_per_width``. With
    ``t^2 = t_io^2 + a x``, ``int_0^L t dx = 2 ((t_io^2 + a L)^(3/2) - t_io^3) / (3a)``,
    hence ``t_toe^3 = t_io^3 + 1.5 a V`` (V = ice_per_width / N_max) and
    ``L = (t_toe^2 - t_io^2) / a``.

    Parameters
    ----------
    ice_per_width : float
        Ice volume per unit width, ``int N t dx``, m^2 (see
        :func:`ice_volume_per_width`; 540 m^2 for the paper's Fig. 3 case).
    t_io, v_water, c_w : float
        As in :func:`jam_thickness_eq47`.
    max_concentration : float
        N_max, the concentration in the jam.
    **params
        Passed to :func:`eq47_slope`.

    Returns
    -------
    (float, float)
        ``(L, t_toe)``.
    """
    vol = check_positive("ice_per_width", ice_per_width)
    n_max = check_range("max_concentration", max_concentration, 0.0, 1.0, low_open=True)
    t_io = check_positive("t_io", t_io)
    a = eq47_slope(v_water=v_water, c_w=c_w, **params)
    t_toe = (t_io**3 + 1.5 * a * vol / n_max) ** (1.0 / 3.0)
    return (t_toe**2 - t_io**2) / a, t_toe


@dataclass(frozen=True)
class FreeHeadJam:
    """The frictionless static jam with a stress-free head (see :func:`jam_free_head_eq47`).

    Attributes
    ----------
    length : float
        Jam length L, head to boom, m.
    head_length : float
        Length x_c of the head zone (N < N_max, t = t_io), m.
    toe_thickness : float
        Thickness at the boom, m.
    slope : float
        ``a`` of eq. 47 (:func:`eq47_slope`), m.
    t_io : float
        Single-layer thickness, m.
    max_concentration : float
        N_max.
    exponent : float
        j of eq. 7.
    """

    length: float
    head_length: float
    toe_thickness: float
    slope: float
    t_io: float
    max_concentration: float
    exponent: float

    def thickness(self, x_j: ArrayLike) -> np.ndarray:
        """Thickness at ``x_j`` (m from the head, clipped to [0, L]), m."""
        x = np.clip(np.asarray(x_j, dtype=np.float64), 0.0, self.length)
        return np.sqrt(self.t_io**2 + self.slope * np.maximum(x - self.head_length, 0.0))

    def concentration(self, x_j: ArrayLike) -> np.ndarray:
        """Concentration N at ``x_j`` (m from the head, clipped to [0, L])."""
        x = np.clip(np.asarray(x_j, dtype=np.float64), 0.0, self.length)
        frac = np.minimum(x / self.head_length, 1.0)
        return self.max_concentration * frac ** (1.0 / self.exponent)


def jam_free_head_eq47(
    ice_per_width: float,
    *,
    t_io: float,
    v_water: float,
    c_w: float,
    max_concentration: float = 0.6,
    exponent: float = 15.0,
    **params,
) -> FreeHeadJam:
    """Eq. 46 solved with a stress-free jam head instead of eq. 47's ``t(0) = t_io`` at N_max.

    Eq. 47 starts at the head with ``t = t_io`` and ``N = N_max``, i.e. with the
    internal stress ``P N_max t_io`` (eq. 7) already there, and nothing upstream
    to balance it. At a free head (no ice upstream, as in Fig. 3) the stress
    must vanish; eq. 7's factor ``(N/N_max)^j`` lets it: in a head zone the ice
    stays one layer thick (``t = t_io``) below the cap, and eq. 46 with the
    drag of eq. 1 (``F = N rho C_w V^2``) and ``R_x = -d(P N t)/dx`` gives
    ``(N/N_max)^j = x_j / x_c`` with ``x_c = (j + 1) t_io^2 / (j a)`` (a of
    :func:`eq47_slope`). Beyond x_c the jam is eq. 47 shifted by x_c:
    ``t^2 = t_io^2 + a (x_j - x_c)``. The head zone holds the ice volume
    ``N_max t_io^3 / a`` per width (whatever j), so
    ``t_toe^3 = 1.5 a V / N_max - t_io^3 / 2`` (V = ice_per_width) and
    ``L = x_c + (t_toe^2 - t_io^2) / a``. A volume below ``N_max t_io^3 / a``
    is all head zone, ``L = x_c (V a / (N_max t_io^3))^(j / (j + 1))``.

    The head zone does not shrink with the parcel size: its length x_c is
    physical (13.5 m for the paper's V = 0.6 m/s, C_w = 0.02, t_io = 0.2 m,
    phi = 46 deg, j = 15), so a converging simulation tends to this solution, not to
    eq. 47; they differ by about ``x_c / L`` (verification/fig3_static_jam.py).

    Parameters
    ----------
    ice_per_width : float
        Ice volume per unit width, ``int N t dx``, m^2.
    t_io, v_water, c_w : float
        As in :func:`jam_thickness_eq47` (m, m/s, dimensionless).
    max_concentration : float
        N_max, in (0, 1].
    exponent : float
        j of eq. 7, > 0.
    **params
        Passed to :func:`eq47_slope` (friction_angle_deg, rest_stress_factor,
        rho_water, rho_ice, gravity).

    Returns
    -------
    FreeHeadJam
    """
    vol = check_positive("ice_per_width", ice_per_width)
    n_max = check_range("max_concentration", max_concentration, 0.0, 1.0, low_open=True)
    t_io = check_positive("t_io", t_io)
    j = check_positive("exponent", exponent)
    a = eq47_slope(v_water=v_water, c_w=c_w, **params)
    x_c = (j + 1.0) * t_io**2 / (j * a)
    head_volume = n_max * t_io**3 / a
    if vol <= head_volume:
        length = x_c * (vol / head_volume) ** (j / (j + 1.0))
        return FreeHeadJam(length, x_c, t_io, a, t_io, n_max, j)
    t_toe = (1.5 * a * vol / n_max - 0.5 * t_io**3) ** (1.0 / 3.0)
    return FreeHeadJam(x_c + (t_toe**2 - t_io**2) / a, x_c, t_toe, a, t_io, n_max, j)


# --------------------------------------------------------------------- eqs. 48-49


def pariset_hausser_coefficients(
    friction_angle_deg: float = 46.0, concentration: float = 0.6
) -> tuple[float, float]:
    """``(mu_1, mu_2)`` of eqs. 48-49: ``mu_1 = tan phi (1 - sin phi)``,
    ``mu_2 = N tan phi (1 + sin phi)`` (0.29 and 1.068 for phi = 46 deg, N = 0.6).
    """
    phi = math.radians(
        check_range("friction_angle_deg", friction_angle_deg, 0, 90, low_open=True, high_open=True)
    )
    n = check_range("concentration", concentration, 0.0, 1.0, low_open=True)
    return math.tan(phi) * (1.0 - math.sin(phi)), n * math.tan(phi) * (1.0 + math.sin(phi))


def equilibrium_thickness_eq49(
    *,
    width: float,
    v_water: float,
    c_w: float,
    concentration: float = 0.6,
    friction_angle_deg: float = 46.0,
    rho_water: float = RHO_WATER,
    rho_ice: float = RHO_ICE,
    gravity: float = GRAVITY,
) -> float:
    """Equilibrium jam thickness of eq. 49, m.

    ``t_eq = (B N C_w V^2 / (g mu_2 (rho_i/rho)(1 - rho_i/rho)))^(1/2)``; with
    ``mu_2 = N tan phi (1 + sin phi)`` the concentration N cancels.
    """
    b = check_positive("width", width)
    v_water = check_positive("v_water", v_water, allow_zero=True)
    c_w = check_positive("c_w", c_w)
    _, mu2 = pariset_hausser_coefficients(friction_angle_deg, concentration)
    rho_water, rho_ice, gravity = check_floating_ice(rho_water, rho_ice, gravity)
    s = rho_ice / rho_water
    return math.sqrt(b * concentration * c_w * v_water**2 / (gravity * mu2 * s * (1.0 - s)))


def jam_thickness_eq48(
    x_j: ArrayLike,
    *,
    width: float,
    v_water: float,
    c_w: float,
    concentration: float = 0.6,
    friction_angle_deg: float = 46.0,
    head_thickness: float = 0.0,
    **params,
) -> np.ndarray:
    """Jam thickness with bank friction, eq. 48 (Pariset & Hausser), m.

    ``t(x_j) = t_eq (1 - exp(-2 mu_1 x_j / B))^(1/2)`` with t_eq of eq. 49
    (``params``: rho_water, rho_ice, gravity). It solves
    ``d(t^2)/dx_j = (2 mu_1 / B)(t_eq^2 - t^2)`` with t = 0 at the head (the
    continuum assumption: not limited by t_io).

    ``head_thickness`` t_h (m, default 0 = eq. 48 as printed) starts the same
    equation from t = t_h at the head instead, as eq. 47 starts from t_io:
    ``t^2 = t_eq^2 - (t_eq^2 - t_h^2) exp(-2 mu_1 x_j / B)`` (a diagnostic for
    a jam that cannot be thinner than its single layer).
    """
    mu1, _ = pariset_hausser_coefficients(friction_angle_deg, concentration)
    t_eq = equilibrium_thickness_eq49(
        width=width,
        v_water=v_water,
        c_w=c_w,
        concentration=concentration,
        friction_angle_deg=friction_angle_deg,
        **params,
    )
    x = np.asarray(x_j, dtype=np.float64)
    th = check_positive("head_thickness", head_thickness, allow_zero=True)
    if th == 0.0:
        return t_eq * np.sqrt(-np.expm1(-2.0 * mu1 * x / width))
    return np.sqrt(t_eq**2 - (t_eq**2 - th**2) * np.exp(-2.0 * mu1 * x / width))


def jam_length_eq48(
    ice_per_width: float,
    *,
    width: float,
    v_water: float,
    c_w: float,
    concentration: float = 0.6,
    friction_angle_deg: float = 46.0,
    **params,
) -> tuple[float, float]:
    """Length (m) and toe thickness (m) of the eq. 48 jam holding a given ice volume.

    With ``c = 2 mu_1 / B`` and ``u = (1 - exp(-c x))^(1/2)``,
    ``int_0^L t dx = (2 t_eq / c)(artanh u_L - u_L)``, evaluated in the
    overflow-free form ``artanh u = ln(1 + u) + c L / 2``. It is set equal to
    ``ice_per_width / N`` and solved for L (bracketed root).

    Raises
    ------
    ValueError
        For ``v_water <= 0`` (no current, no jam: the length would be unbounded) and
        the checks of :func:`equilibrium_thickness_eq49`.
    """
    vol = check_positive("ice_per_width", ice_per_width) / concentration
    if not v_water > 0:
        raise ValueError(f"v_water = {v_water!r} m/s; allowed: a current > 0 (without one "
                         "the ice is not pushed into a jam and eq. 48 has no finite length)")
    mu1, _ = pariset_hausser_coefficients(friction_angle_deg, concentration)
    c = 2.0 * mu1 / check_positive("width", width)
    t_eq = equilibrium_thickness_eq49(
        width=width,
        v_water=v_water,
        c_w=c_w,
        concentration=concentration,
        friction_angle_deg=friction_angle_deg,
        **params,
    )
    scale = 2.0 * t_eq / c

    def excess(length: float) -> float:
        u = math.sqrt(-math.expm1(-c * length))
        return scale * (math.log1p(u) + 0.5 * c * length - u) - vol

    hi = 2.0 * (vol / scale + 1.0) / c
    while excess(hi) < 0.0:  # pragma: no cover - the bound above already suffices
        hi *= 2.0
    length = brentq(excess, 0.0, hi, xtol=1e-12, rtol=4 * np.finfo(float).eps)
    return length, t_eq * math.sqrt(-math.expm1(-c * length))


# --------------------------------------------------------------------- whole profile


@dataclass(frozen=True)
class JamProfile:
    """A static jam profile sampled along the channel.

    Attributes
    ----------
    x : ndarray
        Channel coordinate (current towards +x), m.
    thickness : ndarray
        Ice thickness, m (0 where there is open water).
    concentration : ndarray
        Concentration N (0 outside the jam).
    head : float
        Coordinate of the jam head (upstream end), m.
    toe : float
        Coordinate of the toe (the boom), m.
    length : float
        ``toe - head``, m.
    toe_thickness : float
        Thickness at the boom, m.
    ice_per_width : float
        Ice volume per unit width held by the jam, m^2.
    theory : str
        ``"eq47"`` or ``"eq48"``.
    """

    x: np.ndarray
    thickness: np.ndarray
    concentration: np.ndarray
    head: float
    toe: float
    length: float
    toe_thickness: float
    ice_per_width: float
    theory: str

    def in_jam(self) -> np.ndarray:
        """Boolean mask of the samples inside the jam (head <= x <= toe)."""
        return (self.x >= self.head) & (self.x <= self.toe)


JAM_THEORIES: tuple[str, ...] = ("eq47", "eq48")
"""Allowed ``theory`` names of :func:`static_jam_profile`."""


def static_jam_profile(
    x: ArrayLike,
    *,
    boom_x: float,
    ice_per_width: float,
    v_water: float,
    c_w: float,
    theory: str = "eq47",
    t_io: float | None = None,
    width: float | None = None,
    max_concentration: float = 0.6,
    friction_angle_deg: float = 46.0,
    **params,
) -> JamProfile:
    """The static jam held by a boom, sampled at channel coordinates ``x``.

    The jam's toe rests on the boom at ``boom_x`` and its head lies upstream at
    ``boom_x - L``; L (and the toe thickness) come from the ice volume
    (:func:`jam_length_eq47` or :func:`jam_length_eq48`). Upstream of the head
    and downstream of the boom the channel is open water (thickness 0).

    Parameters
    ----------
    x : ndarray
        Channel coordinates, m (current towards +x).
    boom_x : float
        Boom position, m.
    ice_per_width : float
        Ice volume per unit width, m^2.
    v_water, c_w : float
        Current (m/s) and drag coefficient.
    theory : {"eq47", "eq48"}
        Without bank friction (eq. 47; needs ``t_io``) or with it (eqs. 48-49;
        needs ``width``).
    t_io, width : float
        Single-layer thickness (m) and channel width (m), as needed.
    max_concentration : float
        Concentration in the jam.
    friction_angle_deg : float
        phi, degrees.
    **params
        rho_water, rho_ice, gravity (and rest_stress_factor for eq. 47).
    """
    check_choice("theory", theory, JAM_THEORIES)
    xs = np.asarray(x, dtype=np.float64)
    if theory == "eq47":
        if t_io is None:
            raise ValueError("t_io = None: theory 'eq47' needs the single-layer thickness t_io")
        length, t_toe = jam_length_eq47(
            ice_per_width,
            t_io=t_io,
            v_water=v_water,
            c_w=c_w,
            max_concentration=max_concentration,
            friction_angle_deg=friction_angle_deg,
            **params,
        )

        def thick(xj):
            return jam_thickness_eq47(
                xj,
                t_io=t_io,
                v_water=v_water,
                c_w=c_w,
                friction_angle_deg=friction_angle_deg,
                **params,
            )
    else:
        if width is None:
            raise ValueError("width = None: theory 'eq48' needs the channel width B")
        length, t_toe = jam_length_eq48(
            ice_per_width,
            width=width,
            v_water=v_water,
            c_w=c_w,
            concentration=max_concentration,
            friction_angle_deg=friction_angle_deg,
            **params,
        )

        def thick(xj):
            return jam_thickness_eq48(
                xj,
                width=width,
                v_water=v_water,
                c_w=c_w,
                concentration=max_concentration,
                friction_angle_deg=friction_angle_deg,
                **params,
            )

    head = float(boom_x) - length
    inside = (xs >= head) & (xs <= boom_x)
    t = np.where(inside, thick(np.clip(xs - head, 0.0, length)), 0.0)
    return JamProfile(
        x=xs,
        thickness=t,
        concentration=np.where(inside, max_concentration, 0.0),
        head=head,
        toe=float(boom_x),
        length=length,
        toe_thickness=t_toe,
        ice_per_width=float(ice_per_width),
        theory=theory,
    )
