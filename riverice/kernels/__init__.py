"""Smoothing kernels (eq. 17 and others), behind one :class:`Kernel` contract."""

from riverice.kernels.base import KERNELS, Kernel

get = KERNELS.get
available = KERNELS.available

__all__ = ["KERNELS", "Kernel", "available", "get"]
