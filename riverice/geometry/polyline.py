"""Polylines: banks and booms as chains of straight segments (units: m)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from riverice.validation import check_choice, check_finite_array

BACKENDS = ("auto", "numpy", "numba")
"""Paths of :meth:`Polyline.project` and :meth:`Polyline.crosses`: ``"numpy"`` is the
readable reference (one vectorised pass per segment), ``"numba"`` the compiled loops of
:mod:`riverice.geometry._compiled_polyline`, ``"auto"`` the compiled one. Both give the
same numbers (tested)."""


def _compiled():
    from riverice.geometry import _compiled_polyline

    return _compiled_polyline


@dataclass(frozen=True)
class Projection:
    """Nearest point of a polyline to each query point.

    Attributes
    ----------
    distance : ndarray, shape (n,)
        Unsigned distance to the polyline, m.
    signed_distance : ndarray, shape (n,)
        Distance with the sign of the side: positive on the left of the
        polyline's direction of travel, negative on the right, m.
    foot : ndarray, shape (n, 2)
        The nearest point on the polyline, m.
    normal : ndarray, shape (n, 2)
        Unit normal of the nearest segment, pointing to the left side.
    tangent : ndarray, shape (n, 2)
        Unit tangent of the nearest segment (direction of travel).
    segment : ndarray of int, shape (n,)
        Index of the nearest segment.
    arclength : ndarray, shape (n,)
        Distance along the polyline from its first vertex to the foot, m.
    """

    distance: np.ndarray
    signed_distance: np.ndarray
    foot: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray
    segment: np.ndarray
    arclength: np.ndarray


class Polyline:
    """An open chain of straight segments through ``vertices``.

    Parameters
    ----------
    vertices : array_like, shape (m, 2)
        At least two distinct points, m.

    Raises
    ------
    ValueError
        If fewer than two vertices are given, a vertex is not finite, or two
        consecutive vertices coincide (a zero-length segment).
    """

    def __init__(self, vertices) -> None:
        v = np.ascontiguousarray(vertices, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 2:
            raise ValueError(f"vertices must have shape (m >= 2, 2), got {v.shape}")
        check_finite_array("vertices", v)
        seg = np.diff(v, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        if np.any(length <= 0):
            k = int(np.argmax(length <= 0))
            raise ValueError(f"vertices {k} and {k + 1} coincide at {v[k].tolist()}")
        self.vertices = v
        self._start = v[:-1]
        self._seg = seg
        self._length = length
        self._tangent = seg / length[:, None]
        self._normal = np.column_stack([-self._tangent[:, 1], self._tangent[:, 0]])
        self._cum = np.concatenate([[0.0], np.cumsum(length)])

    @property
    def length(self) -> float:
        """Total length, m."""
        return float(self._cum[-1])

    @property
    def n_segments(self) -> int:
        """Number of straight segments."""
        return int(self._seg.shape[0])

    def project(self, points: np.ndarray, backend: str = "auto") -> Projection:
        """Nearest point of the polyline to each of ``points`` (shape (n, 2), m).

        ``backend``: one of :data:`BACKENDS`; the paths agree to round-off (a
        tie between two segments goes to the first in both).
        """
        check_choice("backend", backend, BACKENDS)
        p = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        if backend == "numpy":
            best_seg, best_s, best_d2 = self._nearest_numpy(p)
        else:
            best_seg, best_s, best_d2 = _compiled().nearest_segment(
                p[:, 0].copy(), p[:, 1].copy(), self._start, self._tangent, self._length)
        tangent = self._tangent[best_seg]
        normal = self._normal[best_seg]
        foot = self._start[best_seg] + best_s[:, None] * tangent
        dist = np.sqrt(best_d2)
        side = np.sign(np.sum((p - foot) * normal, axis=1))
        # At a vertex the nearest-segment normal can be ambiguous; use the
        # direction from the foot when it is well defined.
        return Projection(
            distance=dist,
            signed_distance=side * dist,
            foot=foot,
            normal=normal,
            tangent=tangent,
            segment=best_seg,
            arclength=self._cum[best_seg] + best_s,
        )

    def _nearest_numpy(self, p: np.ndarray):
        """Reference path of :meth:`project`: nearest segment, foot offset, squared distance."""
        n = p.shape[0]
        best_d2 = np.full(n, np.inf)
        best_seg = np.zeros(n, dtype=np.int64)
        best_s = np.zeros(n)
        for k in range(self.n_segments):  # one vectorised pass over the points per segment
            rel = p - self._start[k]
            s = np.clip(rel[:, 0] * self._tangent[k, 0] + rel[:, 1] * self._tangent[k, 1],
                        0.0, self._length[k])
            foot = self._start[k] + s[:, None] * self._tangent[k]
            d2 = np.sum((p - foot) ** 2, axis=1)
            better = d2 < best_d2
            best_d2[better] = d2[better]
            best_seg[better] = k
            best_s[better] = s[better]
        return best_seg, best_s, best_d2

    def point_at(self, s: np.ndarray) -> np.ndarray:
        """Points at arclength ``s`` (m) from the first vertex, clipped to the ends."""
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        k = np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, self.n_segments - 1)
        return self._start[k] + (s - self._cum[k])[..., None] * self._tangent[k]

    def reflect(self, points: np.ndarray) -> np.ndarray:
        """Mirror images of ``points`` across their nearest segment's line."""
        pr = self.project(points)
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        d = np.sum((p - pr.foot) * pr.normal, axis=1)
        return p - 2.0 * d[:, None] * pr.normal

    def crosses(self, a: np.ndarray, b: np.ndarray, backend: str = "auto") -> np.ndarray:
        """Whether the straight move from ``a[k]`` to ``b[k]`` (m) crosses the polyline.

        A move that ends exactly on the polyline counts as crossing; a move
        parallel to a segment never crosses it. ``backend``: one of
        :data:`BACKENDS` (the compiled path also skips the segments whose
        bounding box misses the move's, which cannot be crossed).
        """
        check_choice("backend", backend, BACKENDS)
        a = np.ascontiguousarray(a, dtype=np.float64).reshape(-1, 2)
        b = np.ascontiguousarray(b, dtype=np.float64).reshape(-1, 2)
        if a.shape != b.shape:
            raise ValueError(f"a and b must have the same shape, got {a.shape} and {b.shape}")
        if backend != "numpy":
            return _compiled().moves_crossing(a, b, self._start, self._seg)
        out = np.zeros(a.shape[0], dtype=bool)
        d = b - a
        for k in range(self.n_segments):
            s0 = self._start[k]
            e = self._seg[k]
            denom = d[:, 0] * e[1] - d[:, 1] * e[0]
            w = s0 - a
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (w[:, 0] * e[1] - w[:, 1] * e[0]) / denom
                u = (w[:, 0] * d[:, 1] - w[:, 1] * d[:, 0]) / denom
            hit = (denom != 0) & (t > 0) & (t <= 1) & (u >= 0) & (u <= 1)
            out |= hit
        return out

    def self_intersects(self) -> bool:
        """True if two non-adjacent segments intersect."""
        m = self.n_segments
        for a in range(m):
            for b in range(a + 2, m):
                if _segments_intersect(
                    self._start[a],
                    self._start[a] + self._seg[a],
                    self._start[b],
                    self._start[b] + self._seg[b],
                ):
                    return True
        return False

    def __repr__(self) -> str:
        return f"Polyline({self.vertices.tolist()})"


