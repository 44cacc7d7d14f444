"""The object interface that shape sources build and contact samplers read."""

from __future__ import annotations

import numpy as np

__all__ = ["Shape", "CutStack", "cap_pieces", "loops_centroid"]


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
    #: for an outline cut or projected from a 3-D object (a mesh section or silhouette):
    #: the 4x4 affine transform taking a plane point (x, y, 0, 1) to the object's frame
    #: (a rigid motion, scaled by 1 / the source's ``scale``); None for a planar object
    frame: np.ndarray | None = None
    #: for a silhouette: the unit direction, in the object's frame, along which a gripper
    #: approaches (the projection's view direction); None for sections and planar objects
    approach: np.ndarray | None = None
    #: for an outline of a mesh: the mesh's vertices (v, 3) float64 and triangles (f, 3)
    #: int64 in its own frame (the one ``frame`` maps into), for display: the run log keeps
    #: them (decimated when large) so that a replay shows the object in 3-D; None otherwise
    solid: tuple[np.ndarray, np.ndarray] | None = None
    #: for an object cut at several heights (a mesh section with ``levels`` or
    #: ``heights``): the cuts, each a Shape with its own ``frame``, in height order; the
    #: run samples, enumerates and ranks each cut apart (a grasp across two planes is not
    #: planar) and ranks all their grasps together. Empty for one outline.
    cuts: tuple[Shape, ...] = ()
    #: the cuts' heights along the plane normal (same length as :attr:`cuts`)
    heights: tuple[float, ...] = ()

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

    def caps(self) -> np.ndarray:
        """Arc-length intervals (c, 2) [start, end) of the boundary that is not material,
        sorted and disjoint: the straight caps a source drew across the holes of an open
        outline (a mesh section's open mouth). Samplers put no contact there; pictures draw
        them dashed. Empty (the default): all of the boundary is material."""
        return np.zeros((0, 2))

    @property
    def material_length(self) -> float:
        """Boundary length that is material: :attr:`perimeter` less the :meth:`caps`."""
        c = self.caps()
        return float(self.perimeter - (c[:, 1] - c[:, 0]).sum()) if len(c) else self.perimeter

    def material_arclength(self, t: np.ndarray) -> np.ndarray:
        """Arc length s (m,) in [0, perimeter) of the material position t (m,) in
        [0, :attr:`material_length`): the boundary walked with the caps skipped. Without
        caps this is t itself (modulo the perimeter)."""
        c = self.caps()
        if len(c) == 0:
            return np.mod(np.asarray(t, dtype=np.float64), self.perimeter)
        t = np.mod(np.asarray(t, dtype=np.float64), self.material_length)
        skipped = np.concatenate([[0.0], np.cumsum(c[:, 1] - c[:, 0])])
        starts_t = c[:, 0] - skipped[:-1]  # material position where each cap begins
        k = np.searchsorted(starts_t, t, side="right")  # caps lying before t
        return np.minimum(t + skipped[k], np.nextafter(self.perimeter, 0.0))


