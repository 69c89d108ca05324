"""Constitutive laws: Hibler's VP law (eqs. 5-7, corrected 22-24, stoppage eq. 50), linear
viscous, and the EVP law of Hunke & Dukowicz (1997)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from riverice.laws import (
    LAWS,
    ElasticViscousPlasticLaw,
    LinearViscousLaw,
    StrainRates,
    ViscousPlasticLaw,
    deformation_invariants,
    ice_strength_eq7,
    passive_coefficient,
    plastic_stress,
    principal_values,
    yield_ellipse_residual,
)
from riverice.parcels import Parcels

# Velocity-gradient components, 1/s. Not subnormal: a subnormal number has fewer
# significant bits than these tests' 1e-9 tolerances ask of the rotated gradient
# R G R^T (5e-324 has one), so that product is not the rotation of G, and no law can be
# frame-invariant on it (hypothesis found G = diag(0, 5e-324), whose rotation by 1 rad
# rounds to diag(5e-324, 0)). Subnormal rates are tested on their own below.
rate = st.floats(-1e-2, 1e-2, allow_nan=False, allow_infinity=False, allow_subnormal=False)
angle = st.floats(0.0, 2.0 * math.pi)
strength = st.floats(1.0, 1e5)


def rates_of(g: np.ndarray) -> StrainRates:
    """StrainRates from velocity-gradient matrices g[..., i, j] = du_i/dx_j."""
    g = np.asarray(g, dtype=float)
    return StrainRates(
        dudx=np.atleast_1d(g[..., 0, 0]),
        dudy=np.atleast_1d(g[..., 0, 1]),
        dvdx=np.atleast_1d(g[..., 1, 0]),
        dvdy=np.atleast_1d(g[..., 1, 1]),
    )


def as_matrix(sxx, syy, sxy) -> np.ndarray:
    return np.array([[sxx[0], sxy[0]], [sxy[0], syy[0]]])


def rotation(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def make_parcels(n: int = 1, speed: float = 0.0, thickness: float = 1.0) -> Parcels:
    vel = np.zeros((n, 2))
    vel[:, 0] = speed
    return Parcels.from_arrays(
        position=np.zeros((n, 2)),
        mass=1.0,
        smoothing_length=1.0,
        thickness=thickness,
        concentration=0.6,
        velocity=vel,
    )


def gradient(dudx=0.0, dudy=0.0, dvdx=0.0, dvdy=0.0) -> StrainRates:
    return StrainRates(*(np.atleast_1d(np.float64(v)) for v in (dudx, dudy, dvdx, dvdy)))


# --------------------------------------------------------------------- registry, eq. 7


def test_laws_registered_and_unknown_name_lists_known():
    assert {"viscous-plastic", "linear-viscous", "elastic-viscous-plastic"} <= set(
        LAWS.available()
    )
    with pytest.raises(ValueError, match="viscous-plastic"):
        LAWS.get("viscus-plastic")


def test_bad_parameters_name_the_parameter():
    with pytest.raises(ValueError, match="stoppage"):
        ViscousPlasticLaw(stoppage="sometimes")
    with pytest.raises(ValueError, match="delta_min"):
        ViscousPlasticLaw(delta_min=0.0)
    with pytest.raises(ValueError, match="release_strain_rate"):
        ViscousPlasticLaw(critical_strain_rate=1e-4, release_strain_rate=1e-5)
    with pytest.raises(ValueError, match="zeta"):
        LinearViscousLaw(zeta=-1.0)


def test_ice_strength_eq7_value_and_scalings():
    # tan(68 deg)^2 = 6.1261 (four-figure tables)
    assert passive_coefficient(46.0) == pytest.approx(6.1261, abs=1e-4)
    law = ViscousPlasticLaw()
    p1 = law.ice_strength(np.array([1.0]), np.array([0.6]))[0]
    # by hand: 6.1261 * (1 - 0.917) * 917 * 9.81 / 2 = 2287 Pa per metre of thickness
    assert p1 == pytest.approx(6.1261 * 0.083 * 917.0 * 9.81 / 2.0, rel=1e-4)
    assert law.ice_strength(np.array([2.5]), np.array([0.6]))[0] == pytest.approx(2.5 * p1)
    assert law.ice_strength(np.array([1.0]), np.array([0.3]))[0] == pytest.approx(p1 * 0.5**15)
    assert ice_strength_eq7(1.0, 0.6, exponent=0.0) == pytest.approx(p1)


# --------------------------------------------------------------------- errata (eqs. 22-24)


def test_erratum_eq22_sigma_xx_uses_dudx_not_dudy():
    """Printed eq. 22 has 2 eta du/dy; eq. 5 needs 2 eta du/dx."""
    law = ViscousPlasticLaw(delta_min=1.0)  # linear regime: zeta = P/2, eta = P/8
    p = np.array([8.0])
    sxx, syy, _ = law.stress(gradient(dudy=0.1), p)
    assert sxx[0] == pytest.approx(-4.0)  # only -P/2: du/dy does not enter sigma_xx
    assert syy[0] == pytest.approx(-4.0)
    sxx, _, _ = law.stress(gradient(dudx=0.1), p)
    # 2 eta eps_xx + (zeta - eta) eps_xx - P/2 = (2 + 3) * 0.1 - 4 = -3.5
    assert sxx[0] == pytest.approx(2 * 1.0 * 0.1 + (4.0 - 1.0) * 0.1 - 4.0)


def test_erratum_eq22_23_sign_of_bulk_term_is_plus():
    """Printed eqs. 22-23 have -(zeta - eta) D_I; eq. 5 needs +."""
    law = ViscousPlasticLaw(delta_min=1.0)
    p = np.array([8.0])  # zeta = 4, eta = 1
    sxx, syy, _ = law.stress(gradient(dvdy=0.1), p)  # D_I = 0.1, only eps_yy
    assert sxx[0] == pytest.approx(+3.0 * 0.1 - 4.0)  # printed sign would give -4.3
    assert syy[0] == pytest.approx(2.0 * 0.1 + 3.0 * 0.1 - 4.0)


def test_erratum_eq24_shear_uses_dvdx_plus_dudy():
    """Printed eq. 24 has eta (dv/dy + du/dx); eq. 5 needs eta (dv/dx + du/dy)."""
    law = ViscousPlasticLaw(delta_min=1.0)
    p = np.array([8.0])  # eta = 1
    _, _, sxy = law.stress(gradient(dvdx=0.1), p)
    assert sxy[0] == pytest.approx(0.1)
    _, _, sxy = law.stress(gradient(dudy=0.05, dvdx=0.05), p)
    assert sxy[0] == pytest.approx(0.1)
    _, _, sxy = law.stress(gradient(dudx=0.1, dvdy=0.1), p)
    assert sxy[0] == pytest.approx(0.0)  # printed form would give 0.2


# --------------------------------------------------------------------- property tests


LAW_FACTORIES = {
    "viscous-plastic": lambda: ViscousPlasticLaw(stoppage="off"),
    "viscous-plastic-small-cap": lambda: ViscousPlasticLaw(stoppage="off", delta_min=1e-9),
    "linear-viscous": lambda: LinearViscousLaw(zeta=3e5),
}


@pytest.mark.parametrize("name", sorted(LAW_FACTORIES))
@given(g=st.lists(rate, min_size=4, max_size=4), theta=angle, p=strength)
def test_frame_invariance(name, g, theta, p):
    """Rotating the velocity field by R rotates the stress: sigma(R G R^T) = R sigma(G) R^T."""
    law = LAW_FACTORIES[name]()
    grad = np.array(g).reshape(2, 2)
    r = rotation(theta)
    s = as_matrix(*law.stress(rates_of(grad), np.array([p])))
    s_rot = as_matrix(*law.stress(rates_of(r @ grad @ r.T), np.array([p])))
    np.testing.assert_allclose(s_rot, r @ s @ r.T, rtol=1e-9, atol=1e-9 * p)


@given(g=st.lists(rate, min_size=4, max_size=4), theta=angle, p=strength)
def test_frame_invariance_plastic_stress(g, theta, p):
    """The plastic (uncapped) stress is frame-invariant: sigma(R G R^T) = R sigma(G) R^T."""
    grad = np.array(g).reshape(2, 2)
    r = rotation(theta)
    s = as_matrix(*plastic_stress(rates_of(grad), np.array([p])))
    s_rot = as_matrix(*plastic_stress(rates_of(r @ grad @ r.T), np.array([p])))
    np.testing.assert_allclose(s_rot, r @ s @ r.T, rtol=1e-9, atol=1e-9 * p)


@pytest.mark.parametrize("tiny", [5e-324, 1e-315, 2.2e-308, 1e-200])
def test_plastic_stress_of_a_tiny_rate_is_that_of_its_direction(tiny):
    """Rate-independent down to subnormal rates (the direction is scaled before squaring)."""
    for direction in ([0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, -1.0], [0.0, 1.0, 1.0, 0.0]):
        unit = np.array(direction).reshape(2, 2)
        expected = plastic_stress(rates_of(unit), np.array([1.0]))
        got = plastic_stress(rates_of(unit * tiny), np.array([1.0]))
        np.testing.assert_allclose(np.ravel(got), np.ravel(expected), rtol=1e-12, atol=1e-15)
        assert np.any(np.abs(np.ravel(got)) > 0.01)  # a stress on the ellipse, not zero


@given(
    g=st.lists(rate, min_size=4, max_size=4),
    s0=st.lists(st.floats(-1e4, 1e4), min_size=3, max_size=3),
    theta=angle,
    p=strength,
    dt=st.floats(0.1, 100.0),
)
def test_frame_invariance_evp(g, s0, theta, p, dt):
    """One EVP step is frame-invariant when the prior stress is rotated with the velocity field."""
    law = ElasticViscousPlasticLaw(elastic_time_scale=10.0)
    grad = np.array(g).reshape(2, 2)
    r = rotation(theta)
    sig0 = np.array([[s0[0], s0[2]], [s0[2], s0[1]]])
    sig0_rot = r @ sig0 @ r.T
    new = as_matrix(*law.advance([s0[0]], [s0[1]], [s0[2]], rates_of(grad), np.array([p]), dt))
    new_rot = as_matrix(
        *law.advance(
            [sig0_rot[0, 0]], [sig0_rot[1, 1]], [sig0_rot[0, 1]],
            rates_of(r @ grad @ r.T), np.array([p]), dt,
        )
    )
    np.testing.assert_allclose(new_rot, r @ new @ r.T, rtol=1e-8, atol=1e-8 * (p + 1e4))


@given(a=st.floats(1e-4, 1.0), p=strength)
def test_isotropic_convergence_at_yield_gives_minus_p(a, p):
    """eps_xx = eps_yy = -a, eps_xy = 0 with Delta = 2a >= Delta_min: sigma = -P I."""
    law = ViscousPlasticLaw(stoppage="off", delta_min=1e-4)
    sxx, syy, sxy = law.stress(gradient(dudx=-a, dvdy=-a), np.array([p]))
    np.testing.assert_allclose([sxx[0], syy[0], sxy[0]], [-p, -p, 0.0], rtol=1e-12, atol=1e-9)


def test_uniaxial_compression_at_yield():
    """PAPER_NOTES: sigma_xx ~ -1.06 P under uniaxial compression with e = 2."""
    law = ViscousPlasticLaw(stoppage="off")
    sxx, syy, _ = law.stress(gradient(dudx=-1e-2), np.array([1.0]))
    # sigma_xx/P = -(1 + 1/e^2)/(2 sqrt(1 + 1/e^2)) - 1/2 = -sqrt(1.25)/2 - 1/2
    assert sxx[0] == pytest.approx(-0.5 * math.sqrt(1.25) - 0.5)
    assert sxx[0] == pytest.approx(-1.059, abs=1e-3)
    assert yield_ellipse_residual(sxx, syy, np.zeros(1), np.ones(1)) == pytest.approx(0.0)


@given(g=st.lists(rate, min_size=4, max_size=4), p=strength, e=st.floats(1.2, 4.0))
def test_plastic_states_lie_on_yield_ellipse(g, p, e):
    """Above the cap: ((s1+s2+P)/P)^2 + ((s1-s2)/(P/e))^2 = 1 (derived in tensors.py)."""
    delta_min = 1e-6
    law = ViscousPlasticLaw(stoppage="off", e=e, delta_min=delta_min)
    rates = rates_of(np.array(g).reshape(2, 2))
    _, _, delta = deformation_invariants(rates, e)
    sxx, syy, sxy = law.stress(rates, np.array([p]))
    res = yield_ellipse_residual(sxx, syy, sxy, np.array([p]), e)[0]
    if delta[0] >= delta_min:
        assert abs(res) < 1e-9
    else:
        assert res <= 1e-12  # viscous states are inside the ellipse
    # the uncapped plastic stress is always on the curve
    res_plastic = yield_ellipse_residual(*plastic_stress(rates, np.array([p]), e), [p], e)[0]
    assert abs(res_plastic) < 1e-9


@given(g=st.lists(rate, min_size=4, max_size=4), theta=angle, p=strength,
       e=st.floats(1.2, 4.0))
def test_shear_in_any_frame_is_at_most_p_over_2e(g, theta, p, e):
    """Hibler's ellipse caps the shear stress on every plane at P/(2e) (eqs. 5-6).

    On the ellipse of :func:`yield_ellipse_residual` the largest shear
    (s1 - s2)/2 is P/(2e), at s1 + s2 = -P; the shear on a plane at any angle
    is at most (s1 - s2)/2. This is the bound on the bank coefficient of a
    yielding jam (docs, theory: "The ice's shear strength bounds the bank
    coefficient"): a bank carries no more shear than the ice beside it.
    """
    law = ViscousPlasticLaw(stoppage="off", e=e, delta_min=1e-6)
    sxx, syy, sxy = law.stress(rates_of(np.array(g).reshape(2, 2)), np.array([p]))
    c, s = math.cos(theta), math.sin(theta)
    shear = (syy[0] - sxx[0]) * s * c + sxy[0] * (c * c - s * s)  # the n-t component
    assert abs(shear) <= p / (2.0 * e) * (1.0 + 1e-12)


def test_pure_shear_reaches_the_shear_cap():
    """The cap P/(2e) is reached: pure shear above the cap gives -P/2 and P/(2e)."""
    e, p = 2.0, 1000.0
    law = ViscousPlasticLaw(stoppage="off", e=e, delta_min=1e-9)
    sxx, syy, sxy = law.stress(rates_of(np.array([[0.0, 1e-4], [0.0, 0.0]])), np.array([p]))
    assert sxx[0] == pytest.approx(-p / 2) and syy[0] == pytest.approx(-p / 2)
    assert abs(sxy[0]) == pytest.approx(p / (2 * e), rel=1e-9)


@given(e=st.floats(1.0, 4.0), r=st.floats(0.0, 1e3), c=st.floats(1e-6, 1e-2), p=strength)
def test_bank_shear_under_convergence_has_its_closed_form(e, r, c, p):
    """Shear along a bank (du/dy = r c) while the ice shortens (du/dx = -c), above the cap:
    |sigma_xy| / P = r / (2 e sqrt(e^2 + 1 + r^2)) from eqs. 5-6 (tutorial 3), which
    tends to the cap 1/(2e) only as r grows."""
    law = ViscousPlasticLaw(stoppage="off", e=e, delta_min=1e-9)
    _, _, sxy = law.stress(rates_of(np.array([[-c, r * c], [0.0, 0.0]])), np.array([p]))
    expected = r / (2.0 * e * math.sqrt(e * e + 1.0 + r * r))
    assert abs(sxy[0]) / p == pytest.approx(expected, rel=1e-9, abs=1e-15)
    assert abs(sxy[0]) / p < 1.0 / (2.0 * e)


@given(
    g1=st.lists(st.floats(-1e-5, 1e-5), min_size=4, max_size=4),
    g2=st.lists(st.floats(-1e-5, 1e-5), min_size=4, max_size=4),
    c=st.floats(-3.0, 3.0),
    p=strength,
)
def test_below_cap_the_law_is_linear_viscous(g1, g2, c, p):
    """For Delta < Delta_min, sigma + P/2 I is linear in the velocity gradient, with
    zeta = P/(2 Delta_min): the linear-viscous law with those viscosities."""
    delta_min = 1e-3  # |G| <= 1e-5 * 3 * ... keeps Delta well below it
    law = ViscousPlasticLaw(stoppage="off", delta_min=delta_min)
    pa = np.array([p])
    a, b = np.array(g1).reshape(2, 2), np.array(g2).reshape(2, 2)
    s_a = np.array(law.stress(rates_of(a), pa)) + [[p / 2], [p / 2], [0]]
    s_b = np.array(law.stress(rates_of(b), pa)) + [[p / 2], [p / 2], [0]]
    s_ab = np.array(law.stress(rates_of(a + c * b), pa)) + [[p / 2], [p / 2], [0]]
    np.testing.assert_allclose(s_ab, s_a + c * s_b, rtol=1e-9, atol=1e-12 * p)
    lin = LinearViscousLaw(zeta=p / (2 * delta_min), e=2.0)
    np.testing.assert_allclose(law.stress(rates_of(a), pa), lin.stress(rates_of(a), pa),
                               rtol=1e-12, atol=1e-12 * p)


def test_capped_law_relaxes_to_half_p_at_rest_pitfall_1():
    law = ViscousPlasticLaw(stoppage="off")
    sxx, syy, sxy = law.stress(gradient(), np.array([10.0]))
    np.testing.assert_allclose([sxx[0], syy[0], sxy[0]], [-5.0, -5.0, 0.0])
    lin = LinearViscousLaw()
    sxx, syy, _ = lin.stress(gradient(), np.array([10.0]))
    np.testing.assert_allclose([sxx[0], syy[0]], [-5.0, -5.0])


# --------------------------------------------------------------------- critical stoppage


SLOW = 5e-5  # a strain rate below delta_c = 1e-4


def freeze(mode: str, grad: StrainRates, p: float = 100.0, speed: float = 4e-4):
    law = ViscousPlasticLaw(stoppage=mode)
    parcels = make_parcels(speed=speed)
    out = law.stress(grad, np.array([p]), parcels)
    return law, parcels, out


def test_stoppage_conditions_each_required():
    grad = gradient(dudx=-SLOW)
    # all three met
    _, parcels, _ = freeze("paper", grad, speed=9e-4)
    assert parcels.critical[0] and not parcels.stopped[0]  # 0.9 mm/s: critical, not stopped
    # (1) too fast
    _, parcels, _ = freeze("paper", grad, speed=2e-3)
    assert not parcels.critical[0]
    # (2) not slower than at the previous step
    law = ViscousPlasticLaw(stoppage="paper")
    parcels = make_parcels(speed=9e-4)
    parcels.prev_speed[:] = 8e-4
    law.stress(grad, np.array([100.0]), parcels)
    assert not parcels.critical[0]
    assert parcels.prev_speed[0] == pytest.approx(9e-4)  # bookkeeping for the next step
    # (3) delta = |eps1 - eps2| too large (pure shear 2e-4 1/s)
    _, parcels, _ = freeze("paper", gradient(dudy=2e-4, dvdx=2e-4))
    assert not parcels.critical[0]
    # isotropic compression has eps1 = eps2: delta = 0 however fast it converges
    _, parcels, _ = freeze("paper", gradient(dudx=-1e-2, dvdy=-1e-2))
    assert parcels.critical[0]


def test_stopped_below_half_mm_per_s():
    _, parcels, _ = freeze("paper", gradient(dudx=-SLOW), speed=4e-4)
    assert parcels.critical[0] and parcels.stopped[0]
    law = ViscousPlasticLaw(stoppage="off")
    parcels = make_parcels(speed=1e-5)
    law.stress(gradient(), np.array([100.0]), parcels)
    assert not parcels.stopped[0] and not parcels.critical[0]  # switch really switches


def test_paper_mode_freezes_the_capped_stress_inside_the_ellipse():
    """As literally specified, eq. 50 freezes a viscous (sub-plastic) state: pitfall 1."""
    grad = gradient(dudx=-SLOW)
    law, parcels, (sxx, syy, sxy) = freeze("paper", grad)
    plain = law.plain_stress(grad, np.array([100.0]))
    np.testing.assert_allclose([parcels.sxx_c[0], parcels.syy_c[0]], [plain[0][0], plain[1][0]])
    ratio = parcels.sxx_c[0] / parcels.pressure_c[0]
    # capped: -1/2 - (1 + 1/e^2) a / (2 Delta_min) = -0.8125, short of the plastic -1.059
    assert ratio == pytest.approx(-0.5 - 1.25 * SLOW / (2 * 1e-4))
    assert ratio > -1.0
    assert yield_ellipse_residual(sxx, syy, sxy, [100.0])[0] < -0.1


@pytest.mark.parametrize(
    "grad",
    [gradient(dudx=-SLOW), gradient(dudx=-SLOW, dvdy=-0.3 * SLOW, dudy=2e-5), gradient()],
    ids=["uniaxial", "mixed", "zero"],
)
def test_plastic_mode_freezes_the_plastic_stress(grad):
    """sigma/P at freezing equals the plastic value for the current strain-rate direction."""
    p = 100.0
    _, parcels, (sxx, syy, sxy) = freeze("plastic", grad, p=p)
    assert parcels.critical[0]
    expected = plastic_stress(grad, np.array([p]))
    got = np.array([parcels.sxx_c[0], parcels.syy_c[0], parcels.sxy_c[0]]) / parcels.pressure_c[0]
    np.testing.assert_allclose(got, np.array(expected)[:, 0] / p, rtol=1e-12, atol=1e-15)
    assert abs(yield_ellipse_residual(sxx, syy, sxy, [p])[0]) < 1e-12
    if not np.any([grad.dudx, grad.dudy, grad.dvdx, grad.dvdy]):
        np.testing.assert_allclose(got, [-1.0, -1.0, 0.0])
    else:
        assert got[0] < -1.0  # uniaxial-type compression along x: about -1.06


def test_isotropic_mode_freezes_minus_p():
    p = 250.0
    _, parcels, (sxx, syy, sxy) = freeze("isotropic", gradient(dudx=-SLOW, dudy=3e-5), p=p)
    np.testing.assert_allclose([sxx[0], syy[0], sxy[0]], [-p, -p, 0.0])
    assert parcels.pressure_c[0] == p


@pytest.mark.parametrize("mode", ["paper", "plastic", "isotropic"])
@given(scale=st.floats(0.01, 100.0))
def test_stopped_state_keeps_sigma_over_p_fixed(mode, scale):
    """Eq. 50: after freezing, sigma = sigma_c P / P_c whatever the strain rate below release."""
    law, parcels, first = freeze(mode, gradient(dudx=-SLOW, dudy=2e-5), p=100.0)
    parcels.velocity[:] = 0.0
    p_new = 100.0 * scale
    later = law.stress(gradient(dvdy=-3e-5), np.array([p_new]), parcels)
    np.testing.assert_allclose(np.array(later)[:, 0] / p_new, np.array(first)[:, 0] / 100.0,
                               rtol=1e-12)
    assert parcels.stopped[0]


def test_release_by_strain_rate_and_by_speed():
    law, parcels, _ = freeze("isotropic", gradient(dudx=-SLOW))
    assert parcels.stopped[0]
    law.stress(gradient(dudx=-5e-4), np.array([100.0]), parcels)  # delta 5e-4 > delta_c
    assert not parcels.critical[0] and not parcels.stopped[0]
    assert math.isnan(parcels.pressure_c[0])
    law, parcels, _ = freeze("isotropic", gradient(dudx=-SLOW), speed=9e-4)
    parcels.velocity[:, 0] = 2e-3  # moving again
    law.stress(gradient(dudx=-SLOW), np.array([100.0]), parcels)
    assert not parcels.critical[0]


def test_release_never_keeps_the_critical_state():
    law = ViscousPlasticLaw(stoppage="plastic", release="never")
    parcels = make_parcels(speed=4e-4)
    law.stress(gradient(dudx=-SLOW), np.array([100.0]), parcels)
    sxx, _, _ = law.stress(gradient(dudx=-1e-2), np.array([50.0]), parcels)
    assert parcels.critical[0]
    assert sxx[0] / 50.0 == pytest.approx(parcels.sxx_c[0] / parcels.pressure_c[0])


def test_release_parcels_by_mask():
    law, parcels, _ = freeze("plastic", gradient(dudx=-SLOW))
    law.release_parcels(parcels, np.array([True]))
    assert not parcels.critical[0] and not parcels.stopped[0]
    assert np.isnan([parcels.sxx_c[0], parcels.syy_c[0], parcels.sxy_c[0]]).all()


def test_stoppage_is_per_parcel():
    law = ViscousPlasticLaw(stoppage="isotropic")
    parcels = make_parcels(n=3)
    parcels.velocity[:, 0] = [4e-4, 5e-3, 4e-4]
    grad = StrainRates(
        dudx=np.array([-SLOW, -SLOW, -1e-3]), dudy=np.zeros(3), dvdx=np.zeros(3),
        dvdy=np.zeros(3),
    )
    p = np.array([10.0, 20.0, 30.0])
    sxx, _, _ = law.stress(grad, p, parcels)
    np.testing.assert_array_equal(parcels.critical, [True, False, False])
    assert sxx[0] == pytest.approx(-10.0)
    plain = law.plain_stress(grad, p)[0]
    np.testing.assert_allclose(sxx[1:], plain[1:])


def test_plastic_stress_of_rigid_rotation_is_minus_p():
    sxx, syy, sxy = plastic_stress(gradient(dudy=1e-3, dvdx=-1e-3), np.array([7.0]))
    np.testing.assert_allclose([sxx[0], syy[0], sxy[0]], [-7.0, -7.0, 0.0])
    sxx, _, _ = plastic_stress(gradient(dudx=-1e-300), np.array([1.0]))
    assert sxx[0] == pytest.approx(-0.5 * math.sqrt(1.25) - 0.5)  # tiny rates: same direction


def test_principal_values():
    s1, s2 = principal_values(np.array([3.0]), np.array([1.0]), np.array([0.0]))
    assert (s1[0], s2[0]) == (3.0, 1.0)
    s1, s2 = principal_values(np.array([0.0]), np.array([0.0]), np.array([2.0]))
    assert (s1[0], s2[0]) == (2.0, -2.0)


# --------------------------------------------------------------------- EVP


def test_evp_relaxes_to_the_viscous_plastic_stress():
    evp = ElasticViscousPlasticLaw(elastic_time_scale=5.0, delta_min=1e-9)
    vp = ViscousPlasticLaw(stoppage="off", delta_min=1e-9)
    grad = gradient(dudx=-2e-4, dvdy=5e-5, dudy=1e-4, dvdx=-3e-5)
    p = np.array([500.0])
    parcels = make_parcels()
    for _ in range(400):  # 400 s = 80 T
        evp.stress(grad, p, parcels, dt=1.0)
    target = vp.stress(grad, p)
    np.testing.assert_allclose([parcels.sxx[0], parcels.syy[0], parcels.sxy[0]],
                               np.array(target)[:, 0], rtol=1e-9, atol=1e-9)
    assert abs(yield_ellipse_residual(*target, p)[0]) < 1e-9


def test_evp_relaxation_time_is_2T_for_the_trace():
    """From sigma = 0 at rest (D = 0): s_I relaxes to -P; one small step gives the rate 1/(2T)."""
    t_e = 20.0
    evp = ElasticViscousPlasticLaw(elastic_time_scale=t_e)
    dt = 1e-3
    sxx, syy, sxy = evp.advance([0.0], [0.0], [0.0], gradient(), np.array([100.0]), dt)
    # d(s_I)/dt = -(s_I + P)/(2T) = -P/(2T) at s_I = 0
    assert (sxx[0] + syy[0]) / dt == pytest.approx(-100.0 / (2 * t_e), rel=1e-3)
    assert sxy[0] == 0.0


def test_evp_requires_dt_and_parcels():
    evp = ElasticViscousPlasticLaw()
    assert evp.needs_time_step and not ViscousPlasticLaw().needs_time_step
    with pytest.raises(ValueError, match="dt"):
        evp.stress(gradient(), np.array([1.0]), make_parcels())
    with pytest.raises(ValueError, match="parcels"):
        evp.stress(gradient(), np.array([1.0]), dt=1.0)
    with pytest.raises(ValueError, match="dt"):
        evp.stress(gradient(), np.array([1.0]), make_parcels(), dt=-1.0)


# --------------------------------------------------------------------- viscosities


@pytest.mark.parametrize("law", [ViscousPlasticLaw(stoppage="off"), LinearViscousLaw(zeta=2e5)],
                         ids=["viscous-plastic", "linear-viscous"])
def test_viscosities_reproduce_the_stress(law):
    grad = gradient(dudx=-3e-5, dvdy=1e-5, dudy=2e-5, dvdx=-1e-5)  # below the VP cap
    p = np.array([40.0])
    zeta, eta = law.viscosities(grad, p)
    from riverice.laws import viscous_stress

    np.testing.assert_allclose(viscous_stress(grad, p, zeta, eta), law.stress(grad, p))


def test_viscosities_zero_for_critical_parcels_and_default():
    law, parcels, _ = freeze("plastic", gradient(dudx=-SLOW))
    zeta, eta = law.viscosities(gradient(dudx=-SLOW), np.array([100.0]), parcels)
    assert zeta[0] == 0.0 and eta[0] == 0.0
    assert ViscousPlasticLaw(stoppage="off").viscosities(gradient(), np.array([100.0]),
                                                         parcels)[0][0] == pytest.approx(5e5)


@given(dt=st.floats(0.01, 1000.0), g=st.lists(st.floats(-1e-5, 1e-5), min_size=4, max_size=4))
def test_evp_effective_viscosities_are_the_stress_derivative(dt, g):
    """Below the cap zeta is constant and one EVP step is affine in the rates: its linear
    part is eq. 5 with the effective viscosities."""
    from riverice.laws import viscous_stress

    evp = ElasticViscousPlasticLaw(elastic_time_scale=10.0, delta_min=1e-3)
    p = np.array([300.0])
    rates = rates_of(np.array(g).reshape(2, 2))
    zeta, eta = evp.viscosities(rates, p, dt=dt)
    step = np.array(evp.advance([0.0], [0.0], [0.0], rates, p, dt))
    at_rest = np.array(evp.advance([0.0], [0.0], [0.0], gradient(), p, dt))
    np.testing.assert_allclose(step - at_rest,
                               np.array(viscous_stress(rates, np.zeros(1), zeta, eta)),
                               rtol=1e-9, atol=1e-12)
    z_vp, e_vp = evp.viscosities(rates, p)
    assert z_vp[0] == pytest.approx(300.0 / 2e-3) and e_vp[0] == pytest.approx(z_vp[0] / 4)


def test_mismatched_inputs_are_named():
    law = ViscousPlasticLaw()
    two = StrainRates(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="pressure"):
        law.stress(two, np.ones(3))
    with pytest.raises(ValueError, match="parcels.n"):
        law.stress(two, np.ones(2), make_parcels(n=3))
    with pytest.raises(ValueError, match="rates.dvdy"):
        LinearViscousLaw().stress(StrainRates(np.zeros(2), np.zeros(2), np.zeros(2),
                                              np.zeros(1)), 1.0)
    assert law.stress(two, 5.0)[0].tolist() == [-2.5, -2.5]  # a scalar P broadcasts
