"""Contact samplers over a Shape's boundary: ``uniform``, ``random`` and ``lattice``.

Every sampler returns contacts in boundary order (arc length over the loops, outer
boundary first) with inward normals, each with its loop and its position along that loop
(``Contacts.loop``, ``Contacts.order``: the neighbourhoods of the ``icr`` metric). A
shape's corners (``Shape.corners()``, e.g. polygon vertices) have no normal: a contact
never lands on one unless ``corners: bisector`` asks for the bisector of the two edge
normals there. Nor does one land on a cap (``Shape.caps()``: the straight edges a mesh
section draws across the holes of an open mesh, which are not material): ``uniform`` and
``random`` space contacts along the material only, ``lattice`` skips cap edges and their
corners.
"""

from __future__ import annotations

import numpy as np
from fcgrasp import Contacts, InputError, Shape, hookimpl
from fcgrasp.api import PolygonShape
from fcgrasp.options import Corners, Finite, NonNegativeInt, PositiveInt, checked

# A sample this close to a corner (relative to the perimeter) is on the corner: well above
# the rounding of arc lengths, small enough that a chance hit is rare.
_CORNER_TOL = 1e-12
# Default uniform offset (in spacings) on outlines with corners: the golden-section fraction
# (3 - sqrt 5) / 2, irrational, so evenly spaced contacts do not fall on the corners of
# regular or symmetric polygons (0.5 would, e.g. 6 contacts on a square).
CORNER_OFFSET = (3 - 5**0.5) / 2


def loop_order(loop: np.ndarray, position: np.ndarray | None = None) -> np.ndarray:
    """Position (n,) of each contact along its loop: the rank of ``position`` (default: the
    contact index, for contacts in boundary order) among the contacts of the same loop."""
    loop = np.asarray(loop, dtype=np.int64)
    n = len(loop)
    pos = np.arange(n) if position is None else np.asarray(position)
    key = np.lexsort((pos, loop))
    sl = loop[key]
    first = np.r_[True, sl[1:] != sl[:-1]] if n else np.zeros(0, dtype=bool)
    idx = np.arange(n)
    order = np.empty(n, dtype=np.int64)
    order[key] = idx - np.maximum.accumulate(np.where(first, idx, 0))
    return order


def _contacts(
    shape: Shape,
    pts: np.ndarray,
    nrm: np.ndarray,
    meta: dict,
    loop: np.ndarray,
    position: np.ndarray | None = None,
) -> Contacts:
    """Contacts after checking that the points are distinct (the count fits the boundary),
    with each contact's loop and its position along it."""
    uniq = len(np.unique(pts, axis=0)) if len(pts) else 0
    if uniq < len(pts):
        raise InputError(
            f"contacts.count: {len(pts)} contacts do not fit on object {shape.name!r} as "
            f"distinct points (only {uniq} are distinct): use a smaller count"
        )
    if len(shape.caps()):  # the share of the outline that is cap, not material
        meta = {**meta, "cap_fraction": 1.0 - shape.material_length / shape.perimeter}
    return Contacts(
        pts,
        nrm,
        outline=shape.loops(),
        meta={"object": shape.name, **meta},
        loop=loop,
        order=loop_order(loop, position),
    )


def sample_arclength(shape: Shape, s: np.ndarray, corners: str, sampler: str) -> tuple:
    """Points and normals at arc lengths s (m,), with the corner policy applied."""
    pts, nrm = shape.at_arclength(s)
    cs, cp, cn = shape.corners()
    if len(cs) == 0:
        return pts, nrm
    per = shape.perimeter
    s = np.mod(np.asarray(s, dtype=np.float64), per)
    # cs is sorted and lists each loop's first vertex at the loop's start and end, so the
    # corner nearest in arc length is the nearest corner along the same loop.
    hi = np.clip(np.searchsorted(cs, s, side="right"), 1, len(cs) - 1)
    lo = hi - 1
    up = (cs[hi] - s) < (s - cs[lo])
    near = np.where(up, hi, lo)
    dist = np.where(up, cs[hi] - s, s - cs[lo])
    hit = np.abs(dist) <= _CORNER_TOL * per
    if hit.any():
        if corners == "none":
            i = int(np.argmax(hit))
            raise InputError(
                f"contacts: {sampler} contact {i} falls on a corner of object {shape.name!r} "
                f"at {cp[near[i]].tolist()}, where the normal is undefined: change "
                "contacts.offset or contacts.count, or set contacts.corners: bisector"
            )
        pts, nrm = pts.copy(), nrm.copy()
        pts[hit], nrm[hit] = cp[near[hit]], cn[near[hit]]
    return pts, nrm


