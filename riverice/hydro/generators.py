"""Mesh generators for river reaches (units: m).

- :func:`rectangle_mesh`: a straight rectangular channel (the verification workhorse).
- :func:`channel_mesh`: a structured curvilinear triangulation along a centreline
  (a polyline or a smooth parametric curve), with a width and a bed elevation given
  along it. ``refine=k`` doubles both resolutions ``k`` times for convergence studies.
- :func:`bathymetry_mesh`: a gridded bathymetry (x, y, z) clipped to two bank lines
  (the simple "rectangular grid cut by the banks" version: the boundary is a
  staircase at the grid resolution).

Every generator tags the upstream end ``"inflow"``, the downstream end ``"outflow"``
and the banks ``"wall"`` (pass ``closed=True`` to make every edge a wall).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from matplotlib.path import Path
from numpy.typing import ArrayLike

from riverice.geometry.polyline import Polyline
from riverice.hydro.mesh import TriangleMesh
from riverice.validation import check_positive


def _structured_triangles(n_along: int, n_across: int) -> np.ndarray:
    """Triangles of an (n_along+1) x (n_across+1) node grid, node (i, j) = i*(n_across+1)+j.

    Quads are split along alternating diagonals (a "criss-cross-free" pattern that
    avoids a preferred direction) and every triangle is counter-clockwise when i
    increases along x and j along y.
    """
    i, j = np.meshgrid(np.arange(n_along), np.arange(n_across), indexing="ij")
    i, j = i.ravel(), j.ravel()
    m = n_across + 1
    p00 = i * m + j
    p10 = (i + 1) * m + j
    p01 = i * m + j + 1
    p11 = (i + 1) * m + j + 1
    even = (i + j) % 2 == 0
    t1 = np.where(even[:, None], np.column_stack([p00, p10, p11]), np.column_stack([p00, p10, p01]))
    t2 = np.where(even[:, None], np.column_stack([p00, p11, p01]), np.column_stack([p10, p11, p01]))
    return np.concatenate([t1, t2])


def _structured_tags(n_along: int, n_across: int, closed: bool) -> dict[str, np.ndarray]:
    m = n_across + 1
    j = np.arange(n_across)
    i = np.arange(n_along)
    up = np.column_stack([j, j + 1])
    down = np.column_stack([n_along * m + j, n_along * m + j + 1])
    right = np.column_stack([i * m, (i + 1) * m])
    left = np.column_stack([i * m + n_across, (i + 1) * m + n_across])
    walls = np.concatenate([right, left])
    if closed:
        return {"wall": np.concatenate([walls, up, down])}
    return {"inflow": up, "outflow": down, "wall": walls}


def rectangle_mesh(
    length: float,
    width: float,
    n_along: int,
    n_across: int,
    bed: float | Callable[[np.ndarray, np.ndarray], np.ndarray] = 0.0,
    *,
    origin: tuple[float, float] = (0.0, 0.0),
    refine: int = 0,
    closed: bool = False,
) -> TriangleMesh:
    """A straight channel [x0, x0+length] x [y0, y0+width] of 2*n_along*n_across triangles.

    Parameters
    ----------
    length, width : float
        Channel length (along x) and width, m.
    n_along, n_across : int
        Number of cells along and across (each cell is two triangles).
    bed : float or callable
        Bed elevation, m, constant or ``bed(x, y)``.
    origin : (float, float)
        Lower-left corner, m.
    refine : int
        Double both resolutions this many times.
    closed : bool
        Tag every boundary edge a wall (a closed basin) instead of inflow at x0,
        outflow at x0+length and walls on the sides.
    """
    check_positive("length", length)
    check_positive("width", width)
    na, nc = _resolution("n_along", n_along, refine), _resolution("n_across", n_across, refine)
    x = origin[0] + np.linspace(0.0, length, na + 1)
    y = origin[1] + np.linspace(0.0, width, nc + 1)
    xx, yy = np.meshgrid(x, y, indexing="ij")
    nodes = np.column_stack([xx.ravel(), yy.ravel()])
    zb = bed(nodes[:, 0], nodes[:, 1]) if callable(bed) else bed
    return TriangleMesh(nodes, _structured_triangles(na, nc), zb, _structured_tags(na, nc, closed))


def _resolution(name: str, n: int, refine: int) -> int:
    if int(n) != n or n < 1:
        raise ValueError(f"{name} = {n!r} must be an integer >= 1")
    if int(refine) != refine or refine < 0:
        raise ValueError(f"refine = {refine!r} must be an integer >= 0")
    return int(n) * 2 ** int(refine)


def _dense_curve(centreline) -> np.ndarray:
    """Points (k, 2) of the centreline: a Polyline, vertices, or a callable of u in [0, 1]."""
    if isinstance(centreline, Polyline):
        return centreline.vertices
    if callable(centreline):
        u = np.linspace(0.0, 1.0, 4097)
        pts = np.asarray(centreline(u), dtype=np.float64)
        if pts.shape == (2, u.size):
            pts = pts.T
        if pts.shape != (u.size, 2):
            raise ValueError(
                f"centreline callable must return shape (k, 2) or (2, k), got {pts.shape}"
            )
        return pts
    return Polyline(centreline).vertices


def channel_mesh(
    centreline: Polyline | ArrayLike | Callable[[np.ndarray], np.ndarray],
    width: float | Callable[[np.ndarray], np.ndarray],
    n_along: int,
    n_across: int,
    bed: float | Callable[[np.ndarray, np.ndarray], np.ndarray] = 0.0,
    *,
    refine: int = 0,
    closed: bool = False,
) -> TriangleMesh:
    """A structured curvilinear triangulation of a reach around a centreline.

    Stations are equally spaced in arclength s along the centreline; at each the
    cross-section is a straight line along the local normal (central differences of
    the resampled centreline), of length ``width(s)``, cut into ``n_across`` equal
    cells. The upstream end (s = 0) is tagged inflow, the downstream end outflow.

    Parameters
    ----------
    centreline : Polyline, array_like (k, 2) or callable
        The centreline; a callable maps u in [0, 1] to points (k, 2) (a smooth curve).
    width : float or callable
        Channel width, m, constant or ``width(s)`` with s the arclength, m.
    n_along, n_across : int
        Cells along and across.
    bed : float or callable
        Bed elevation, m: constant, or ``bed(s, n)`` with n the signed offset from
        the centreline (positive to the left), m.
    refine : int
        Double both resolutions this many times.
    closed : bool
        Make every boundary edge a wall.

    Raises
    ------
    ValueError
        If the width is not positive or the sections overlap (the half-width exceeds
        the radius of curvature), which shows up as an inverted triangle.
    """
    na, nc = _resolution("n_along", n_along, refine), _resolution("n_across", n_across, refine)
    pts = _dense_curve(centreline)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = float(cum[-1])
    check_positive("centreline length", total)
    s = np.linspace(0.0, total, na + 1)
    cx = np.interp(s, cum, pts[:, 0])
    cy = np.interp(s, cum, pts[:, 1])
    # tangents from a finer resampling so that the normal is smooth along the stations
    fine = np.linspace(0.0, total, max(4 * na + 1, 9))
    fx, fy = np.interp(fine, cum, pts[:, 0]), np.interp(fine, cum, pts[:, 1])
    tx, ty = np.interp(s, fine, np.gradient(fx, fine)), np.interp(s, fine, np.gradient(fy, fine))
    tn = np.hypot(tx, ty)
    nx, ny = -ty / tn, tx / tn
    w = np.asarray(width(s), np.float64) if callable(width) else np.full(s.size, float(width))
    if not (np.all(np.isfinite(w)) and np.all(w > 0)):
        k = int(np.argmax(~(np.isfinite(w) & (w > 0))))
        raise ValueError(f"width at s = {s[k]!r} m is {w[k]!r}; must be finite and > 0")
    frac = np.linspace(-0.5, 0.5, nc + 1)
    # node (i, j): j = 0 on the right bank (n = -w/2), j = nc on the left bank
    off = w[:, None] * frac[None, :]
    X = cx[:, None] + nx[:, None] * off
    Y = cy[:, None] + ny[:, None] * off
    nodes = np.column_stack([X.ravel(), Y.ravel()])
    if callable(bed):
        zb = np.asarray(bed(np.repeat(s, nc + 1), off.ravel()), dtype=np.float64)
    else:
        zb = float(bed)
    return TriangleMesh(nodes, _structured_triangles(na, nc), zb, _structured_tags(na, nc, closed))


def _bank_parameter(bank: np.ndarray, u_vertices: np.ndarray | None) -> np.ndarray:
    """The parameter u in [0, 1] of each vertex: given, or the bank's arclength fraction."""
    if u_vertices is not None:
        return u_vertices
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(bank, axis=0).T))])
    return cum / cum[-1]


