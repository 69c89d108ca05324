"""Prescribed currents: the water is given, not computed (verification cases, teaching).

Two models are registered in :data:`~riverice.hydro.HYDRODYNAMICS`:

- ``"uniform"``: a constant current (u, v), flat surface (or a constant
  surface slope), constant or infinite depth;
- ``"function"``: any user function ``f(x, y, t) -> (u, v)`` (optionally also
  returning eta and its slope), for curved channels or unsteady currents.

Neither model is changed by the ice: :meth:`advance` only moves the clock.
Units: m, s, m/s.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from riverice.hydro.base import HYDRODYNAMICS, Hydrodynamics, WaterSample
from riverice.parcels import Parcels
from riverice.validation import check_positive


def _points(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (n, 2), got {p.shape}")
    return p


@HYDRODYNAMICS.register("uniform")
class UniformCurrent(Hydrodynamics):
    """A steady, spatially uniform current.

    Parameters
    ----------
    velocity : tuple of float
        Current (u, v), m/s.
    surface_slope : tuple of float
        Constant water-surface slope (d eta/dx, d eta/dy), dimensionless (drives
        the gravity term of eqs. 33-34).
    depth : float
        Water depth H, m (``inf``: deep water, no grounding).
    eta0 : float
        Surface elevation at the origin, m.
    """

    def __init__(self, velocity: tuple[float, float] = (0.6, 0.0),
                 surface_slope: tuple[float, float] = (0.0, 0.0), depth: float = float("inf"),
                 eta0: float = 0.0) -> None:
        vel = tuple(float(c) for c in velocity)
        slope = tuple(float(c) for c in surface_slope)
        if len(vel) != 2 or not np.all(np.isfinite(vel)):
            raise ValueError(f"velocity = {velocity!r}; must be two finite numbers (m/s)")
        if len(slope) != 2 or not np.all(np.isfinite(slope)):
            raise ValueError(f"surface_slope = {surface_slope!r}; must be two finite numbers")
        if not (depth == float("inf")):
            check_positive("depth", depth)
        self.velocity = vel
        self.surface_slope = slope
        self.depth = float(depth)
        self.eta0 = float(eta0)
        self.time = 0.0

    def sample(self, points: np.ndarray, time: float | None = None) -> WaterSample:
        """Current, surface and depth at ``points`` (shape (n, 2), m)."""
        p = _points(points)
        n = p.shape[0]
        sx, sy = self.surface_slope
        return WaterSample(
            u=np.full(n, self.velocity[0]),
            v=np.full(n, self.velocity[1]),
            eta=self.eta0 + sx * p[:, 0] + sy * p[:, 1],
            deta_dx=np.full(n, sx),
            deta_dy=np.full(n, sy),
            depth=np.full(n, self.depth),
        )

    def advance(self, dt: float, parcels: Parcels | None = None) -> None:
        """Move the clock by ``dt`` s (the current does not respond to the ice)."""
        self.time += float(dt)

    def __repr__(self) -> str:
        return (f"UniformCurrent(velocity={self.velocity!r}, surface_slope={self.surface_slope!r},"
                f" depth={self.depth!r}, eta0={self.eta0!r})")


@HYDRODYNAMICS.register("function")
class FunctionCurrent(Hydrodynamics):
    """A current given by a user function of position and time.

    Parameters
    ----------
    current : callable
        ``current(x, y, t)`` with x, y arrays (m) and t a float (s), returning
        ``(u, v)`` (m/s) or ``(u, v, eta, deta_dx, deta_dy)``. Arrays broadcast
        to the shape of ``x``.
    depth : float or callable
        Water depth H, m, or a function ``depth(x, y, t)``; ``inf`` = deep water.

    Examples
    --------
    >>> import numpy as np
    >>> hydro = FunctionCurrent(lambda x, y, t: (0.6 * np.ones_like(x), 0.0 * x))
    >>> float(hydro.sample(np.zeros((1, 2))).u[0])
    0.6
    """

    def __init__(self, current: Callable, depth: float | Callable = float("inf")) -> None:
        if not callable(current):
            raise ValueError(f"current = {current!r}; must be a callable f(x, y, t) -> (u, v)")
        if not callable(depth) and depth != float("inf"):
            check_positive("depth", depth)
        self.current = current
        self.depth = depth
        self.time = 0.0

    def sample(self, points: np.ndarray, time: float | None = None) -> WaterSample:
        """Evaluate the user function at ``points`` (shape (n, 2), m) and ``time`` (s)."""
        p = _points(points)
        t = self.time if time is None else float(time)
        x, y = p[:, 0], p[:, 1]
        out = self.current(x, y, t)
        if len(out) == 2:
            u, v = out
            eta = dx = dy = np.zeros_like(x)
        elif len(out) == 5:
            u, v, eta, dx, dy = out
        else:
            raise ValueError(
                f"current function returned {len(out)} values; expected (u, v) or "
                "(u, v, eta, deta_dx, deta_dy)"
            )
        depth = self.depth(x, y, t) if callable(self.depth) else self.depth
        arrs = [np.ascontiguousarray(np.broadcast_to(np.asarray(a, np.float64), x.shape))
                for a in (u, v, eta, dx, dy, depth)]
        for name, a in zip(("u", "v", "eta", "deta_dx", "deta_dy"), arrs[:5], strict=True):
            if not np.all(np.isfinite(a)):
                k = int(np.flatnonzero(~np.isfinite(a))[0])
                raise ValueError(f"current function gave {name}[{k}] = {a[k]!r} at "
                                 f"({x[k]!r}, {y[k]!r}), t = {t!r}; must be finite")
        return WaterSample(*arrs)

    def advance(self, dt: float, parcels: Parcels | None = None) -> None:
        """Move the clock by ``dt`` s."""
        self.time += float(dt)

    def __repr__(self) -> str:
        return f"FunctionCurrent(current={self.current!r}, depth={self.depth!r})"
