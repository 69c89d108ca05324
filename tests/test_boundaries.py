"""Tests of the boundary treatments (section 3.3) and the channel checks.

Bank shapes used throughout: straight (any direction), curved (a circular
arc), a bend (one vertex turning by up to 60 degrees) and a narrowing (the
width shrinking linearly to half).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from riverice.boundaries import BOUNDARIES, Ghosts, available, get
from riverice.boundaries.friction import REST_SPEED, coulomb_friction, normal_bank_force
from riverice.boundaries.guard import crossing_mask
from riverice.boundaries.repulsive import lennard_jones_acceleration
from riverice.boundaries.walls import (
    mirror_stress,
    normal_stress,
    shear_stress,
    wall_frame,
)
from riverice.geometry import Polyline
from riverice.geometry.checks import (
    channel_polygon,
    check_boom,
    check_friction_coefficient,
    check_parcels_inside,
    points_in_polygon,
)
from riverice.parcels import Parcels

WIDTH = 100.0
LENGTH = 400.0
SHAPES = ["straight", "curved", "bend", "narrowing"]


def channel(shape: str, angle: float = 0.0, amount: float = 0.5) -> tuple[Polyline, Polyline]:
    """Left and right banks of a channel of the given shape, rotated by ``angle`` (rad).

    ``amount`` in [0, 1] sets the curvature / bend angle / narrowing.
    """
    s = np.linspace(0.0, LENGTH, 21)
    if shape == "straight":
        left = np.column_stack([s, np.full_like(s, WIDTH)])
        right = np.column_stack([s, np.zeros_like(s)])
    elif shape == "curved":
        # centreline: a left-turning arc of radius rc from the origin, heading +x
        rc = 300.0 + 1200.0 * (1.0 - amount)
        theta = s / rc
        arc = np.column_stack([np.sin(theta), -np.cos(theta)])
        centre = np.array([0.0, rc + WIDTH / 2])
        left = centre + (rc - WIDTH / 2) * arc
        right = centre + (rc + WIDTH / 2) * arc
    elif shape == "bend":
        turn = np.deg2rad(60.0) * amount
        half = LENGTH / 2
        d = np.array([np.cos(turn), np.sin(turn)])
        nrm = np.array([-d[1], d[0]])
        # right bank: straight to the corner, then along d; left bank offset by WIDTH
        corner_r = np.array([half, 0.0])
        # left corner: intersection of y = WIDTH with the line through corner_r + WIDTH*nrm along d
        base = corner_r + WIDTH * nrm
        tl = (WIDTH - base[1]) / d[1] if abs(d[1]) > 1e-12 else 0.0
        corner_l = base + tl * d
        right = np.array([[0.0, 0.0], corner_r, corner_r + half * d])
        left = np.array([[0.0, WIDTH], corner_l, corner_l + half * d])
    elif shape == "narrowing":
        w = WIDTH * (1.0 - 0.5 * amount * np.clip((s - LENGTH / 4) / (LENGTH / 2), 0, 1))
        left = np.column_stack([s, WIDTH / 2 + w / 2])
        right = np.column_stack([s, WIDTH / 2 - w / 2])
    else:
        raise ValueError(shape)
    c, sn = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -sn], [sn, c]])
    return Polyline(left @ rot.T), Polyline(right @ rot.T)


def parcels_at(points: np.ndarray, l: float = 10.0, velocity=None) -> Parcels:
    p = Parcels.from_arrays(
        points,
        mass=l * l * 917 * 0.6 * 0.2,
        smoothing_length=l,
        thickness=0.2,
        concentration=0.6,
        velocity=velocity,
    )
    return p


def inside_points(banks, rng, n: int, margin: float) -> np.ndarray:
    """Random points inside the channel, at least ``margin`` from either bank."""
    poly = channel_polygon(banks)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    out = []
    while len(out) < n:
        p = lo + rng.random((4 * n, 2)) * (hi - lo)
        ok = points_in_polygon(p, poly)
        for b in banks:
            ok &= b.project(p).distance > margin
        # stay away from the open inflow/outflow ends
        s = banks[1].project(p).arclength
        ok &= (s > 0.1 * banks[1].length) & (s < 0.9 * banks[1].length)
        out.extend(p[ok].tolist())
    return np.array(out[:n])


# --- registry -----------------------------------------------------------------


def test_registry_has_the_three_treatments():
    assert available() == ["fixed", "images", "repulsive"]
    with pytest.raises(ValueError, match="known: fixed, images, repulsive"):
        get("mirror")
    for name in available():
        assert isinstance(BOUNDARIES.create(name), BOUNDARIES.get(name))


# --- image rules ----------------------------------------------------------------


@given(
    shape=st.sampled_from(SHAPES),
    angle=st.floats(-np.pi, np.pi),
    amount=st.floats(0.0, 1.0),
    seed=st.integers(0, 2**31),
)
def test_image_rules_hold_exactly_in_the_wall_frame(shape, angle, amount, seed):
    rng = np.random.default_rng(seed)
    banks = list(channel(shape, angle, amount))
    l = 10.0
    pts = inside_points(banks, rng, 30, margin=0.5 * l + 1e-6)
    p = parcels_at(pts, l, velocity=rng.normal(size=(30, 2)))
    p.sxx[:], p.syy[:], p.sxy[:] = rng.normal(size=(3, 30)) * 1e3
    p.pressure[:] = rng.random(30) * 1e3
    p.concentration[:] = rng.random(30) * 0.6 + 0.01
    treatment = get("images")(min_image_depth=0.5)
    g = treatment.ghosts(p, banks)
    # every parcel within 2l of a bank has exactly one image per such bank
    expected = sum(int(np.sum(b.project(pts).distance < 2 * l)) for b in banks)
    assert g.n == expected
    for k in range(g.n):
        s = g.source[k]
        # which bank mirrored it: the one whose nearest point is the midpoint
        mid = 0.5 * (g.position[k] + p.position[s])
        frames = [wall_frame(b, p.position[s : s + 1]) for b in banks]
        fr = min(frames, key=lambda f: np.hypot(*(f.foot[0] - mid)))
        np.testing.assert_allclose(mid, fr.foot[0], atol=1e-9 * LENGTH)
        n = fr.normal
        np.testing.assert_allclose(
            g.position[k] - p.position[s], -2 * fr.distance[0] * n[0], atol=1e-9 * LENGTH
        )
        v, vs = p.velocity[s], g.velocity[k]
        t = fr.tangent[0]
        assert np.isclose(vs @ t, v @ t, atol=1e-12)
        assert np.isclose(vs @ n[0], -(v @ n[0]), atol=1e-12)
        a = (p.sxx[s : s + 1], p.syy[s : s + 1], p.sxy[s : s + 1])
        b = (g.sxx[k : k + 1], g.syy[k : k + 1], g.sxy[k : k + 1])
        assert np.isclose(normal_stress(*b, n), normal_stress(*a, n), rtol=1e-12, atol=1e-9)
        tn = np.array([t[1], -t[0]])[None, :]  # normal of the tangent direction: sigma_tt
        assert np.isclose(normal_stress(*b, tn), normal_stress(*a, tn), rtol=1e-12, atol=1e-9)
        assert np.isclose(shear_stress(*b, n), -shear_stress(*a, n), rtol=1e-12, atol=1e-9)
        for name in (
            "mass",
            "concentration",
            "pressure",
            "thickness",
            "density",
            "smoothing_length",
        ):
            assert getattr(g, name)[k] == getattr(p, name)[s]


def test_image_rules_for_a_wall_along_x_are_the_papers():
    wall = Polyline([[0.0, 0.0], [100.0, 0.0]])
    p = parcels_at(np.array([[30.0, 12.0]]), 10.0, velocity=np.array([[0.3, -0.2]]))
    p.sxx[:], p.syy[:], p.sxy[:] = -5.0, -7.0, 2.0
    g = get("images")().ghosts(p, [wall])
    np.testing.assert_allclose(g.position, [[30.0, -12.0]])
    np.testing.assert_allclose(g.velocity, [[0.3, 0.2]])
    assert (g.sxx[0], g.syy[0], g.sxy[0]) == (-5.0, -7.0, -2.0)


def test_image_of_a_parcel_near_the_wall_keeps_the_minimum_depth():
    # pitfall 4: a parcel on the wall must not sit on its own image
    wall = Polyline([[0.0, 0.0], [100.0, 0.0]])
    p = parcels_at(np.array([[30.0, 0.5], [40.0, 0.0]]), 10.0)
    g = get("images")(min_image_depth=0.5).ghosts(p, [wall])
    np.testing.assert_allclose(g.position[:, 1], [-5.0, -5.0])
    g0 = get("images")(min_image_depth=0.0).ghosts(p, [wall])
    np.testing.assert_allclose(g0.position[:, 1], [-0.5, 0.0])


def test_mirror_stress_is_an_involution_and_keeps_invariants():
    rng = np.random.default_rng(1)
    ang = rng.uniform(-np.pi, np.pi, 50)
    n = np.column_stack([np.cos(ang), np.sin(ang)])
    s = rng.normal(size=(3, 50))
    m = mirror_stress(*s, n)
    back = mirror_stress(*m, n)
    np.testing.assert_allclose(back, s, atol=1e-12)
    np.testing.assert_allclose(m[0] + m[1], s[0] + s[1], atol=1e-12)  # trace
    np.testing.assert_allclose(m[0] * m[1] - m[2] ** 2, s[0] * s[1] - s[2] ** 2, atol=1e-12)


# --- crossing guard -------------------------------------------------------------


@given(
    shape=st.sampled_from(SHAPES),
    angle=st.floats(-np.pi, np.pi),
    amount=st.floats(0.0, 1.0),
    courant=st.floats(0.01, 1.0),
    seed=st.integers(0, 2**31),
)
def test_images_never_let_a_parcel_cross_a_bank(shape, angle, amount, courant, seed):
    """Ballistic moves of up to one smoothing length per step (|v| dt / l <= 1, eq. 36 with
    beta = 1), aimed at the banks from random angles, over 10 steps."""
    rng = np.random.default_rng(seed)
    banks = list(channel(shape, angle, amount))
    l, dt = 10.0, 1.0
    poly = channel_polygon(banks)
    pts, vel = [], []
    for i in range(40):
        b = banks[i % 2]
        foot = b.point_at(rng.uniform(0.2, 0.8) * b.length)
        f = wall_frame(b, foot[None, :] + 1e-3 * b.project(foot[None, :]).normal)
        inward = f.normal[0] if points_in_polygon(foot + 1e-3 * f.normal, poly)[0] else -f.normal[0]
        # start within 5 steps of the bank, aim at it from a random angle
        d = rng.uniform(1e-3, 5.0) * courant * l
        a = rng.uniform(-0.45 * np.pi, 0.45 * np.pi)
        tangent = np.array([inward[1], -inward[0]])
        pts.append(foot + d * inward)
        vel.append(-courant * l / dt * (np.cos(a) * inward + np.sin(a) * tangent))
    pts, vel = np.array(pts), np.array(vel)
    p = parcels_at(pts, l, velocity=vel)
    treatment = get("images")()
    for _ in range(10):
        old = p.position.copy()
        p.position += dt * p.velocity
        treatment.constrain(p, old, banks)
        assert not crossing_mask(old, p.position, banks).any()
        for b in banks:
            assert np.all(b.project(p.position).distance > 0)
        assert np.all(np.hypot(*(p.position - old).T) <= courant * l + 1e-9)
    assert treatment.guard_actions > 0  # the harness did aim at the banks


def test_guard_removes_the_normal_velocity_and_keeps_the_tangential():
    wall = Polyline([[0.0, 0.0], [100.0, 0.0]])
    p = parcels_at(np.array([[30.0, 2.0]]), 10.0, velocity=np.array([[1.0, -5.0]]))
    old = p.position.copy()
    p.position += p.velocity
    t = get("images")()
    t.constrain(p, old, [wall])
    assert t.guard_actions == 1 and t.guarded_ids == {0}
    np.testing.assert_allclose(p.velocity, [[1.0, 0.0]])
    assert 0 < p.position[0, 1] <= 2.0


# --- forces -----------------------------------------------------------------------


def _pair_force_symmetric(pi, pj, si, sj, mi, mj, Mi, Mj, l):
    """Reference symmetric SPH internal force of j on i (eqs. 20-21 form), N."""
    d = pi - pj
    r = np.hypot(*d)
    dw = -2 * r / l**2 * np.exp(-((r / l) ** 2)) / (np.pi * l**2)
    grad = dw * d / r
    S = si / Mi**2 + sj / Mj**2
    return mi * mj * (S @ grad)


@given(
    angle=st.floats(-np.pi, np.pi),
    dist=st.floats(0.6, 1.9),
    stress=st.lists(st.floats(-1e4, 1e4, allow_subnormal=False), min_size=3, max_size=3),
)
def test_frictionless_image_wall_pushes_along_its_normal(angle, dist, stress):
    l = 10.0
    c, s = np.cos(angle), np.sin(angle)
    wall = Polyline([[-500 * c, -500 * s], [500 * c, 500 * s]])
    n = np.array([-s, c])
    p = parcels_at(np.array([dist * l * n]), l)
    p.sxx[:], p.syy[:], p.sxy[:] = stress
    t = get("images")(friction_coefficient=0.0)
    g = t.ghosts(p, [wall])
    assert g.n == 1
    Si = np.array([[p.sxx[0], p.sxy[0]], [p.sxy[0], p.syy[0]]])
    Sj = np.array([[g.sxx[0], g.sxy[0]], [g.sxy[0], g.syy[0]]])
    f = _pair_force_symmetric(
        p.position[0], g.position[0], Si, Sj, p.mass[0], g.mass[0], p.density[0], g.density[0], l
    )
    tangent = np.array([c, s])
    scale = p.mass[0] ** 2 * max(map(abs, stress)) / p.density[0] ** 2 / l**3
    assert abs(f @ tangent) <= 1e-9 * scale
    extra = t.forces(p, [wall], np.zeros((1, 2)), np.ones((1, 2)), dt=1.0)
    np.testing.assert_array_equal(extra, 0.0)


@given(angle=st.floats(-np.pi, np.pi), frac=st.floats(0.05, 0.99))
def test_frictionless_repulsive_wall_pushes_along_its_normal(angle, frac):
    c, s = np.cos(angle), np.sin(angle)
    wall = Polyline([[-500 * c, -500 * s], [500 * c, 500 * s]])
    n = np.array([-s, c])
    p = parcels_at(np.array([frac * 5.0 * n]), 10.0)  # r0 = 0.5 l0 = 5 m
    t = get("repulsive")(friction_coefficient=0.0)
    f = t.forces(p, [wall], np.zeros((1, 2)), np.array([[3.0, -2.0]]), dt=1.0)[0]
    assert f @ n > 0
    assert abs(f @ np.array([c, s])) <= 1e-12 * np.hypot(*f)


@given(
    v_t=st.floats(-2, 2),
    f_t=st.floats(-1e6, 1e6),
    f_n=st.floats(0, 1e6),
    mass=st.floats(1e3, 1e6),
    dt=st.floats(0.01, 10),
    coefficient=st.floats(0, 2),
)
def test_bank_friction_never_reverses_and_never_exceeds_coulomb(
    v_t, f_t, f_n, mass, dt, coefficient
):
    tangent = np.array([[0.6, 0.8]])
    vel = v_t * tangent
    drive = f_t * tangent + 7.0 * np.array([[0.8, -0.6]])  # plus a normal part
    f = coulomb_friction(np.array([f_n]), tangent, vel, drive, np.array([mass]), coefficient, dt)[0]
    ft = f @ tangent[0]
    assert abs(ft) <= coefficient * f_n * (1 + 1e-12) + 1e-12
    np.testing.assert_allclose(f, ft * tangent[0], atol=1e-9 * (abs(ft) + 1))
    # sliding or static exactly as coulomb_friction classifies it (the projected speed
    # against REST_SPEED: v_t = 1e-9 projects to 1.0000000000000002e-9, which slides)
    if abs(vel[0] @ tangent[0]) > REST_SPEED:
        assert ft * v_t <= 0  # opposes the sliding
        new = mass * v_t + dt * (f_t + ft)
        old_dir = np.sign(v_t)
        if mass * v_t * old_dir + dt * f_t * old_dir >= 0:
            assert new * old_dir >= -1e-9 * (mass * abs(v_t) + dt * abs(f_t))  # not reversed
    else:
        # static hold only (round-off of the projection: the drive also has a normal part of 7 N)
        assert ft * f_t <= 0 and abs(ft) <= abs(f_t) + 1e-12 * (abs(f_t) + 7.0)


def test_bank_friction_only_while_ice_presses_on_the_bank():
    assert normal_bank_force(np.array([5.0]), 0.6, 0.2, 50.0)[0] == 0.0
    assert normal_bank_force(np.array([-5.0]), 0.6, 0.2, 50.0)[0] == pytest.approx(30.0)
    wall = Polyline([[0.0, 0.0], [1000.0, 0.0]])
    p = parcels_at(np.array([[300.0, 5.0]]), 10.0, velocity=np.array([[0.5, 0.0]]))
    t = get("images")(friction_coefficient=1.04)
    p.syy[:] = 1e3  # tension across the bank
    assert np.all(t.forces(p, [wall], np.zeros((1, 2)), np.zeros((1, 2)), dt=1.0) == 0)
    p.syy[:] = -1e3  # compression: eq. 40, F_f = tan(phi_B) sigma_N N t l_B
    f = t.forces(p, [wall], np.zeros((1, 2)), np.zeros((1, 2)), dt=1e-3)
    l_b = np.sqrt(p.mass[0] / (917 * 0.6 * 0.2))
    assert f[0, 0] == pytest.approx(-1.04 * 1e3 * 0.6 * 0.2 * l_b)
    assert f[0, 1] == 0.0


# --- where repulsive walls hold and where they fail --------------------------------


def _ballistic_repulsive(speed, dt, angle, steps, strength=10.0, r0=5.0, start=0.99):
    wall = Polyline([[-1e4, 0.0], [1e4, 0.0]])
    t = get("repulsive")(strength=strength, cutoff=r0, friction_coefficient=0.0)
    p = parcels_at(
        np.array([[0.0, start * r0]]),
        10.0,
        velocity=speed * np.array([[np.sin(angle), -np.cos(angle)]]),
    )
    for _ in range(steps):
        f = t.forces(p, [wall], np.zeros((1, 2)), np.zeros((1, 2)), dt=dt)
        p.velocity += dt * f / p.mass[:, None]
        old = p.position.copy()
        p.position += dt * p.velocity
        t.constrain(p, old, [wall])
    return t.crossings


@given(speed=st.floats(0.01, 3.0), angle=st.floats(-1.4, 1.4))
def test_repulsive_wall_holds_for_small_steps(speed, angle):
    """Stated condition: |v| dt <= 0.01 r0 and v^2 / 2 <= D (here D = 10 m^2/s^2, r0 = 5 m)."""
    r0 = 5.0
    dt = 0.01 * r0 / speed
    assume(speed**2 / 2 <= 10.0)
    assert _ballistic_repulsive(speed, dt, angle, steps=250) == 0


def test_repulsive_wall_lets_a_parcel_through_when_a_step_jumps_the_layer():
    # a move of 2 r0 per step jumps over the repulsive layer: the parcel crosses
    assert _ballistic_repulsive(speed=1.0, dt=10.0, angle=0.0, steps=3, start=1.5) >= 1
    assert lennard_jones_acceleration(np.array([6.0]), 5.0, 10.0, 12, 4)[0] == 0.0


# --- fixed particles ---------------------------------------------------------------


@given(shape=st.sampled_from(SHAPES), angle=st.floats(-np.pi, np.pi), amount=st.floats(0, 1))
def test_fixed_particles_lie_on_and_behind_the_walls_at_rest(shape, angle, amount):
    banks = list(channel(shape, angle, amount))
    rng = np.random.default_rng(0)
    pts = inside_points(banks, rng, 200, margin=1.0)
    p = parcels_at(pts, 10.0)
    t = get("fixed")(spacing=5.0, layers=2)
    g = t.ghosts(p, banks)
    assert g.n > 0
    assert np.all(g.source == -1)
    np.testing.assert_array_equal(g.velocity, 0.0)
    np.testing.assert_allclose(g.smoothing_length, 5.0)
    poly = channel_polygon(banks)
    # none inside the channel (beyond round-off on the wall line itself)
    d = np.min([b.project(g.position).distance for b in banks], axis=0)
    inside = points_in_polygon(g.position, poly) & (d > 1e-6)
    assert not inside.any()


# --- bad input -----------------------------------------------------------------------


def test_self_intersecting_bank_is_rejected_naming_segments():
    left = Polyline([[0, 100], [100, 100], [100, 150], [50, 50], [0, 120]])
    right = Polyline([[0, 0], [200, 0]])
    msg = r"left bank self-intersects: segment 0 .* segment 2 .* near \(75, 100\)"
    with pytest.raises(ValueError, match=msg):
        channel_polygon([left, right])


def test_crossing_banks_are_rejected():
    left = Polyline([[0, 100], [200, -10]])
    right = Polyline([[0, 0], [200, 0]])
    with pytest.raises(ValueError, match=r"banks cross each other"):
        channel_polygon([left, right])


def test_parcels_outside_the_banks_are_rejected_with_where():
    banks = list(channel("straight"))
    check_parcels_inside(np.array([[50.0, 50.0]]), 10.0, banks)
    with pytest.raises(
        ValueError,
        match=r"parcel 1 at \(50, -4\) starts 4 m outside the right "
        r"bank, within one smoothing length \(l = 10 m\)",
    ):
        check_parcels_inside(np.array([[50.0, 50.0], [50.0, -4.0]]), 10.0, banks)
    with pytest.raises(
        ValueError,
        match=r"banks do not enclose the parcels: parcel 0 at "
        r"\(50, 130\) lies 30 m outside the left bank",
    ):
        check_parcels_inside(np.array([[50.0, 130.0]]), 10.0, banks)


def test_boom_must_be_anchored_between_the_banks():
    banks = list(channel("straight"))
    check_boom(Polyline([[300, 0], [300, 100]]), banks)
    check_boom(Polyline([[300, 0], [320, 50], [300, 100]]), banks)
    with pytest.raises(ValueError, match=r"last end \(300, 80\) is 20 m from the nearest bank"):
        check_boom(Polyline([[300, 0], [300, 80]]), banks)
    with pytest.raises(ValueError, match=r"both ends lie on the right bank"):
        check_boom(Polyline([[300, 0], [320, 50], [340, 0]]), banks)


def test_a_boom_short_of_its_banks_is_closed_onto_them():
    """Ends within the anchor tolerance are moved onto the banks: no gap for the ice.

    The reconstructed section 5 boom stopped 0.165 m short of each bank, and a parcel
    (a point) went round its end and out of the reach (found 2026-12-24).
    """
    from riverice.geometry.channel import Boom, Channel
    from riverice.hydro.prescribed import UniformCurrent
    from riverice.simulation import Simulation, lattice_parcels

    ch = Channel.straight(400.0, 40.0)
    boom = Boom([[300.0, 0.4], [310.0, 20.0], [300.0, 39.7]], name="short")
    ch.add_boom(boom)
    assert ch.booms[0] is boom  # the caller's object, in which the loads are recorded
    v = boom.line.vertices
    np.testing.assert_allclose(v[[0, -1]], [[300.0, 0.0], [300.0, 40.0]])
    np.testing.assert_allclose(v[1], [310.0, 20.0])  # the interior is left alone
    # ice pressed against it, hugging the banks, stays upstream of it
    p = lattice_parcels(200.0, 290.0, 0.0, 40.0, 10.0, 0.3, 0.6)
    sim = Simulation(p, ch, hydrodynamics=UniformCurrent((1.0, 0.0)))
    sim.run(1200.0)
    assert sim.state.mass_out == 0.0 and sim.state.boom_crossings == 0
    assert (sim.parcels.position[:, 0] < 310.0).all()


@pytest.mark.parametrize("name", ["images", "repulsive", "fixed"])
def test_friction_coefficient_outside_zero_to_infinity_is_rejected(name):
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match=r"friction_coefficient = .* \[0, inf\)"):
            get(name)(friction_coefficient=bad)
    assert check_friction_coefficient(0.0) == 0.0


def test_ghosts_empty_without_walls():
    p = parcels_at(np.array([[0.0, 0.0]]))
    for name in available():
        g = get(name)().ghosts(p, [])
        assert isinstance(g, Ghosts) and g.n == 0


def test_refreshed_ghosts_follow_their_parcels_and_fixed_ones_keep_their_state():
    banks = list(channel("bend", 0.3, 0.7))
    rng = np.random.default_rng(3)
    pts = inside_points(banks, rng, 60, margin=1.0)
    p = parcels_at(pts, 10.0, velocity=rng.normal(size=(60, 2)))
    images = get("images")()
    g = images.ghosts(p, banks)
    # the parcels' state changes after the ghosts were made (density, stress passes)
    p.velocity[:] = rng.normal(size=(60, 2))
    p.sxx[:], p.syy[:], p.sxy[:] = rng.normal(size=(3, 60))
    p.density[:] *= 1.7
    fresh = images.ghosts(p, banks)
    r = g.refreshed(p)
    for name in ("velocity", "sxx", "syy", "sxy", "density", "mass", "position"):
        np.testing.assert_allclose(getattr(r, name), getattr(fresh, name), atol=1e-12)
    fixed = get("fixed")(spacing=5.0)
    gf = fixed.ghosts(p, banks)
    # fixed particles keep their own velocity (zero), mass, density and size, and carry the
    # state of their nearest parcel as it is now (not as it was when they were made)
    p.sxx[:], p.syy[:], p.sxy[:] = rng.normal(size=(3, 60))
    p.concentration[:] = rng.uniform(0.3, 0.6, 60)
    p.thickness[:] = rng.uniform(0.2, 2.0, 60)
    p.pressure[:] = rng.uniform(10.0, 900.0, 60)
    rf = gf.refreshed(p)
    for name in ("velocity", "density", "mass", "smoothing_length"):
        np.testing.assert_array_equal(getattr(rf, name), getattr(gf, name))
    assert np.all(gf.source == -1) and np.all(gf.stress_source >= 0)
    near = cKDTree(p.position).query(gf.position)[1]
    np.testing.assert_array_equal(gf.stress_source, near)
    for name in ("sxx", "syy", "sxy", "concentration", "thickness", "pressure"):
        np.testing.assert_array_equal(getattr(rf, name), getattr(p, name)[near])
        assert not np.array_equal(getattr(gf, name), getattr(rf, name))
    src, r = gf.stress_maps(p.position)
    np.testing.assert_array_equal(src, near)
    np.testing.assert_array_equal(r, np.broadcast_to(np.eye(2), r.shape))


def test_corner_image_in_a_right_angled_corner_is_the_point_reflection():
    walls = [Polyline([[0.0, 0.0], [100.0, 0.0]]), Polyline([[0.0, 0.0], [0.0, 100.0]])]
    p = parcels_at(np.array([[6.0, 8.0]]), 10.0, velocity=np.array([[0.3, -0.2]]))
    p.sxx[:], p.syy[:], p.sxy[:] = -5.0, -7.0, 2.0
    g = get("images")().ghosts(p, walls)
    assert g.n == 3
    np.testing.assert_allclose(g.position, [[6.0, -8.0], [-6.0, 8.0], [-6.0, -8.0]])
    np.testing.assert_allclose(g.velocity[2], [-0.3, 0.2])
    np.testing.assert_allclose([g.sxx[2], g.syy[2], g.sxy[2]], [-5.0, -7.0, 2.0])
    np.testing.assert_allclose([g.sxy[0], g.sxy[1]], [-2.0, -2.0])
    assert get("images")(corner_images=False).ghosts(p, walls).n == 2


# --- active walls: a block of ice pushed onto a wall (riverice.boundaries.probe) -------
# Load ratio Pi = carried weight per wall length / ice pressure capacity P0 N t
# (see the probe's docstring); 3 x 6 lattice, 300 steps, Courant 0.25.


def _probe(name: str, load: float):
    from riverice.boundaries.probe import wall_push_probe

    return wall_push_probe(get(name)(friction_coefficient=0.0), load, rows=3, columns=6, steps=300)


def test_images_hold_an_active_wall_without_the_guard_up_to_pi_3_and_with_it_beyond():
    r = _probe("images", 3.0)
    assert r.crossings == 0 and r.guard_actions == 0 and r.outside_at_end == 0
    r = _probe("images", 30.0)
    assert r.outside_at_end == 0  # the guard puts back what the images let through
    assert r.guard_actions > 0  # measured: the images alone do not hold at Pi = 30


def test_fixed_particles_hold_up_to_pi_10_and_let_parcels_through_at_pi_30():
    r = _probe("fixed", 10.0)
    assert r.crossings == 0 and r.outside_at_end == 0
    r = _probe("fixed", 30.0)
    assert r.crossings > 0 and r.outside_at_end > 0


def test_repulsive_wall_with_default_parameters_lets_parcels_through_an_active_wall():
    # measured: the free edge of the block (no images) is pushed out by the ice's own
    # pressure; the constant Lennard-Jones force does not stop it at Pi = 3
    r = _probe("repulsive", 3.0)
    assert r.crossings > 0


def test_fig4_measure_recovers_an_eq48_jam_and_the_bank_stress_balance():
    """The Fig. 4 measuring code, on a synthetic jam that follows eq. 48 exactly."""
    from riverice import analytic
    from verification.fig4_bank_friction import measure

    width, size, x_boom = 500.0, 25.0, 4500.0
    eq = dict(width=width, v_water=0.6, c_w=0.02, concentration=0.6, friction_angle_deg=46.0)
    length, _ = analytic.jam_length_eq48(540.0, **eq)
    xs = np.arange(x_boom - length + size / 2, x_boom, size)
    ys = (np.arange(width / size) + 0.5) * size
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pos = np.column_stack([gx.ravel(), gy.ravel()])
    t = analytic.jam_thickness_eq48(pos[:, 0] - (x_boom - length), **eq)
    p = Parcels.from_arrays(pos, 1.0, size, np.maximum(t, 1e-3), 0.6)
    # a rest state with the bank stress ratio eqs. 48-49 assume, k = 1 - sin(phi)
    k = 1 - np.sin(np.radians(46.0))
    p.sxx[:] = -1e3 * t
    p.syy[:] = k * p.sxx
    r = measure(
        p,
        x_boom=x_boom,
        width=width,
        parcel_size=size,
        current=0.6,
        c_w=0.02,
        t_io=0.2,
        concentration=0.6,
        max_concentration=0.6,
        friction_angle_deg=46.0,
        bank_friction=np.tan(np.radians(46.0)),
        fill=4500.0,
    )
    assert r["l2"] < 0.01
    assert abs(r["length_error"]) < size / length
    assert r["aspect_ratio"] == pytest.approx(length / width, abs=size / width)
    assert r["aspect_ratio"] == r["length_sim"] / width
    assert r["bank_stress_ratio"] == pytest.approx(k)
    # with that k the "SPH-consistent" prediction is eqs. 48-49 themselves
    assert r["t_eq_sph_consistent"] == pytest.approx(r["t_eq"], rel=0.02)
    assert r["mu1_sph_consistent"] == pytest.approx(
        analytic.pariset_hausser_coefficients()[0], rel=0.02
    )



def test_fig4_strength_at_critical_is_the_share_of_strength_reached_before_the_stoppage():
    """``_strength_at_critical``: thickness-weighted P_c/P over critical body parcels only."""
    from verification.fig4_bank_friction import _strength_at_critical

    pos = np.column_stack([np.arange(4.0) * 25.0, np.full(4, 10.0)])
    p = Parcels.from_arrays(pos, 1.0, 25.0, np.array([1.0, 1.0, 2.0, 3.0]), 0.6)
    p.pressure[:] = 1e3 * p.thickness
    body = np.array([True, True, True, False])
    assert np.isnan(_strength_at_critical(p, body))  # nothing critical yet
    p.critical[:] = [False, True, True, True]
    p.pressure_c[:] = [0.0, 0.5e3, 2e3, 0.0]  # parcel 1 at half its strength, 2 at all
    # parcels 1 and 2 (parcel 0 not critical, parcel 3 outside the body): (0.5 + 2 * 1) / 3
    assert _strength_at_critical(p, body) == pytest.approx(2.5 / 3.0)

def _repulsive_approach(use_limit: bool):
    wall = Polyline([[-1e4, 0.0], [1e4, 0.0]])
    t = get("repulsive")(strength=10.0, cutoff=25.0, friction_coefficient=0.0)
    p = parcels_at(np.array([[0.0, 25.0]]), 50.0, velocity=np.array([[0.0, -0.6]]))
    speeds = []
    for _ in range(200):
        dt = min(10.0, t.max_time_step(p, [wall])) if use_limit else 10.0
        f = t.forces(p, [wall], np.zeros((1, 2)), np.zeros((1, 2)), dt=dt)
        p.velocity += dt * f / p.mass[:, None]
        old = p.position.copy()
        p.position += dt * p.velocity
        t.constrain(p, old, [wall])
        speeds.append(np.hypot(*p.velocity[0]))
    return t.crossings, max(speeds)


def test_repulsive_time_step_limit_keeps_a_ballistic_approach_stable():
    """Fig. 4 scales (r0 = 25 m, D = 10 m^2/s^2, 0.6 m/s): a 10 s step blows up or crosses;
    the treatment's own step limit bounces the parcel back (symplectic Euler: within 20 %)."""
    crossings, top = _repulsive_approach(use_limit=True)
    assert crossings == 0 and top <= 0.6 * 1.2
    crossings, top = _repulsive_approach(use_limit=False)
    assert crossings > 0 or top > 5 * 0.6
    wall = Polyline([[-1e4, 0.0], [1e4, 0.0]])
    assert np.isinf(get("images")().max_time_step(parcels_at(np.zeros((1, 2))), [wall]))


