"""Local wall frames shared by the boundary treatments (section 3.3).

Every treatment needs, for each parcel and each wall (a bank or a boom, a
:class:`~riverice.geometry.Polyline`), the nearest point of the wall, the
distance to it and a local frame (n, t): ``n`` the unit normal pointing from
the wall towards the parcel, ``t`` the unit tangent. Taking ``n`` along
``parcel - foot`` (rather than the nearest segment's normal) makes the frame
well defined at the vertices of a bend or a narrowing, where the nearest
point is a vertex; away from vertices the two agree up to sign.

The treatments are orientation-free: the side of a wall the ice is on is the
side the parcel is on (a boom holds ice on its upstream side, a bank on the
channel side), so banks and booms can be given in either direction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from riverice.geometry import Polyline


@dataclass(frozen=True)
class WallFrame:
    """Nearest point and local frame of one wall for each query point.

    Attributes
    ----------
    distance : ndarray, shape (n,)
        Unsigned distance from the point to the wall, m.
    foot : ndarray, shape (n, 2)
        Nearest point of the wall, m.
    normal : ndarray, shape (n, 2)
        Unit normal pointing from the wall towards the point (the segment
        normal where the point lies exactly on the wall).
    tangent : ndarray, shape (n, 2)
        Unit tangent, ``normal`` turned clockwise by 90 degrees.
    """

    distance: np.ndarray
    foot: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray


def wall_frame(wall: Polyline, points: np.ndarray, scale: float | None = None) -> WallFrame:
    """Nearest point of ``wall`` and the local (n, t) frame at each of ``points``.

    Parameters
    ----------
    wall : Polyline
        The bank or boom.
    points : ndarray, shape (n, 2)
        Query points, m.
    scale : float, optional
        Length scale (m) of the "on the wall" test ``d <= 1e-12 * max(1, scale)``;
        default the largest coordinate magnitude of ``points``. A caller that
        frames a subset of its points passes the scale of the whole set so the
        subset gets the same frames.

    Returns
    -------
    WallFrame
        Distances (m), feet (m) and unit vectors.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    pr = wall.project(p)
    rel = p - pr.foot
    d = pr.distance
    if scale is None:
        scale = np.abs(p).max(initial=1.0)
    on_wall = d <= 1e-12 * np.maximum(1.0, scale)
    safe = np.where(on_wall, 1.0, d)
    normal = np.where(on_wall[:, None], pr.normal, rel / safe[:, None])
    tangent = np.column_stack([normal[:, 1], -normal[:, 0]])
    return WallFrame(distance=d, foot=pr.foot, normal=normal, tangent=tangent)


def wall_frame_near(wall: Polyline, points: np.ndarray, reach: np.ndarray | float) -> WallFrame:
    """:func:`wall_frame` for the points closer than ``reach`` to the wall's bounding box.

    The distance to a polyline is at least the distance to its bounding box,
    so a point farther than ``reach`` (m, scalar or one per point) from the
    box is farther than ``reach`` from the wall: it is not projected and gets
    ``distance = inf``, a zero foot and zero unit vectors. The other points get
    exactly the frames of :func:`wall_frame` on all points. Use it when only
    the points within ``reach`` matter (images, contact): for a straight bank
    the box is the bank itself and most of a wide channel is skipped.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    n = p.shape[0]
    v = wall.vertices
    lo, hi = v.min(axis=0), v.max(axis=0)
    out_x = np.maximum(np.maximum(lo[0] - p[:, 0], p[:, 0] - hi[0]), 0.0)
    out_y = np.maximum(np.maximum(lo[1] - p[:, 1], p[:, 1] - hi[1]), 0.0)
    # a relative margin so round-off in the projection cannot drop a point at d ~ reach
    reach = np.broadcast_to(np.asarray(reach, dtype=np.float64), (n,))
    idx = np.flatnonzero(np.hypot(out_x, out_y) < reach * (1.0 + 1e-9))
    if idx.size == n:
        return wall_frame(wall, p)
    distance = np.full(n, np.inf)
    foot = np.zeros((n, 2))
    normal = np.zeros((n, 2))
    tangent = np.zeros((n, 2))
    if idx.size:
        sub = wall_frame(wall, p[idx], scale=float(np.abs(p).max(initial=1.0)))
        distance[idx], foot[idx], normal[idx], tangent[idx] = (
            sub.distance, sub.foot, sub.normal, sub.tangent)
    return WallFrame(distance=distance, foot=foot, normal=normal, tangent=tangent)


def reflection_matrices(normal: np.ndarray) -> np.ndarray:
    """Householder reflections R = I - 2 n n^T for unit normals (shape (n, 2) -> (n, 2, 2)).

    A vector ``v`` mirrors as ``R v`` (normal part reversed, tangential part
    kept); a stress tensor ``S`` mirrors as ``R S R``, which keeps the normal
    stresses sigma_nn and sigma_tt in the wall frame and reverses the shear
    sigma_nt (section 3.3; for a wall along x it is the paper's
    sigma_xx* = sigma_xx, sigma_yy* = sigma_yy, sigma_xy* = -sigma_xy).
    """
    n = np.asarray(normal, dtype=np.float64).reshape(-1, 2)
    eye = np.eye(2)[None, :, :]
    return eye - 2.0 * n[:, :, None] * n[:, None, :]


def mirror_stress(
    sxx: np.ndarray, syy: np.ndarray, sxy: np.ndarray, normal: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stress of a mirror image across a wall with unit normal ``normal``, Pa.

    Rotating the stress into the wall frame (n, t), reversing sigma_nt and
    rotating back is the same as ``R S R`` with ``R = I - 2 n n^T`` (section
    3.3, image rule for the stresses, generalised to walls not along x).
    """
    nx, ny = normal[:, 0], normal[:, 1]
    # R = [[1-2nx^2, -2nxny], [-2nxny, 1-2ny^2]] = [[a, b], [b, c]]
    a = 1.0 - 2.0 * nx * nx
    b = -2.0 * nx * ny
    c = 1.0 - 2.0 * ny * ny
    # R S R for symmetric S = [[sxx, sxy], [sxy, syy]]
    rs_xx = a * sxx + b * sxy
    rs_xy = a * sxy + b * syy
    rs_yx = b * sxx + c * sxy
    rs_yy = b * sxy + c * syy
    mxx = rs_xx * a + rs_xy * b
    mxy = rs_xx * b + rs_xy * c
    myy = rs_yx * b + rs_yy * c
    return mxx, myy, mxy


def normal_stress(
    sxx: np.ndarray, syy: np.ndarray, sxy: np.ndarray, normal: np.ndarray
) -> np.ndarray:
    """Normal stress sigma_N = n^T S n on a wall with unit normal ``normal``, Pa.

    Negative in compression (the sign convention of eq. 5).
    """
    nx, ny = normal[:, 0], normal[:, 1]
    return sxx * nx * nx + 2.0 * sxy * nx * ny + syy * ny * ny


def shear_stress(
    sxx: np.ndarray, syy: np.ndarray, sxy: np.ndarray, normal: np.ndarray
) -> np.ndarray:
    """Shear stress sigma_nt = n^T S t in the wall frame (t = n turned clockwise), Pa."""
    nx, ny = normal[:, 0], normal[:, 1]
    tx, ty = ny, -nx
    return sxx * nx * tx + sxy * (nx * ty + ny * tx) + syy * ny * ty
