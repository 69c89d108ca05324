"""Boundary data as functions of time: constants, callables or tabulated series (SI units)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from riverice.validation import check_finite_array


def as_time_function(name: str, value: float | ArrayLike | Callable[[float], float] | None,
                     ) -> Callable[[float], float] | None:
    """Turn boundary data into a function of time t (s).

    Parameters
    ----------
    name : str
        Parameter name for error messages.
    value : None, float, callable or (times, values)
        ``None`` (not given), a constant, ``f(t)``, or a pair of equal-length arrays
        (times increasing, s; values) interpolated linearly and held constant
        outside the table (a hydrograph or a stage series).

    Raises
    ------
    ValueError
        If a constant is not finite, or the table is malformed.
    """
    if value is None:
        return None
    if callable(value):
        return value
    if np.ndim(value) == 0:
        v = float(value)
        if not np.isfinite(v):
            raise ValueError(f"{name} = {value!r} is not finite")
        return lambda t: v
    try:
        times, values = (np.asarray(a, np.float64) for a in value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a number, a callable f(t) or a pair (times, values); got {value!r}"
        ) from None
    if times.ndim != 1 or times.shape != values.shape or times.size < 1:
        raise ValueError(
            f"{name}: times and values must be 1-D of equal length, got {times.shape}, "
            f"{values.shape}"
        )
    check_finite_array(f"{name} times", times)
    check_finite_array(f"{name} values", values)
    if np.any(np.diff(times) <= 0):
        raise ValueError(f"{name}: times must be strictly increasing")
    return lambda t: float(np.interp(t, times, values))
