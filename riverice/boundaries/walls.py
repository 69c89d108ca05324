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


def wall_frame(wall: Polyline, points: np.ndarray) -> WallFrame:
    """Nearest point of ``wall`` and the local (n, t) frame at each of ``points``.

    Parameters
    ----------
    wall : Polyline
        The bank or boom.
    points : ndarray, shape (n, 2)
        Query points, m.

    Returns
    -------
    WallFrame
        Distances (m), feet (m) and unit vectors.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    pr = wall.project(p)
    rel = p - pr.foot
    d = pr.distance
    on_wall = d <= 1e-12 * np.maximum(1.0, np.abs(p).max(initial=1.0))
    safe = np.where(on_wall, 1.0, d)
    normal = np.where(on_wall[:, None], pr.normal, rel / safe[:, None])
    tangent = np.column_stack([normal[:, 1], -normal[:, 0]])
    return WallFrame(distance=d, foot=pr.foot, normal=normal, tangent=tangent)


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
