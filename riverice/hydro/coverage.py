"""How far a channel's banks lie outside a finite-element mesh.

A parcel outside the mesh takes the water of the nearest node
(:class:`~riverice.hydro.coupling.PointSampler`), so a mesh that does not cover the
channel gives its ice a wrong current without an error. The scenario builder measures
the gap with :func:`bank_gap` and refuses a mesh that leaves part of the channel dry.
"""

from __future__ import annotations

import numpy as np

from riverice.hydro.coupling import PointSampler
from riverice.hydro.mesh import TriangleMesh


def distance_outside(mesh: TriangleMesh, points: np.ndarray) -> np.ndarray:
    """Distance of each point (k, 2) outside the mesh to its boundary, m (0 inside)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    out = np.zeros(pts.shape[0])
    outside = np.flatnonzero(PointSampler(mesh).locate(pts) < 0)
    if outside.size == 0:
        return out
    a = mesh.nodes[mesh.boundary_edges[:, 0]]
    ab = mesh.nodes[mesh.boundary_edges[:, 1]] - a
    length2 = np.maximum((ab**2).sum(axis=1), 1e-300)
    for chunk in np.array_split(outside, max(1, outside.size // 256)):
        d = pts[chunk, None, :] - a[None]  # (c, edges, 2)
        t = np.clip((d * ab[None]).sum(axis=2) / length2[None], 0.0, 1.0)
        gap = d - t[..., None] * ab[None]
        out[chunk] = np.sqrt((gap**2).sum(axis=2).min(axis=1))
    return out


def _dense(polyline: np.ndarray, step: float) -> np.ndarray:
    pieces = []
    for a, b in zip(polyline[:-1], polyline[1:], strict=True):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / step)))
        pieces.append(a + (b - a) * (np.arange(n) / n)[:, None])
    pieces.append(polyline[-1:])
    return np.vstack(pieces)


def bank_gap(mesh: TriangleMesh, left_bank: np.ndarray, right_bank: np.ndarray,
             step: float) -> tuple[float, np.ndarray]:
    """The largest distance of a bank point outside the mesh, m, and that point (2,).

    Parameters
    ----------
    mesh : TriangleMesh
        The water model's mesh.
    left_bank, right_bank : ndarray, (k, 2)
        The channel's banks, m.
    step : float
        Spacing of the points checked along each bank, m.
    """
    pts = np.vstack([_dense(np.asarray(b, dtype=np.float64), step)
                     for b in (left_bank, right_bank)])
    d = distance_outside(mesh, pts)
    k = int(np.argmax(d))
    return float(d[k]), pts[k]