def _stations(vertex_u: np.ndarray, n: int) -> np.ndarray:
    """About ``n`` + 1 stations in [0, 1], with a station at every bank vertex's parameter.

    The vertices are the break points (so that the mesh's walls pass through the banks'
    corners instead of cutting them); break points closer than half a cell to the
    previous one are dropped (no sliver cells: the time step follows the smallest
    element), and each interval between them is cut into equal cells about 1/n long.
    """
    cell = 1.0 / n
    kept = [0.0]
    for b in np.unique(np.clip(vertex_u, 0.0, 1.0)):
        if b - kept[-1] >= 0.5 * cell and 1.0 - b >= 0.5 * cell:
            kept.append(float(b))
    kept.append(1.0)
    pieces = [np.linspace(a, b, max(1, round((b - a) / cell)) + 1)[:-1]
              for a, b in zip(kept[:-1], kept[1:], strict=True)]
    return np.concatenate([*pieces, [1.0]])


def bank_mesh(
    left_bank: Polyline | ArrayLike,
    right_bank: Polyline | ArrayLike,
    n_along: int,
    n_across: int,
    bed: float | Callable[[np.ndarray, np.ndarray], np.ndarray] = 0.0,
    *,
    refine: int = 0,
) -> TriangleMesh:
    """A structured triangulation of the reach between two bank lines, which it follows.

    About ``n_along + 1`` stations are placed on each bank and joined by straight sections
    cut into ``n_across`` equal cells, so that the mesh's walls run along the banks: every
    bank vertex is a station (unless it is within half a cell of another, whose chord then
    cuts it), and the cells between them are about equally long. Where the
    banks have as many vertices as each other, vertex k of one bank is paired with
    vertex k of the other (the user's cross-sections) and the stations are equally
    spaced along the midline of the pairs (unless that pairing turns a cell inside out);
    otherwise each bank is divided by its own arclength. The upstream section (first
    vertices) is tagged inflow, the downstream one outflow, the banks wall. Unlike
    :func:`channel_mesh` (a constant or given width around a centreline), a reach that
    widens, narrows or bends is covered as its banks draw it.

    Parameters
    ----------
    left_bank, right_bank : Polyline or array_like (k, 2)
        Bank lines, both from upstream to downstream, the left bank on the left looking
        downstream, m.
    n_along, n_across : int
        Cells along (about; the bank vertices may add or take one or two) and across.
    bed : float or callable
        Bed elevation, m: constant, or ``bed(s, n)`` with s the arclength of the
        stations' midline, m, and n the signed offset from the midpoint of the section,
        positive to the left, m.
    refine : int
        Double both resolutions this many times.

    Raises
    ------
    ValueError
        If the banks cross or the sections overlap (a bend too sharp for the number of
        cells along), which shows up as an inverted triangle.
    """
    na, nc = _resolution("n_along", n_along, refine), _resolution("n_across", n_across, refine)
    lb = left_bank.vertices if isinstance(left_bank, Polyline) else Polyline(left_bank).vertices
    rb = right_bank.vertices if isinstance(right_bank, Polyline) else Polyline(right_bank).vertices
    paired = None
    if lb.shape == rb.shape:
        mid = 0.5 * (lb + rb)
        cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(mid, axis=0).T))])
        if cum[-1] > 0 and np.all(np.diff(cum) > 0):
            paired = cum / cum[-1]
    try:
        return _bank_mesh(lb, rb, na, nc, bed, paired)
    except ValueError:
        if paired is None:
            raise
        # the user's vertex pairs skew a section across another (an inverted cell): each
        # bank divided by its own arclength instead (a review found 5 % of the bank pairs
        # a Channel accepts failing here)
        return _bank_mesh(lb, rb, na, nc, bed, None)