def _orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def _on_segment(a, b, c, tol: float) -> bool:
    """For (nearly) collinear a, b, c: whether c lies on segment a-b, within ``tol``."""
    return bool(
        min(a[0], b[0]) - tol <= c[0] <= max(a[0], b[0]) + tol
        and min(a[1], b[1]) - tol <= c[1] <= max(a[1], b[1]) + tol
    )


def _segments_intersect(p1, p2, q1, q2) -> bool:
    """Whether closed segments p1-p2 and q1-q2 share a point (touching counts).

    Orientations within a relative round-off tolerance (1e-10 of the longer
    segment, as a distance) count as collinear, and collinear segments
    intersect only if they overlap (checked on the bounding boxes). An earlier
    version called any two collinear segments intersecting, so every straight
    bank with more than two vertices "self-intersected".
    """
    lp = float(np.hypot(p2[0] - p1[0], p2[1] - p1[1]))
    lq = float(np.hypot(q2[0] - q1[0], q2[1] - q1[1]))
    scale = max(lp, lq)
    tol = 1e-10 * scale
    d1 = _orient(q1, q2, p1)
    d2 = _orient(q1, q2, p2)
    d3 = _orient(p1, p2, q1)
    d4 = _orient(p1, p2, q2)
    # orient(a, b, c) = |b - a| * (signed distance of c from line a-b)
    z1, z2 = abs(d1) <= tol * lq, abs(d2) <= tol * lq
    z3, z4 = abs(d3) <= tol * lp, abs(d4) <= tol * lp
    if not (z1 or z2 or z3 or z4):
        return (d1 > 0) != (d2 > 0) and (d3 > 0) != (d4 > 0)
    return (
        (z1 and _on_segment(q1, q2, p1, tol))
        or (z2 and _on_segment(q1, q2, p2, tol))
        or (z3 and _on_segment(p1, p2, q1, tol))
        or (z4 and _on_segment(p1, p2, q2, tol))
        or ((d1 > 0) != (d2 > 0) and not (z1 or z2) and (d3 > 0) != (d4 > 0) and not (z3 or z4))
    )