@pytest.mark.parametrize("shape", ["bend", "narrowing"])
def test_images_keep_every_parcel_inside_end_to_end_with_the_simulation(shape):
    """The whole simulator, a current driving ice obliquely into the banks of a bend or a
    narrowing with a boom at its end: no parcel leaves the channel (the images hold, the
    guard corrects what they let through and says how often)."""
    from riverice.forces import ExternalForces
    from riverice.geometry.channel import Channel
    from riverice.hydro.prescribed import UniformCurrent
    from riverice.simulation import Simulation

    left, right = channel(shape, 0.0, 1.0)
    ch = Channel(left.vertices, right.vertices)
    rng = np.random.default_rng(5)
    pts = inside_points([left, right], rng, 40, margin=6.0)
    p = Parcels.from_arrays(pts, 10.0**2 * 917 * 0.6 * 0.2, 10.0, 0.2, 0.6)
    p.density[:] = 917 * 0.6 * 0.2
    p.initial_density[:] = p.density
    treatment = get("images")()
    sim = Simulation(p, ch, boundary=treatment, hydrodynamics=UniformCurrent((0.8, 0.8)),
                     forces=ExternalForces(water_drag_coefficient=0.02), wall_standoff=0.0,
                     remove_outflow=False)
    gone = np.zeros(sim.parcels.n, dtype=bool)  # left through the (open) outflow section
    for _ in range(40):
        old = sim.parcels.position.copy()
        sim.step(max_dt=5.0)
        assert not crossing_mask(old, sim.parcels.position, ch.banks).any()
        gone |= ch.outflow.crosses(old, sim.parcels.position)
        assert (ch.contains(sim.parcels.position) | gone).all()
    assert (~gone).sum() >= 20  # most of the ice is still in the reach, against the banks