class CutStack(Shape):
    """Several planar cuts of one object (:attr:`Shape.cuts`), as one Shape for display and
    the log: its loops are the cuts' loops in cut order, arc length runs over them in that
    order, and :meth:`loop_cuts` says which cut each loop belongs to. ``frame`` is the first
    cut's; each cut keeps its own. A run never samples a CutStack whole: the pipeline
    samples each cut apart."""

    def __init__(self, cuts: tuple[Shape, ...], heights: tuple[float, ...], name: str):
        if not cuts or len(cuts) != len(heights):
            raise ValueError("a CutStack needs one height per cut, and at least one cut")
        self.cuts = tuple(cuts)
        self.heights = tuple(float(h) for h in heights)
        self.name = name
        self.frame = cuts[0].frame
        self.solid = cuts[0].solid  # the mesh every cut is cut from
        self.notes = tuple(
            f"cut {k} (height {h:.6g}): {note}"
            for k, (cut, h) in enumerate(zip(self.cuts, self.heights, strict=True))
            for note in cut.notes
        )
        self._lengths = [np.asarray(c.loop_lengths(), dtype=np.float64) for c in self.cuts]
        self._starts = np.r_[0.0, np.cumsum([c.perimeter for c in self.cuts])]

    def loops(self) -> tuple[np.ndarray, ...]:
        return tuple(loop for cut in self.cuts for loop in cut.loops())

    @property
    def perimeter(self) -> float:
        return float(self._starts[-1])

    def loop_lengths(self) -> np.ndarray:
        return np.concatenate(self._lengths)

    def loop_cuts(self) -> np.ndarray:
        """The cut (L,) int64 of each loop, in arc-length order."""
        return np.repeat(np.arange(len(self.cuts)), [len(x) for x in self._lengths])

    def cut_at(self, s: np.ndarray) -> np.ndarray:
        """The cut (m,) int64 holding each arc length s (m,) in [0, perimeter)."""
        s = np.mod(np.asarray(s, dtype=np.float64), self.perimeter)
        k = np.searchsorted(self._starts[1:], s, side="right")
        return np.minimum(k, len(self.cuts) - 1).astype(np.int64)

    def at_arclength(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.mod(np.asarray(s, dtype=np.float64), self.perimeter)
        k = self.cut_at(s)
        pts, nrm = np.zeros((len(s), 2)), np.zeros((len(s), 2))
        for c in np.unique(k).tolist():
            at = k == c
            pts[at], nrm[at] = self.cuts[c].at_arclength(s[at] - self._starts[c])
        return pts, nrm

    def corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        parts = [cut.corners() for cut in self.cuts]
        return (
            np.concatenate([p[0] + s for p, s in zip(parts, self._starts, strict=False)]),
            np.concatenate([p[1].reshape(-1, 2) for p in parts]),
            np.concatenate([p[2].reshape(-1, 2) for p in parts]),
        )

    def caps(self) -> np.ndarray:
        parts = [
            np.asarray(cut.caps()).reshape(-1, 2) + s
            for cut, s in zip(self.cuts, self._starts, strict=False)
        ]
        return np.concatenate(parts)


def cap_pieces(
    loops: tuple[np.ndarray, ...], caps: np.ndarray, dash: float
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """For drawing an outline whose caps (``Shape.caps``: arc-length intervals over the
    loops in order) are not material: the material as open polylines (m, 2) (a loop
    without caps closed back to its start), and the cap edges as dashes, segments (2, 2)
    of length ``dash / 2`` every ``dash`` along each cap edge.

    A square of side 4 whose bottom edge (arc length 0 to 4) is a cap:

    >>> import numpy as np
    >>> sq = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]], dtype=float)
    >>> material, dashes = cap_pieces((sq,), np.array([[0.0, 4.0]]), dash=2.0)
    >>> [m.tolist() for m in material], len(dashes), dashes[0].tolist()
    ([[[4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [0.0, 0.0], [0.0, 0.0]]], 2, [[0.0, 0.0], [1.0, 0.0]])
    """
    caps = np.asarray(caps, dtype=np.float64).reshape(-1, 2)
    material: list[np.ndarray] = []
    dashes: list[np.ndarray] = []
    s0 = 0.0
    for loop in loops:
        v = np.asarray(loop, dtype=np.float64)
        w = np.roll(v, -1, axis=0)
        length = np.hypot(*(w - v).T)
        mid = s0 + np.r_[0.0, np.cumsum(length)[:-1]] + length / 2
        s0 += float(length.sum())
        k = np.searchsorted(caps[:, 0], mid, side="right") - 1
        is_cap = (k >= 0) & (mid < caps[np.maximum(k, 0), 1]) if len(caps) else mid < 0
        if not is_cap.any():
            material.append(np.vstack([v, v[:1]]))
            continue
        m = len(v)
        for e in np.nonzero(is_cap)[0].tolist():
            d = (w[e] - v[e]) / length[e]
            for t in np.arange(0.0, length[e], dash).tolist():
                dashes.append(np.stack([v[e] + t * d, v[e] + min(t + dash / 2, length[e]) * d]))
        if is_cap.all():
            continue
        start = next(e for e in range(m) if is_cap[e - 1] and not is_cap[e])
        run: list[int] = []
        for e in [(start + i) % m for i in range(m)]:
            if not is_cap[e]:
                run.append(e)
            elif run:
                material.append(np.vstack([v[run], w[run[-1]][None]]))
                run = []
        if run:
            material.append(np.vstack([v[run], w[run[-1]][None]]))
    return material, dashes


def loops_centroid(loops: tuple[np.ndarray, ...]) -> np.ndarray:
    """Area centroid (2,) of the region bounded by closed polylines (m, 2), outer boundary
    counter-clockwise and holes clockwise; NaN when the signed area is zero.

    >>> import numpy as np
    >>> sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]], dtype=float)
    >>> loops_centroid((sq,)).tolist()
    [1.0, 1.0]
    """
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
