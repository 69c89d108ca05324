"""Plug-in kernels and laws that break their contract are named before they give wrong ice."""

import runpy
from pathlib import Path

import numpy as np
import pytest

import riverice.methods  # noqa: F401  (fills the registries)
from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.kernels import KERNELS
from riverice.kernels.contract import check_kernel
from riverice.kernels.cubic_spline import CubicSpline
from riverice.laws.viscous_plastic import ViscousPlasticLaw
from riverice.simulation import Simulation, lattice_parcels

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.parametrize("name", KERNELS.available())
def test_every_builtin_kernel_keeps_the_contract(name):
    check_kernel(KERNELS.create(name))


def test_the_design_page_kernel_keeps_the_contract():
    namespace = runpy.run_path(str(DOCS / "snippets" / "add_kernel.py"))
    try:
        check_kernel(namespace["ParabolicKernel"]())
    finally:
        KERNELS._classes.pop("parabolic", None)


class TwiceTheSpline(CubicSpline):
    """Not normalised: W twice the cubic spline's."""

    def w(self, r, l):
        return 2.0 * super().w(r, l)

    def dw_dr(self, r, l):
        return 2.0 * super().dw_dr(r, l)


class WrongSlope(CubicSpline):
    """dw_dr with the wrong sign."""

    def dw_dr(self, r, l):
        return -super().dw_dr(r, l)


class LeaksPastSupport(CubicSpline):
    """Non-zero beyond its support (a Gaussian-like tail added)."""

    def w(self, r, l):
        return super().w(r, l) + 1e-9 * np.exp(-np.asarray(r) / np.asarray(l))


class ScalarKernel(CubicSpline):
    """Returns one number, whatever the shape of r."""

    def w(self, r, l):
        return 0.1


@pytest.mark.parametrize("kernel, words", [
    (TwiceTheSpline(), "integrates to 2"),
    (WrongSlope(), "but the slope of w there is"),
    (LeaksPastSupport(), "beyond its support"),
    (ScalarKernel(), "w returned shape ()"),
])
def test_a_kernel_that_breaks_the_contract_is_named(kernel, words):
    with pytest.raises(ValueError, match=type(kernel).__name__) as caught:
        check_kernel(kernel)
    assert words in str(caught.value)
    assert "contract of riverice.kernels.base.Kernel" in str(caught.value)


def small_simulation(**parts):
    channel = Channel.straight(300.0, 40.0, booms_at=(250.0,))
    parcels = lattice_parcels(50.0, 150.0, 0.0, 40.0, 10.0, 0.2, 0.6)
    return Simulation(parcels, channel, hydrodynamics=UniformCurrent((0.6, 0.0)), **parts)


def test_the_simulation_checks_a_plugin_kernel_when_it_is_built():
    with pytest.raises(ValueError, match="kernel TwiceTheSpline integrates to 2"):
        small_simulation(kernel=TwiceTheSpline())


class TwoStresses(ViscousPlasticLaw):
    def stress(self, *args, **kwargs):
        return super().stress(*args, **kwargs)[:2]


class ColumnStresses(ViscousPlasticLaw):
    def stress(self, *args, **kwargs):
        return tuple(a[:, None] for a in super().stress(*args, **kwargs))


class ConstantStrength(ViscousPlasticLaw):
    """A constant ice strength, returned as one number: allowed (broadcast)."""

    def ice_strength(self, thickness, concentration):
        return 1000.0


class ListStrength(ViscousPlasticLaw):
    def ice_strength(self, thickness, concentration):
        return [1000.0, 2000.0]


class ThreeViscosities(ViscousPlasticLaw):
    def viscosities(self, *args, **kwargs):
        zeta, eta = super().viscosities(*args, **kwargs)
        return zeta, eta, eta


@pytest.mark.parametrize("law, words", [
    (TwoStresses(), "law TwoStresses.stress() returned 2 values for 40 parcels; allowed: "
                    "3 arrays of shape (40,)"),
    (ColumnStresses(), "law ColumnStresses.stress() returned shape (40, 1) (value 1 of 3)"),
    (ListStrength(), "law ListStrength.ice_strength() returned shape (2,)"),
    (ThreeViscosities(), "law ThreeViscosities.viscosities() returned 3 values"),
])
def test_a_law_returning_the_wrong_shapes_is_named(law, words):
    sim = small_simulation(law=law)
    with pytest.raises(ValueError) as caught:
        sim.run(30.0)
    assert words in str(caught.value)


def test_a_law_returning_a_constant_strength_runs():
    sim = small_simulation(law=ConstantStrength())
    sim.run(30.0)
    assert sim.step_count > 0
    np.testing.assert_array_equal(sim.parcels.pressure, 1000.0)


class RaisesInW(CubicSpline):
    def w(self, r, l):
        raise RuntimeError("boom in w")


def test_a_kernel_that_raises_is_named_with_what_it_raised():
    with pytest.raises(ValueError, match=r"kernel RaisesInW w raised RuntimeError: boom in w "
                                         r"\(called with arrays of shapes \(241,\), \(241,\)\)"):
        check_kernel(RaisesInW())
