"""The river reach seen by the ice: two banks, an inflow and an outflow section, booms.

Banks are :class:`~riverice.geometry.Polyline` objects, straight or curved,
both running downstream (the left bank on the left of the flow). The inflow
section joins the banks' upstream ends, the outflow section their downstream
ends; together the four lines bound the water surface (a polygon). Booms are
polylines inside that polygon (their ends may touch the banks); they hold all
ice (100 % effective, section 4). Units: m.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from riverice.geometry.checks import channel_polygon, check_boom
from riverice.geometry.polyline import BACKENDS, Polyline
from riverice.validation import check_choice


def _as_polyline(name: str, line) -> Polyline:
    if isinstance(line, Polyline):
        return line
    try:
        return Polyline(line)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


@dataclass
class Boom:
    """An ice boom: a polyline that no ice passes.

    Parameters
    ----------
    line : Polyline or array_like, shape (m, 2)
        The boom's vertices, m.
    name : str
        Label used in outputs.
    n_bins : int
        Number of equal arclength bins for the load distribution along the boom.

    Attributes
    ----------
    load_history : list of ndarray
        One array per recorded step: load per unit length in each bin, N/m
        (force of the ice on the boom, component along the boom's downstream
        normal, i.e. the push of the jam), see :meth:`record`.
    force_history : list of ndarray
        Total force of the ice on the boom, (F_x, F_y), N.
    times : list of float
        Simulated time of each record, s.
    """

    line: Polyline
    name: str = "boom"
    n_bins: int = 10
    load_history: list = field(default_factory=list, repr=False)
    force_history: list = field(default_factory=list, repr=False)
    times: list = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        self.line = _as_polyline(f"boom {self.name!r}", self.line)
        if int(self.n_bins) < 1:
            raise ValueError(f"n_bins = {self.n_bins!r}; must be an integer >= 1")
        self.n_bins = int(self.n_bins)

    @property
    def bin_edges(self) -> np.ndarray:
        """Arclength edges of the load bins, m."""
        return np.linspace(0.0, self.line.length, self.n_bins + 1)

    def record(self, time: float, arclength: np.ndarray, force: np.ndarray) -> None:
        """Store the load of one step from point forces of the ice on the boom.

        Parameters
        ----------
        time : float
            Simulated time, s.
        arclength : ndarray, shape (k,)
            Where along the boom each force acts, m.
        force : ndarray, shape (k, 2)
            Force of the ice on the boom at those points, N.
        """
        edges = self.bin_edges
        width = np.diff(edges)
        force = np.asarray(force, dtype=np.float64).reshape(-1, 2)
        k = np.clip(np.searchsorted(edges, arclength, side="right") - 1, 0, self.n_bins - 1)
        proj = self.line.project(self.line.point_at(np.asarray(arclength)))
        # push of the ice = magnitude of the normal component (the side the ice is on)
        fn = np.abs(np.sum(force * proj.normal, axis=1)) if len(force) else np.zeros(0)
        load = np.bincount(k, weights=fn, minlength=self.n_bins) / width
        self.times.append(float(time))
        self.load_history.append(load)
        self.force_history.append(force.sum(axis=0) if len(force) else np.zeros(2))

    def load_series(self) -> tuple[np.ndarray, np.ndarray]:
        """``(times (s), loads (N/m), shape (n_records, n_bins))``."""
        if not self.times:
            return np.zeros(0), np.zeros((0, self.n_bins))
        return np.asarray(self.times), np.vstack(self.load_history)


BOOM_ANCHOR_TOLERANCE = 1.0
"""Largest distance of a boom end from a bank, m (the boom must be anchored on both banks)."""


class Channel:
    """A reach bounded by two banks, an inflow and an outflow section.

    Parameters
    ----------
    left_bank, right_bank : Polyline or array_like, shape (m, 2)
        The banks, both listed from upstream to downstream, m. The left bank is
        on the left looking downstream.
    booms : list of Boom or array_like, optional
        Ice booms inside the channel.

    Raises
    ------
    ValueError
        If a bank self-intersects or the banks cross (naming the segments and
        the point), or a boom is not anchored between the banks or not inside
        the channel (naming the boom and the offending end or vertex).
    """

    def __init__(self, left_bank, right_bank, booms=()) -> None:
        self.left_bank = _as_polyline("left_bank", left_bank)
        self.right_bank = _as_polyline("right_bank", right_bank)
        # section 5 input checks: a bank crossing itself, the banks crossing each other
        # or the inflow/outflow sections cutting a bank (errors name segments and points)
        channel_polygon([self.left_bank, self.right_bank])
        lv, rv = self.left_bank.vertices, self.right_bank.vertices
        self.inflow = Polyline(np.vstack([lv[0], rv[0]]))
        self.outflow = Polyline(np.vstack([lv[-1], rv[-1]]))
        self._polygon = np.vstack([lv, rv[::-1]])
        if _polygon_self_intersects(self._polygon):
            if not _polygon_self_intersects(np.vstack([lv, rv])):  # one bank listed backwards
                raise ValueError(
                    f"left_bank runs from {lv[0].tolist()} to {lv[-1].tolist()} and right_bank "
                    f"from {rv[0].tolist()} to {rv[-1].tolist()}: opposite directions; list "
                    "both banks from upstream to downstream")
            raise ValueError("left_bank and right_bank cross; the banks must bound one reach")
        if _signed_area(self._polygon) > 0:
            raise ValueError(
                "left_bank lies on the right of right_bank; list both banks from upstream to "
                "downstream with the left bank on the left looking downstream"
            )
        self.booms: list[Boom] = []
        for k, b in enumerate(booms):
            self.add_boom(b if isinstance(b, Boom) else Boom(b, name=f"boom{k}"))

    @classmethod
    def straight(cls, length: float, width: float, booms_at: tuple[float, ...] = (),
                 origin: tuple[float, float] = (0.0, 0.0), boom_bins: int = 10) -> Channel:
        """A straight rectangular reach along +x: x in [0, length], y in [0, width] (+origin).

        ``booms_at`` gives x positions (m from the upstream end) of straight
        booms across the full width.
        """
        from riverice.validation import check_finite_array, check_positive

        length = check_positive("length", length)
        width = check_positive("width", width)
        o = np.asarray(origin, dtype=np.float64)
        if o.shape != (2,):
            raise ValueError(f"origin = {origin!r}; allowed: a point (x, y), m")
        check_finite_array("origin", o)
        x0, y0 = float(o[0]), float(o[1])
        if np.ndim(booms_at) != 1:
            raise ValueError(f"booms_at = {booms_at!r}; allowed: a sequence of x positions, m "
                             "(e.g. (4500.0,) for one boom)")
        booms_at = [check_positive(f"booms_at[{k}]", xb) for k, xb in enumerate(booms_at)]
        whole = isinstance(boom_bins, (int, np.integer)) or (
            isinstance(boom_bins, (float, np.floating)) and float(boom_bins).is_integer())
        if isinstance(boom_bins, bool) or not whole or boom_bins < 1:
            raise ValueError(f"boom_bins = {boom_bins!r}; allowed: an integer >= 1")
        boom_bins = int(boom_bins)
        left = [(x0, y0 + width), (x0 + length, y0 + width)]
        right = [(x0, y0), (x0 + length, y0)]
        booms = []
        for k, xb in enumerate(booms_at):
            booms.append(Boom([(x0 + xb, y0), (x0 + xb, y0 + width)], name=f"boom{k}",
                              n_bins=boom_bins))
        return cls(left, right, booms)

    def add_boom(self, boom: Boom) -> None:
        """Add a boom after checking that it lies inside the channel, anchored on both banks.

        An end that stops short of its bank (by at most :data:`BOOM_ANCHOR_TOLERANCE`) is
        moved onto the bank, at its nearest point: no ice passes between a boom and a bank.
        The boom added is ``boom`` itself (its ``line`` then replaced by the moved one),
        so that the loads a run records reach the caller's object.

        Raises
        ------
        ValueError
            If the boom crosses itself, an end is more than
            :data:`BOOM_ANCHOR_TOLERANCE` from a bank, both ends lie on the same
            bank (:func:`~riverice.geometry.checks.check_boom`), or a vertex or
            segment lies outside the channel; the message names the boom and
            the offending end or vertex.
        """
        v = boom.line.vertices
        tol = 1e-6 * max(1.0, float(np.ptp(self._polygon, axis=0).max()))
        inside = self.contains(v)
        on_bank = np.minimum(self.left_bank.project(v).distance,
                             self.right_bank.project(v).distance) <= tol
        bad = ~(inside | on_bank)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"boom {boom.name!r} vertex {k} at {v[k].tolist()} is outside the channel; "
                "a boom must lie inside the banks (its ends may touch a bank)"
            )
        mid = 0.5 * (v[:-1] + v[1:])
        if not self.contains(mid).all():
            raise ValueError(f"boom {boom.name!r} leaves the channel between its vertices")
        check_boom(boom.line, self.banks, tolerance=BOOM_ANCHOR_TOLERANCE,
                   name=f"boom {boom.name!r}")
        # close the gap: an end up to BOOM_ANCHOR_TOLERANCE short of its bank is moved onto
        # the bank (a parcel is a point, and went round the end of the section 5 boom
        # through a 0.165 m gap, 2026-12-24)
        v = v.copy()
        for end in (0, -1):
            feet = [bank.project(v[end:end + 1] if end == 0 else v[-1:]) for bank in self.banks]
            nearest = min(feet, key=lambda f: float(f.distance[0]))
            if float(nearest.distance[0]) > 0.0:
                v[end] = nearest.foot[0]
        if not np.array_equal(v, boom.line.vertices):
            snapped = Polyline(v)
            if not self.contains(0.5 * (v[:-1] + v[1:])).all():
                raise ValueError(f"boom {boom.name!r} leaves the channel between its vertices "
                                 "once its ends are moved onto the banks")
            check_boom(snapped, self.banks, tolerance=BOOM_ANCHOR_TOLERANCE,
                       name=f"boom {boom.name!r}")
            boom.line = snapped  # the caller's Boom: its load history is recorded in it
        self.booms.append(boom)

    def set_outflow_at(self, x: float) -> None:
        """Move the outflow section to the straight line across the channel at ``x``, m.

        Parcels crossing it leave (:class:`~riverice.inflow.IceOutflow`); by default the
        section joins the banks' downstream ends. Each bank must cross the line
        ``x = const`` exactly once (a bank that runs along the line for a while
        counts as two crossings, at the two ends of that stretch).

        Parameters
        ----------
        x : float
            Position of the new section along the x axis, m.

        Raises
        ------
        ValueError
            If ``x`` is not finite, lies outside the banks' x range, or a bank
            crosses the line there more than once (naming the bank and the points).
        """
        x = float(x)
        lo = max(float(b.vertices[:, 0].min()) for b in self.banks)
        hi = min(float(b.vertices[:, 0].max()) for b in self.banks)
        if not (np.isfinite(x) and lo < x <= hi):
            raise ValueError(f"outflow x = {x!r} m is outside the channel; allowed: "
                             f"({lo}, {hi}] m, where both banks reach")
        ends = []
        for name, bank in (("left_bank", self.left_bank), ("right_bank", self.right_bank)):
            v = bank.vertices
            a, b = v[:-1], v[1:]
            hit = np.flatnonzero((np.minimum(a[:, 0], b[:, 0]) <= x)
                                 & (x <= np.maximum(a[:, 0], b[:, 0])) & (a[:, 0] != b[:, 0]))
            ys = a[hit, 1] + (x - a[hit, 0]) * (b[hit, 1] - a[hit, 1]) / (b[hit, 0] - a[hit, 0])
            ys = np.unique(ys)
            if ys.size != 1:
                raise ValueError(
                    f"{name} crosses x = {x!r} m {ys.size} times (at y = {ys.tolist()} m); "
                    "an outflow section across the channel needs one crossing per bank")
            ends.append((x, float(ys[0])))
        self.outflow = Polyline(np.array(ends))

    @property
    def banks(self) -> list[Polyline]:
        """Left and right bank."""
        return [self.left_bank, self.right_bank]

    @property
    def walls(self) -> list[Polyline]:
        """Every solid line the ice interacts with: banks, then booms."""
        return [self.left_bank, self.right_bank] + [b.line for b in self.booms]

    @property
    def polygon(self) -> np.ndarray:
        """Outline of the water surface (left bank, then right bank reversed), m."""
        return self._polygon.copy()

    def contains(self, points: np.ndarray, backend: str = "auto") -> np.ndarray:
        """Whether each point (m) lies inside the water surface (even-odd rule).

        A point exactly on the outline may count as inside or outside (the rule is
        half-open: on a straight reach the right bank y = 0 and the inflow line count as
        inside, the left bank and the outflow line as outside); a Simulation refuses
        parcels that start on a bank or boom for that reason.

        ``backend``: ``"numpy"`` (the reference below), ``"numba"`` or ``"auto"``
        (the compiled loop of :mod:`riverice.geometry._compiled_polyline`); both
        give the same answers (tested).
        """
        check_choice("backend", backend, BACKENDS)
        p = np.ascontiguousarray(points, dtype=np.float64)
        if p.shape[-1:] != (2,) or p.ndim > 2:
            raise ValueError(f"points has shape {p.shape}; allowed: (2,) or (n, 2), m")
        p = p.reshape(-1, 2)
        poly = self._polygon
        if backend != "numpy":
            from riverice.geometry._compiled_polyline import inside_polygon

            return inside_polygon(p[:, 0].copy(), p[:, 1].copy(), poly)
        a = poly
        b = np.roll(poly, -1, axis=0)
        inside = np.zeros(p.shape[0], dtype=bool)
        for k in range(a.shape[0]):  # few vertices, many points
            ay, by = a[k, 1], b[k, 1]
            cond = (ay > p[:, 1]) != (by > p[:, 1])
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = a[k, 0] + (p[:, 1] - ay) * (b[k, 0] - a[k, 0]) / (by - ay)
            inside ^= cond & (p[:, 0] < xc)
        return inside

    def area(self) -> float:
        """Water-surface area, m^2."""
        return abs(_signed_area(self._polygon))

    def __repr__(self) -> str:
        return (f"Channel(left_bank={self.left_bank!r}, right_bank={self.right_bank!r}, "
                f"booms={[b.name for b in self.booms]!r})")


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _polygon_self_intersects(poly: np.ndarray) -> bool:
    from riverice.geometry.polyline import _segments_intersect

    m = poly.shape[0]
    seg = [(poly[k], poly[(k + 1) % m]) for k in range(m)]
    for a in range(m):
        for b in range(a + 2, m):
            if a == 0 and b == m - 1:
                continue
            if _segments_intersect(seg[a][0], seg[a][1], seg[b][0], seg[b][1]):
                return True
    return False