def test_wall_frame_near_equals_full_frame_within_reach():
    # the bounding-box skip must not change the frame of any point within reach
    from riverice.boundaries.walls import wall_frame, wall_frame_near

    rng = np.random.default_rng(3)
    wall = Polyline([[0.0, 0.0], [40.0, 5.0], [80.0, -3.0]])
    pts = rng.uniform([-20.0, -60.0], [100.0, 60.0], size=(400, 2))
    reach = rng.uniform(2.0, 20.0, size=400)
    full = wall_frame(wall, pts)
    near = wall_frame_near(wall, pts, reach)
    inside = full.distance < reach
    assert 0 < inside.sum() < 400
    assert np.all(near.distance[~np.isfinite(near.distance)] == np.inf)
    for name in ("distance", "foot", "normal", "tangent"):
        np.testing.assert_array_equal(getattr(near, name)[inside], getattr(full, name)[inside])
    assert np.all(near.distance[~inside] >= reach[~inside])


def test_image_frames_follow_moved_parcels():
    # ghosts() and forces() share cached frames; a move must invalidate them
    bottom = Polyline([[0.0, 0.0], [100.0, 0.0]])
    p = Parcels.from_arrays(np.array([[50.0, 1.0], [50.0, 30.0]]), np.ones(2), 2.0, 0.2, 0.6)
    boundary = get("images")()
    assert boundary.ghosts(p, [bottom]).source.tolist() == [0]
    p.position[:] = [[50.0, 30.0], [50.0, 1.0]]  # moved in place
    assert boundary.ghosts(p, [bottom]).source.tolist() == [1]


def test_fixed_particle_boom_loads_use_the_steps_stress_and_not_the_parcel_order():
    """Fixed particles are nobody's image: they were taken for the boom's by the segment
    from parcel 0 and given zero stress, so the load was about half the force the step
    applied and changed with the parcels' order (found by a review)."""
    from riverice.geometry.channel import Channel
    from riverice.hydro.prescribed import UniformCurrent
    from riverice.simulation import Simulation, lattice_parcels

    def run(reverse):
        p = lattice_parcels(40.0, 110.0, 0.0, 40.0, 5.0, 0.2, 0.6)
        if reverse:
            p = p.select(np.arange(p.n)[::-1])
        sim = Simulation(p, Channel.straight(200.0, 40.0, booms_at=(120.0,)), boundary="fixed",
                         hydrodynamics=UniformCurrent((0.6, 0.0)))
        sim.run(150.0)
        return sim, sim.channel.booms[0].load_series()[1]

    _, forward = run(False)
    _, backward = run(True)
    assert forward.max() > 0
    np.testing.assert_allclose(backward, forward, rtol=0, atol=1e-9 * forward.max())
