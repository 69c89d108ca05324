"""Checks of a channel's walls and of the parcels placed in it, with errors that say what and where.

The channel is the region enclosed by its banks: either two open polylines
(the left and right banks; the region is closed by the straight inflow and
outflow sections joining their ends) or one closed polyline (first vertex
equal to the last). All lengths in m.

Functions raise :class:`ValueError` naming the wall, the index, the position
and what is allowed; each returns nothing (or the channel polygon) when the
input is good. The Channel/Simulation classes call them; they can also be used
directly on hand-made geometry.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from riverice.geometry.polyline import Polyline, _segments_intersect
from riverice.validation import check_positive


def _fmt(p: np.ndarray) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"


def _intersection_point(p1, p2, q1, q2) -> np.ndarray:
    d1 = p2 - p1
    d2 = q2 - q1
    denom = d1[0] * d2[1] - d1[1] * d2[0]
    if denom == 0:  # collinear overlap: report the first shared end
        return p1 if np.allclose(p1, q1) or np.allclose(p1, q2) else p2
    t = ((q1[0] - p1[0]) * d2[1] - (q1[1] - p1[1]) * d2[0]) / denom
    return p1 + t * d1


def _candidate_pairs(va: np.ndarray, vb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (i, j) of segments of va and vb whose bounding boxes overlap (vectorised)."""
    a0, a1 = va[:-1], va[1:]
    b0, b1 = vb[:-1], vb[1:]
    amin, amax = np.minimum(a0, a1), np.maximum(a0, a1)
    bmin, bmax = np.minimum(b0, b1), np.maximum(b0, b1)
    scale = 1e-9 * max(np.abs(va).max(), np.abs(vb).max(), 1.0)
    overlap = np.all(
        (amin[:, None, :] <= bmax[None, :, :] + scale)
        & (bmin[None, :, :] <= amax[:, None, :] + scale),
        axis=2,
    )
    return np.nonzero(overlap)


def check_wall_simple(wall: Polyline, name: str = "wall") -> None:
    """Raise ValueError if ``wall`` crosses itself, naming the segments and the point.

    A closed polyline (first vertex == last) is allowed to meet itself at its
    closing vertex only.
    """
    v = wall.vertices
    m = wall.n_segments
    closed = m >= 3 and np.allclose(v[0], v[-1])
    ii, jj = _candidate_pairs(v, v)
    keep = jj >= ii + 2
    for a, b in zip(ii[keep], jj[keep], strict=True):
        if closed and a == 0 and b == m - 1:
            continue
        if _segments_intersect(v[a], v[a + 1], v[b], v[b + 1]):
            x = _intersection_point(v[a], v[a + 1], v[b], v[b + 1])
            raise ValueError(
                f"{name} self-intersects: segment {a} ({_fmt(v[a])}-{_fmt(v[a + 1])}) "
                f"crosses segment {b} ({_fmt(v[b])}-{_fmt(v[b + 1])}) near {_fmt(x)}"
            )


def _first_crossing(a: Polyline, b: Polyline) -> tuple[int, int, np.ndarray] | None:
    va, vb = a.vertices, b.vertices
    for i, j in zip(*_candidate_pairs(va, vb), strict=True):
        if _segments_intersect(va[i], va[i + 1], vb[j], vb[j + 1]):
            return int(i), int(j), _intersection_point(va[i], va[i + 1], vb[j], vb[j + 1])
    return None


def channel_polygon(banks: Sequence[Polyline]) -> np.ndarray:
    """Vertices (k, 2) of the closed region enclosed by ``banks`` (m), after checking them.

    Two open banks are joined end to end (the second reversed if that gives
    the shorter closing sections, so either orientation works); one closed
    bank is its own polygon.

    Raises
    ------
    ValueError
        If a bank self-intersects, the two banks cross each other, or the
        number of banks is not 1 (closed) or 2.
    """
    banks = list(banks)
    names = ["left bank", "right bank"] if len(banks) == 2 else ["bank"]
    for bank, name in zip(banks, names, strict=False):
        check_wall_simple(bank, name)
    if len(banks) == 1:
        v = banks[0].vertices
        if not np.allclose(v[0], v[-1]) or banks[0].n_segments < 3:
            raise ValueError(
                "a single bank must be a closed polyline (first vertex == last, >= 3 segments); "
                f"got first {_fmt(v[0])} and last {_fmt(v[-1])}"
            )
        return v[:-1].copy()
    if len(banks) != 2:
        raise ValueError(f"banks must be 2 open polylines or 1 closed one, got {len(banks)}")
    left, right = banks[0].vertices, banks[1].vertices
    hit = _first_crossing(banks[0], banks[1])
    if hit is not None:
        i, j, x = hit
        raise ValueError(
            f"the banks cross each other: left bank segment {i} meets right bank segment {j} "
            f"near {_fmt(x)}"
        )
    same = np.hypot(*(left[0] - right[0])) + np.hypot(*(left[-1] - right[-1]))
    flipped = np.hypot(*(left[0] - right[-1])) + np.hypot(*(left[-1] - right[0]))
    r = right[::-1] if same <= flipped else right
    poly = np.concatenate([left, r])
    try:
        check_wall_simple(Polyline(np.vstack([poly, poly[:1]])), "channel outline")
    except ValueError as err:
        raise ValueError(
            f"the inflow/outflow sections joining the ends of the banks cut a bank ({err})"
        ) from None
    return poly