def _bank_mesh(lb: np.ndarray, rb: np.ndarray, na: int, nc: int,
               bed: float | Callable[[np.ndarray, np.ndarray], np.ndarray],
               paired: np.ndarray | None) -> TriangleMesh:
    """:func:`bank_mesh` with the vertices' parameters ``paired`` (None: by arclength)."""
    params = [_bank_parameter(bank, paired) for bank in (lb, rb)]
    u = _stations(np.concatenate(params), na)
    na = u.size - 1
    sides = []
    for bank, ub in zip((lb, rb), params, strict=True):
        sides.append(np.column_stack([np.interp(u, ub, bank[:, 0]),
                                      np.interp(u, ub, bank[:, 1])]))
    left, right = sides
    frac = np.linspace(0.0, 1.0, nc + 1)
    # node (i, j): j = 0 on the right bank, j = nc on the left bank (as channel_mesh)
    xy = right[:, None, :] + (left - right)[:, None, :] * frac[None, :, None]
    nodes = xy.reshape(-1, 2)
    if callable(bed):
        centre = 0.5 * (left + right)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(centre, axis=0).T))])
        width = np.hypot(*(left - right).T)
        off = width[:, None] * (frac[None, :] - 0.5)
        zb = np.asarray(bed(np.repeat(s, nc + 1), off.ravel()), dtype=np.float64)
    else:
        zb = float(bed)
    return TriangleMesh(nodes, _structured_triangles(na, nc), zb, _structured_tags(na, nc, False))


