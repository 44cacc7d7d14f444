"""The object interface that shape sources build and contact samplers read."""

from __future__ import annotations

import numpy as np

__all__ = ["Shape", "loops_centroid"]


class Shape:
    """A planar object bounded by closed loops (an outer boundary and optional holes).

    Subclasses implement :meth:`loops`, :attr:`perimeter` and :meth:`at_arclength`.
    Arc length runs over the loops in order, outer boundary first, each loop
    counter-clockwise for the outer boundary and clockwise for holes, so that the material
    is always on the left and the inward normal is the tangent turned +90 degrees.
    """

    name: str = "shape"
    #: lines saying how the source made the outline (bodies found and taken, repairs);
    #: the CLI prints them and the run log records them with the object stage
    notes: tuple[str, ...] = ()

    def loops(self) -> tuple[np.ndarray, ...]:
        """Display polylines: a tuple of (m, 2) float64 arrays, outer boundary first."""
        raise NotImplementedError

    @property
    def perimeter(self) -> float:
        """Total boundary length over all loops."""
        raise NotImplementedError

    def at_arclength(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points (m, 2) and unit inward normals (m, 2) at arc lengths s (m,) in [0, perimeter)."""
        raise NotImplementedError

    def loop_lengths(self) -> np.ndarray:
        """Arc length (L,) of each loop in arc-length order (outer boundary first); they sum
        to :attr:`perimeter`. The default is one loop."""
        return np.array([self.perimeter])

    def loop_at(self, s: np.ndarray) -> np.ndarray:
        """Index (m,) int64 of the loop holding each arc length s (m,) in [0, perimeter)."""
        ends = np.cumsum(self.loop_lengths())
        s = np.mod(np.asarray(s, dtype=np.float64), self.perimeter)
        return np.minimum(np.searchsorted(ends, s, side="right"), len(ends) - 1).astype(np.int64)

    def corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Where the boundary has no normal: arc lengths (c,), points (c, 2) and unit bisector
        inward normals (c, 2) of its corners, sorted by arc length; a loop's closing corner
        is listed at both the loop's start and end. Smooth outlines have none (the default).
        Samplers keep contacts off these points unless asked (``corners: bisector``)."""
        return np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2))

    def centroid(self) -> np.ndarray:
        """Area centroid (2,) of the material, from the display loops (shoelace formula)."""
        return loops_centroid(self.loops())


def loops_centroid(loops: tuple[np.ndarray, ...]) -> np.ndarray:
    """Area centroid (2,) of the region bounded by closed polylines (m, 2), outer boundary
    counter-clockwise and holes clockwise; NaN when the signed area is zero."""
    area, moment = 0.0, np.zeros(2)
    for loop in loops:
        x, y = loop[:, 0], loop[:, 1]
        x1, y1 = np.roll(x, -1), np.roll(y, -1)
        cross = x * y1 - x1 * y
        area += cross.sum() / 2
        moment += np.array([((x + x1) * cross).sum(), ((y + y1) * cross).sum()]) / 6
    if area == 0:
        return np.full(2, np.nan)
    return moment / area