@checked("contacts", skip=1)
def uniform(
    shape: Shape,
    count: PositiveInt,
    seed: NonNegativeInt | None = None,
    offset: Finite | None = None,
    corners: Corners = "none",
) -> Contacts:
    """``count`` contacts evenly spaced by arc length, the first ``offset`` spacings along
    the boundary (default 0 on smooth outlines, ``CORNER_OFFSET`` ~ 0.382 where there are
    corners, so that contacts miss them). Deterministic: ``seed`` is ignored."""
    if offset is None:
        offset = CORNER_OFFSET if len(shape.corners()[0]) else 0.0
    capped = len(shape.caps()) > 0
    step = (shape.material_length if capped else shape.perimeter) / count
    s = (np.arange(count) + float(offset)) * step
    if capped:  # evenly spaced along the material, the caps skipped
        s = shape.material_arclength(s)
    pts, nrm = sample_arclength(shape, s, corners, "uniform")
    meta = {"sampler": "uniform", "count": count, "offset": offset, "corners": corners}
    meta["spacing"] = step  # arc length between neighbours along a loop (see docs/ranking.md)
    return _contacts(shape, pts, nrm, meta, shape.loop_at(s), np.mod(s, shape.perimeter))


@checked("contacts", skip=1)
def random(
    shape: Shape,
    count: PositiveInt,
    seed: NonNegativeInt | None = 0,
    corners: Corners = "none",
) -> Contacts:
    """``count`` contacts drawn uniformly by arc length (``numpy.random.default_rng(seed)``),
    sorted along the boundary. seed=None draws fresh entropy (not reproducible)."""
    rng = np.random.default_rng(seed)
    if len(shape.caps()):  # uniform along the material, the caps skipped
        s = np.sort(shape.material_arclength(rng.uniform(0.0, shape.material_length, count)))
    else:
        s = np.sort(rng.uniform(0.0, shape.perimeter, count))
    pts, nrm = sample_arclength(shape, s, corners, "random")
    meta = {"sampler": "random", "count": count, "seed": seed}
    return _contacts(shape, pts, nrm, meta, shape.loop_at(s))


@checked("contacts", skip=1)
def lattice(
    shape: Shape,
    count: PositiveInt,
    seed: NonNegativeInt | None = None,
    corners: Corners = "none",
    step: PositiveInt = 1,
) -> Contacts:
    """Integer contacts with integer primitive inward normals on an integer polygon.

    Takes the lattice points along the edges (every ``step``-th one per edge, corners only
    with ``corners: bisector``) and keeps ``count`` of them evenly spread in boundary order
    (index ``floor(i M / count)`` of the M available). With friction "p/q" the wrenches are
    then exact integers. ``seed`` is ignored.
    """
    if not isinstance(shape, PolygonShape):
        raise InputError(
            f"contacts.sampler: lattice needs a polygon with integer vertices; object "
            f"{shape.name!r} is not a polygon (use uniform or random)"
        )
    pts, nrm, loop = shape.lattice_contacts(corners, step, return_loops=True)
    m = len(pts)
    if count > m:
        raise InputError(
            f"contacts.count: object {shape.name!r} holds only {m} lattice contacts "
            f"(corners: {corners}, step: {step}), {count} requested"
        )
    keep = (np.arange(count, dtype=np.int64) * m) // count
    meta = {"sampler": "lattice", "count": count, "corners": corners, "step": step}
    return _contacts(shape, pts[keep], nrm[keep], meta, loop[keep])


@hookimpl
def register_samplers(register):
    register("uniform", uniform, "evenly spaced by arc length (offset: fraction of a spacing)")
    register("random", random, "uniformly random by arc length, seeded, sorted along the boundary")
    register("lattice", lattice, "integer contacts and integer normals on an integer polygon")