def bathymetry_mesh(
    x: ArrayLike,
    y: ArrayLike,
    z: ArrayLike,
    left_bank: ArrayLike,
    right_bank: ArrayLike,
) -> TriangleMesh:
    """A triangulation of a gridded bathymetry clipped to the area between two banks.

    The banks run in the flow direction; the polygon left bank -> reversed right bank
    closes the reach with the upstream end (first vertices) and the downstream end
    (last vertices). Grid cells whose four corners lie inside are kept and split into
    two triangles. Boundary edges are tagged by the nearest of: the upstream end line
    (inflow), the downstream end line (outflow), a bank (wall).

    Parameters
    ----------
    x : array_like, shape (nx,)
        Grid x coordinates, increasing, m.
    y : array_like, shape (ny,)
        Grid y coordinates, increasing, m.
    z : array_like, shape (nx, ny)
        Bed elevation at the grid points, m (index order ``z[i, j]`` at ``(x[i], y[j])``).
    left_bank, right_bank : Polyline or array_like (k, 2)
        Bank lines, both from upstream to downstream, m.

    Raises
    ------
    ValueError
        If the shapes disagree, the grid is not increasing, or no cell lies within
        the banks.
    """
    gx = np.asarray(x, np.float64)
    gy = np.asarray(y, np.float64)
    gz = np.asarray(z, np.float64)
    if gz.shape != (gx.size, gy.size):
        raise ValueError(
            f"z must have shape (len(x), len(y)) = {(gx.size, gy.size)}, got {gz.shape}"
        )
    for name, g in (("x", gx), ("y", gy)):
        if g.size < 2 or np.any(np.diff(g) <= 0):
            raise ValueError(f"{name} must be strictly increasing with at least 2 values")
    lb = left_bank.vertices if isinstance(left_bank, Polyline) else Polyline(left_bank).vertices
    rb = right_bank.vertices if isinstance(right_bank, Polyline) else Polyline(right_bank).vertices
    polygon = Path(np.vstack([lb, rb[::-1], lb[:1]]))
    xx, yy = np.meshgrid(gx, gy, indexing="ij")
    inside = polygon.contains_points(np.column_stack([xx.ravel(), yy.ravel()])).reshape(xx.shape)
    nax, nay = gx.size - 1, gy.size - 1
    tri = _structured_triangles(nax, nay)
    keep_cell = inside[:-1, :-1] & inside[1:, :-1] & inside[:-1, 1:] & inside[1:, 1:]
    cell = np.concatenate([keep_cell.ravel(), keep_cell.ravel()])
    tri = tri[cell]
    if tri.size == 0:
        raise ValueError("no grid cell lies entirely between the banks")
    used = np.unique(tri.ravel())
    renumber = np.full(gx.size * gy.size, -1, dtype=np.int64)
    renumber[used] = np.arange(used.size)
    nodes = np.column_stack([xx.ravel(), yy.ravel()])[used]
    zb = gz.ravel()[used]
    up = Polyline(np.vstack([rb[0], lb[0]]))
    down = Polyline(np.vstack([rb[-1], lb[-1]]))
    banks = (Polyline(lb), Polyline(rb))

    def tagger(mid: np.ndarray, _normal: np.ndarray) -> np.ndarray:
        d_up = up.project(mid).distance
        d_down = down.project(mid).distance
        d_bank = np.minimum(banks[0].project(mid).distance, banks[1].project(mid).distance)
        out = np.full(mid.shape[0], "wall", dtype=object)
        out[(d_up < d_bank) & (d_up <= d_down)] = "inflow"
        out[(d_down < d_bank) & (d_down < d_up)] = "outflow"
        return out

    return TriangleMesh(nodes, renumber[tri], zb, tagger)