def points_in_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd (ray casting) test: True for points strictly inside ``polygon`` (k, 2)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    x, y = p[:, 0], p[:, 1]
    inside = np.zeros(p.shape[0], dtype=bool)
    a = polygon
    b = np.roll(polygon, -1, axis=0)
    for (x1, y1), (x2, y2) in zip(a, b, strict=True):
        cond = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= cond & (x < xc)
    return inside


def check_parcels_inside(
    positions: np.ndarray, smoothing_length: np.ndarray | float, banks: Sequence[Polyline]
) -> None:
    """Raise ValueError if a parcel lies outside the channel enclosed by ``banks``.

    Two messages: a parcel outside by less than its smoothing length l is
    "within one smoothing length outside" the nearest bank (a placement error
    the boundary treatment could not repair: its image would fall inside);
    further out, the banks "do not enclose the parcels". Both name the parcel
    index, its position, the bank and the distance.
    """
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    l = np.broadcast_to(np.asarray(smoothing_length, dtype=np.float64), (p.shape[0],))
    poly = channel_polygon(banks)
    outside = np.flatnonzero(~points_in_polygon(p, poly))
    if outside.size == 0:
        return
    k = int(outside[0])
    names = ["left bank", "right bank"] if len(banks) == 2 else ["bank"]
    dists = [float(b.project(p[k : k + 1]).distance[0]) for b in banks]
    j = int(np.argmin(dists))
    d = dists[j]
    extra = f" ({outside.size} parcels outside in all)" if outside.size > 1 else ""
    if d < l[k]:
        raise ValueError(
            f"parcel {k} at {_fmt(p[k])} starts {d:.6g} m outside the {names[j]}, "
            f"within one smoothing length (l = {l[k]:.6g} m); parcels must start inside "
            f"the channel{extra}"
        )
    raise ValueError(
        f"the banks do not enclose the parcels: parcel {k} at {_fmt(p[k])} lies "
        f"{d:.6g} m outside the {names[j]}{extra}"
    )


def check_boom(
    boom: Polyline, banks: Sequence[Polyline], tolerance: float = 1.0, name: str = "boom"
) -> None:
    """Raise ValueError unless ``boom`` is anchored on the banks and lies between them.

    Anchored: each end of the boom is within ``tolerance`` (m) of a bank, the
    two ends on different banks (for two banks), and the boom's interior
    vertices lie inside the channel. A boom's ends may reach into the bank
    by up to ``tolerance``.
    """
    check_positive("tolerance", tolerance)
    check_wall_simple(boom, name)
    poly = channel_polygon(banks)
    names = ["left bank", "right bank"] if len(banks) == 2 else ["bank"]
    anchor = []
    for end, label in ((0, "first"), (-1, "last")):
        pt = boom.vertices[end : end + 1] if end == 0 else boom.vertices[-1:]
        d = [float(b.project(pt).distance[0]) for b in banks]
        j = int(np.argmin(d))
        if d[j] > tolerance:
            raise ValueError(
                f"{name} is not anchored between the banks: its {label} end {_fmt(pt[0])} is "
                f"{d[j]:.6g} m from the nearest bank ({names[j]}); each end must lie within "
                f"{tolerance:g} m of a bank"
            )
        anchor.append(j)
    if len(banks) == 2 and anchor[0] == anchor[1]:
        raise ValueError(
            f"{name} is not anchored between the banks: both ends lie on the {names[anchor[0]]}"
        )
    interior = boom.vertices[1:-1]
    if interior.size:
        bad = np.flatnonzero(~points_in_polygon(interior, poly))
        if bad.size:
            raise ValueError(
                f"{name} vertex {int(bad[0]) + 1} at {_fmt(interior[bad[0]])} lies outside "
                f"the channel"
            )


def check_friction_coefficient(value: float, name: str = "friction_coefficient") -> float:
    """Return a bank friction coefficient tan(phi_B) in [0, inf) or raise ValueError naming it."""
    return check_positive(name, value, allow_zero=True)
