"""Analytical solutions: free drift (eqs. 19, 31-32), static jam eq. 47, Pariset & Hausser 48-49."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

from riverice import analytic as A
from riverice.laws import ViscousPlasticLaw

PAPER = dict(t_io=0.2, v_water=0.6, c_w=0.02)
PAPER_VOLUME = A.ice_volume_per_width(0.6, 0.2, 4500.0)


# --------------------------------------------------------------------- free drift


def test_free_drift_coefficient():
    assert A.free_drift_coefficient(0.02, 0.2) == pytest.approx(1000 * 0.02 / (917 * 0.2))
    with pytest.raises(ValueError, match="thickness"):
        A.free_drift_coefficient(0.02, 0.0)


@pytest.mark.parametrize("v0", [0.0, 0.3, 0.6, 1.5, -0.4], ids=lambda v: f"v0={v}")
def test_free_drift_1d_against_solve_ivp(v0):
    vw, k = 0.6, A.free_drift_coefficient(0.02, 0.2)
    times = np.linspace(0.0, 600.0, 61)

    def rhs(_t, y):
        return [y[1], k * abs(vw - y[1]) * (vw - y[1])]

    sol = solve_ivp(rhs, (0, times[-1]), [10.0, v0], t_eval=times, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(A.free_drift_velocity(times, v0, vw, k), sol.y[1], atol=1e-9)
    np.testing.assert_allclose(A.free_drift_position(times, v0, vw, k, x0=10.0), sol.y[0],
                               atol=1e-7)


@given(
    v0=st.lists(st.floats(-2, 2), min_size=2, max_size=2),
    vw=st.lists(st.floats(-2, 2), min_size=2, max_size=2),
    k=st.floats(1e-3, 1.0),
)
def test_free_drift_2d_against_solve_ivp(v0, vw, k):
    """The 2-D closed-form free drift matches a tight numerical solution of the drag ODE."""
    vw_a = np.array(vw)
    times = np.linspace(0.0, 50.0, 11)

    def rhs(_t, y):
        u = vw_a - y[2:]
        return [*y[2:], *(k * np.linalg.norm(u) * u)]

    sol = solve_ivp(rhs, (0, 50.0), [1.0, -2.0, *v0], t_eval=times, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(A.free_drift_velocity(times, v0, vw, k), sol.y[2:].T, atol=1e-7)
    np.testing.assert_allclose(A.free_drift_position(times, v0, vw, k, x0=[1.0, -2.0]),
                               sol.y[:2].T, atol=1e-6)


def test_free_drift_limits():
    k = 0.1
    assert A.free_drift_velocity(1e9, 0.0, 0.6, k) == pytest.approx(0.6, abs=1e-8)
    assert A.free_drift_position(100.0, 0.6, 0.6, k) == pytest.approx(60.0)
    # a braked parcel (V0 > Vw) stays faster than the current and travels further
    assert A.free_drift_position(100.0, 1.0, 0.6, k) > 60.0 > A.free_drift_position(
        100.0, 0.0, 0.6, k)


# --------------------------------------------------------------------- eq. 47


def test_eq47_satisfies_eq46():
    """d(P N_max t)/dx_j = N_max rho C_w V^2 with P of eq. 7 (the law's ice_strength)."""
    law = ViscousPlasticLaw()
    x = np.linspace(0.0, 800.0, 4001)
    t = A.jam_thickness_eq47(x, **PAPER)
    assert t[0] == pytest.approx(0.2)
    resistance = law.ice_strength(t, np.full_like(t, 0.6)) * 0.6 * t
    drag = 0.6 * 1000.0 * 0.02 * 0.6**2
    np.testing.assert_allclose(np.gradient(resistance, x)[1:-1], drag, rtol=1e-6)


def test_eq47_closed_form_slope():
    kp = math.tan(math.radians(45 + 23)) ** 2
    a = 2 * 1000 * 0.02 * 0.36 / (kp * 0.083 * 917 * 9.81)
    assert A.eq47_slope(v_water=0.6, c_w=0.02) == pytest.approx(a, rel=1e-12)
    assert A.eq47_slope(v_water=0.6, c_w=0.02, rest_stress_factor=0.5) == pytest.approx(2 * a)


def test_eq47_paper_case_length_and_toe():
    """PAPER_NOTES: roughly 820 m with about 1.6 m at the boom (540 m^2 of ice per metre)."""
    assert PAPER_VOLUME == pytest.approx(540.0)
    length, toe = A.jam_length_eq47(PAPER_VOLUME, **PAPER)
    assert length == pytest.approx(820.0, rel=0.01)
    assert toe == pytest.approx(1.6, rel=0.02)
    assert toe == pytest.approx(float(A.jam_thickness_eq47(length, **PAPER)))
    # the plain capped law's rest stress -P/2 (pitfall 1): about 655 m, about 20 % shorter
    short, _ = A.jam_length_eq47(PAPER_VOLUME, rest_stress_factor=0.5, **PAPER)
    assert short == pytest.approx(655.0, rel=0.01)
    assert 0.75 < short / length < 0.85


@given(
    vol=st.floats(1.0, 5000.0),
    t_io=st.floats(0.05, 2.0),
    v=st.floats(0.05, 3.0),
    c_w=st.floats(1e-3, 0.1),
    n_max=st.floats(0.2, 1.0),
    phi=st.floats(20.0, 60.0),
)
def test_eq47_volume_bookkeeping_closes(vol, t_io, v, c_w, n_max, phi):
    """The eq. 47 jam length holds exactly the given ice volume (quadrature of N_max t)."""
    length, toe = A.jam_length_eq47(vol, t_io=t_io, v_water=v, c_w=c_w, max_concentration=n_max,
                                    friction_angle_deg=phi)
    integral, _ = quad(lambda x: float(A.jam_thickness_eq47(
        x, t_io=t_io, v_water=v, c_w=c_w, friction_angle_deg=phi)), 0.0, length)
    assert n_max * integral == pytest.approx(vol, rel=1e-7)
    assert toe >= t_io


def test_static_jam_profile_eq47_along_channel():
    x = np.linspace(0.0, 5000.0, 50001)
    prof = A.static_jam_profile(x, boom_x=4500.0, ice_per_width=PAPER_VOLUME, theory="eq47",
                                **PAPER)
    assert prof.toe == 4500.0 and prof.head == pytest.approx(4500.0 - prof.length)
    assert np.all(prof.thickness[x < prof.head - 1e-9] == 0)
    assert np.all(prof.thickness[x > 4500.0] == 0)
    inside = prof.in_jam()
    first = np.argmax(inside)
    assert prof.thickness[first] == pytest.approx(
        float(A.jam_thickness_eq47(x[first] - prof.head, **PAPER)), rel=1e-12)
    assert 0.2 <= prof.thickness[inside].min() < 0.201
    assert prof.thickness[inside].max() == pytest.approx(prof.toe_thickness, rel=1e-6)
    # the ice volume along the channel is the volume we put in
    assert np.trapezoid(prof.concentration * prof.thickness, x) == pytest.approx(540.0, rel=2e-3)
    with pytest.raises(ValueError, match="t_io"):
        A.static_jam_profile(x, boom_x=4500.0, ice_per_width=540.0, v_water=0.6, c_w=0.02)
    with pytest.raises(ValueError, match="theory"):
        A.static_jam_profile(x, boom_x=4500.0, ice_per_width=540.0, v_water=0.6, c_w=0.02,
                             t_io=0.2, theory="eq99")


def test_free_head_jam_satisfies_eq46_with_zero_stress_at_the_head():
    """d(P N t)/dx_j = N rho C_w V^2 (eq. 46, eq. 1 drag), P of eq. 7, P N t = 0 at the head."""
    law = ViscousPlasticLaw()
    jam = A.jam_free_head_eq47(72.0, **PAPER)
    x = np.linspace(0.0, jam.length, 200001)
    t, n = jam.thickness(x), jam.concentration(x)
    resistance = law.ice_strength(t, n) * n * t
    assert resistance[0] == 0.0
    # eq. 47's head carries P N_max t_io, which the free head reaches at x_c
    assert float(law.ice_strength(0.2, 0.6) * 0.6 * 0.2) == pytest.approx(
        float(np.interp(jam.head_length, x, resistance)), rel=1e-9)
    drag = n * 1000.0 * 0.02 * 0.6**2
    inner = (x > 1.0) & (np.abs(x - jam.head_length) > 0.05) & (x < jam.length - 0.05)
    np.testing.assert_allclose(np.gradient(resistance, x)[inner], drag[inner], rtol=2e-3)
    assert jam.head_length == pytest.approx(16 * 0.2**2 / (15 * A.eq47_slope(v_water=0.6,
                                                                                   c_w=0.02)))
    assert np.all(t[x < jam.head_length] == 0.2) and np.all(n[x >= jam.head_length] == 0.6)
    assert float(jam.thickness(jam.length)) == pytest.approx(jam.toe_thickness, rel=1e-12)


@given(vol=st.floats(0.01, 5000.0), t_io=st.floats(0.05, 1.0), v=st.floats(0.1, 2.0),
       j=st.floats(1.0, 30.0))
def test_free_head_jam_volume_bookkeeping_closes(vol, t_io, v, j):
    """The stress-free-head jam holds the given ice volume, head zone included (both branches)."""
    jam = A.jam_free_head_eq47(vol, t_io=t_io, v_water=v, c_w=0.02, exponent=j)
    integral = quad(lambda x: float(jam.concentration(x) * jam.thickness(x)), 0.0,
                    min(jam.head_length, jam.length), limit=200)[0]
    if jam.length > jam.head_length:
        integral += quad(lambda x: float(0.6 * jam.thickness(x)), jam.head_length, jam.length,
                         limit=200)[0]
    assert integral == pytest.approx(vol, rel=1e-6)


def test_free_head_jam_tends_to_eq47_when_the_head_zone_is_short():
    """Length difference against eq. 47 shrinks like x_c / L as the ice volume grows."""
    diffs = []
    for vol in (72.0, 540.0, 5000.0, 50000.0):
        jam = A.jam_free_head_eq47(vol, **PAPER)
        length47, toe47 = A.jam_length_eq47(vol, **PAPER)
        diffs.append((jam.length - length47) / length47)
        assert 0 < jam.length - length47 < jam.head_length
        assert jam.toe_thickness < toe47
    assert all(b < a for a, b in zip(diffs, diffs[1:], strict=False))
    with pytest.raises(ValueError, match="exponent"):
        A.jam_free_head_eq47(72.0, exponent=0.0, **PAPER)


# --------------------------------------------------------------------- eqs. 48-49


def test_pariset_hausser_coefficients_at_46_degrees():
    mu1, mu2 = A.pariset_hausser_coefficients(46.0, 0.6)
    assert mu1 == pytest.approx(0.29, abs=0.005)
    assert mu2 == pytest.approx(1.068, abs=0.0005)


def test_eq49_paper_case():
    t_eq = A.equilibrium_thickness_eq49(width=500.0, v_water=0.6, c_w=0.02)
    assert t_eq == pytest.approx(1.65, abs=0.01)
    # N cancels; t_eq scales with V (B C_w)^(1/2)
    assert A.equilibrium_thickness_eq49(width=500.0, v_water=0.6, c_w=0.02,
                                        concentration=0.9) == pytest.approx(t_eq)
    assert A.equilibrium_thickness_eq49(width=2000.0, v_water=1.2, c_w=0.02) == pytest.approx(
        4 * t_eq)


def test_eq48_satisfies_its_ode():
    """d(t^2)/dx = (2 mu_1 / B)(t_eq^2 - t^2), t(0) = 0, t -> t_eq."""
    mu1, _ = A.pariset_hausser_coefficients()
    t_eq = A.equilibrium_thickness_eq49(width=500.0, v_water=0.6, c_w=0.02)
    x = np.linspace(0.0, 3000.0, 30001)
    t = A.jam_thickness_eq48(x, width=500.0, v_water=0.6, c_w=0.02)
    assert t[0] == 0.0
    far = A.jam_thickness_eq48(30000.0, width=500.0, v_water=0.6, c_w=0.02)
    assert far == pytest.approx(t_eq, rel=1e-12)
    np.testing.assert_allclose(np.gradient(t**2, x)[1:-1],
                               (2 * mu1 / 500.0 * (t_eq**2 - t**2))[1:-1], rtol=1e-6,
                               atol=1e-12)


@given(vol=st.floats(1.0, 3000.0), b=st.floats(50.0, 2000.0), v=st.floats(0.1, 2.0))
def test_eq48_volume_bookkeeping_closes(vol, b, v):
    """The eq. 48 jam length holds exactly the given ice volume (quadrature of N t)."""
    length, toe = A.jam_length_eq48(vol, width=b, v_water=v, c_w=0.02)
    # x = s^2 removes the sqrt(x) behaviour at the head that quad resolves poorly
    integral, _ = quad(lambda s: 2 * s * float(A.jam_thickness_eq48(s * s, width=b, v_water=v,
                                                                    c_w=0.02)),
                       0.0, math.sqrt(length), limit=200)
    assert 0.6 * integral == pytest.approx(vol, rel=1e-6)
    assert toe == pytest.approx(float(A.jam_thickness_eq48(length, width=b, v_water=v,
                                                           c_w=0.02)), rel=1e-9)


def test_eq48_paper_case_and_profile():
    length, toe = A.jam_length_eq48(PAPER_VOLUME, width=500.0, v_water=0.6, c_w=0.02)
    assert 547.0 < length  # longer than 900 m^2 / t_eq: thinner than t_eq everywhere
    assert toe < A.equilibrium_thickness_eq49(width=500.0, v_water=0.6, c_w=0.02)
    x = np.linspace(0.0, 5000.0, 50001)
    prof = A.static_jam_profile(x, boom_x=4500.0, ice_per_width=PAPER_VOLUME, theory="eq48",
                                width=500.0, v_water=0.6, c_w=0.02)
    assert prof.length == pytest.approx(length)
    assert np.trapezoid(prof.concentration * prof.thickness, x) == pytest.approx(540.0, rel=2e-3)
    with pytest.raises(ValueError, match="width"):
        A.static_jam_profile(x, boom_x=4500.0, ice_per_width=540.0, v_water=0.6, c_w=0.02,
                             theory="eq48")


def test_helpers_refuse_sinking_ice_and_impossible_inputs():
    from riverice.integrators import courant_time_step, update_smoothing_length
    from riverice.laws.strength import ice_strength_eq7, passive_coefficient
    from riverice.processes.entrainment import critical_entrainment_velocity
    from riverice.processes.static_jam import static_boom_load

    sinking = r"rho_ice = 1100.0 kg/m\^3 is not below rho_water = 1000"
    with pytest.raises(ValueError, match=sinking):
        static_boom_load(1.0, rho_ice=1100.0, rho_water=1000.0)
    with pytest.raises(ValueError, match=sinking):
        A.eq47_slope(v_water=0.6, c_w=0.02, rho_ice=1100.0, rho_water=1000.0)
    with pytest.raises(ValueError, match=r"gravity = -9.81 is outside"):
        A.equilibrium_thickness_eq49(width=500.0, v_water=0.6, c_w=0.02, gravity=-9.81)
    with pytest.raises(ValueError, match=r"rho_ice = -1 is outside"):
        A.free_drift_coefficient(0.02, 0.5, rho_ice=-1)
    with pytest.raises(ValueError, match=r"x_j\[1\] = -100.0 m; allowed: distances >= 0"):
        A.jam_thickness_eq47([0.0, -100.0], t_io=0.2, v_water=0.6, c_w=0.02)
    with pytest.raises(ValueError, match=r"thickness has -1.0; allowed: values >= 0"):
        ice_strength_eq7(np.array([-1.0]), np.array([0.6]))
    with pytest.raises(ValueError, match=r"concentration has 1.3; allowed: \[0, 1\]"):
        ice_strength_eq7(np.array([1.0]), np.array([1.3]))
    with pytest.raises(ValueError, match=r"friction_angle_deg = 90 is outside"):
        passive_coefficient(90)
    with pytest.raises(ValueError, match=r"depth has -1.0; allowed: depths > 0"):
        critical_entrainment_velocity(0.5, -1.0)
    one = np.ones(1)
    with pytest.raises(ValueError, match=r"beta = -1 is outside"):
        courant_time_step(one, one, np.ones((1, 2)), one, beta=-1)
    with pytest.raises(ValueError, match=r"ceiling_fraction = 0.5 is below floor_fraction = 1.0"):
        update_smoothing_length(one, one, one, 0 * one, 1.0, 1.0, 0.5)
    with pytest.raises(ValueError, match=r"density\[0\] = 0.0; must be finite and > 0"):
        update_smoothing_length(one, one, 0 * one, 0 * one, 1.0)


def test_eq48_length_needs_a_current():
    with pytest.raises(ValueError, match=r"v_water = 0.0 m/s; allowed: a current > 0"):
        A.jam_length_eq48(540.0, width=500.0, v_water=0.0, c_w=0.02)
