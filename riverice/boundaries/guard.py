"""Detecting (and, for the method of images, undoing) moves that cross a wall."""

from __future__ import annotations

import numpy as np

from riverice.geometry import Polyline


def crossing_mask(old: np.ndarray, new: np.ndarray, walls: list[Polyline]) -> np.ndarray:
    """True for each straight move ``old[k] -> new[k]`` that crosses any wall.

    A move ending exactly on a wall counts as crossing (see
    :meth:`Polyline.crosses`).
    """
    out = np.zeros(np.asarray(old).reshape(-1, 2).shape[0], dtype=bool)
    for wall in walls:
        out |= wall.crosses(old, new)
    return out


def put_back(
    old: np.ndarray,
    new: np.ndarray,
    velocity: np.ndarray,
    smoothing_length: np.ndarray,
    walls: list[Polyline],
    inset: float,
    max_passes: int = 4,
) -> np.ndarray:
    """Undo wall crossings in place; return the indices of the parcels corrected.

    A parcel whose move crosses a wall is put back on the side it came from, at
    the wall point nearest to its attempted position, moved off the wall along
    the wall normal by ``min(d_old, inset * l)`` (``d_old`` its distance to the
    wall before the move); the normal velocity component pointing into the
    wall is removed (the tangential one is kept). Corrections are repeated, at
    most ``max_passes`` times, for moves that still cross (corners, several
    walls); a parcel that still crosses after that is returned to its old
    position with its velocity normal to the wall removed — the old position
    never crosses, so the guard always succeeds.

    Parameters
    ----------
    old, new : ndarray, shape (n, 2)
        Positions before and after the move, m; ``new`` is changed in place.
    velocity : ndarray, shape (n, 2)
        Velocities, m/s; changed in place.
    smoothing_length : ndarray, shape (n,)
        l of each parcel, m.
    walls : list of Polyline
        Banks and booms.
    inset : float
        Distance off the wall of a put-back parcel, in units of l.
    max_passes : int
        Correction passes before the fall-back to the old position.
    """
    corrected: set[int] = set()
    for _ in range(max_passes):
        any_crossing = False
        for wall in walls:
            hit = np.flatnonzero(wall.crosses(old[:], new[:]))
            if hit.size == 0:
                continue
            any_crossing = True
            corrected.update(hit.tolist())
            a = old[hit]
            pa = wall.project(a)
            pb = wall.project(new[hit])
            # the side the parcel came from, in the frame of the segment nearest
            # to the attempted position
            rel = a - pb.foot
            side = np.sign(np.sum(rel * pb.normal, axis=1))
            side = np.where(side == 0, np.sign(pa.signed_distance), side)
            side = np.where(side == 0, 1.0, side)
            n_in = side[:, None] * pb.normal
            l = smoothing_length[hit]
            d_old = pa.distance
            depth = np.where(d_old > 0, np.minimum(d_old, inset * l), inset * l)
            new[hit] = pb.foot + depth[:, None] * n_in
            vn = np.sum(velocity[hit] * n_in, axis=1)
            velocity[hit] -= np.minimum(vn, 0.0)[:, None] * n_in
        if not any_crossing:
            break
    still = np.flatnonzero(crossing_mask(old, new, walls))
    if still.size:
        new[still] = old[still]
        for wall in walls:
            pr = wall.project(old[still])
            n = pr.normal
            vn = np.sum(velocity[still] * n, axis=1)
            near = pr.distance < 2.0 * smoothing_length[still]
            velocity[still] -= np.where(near, vn, 0.0)[:, None] * n
    return np.array(sorted(corrected), dtype=np.int64)


class CrossingCounter:
    """Counts wall crossings without undoing them (treatments with no guard).

    Attributes
    ----------
    crossings : int
        Number of parcel moves so far that crossed a wall.
    crossed_ids : set of int
        ``Parcels.ids`` of the parcels that ever crossed a wall.
    """

    def reset_counters(self) -> None:
        """Zero the crossing counter."""
        self.crossings = 0
        self.crossed_ids: set[int] = set()

    def count_crossings(
        self, ids: np.ndarray, old: np.ndarray, new: np.ndarray, walls: list[Polyline]
    ) -> int:
        """Record the moves ``old -> new`` that cross a wall; return how many did."""
        hit = np.flatnonzero(crossing_mask(old, new, walls))
        self.crossings += int(hit.size)
        self.crossed_ids.update(np.asarray(ids)[hit].tolist())
        return int(hit.size)
