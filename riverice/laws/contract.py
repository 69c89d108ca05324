"""The shapes a constitutive law returns, checked where the simulator calls it.

A law from outside riverice that returns two stress components instead of three, a
scalar, or arrays of shape ``(n, 1)`` (which numpy broadcasts into ``(n, n)`` tables)
would fail deep in the step with a message that names neither the law nor the method,
or give wrong ice silently. :func:`checked_output` turns the return value into float64
arrays of shape ``(n,)`` and raises an error that names both otherwise.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def checked_output(law: Any, method: str, value: Any, n: int,
                   count: int) -> tuple[np.ndarray, ...]:
    """``count`` float64 arrays of shape ``(n,)`` from what ``law.<method>`` returned.

    A 0-d value (a constant) is broadcast to ``(n,)``.

    Parameters
    ----------
    law : ConstitutiveLaw
        The law (named in the error).
    method : str
        The method that returned ``value``, e.g. ``"stress"``.
    value : object
        Its return value: one array (``count`` = 1) or a sequence of ``count`` arrays.
    n : int
        Number of parcels.
    count : int
        Number of arrays expected (``ice_strength`` 1, ``viscosities`` 2, ``stress`` 3).

    Returns
    -------
    tuple of ndarray
        ``count`` arrays of shape ``(n,)``.

    Raises
    ------
    ValueError
        Another count or shape, or values that are not numbers, naming the law's class,
        the method, what it returned and what is allowed.
    """
    allowed = (f"allowed: {count} arrays of shape ({n},)" if count > 1
               else f"allowed: an array of shape ({n},)")
    where = f"law {type(law).__name__}.{method}()"
    parts = (value,) if count == 1 else value
    if count > 1 and (not isinstance(parts, tuple | list) or len(parts) != count):
        got = (f"{len(parts)} values" if isinstance(parts, tuple | list)
               else type(parts).__name__)
        raise ValueError(f"{where} returned {got} for {n} parcels; {allowed}")
    out = []
    for k, part in enumerate(parts):
        try:
            a = np.asarray(part, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{where} returned {type(part).__name__} (value {k + 1} of "
                             f"{count}), not numbers; {allowed}") from None
        if a.ndim == 0:
            a = np.full(n, float(a))
        if a.shape != (n,):
            raise ValueError(f"{where} returned shape {a.shape} (value {k + 1} of {count}) "
                             f"for {n} parcels; {allowed}")
        out.append(a)
    return tuple(out)
