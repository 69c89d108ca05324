"""Smoothing kernels (eq. 17 and others), behind one :class:`Kernel` contract.

Registered names: ``gaussian`` (eq. 17, the paper's square 4l x 4l window),
``gaussian_circle``, ``gaussian_renormalised``, ``cubic_spline``,
``wendland_c2``, ``quintic_spline``.
"""

from riverice.kernels import cubic_spline, gaussian, quintic, wendland  # noqa: F401
from riverice.kernels.base import KERNELS, Kernel
from riverice.kernels.cubic_spline import CubicSpline
from riverice.kernels.gaussian import Gaussian, GaussianCircle, GaussianRenormalised
from riverice.kernels.quintic import QuinticSpline
from riverice.kernels.wendland import WendlandC2

get = KERNELS.get
available = KERNELS.available

__all__ = [
    "KERNELS",
    "CubicSpline",
    "Gaussian",
    "GaussianCircle",
    "GaussianRenormalised",
    "Kernel",
    "QuinticSpline",
    "WendlandC2",
    "available",
    "get",
]
