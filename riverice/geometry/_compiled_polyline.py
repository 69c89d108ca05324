"""Compiled loops of :class:`~riverice.geometry.polyline.Polyline` and the channel outline.

The readable reference path (numpy, one vectorised pass over the points per
segment) lives in :mod:`riverice.geometry.polyline` and
:meth:`riverice.geometry.channel.Channel.contains`. A river reach has hundreds
of bank vertices, and the numpy path then makes one full set of temporaries
per segment; these loops visit each (point, segment) pair once, with no
temporaries, and skip a segment whose bounding box cannot matter. The
arithmetic of each pair is written in the same order as the reference, and
the tests check that both paths give the same numbers (units: m).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _segment_d2(x, y, sx, sy, tx, ty, length):
    """Foot offset along one segment and squared distance to it (the reference's order)."""
    s = (x - sx) * tx + (y - sy) * ty
    if s < 0.0:
        s = 0.0
    elif s > length:
        s = length
    dx = x - (sx + s * tx)
    dy = y - (sy + s * ty)
    return s, dx * dx + dy * dy


@njit(cache=True)
def nearest_segment(px, py, start, tangent, length):
    """Nearest segment of a polyline to each point, and the foot's distance along it.

    Every (point, segment) pair is visited (a bounding-box skip and a start
    from the previous point's segment were measured: 1.3x on a 226-segment
    reach, not worth the extra code). On an exact tie the segment with the
    lowest index wins, as in the reference.

    Parameters
    ----------
    px, py : ndarray, shape (n,)
        Query points, m.
    start, tangent : ndarray, shape (m, 2)
        First vertex and unit tangent of each segment.
    length : ndarray, shape (m,)
        Segment lengths, m.

    Returns
    -------
    best_seg : ndarray of int64, shape (n,)
        Index of the nearest segment.
    best_s : ndarray, shape (n,)
        Distance of the foot from the segment's first vertex, m.
    best_d2 : ndarray, shape (n,)
        Squared distance to the foot, m^2.
    """
    n = px.shape[0]
    m = start.shape[0]
    best_seg = np.zeros(n, dtype=np.int64)
    best_s = np.zeros(n)
    best_d2 = np.full(n, np.inf)
    for i in range(n):
        x = px[i]
        y = py[i]
        bd2 = np.inf
        bk = 0
        bs = 0.0
        for k in range(m):
            s, d2 = _segment_d2(x, y, start[k, 0], start[k, 1], tangent[k, 0],
                                tangent[k, 1], length[k])
            if d2 < bd2:
                bd2 = d2
                bk = k
                bs = s
        best_seg[i] = bk
        best_s[i] = bs
        best_d2[i] = bd2
    return best_seg, best_s, best_d2


@njit(cache=True)
def moves_crossing(a, b, start, seg):
    """Whether each straight move ``a[i] -> b[i]`` crosses any segment.

    The test of a (move, segment) pair is the reference's: the move's
    parameter ``t`` in (0, 1] and the segment's ``u`` in [0, 1], with parallel
    pairs (zero denominator) never crossing. A segment whose bounding box does
    not overlap the move's is skipped: it cannot be crossed.
    """
    n = a.shape[0]
    m = start.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    lo_x = np.empty(m)
    hi_x = np.empty(m)
    lo_y = np.empty(m)
    hi_y = np.empty(m)
    for k in range(m):
        ex = start[k, 0] + seg[k, 0]
        ey = start[k, 1] + seg[k, 1]
        lo_x[k] = min(start[k, 0], ex)
        hi_x[k] = max(start[k, 0], ex)
        lo_y[k] = min(start[k, 1], ey)
        hi_y[k] = max(start[k, 1], ey)
    for i in range(n):
        ax = a[i, 0]
        ay = a[i, 1]
        bx = b[i, 0]
        by = b[i, 1]
        mx0 = min(ax, bx)
        mx1 = max(ax, bx)
        my0 = min(ay, by)
        my1 = max(ay, by)
        dx = bx - ax
        dy = by - ay
        for k in range(m):
            if hi_x[k] < mx0 or lo_x[k] > mx1 or hi_y[k] < my0 or lo_y[k] > my1:
                continue
            ex = seg[k, 0]
            ey = seg[k, 1]
            denom = dx * ey - dy * ex
            if denom == 0.0:
                continue
            wx = start[k, 0] - ax
            wy = start[k, 1] - ay
            t = (wx * ey - wy * ex) / denom
            u = (wx * dy - wy * dx) / denom
            if t > 0.0 and t <= 1.0 and u >= 0.0 and u <= 1.0:
                out[i] = True
                break
    return out


@njit(cache=True)
def inside_polygon(px, py, poly):
    """Even-odd rule: whether each point lies strictly inside the closed ``poly`` (m, 2)."""
    n = px.shape[0]
    m = poly.shape[0]
    inside = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        x = px[i]
        y = py[i]
        c = False
        for k in range(m):
            ax = poly[k, 0]
            ay = poly[k, 1]
            kb = k + 1 if k + 1 < m else 0
            bx = poly[kb, 0]
            by = poly[kb, 1]
            if (ay > y) != (by > y):
                xc = ax + (y - ay) * (bx - ax) / (by - ay)
                if x < xc:
                    c = not c
        inside[i] = c
    return inside
