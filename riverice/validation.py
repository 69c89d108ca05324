"""Input checks that raise errors naming the parameter, the value and what is allowed."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def _show(value: object) -> str:
    """``repr`` of a value, numpy scalars shown as plain Python numbers (``0.5``, not
    ``np.float64(0.5)``)."""
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def _as_number(name: str, value: object) -> float:
    """``float(value)``; strings are refused (a number was meant, not its text)."""
    if isinstance(value, (str, bytes)):
        raise ValueError(f"{name} must be a number, got the text {value!r}")
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {_show(value)}") from None


def check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    """Return ``value`` as float if it is finite and > 0 (or >= 0).

    Raises
    ------
    ValueError
        Naming ``name``, the value and the allowed range.
    """
    v = _as_number(name, value)
    ok = math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
    if not ok:
        allowed = "[0, inf)" if allow_zero else "(0, inf)"
        raise ValueError(f"{name} = {_show(value)} is outside the allowed range {allowed}")
    return v


def check_range(
    name: str,
    value: float,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Return ``value`` as float if it lies in the stated interval.

    Raises
    ------
    ValueError
        Naming ``name``, the value and the interval.
    """
    v = _as_number(name, value)
    below = v <= low if low_open else v < low
    above = v >= high if high_open else v > high
    if math.isnan(v) or below or above:
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        raise ValueError(
            f"{name} = {_show(value)} is outside the allowed range {lb}{low}, {high}{hb}")
    return v


def check_floating_ice(rho_water: float, rho_ice: float, gravity: float = 9.81
                       ) -> tuple[float, float, float]:
    """``(rho_water, rho_ice, gravity)`` as floats after checking that ice floats.

    Parameters
    ----------
    rho_water, rho_ice : float
        Densities of water and ice, kg/m^3.
    gravity : float
        Gravitational acceleration, m/s^2.

    Returns
    -------
    (rho_water, rho_ice, gravity) : tuple of float

    Raises
    ------
    ValueError
        For a density or gravity that is not finite and > 0, or ``rho_ice >= rho_water``
        (the buoyancy factor ``1 - rho_i/rho`` of eqs. 7 and 47-49 would be <= 0).
    """
    rw = check_positive("rho_water", rho_water)
    ri = check_positive("rho_ice", rho_ice)
    g = check_positive("gravity", gravity)
    if not ri < rw:
        raise ValueError(f"rho_ice = {_show(rho_ice)} kg/m^3 is not below rho_water = "
                         f"{_show(rho_water)} kg/m^3; allowed: floating ice, rho_ice < rho_water "
                         "(the buoyancy factor 1 - rho_i/rho of eqs. 7 and 47-49)")
    return rw, ri, g


def check_choice(name: str, value: str, choices: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``choices``; otherwise raise ValueError listing them."""
    if value not in choices:
        raise ValueError(
            f"{name} = {_show(value)} is not one of {', '.join(map(repr, choices))}")
    return value


def check_finite_array(name: str, array: np.ndarray) -> None:
    """Raise ValueError naming the first non-finite entry of ``array``."""
    a = np.asarray(array)
    bad = ~np.isfinite(a)
    if bad.any():
        idx = np.argwhere(bad)[0]
        where = int(idx[0]) if idx.size == 1 else tuple(int(k) for k in idx)
        raise ValueError(f"{name}[{where}] = {a[tuple(idx)].item()!r} is not finite")


def check_positive_array(name: str, array: np.ndarray) -> None:
    """Raise ValueError naming the first entry of ``array`` that is not finite and > 0."""
    a = np.asarray(array)
    bad = ~(np.isfinite(a) & (a > 0))
    if bad.any():
        idx = np.argwhere(bad)[0]
        where = int(idx[0]) if idx.size == 1 else tuple(int(k) for k in idx)
        raise ValueError(f"{name}[{where}] = {a[tuple(idx)].item()!r}; must be finite and > 0")
