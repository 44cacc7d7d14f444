"""Closing an open section across its holes with straight caps that are not material.

A visual mesh of a CAD part is rarely closed: a bottle's mouth is open, a link's inner
faces were dropped, a seam's vertices are not shared. Its section by a plane is then a set
of directed curves (material on the left) some of which stop at a loose end. The gaps
closer than ``regions.GAP_TOL`` are seams and are joined as material (``regions``); what
stays open is joined the way a user would close it: each loose end to a loose start across
the hole, nearest pairs first and with no limit on the distance (:func:`join_across`), so a
bottle's U-shaped wall becomes its solid section closed by a straight cap over the mouth.

Those caps are not material: after the fill and the repairs, the outline's edges that lie
along a cap (:func:`cap_mask`) are flagged on the :class:`~fcgrasp.polygon.PolygonShape`
(``with_caps``), samplers put no contact there, pictures draw them dashed, and the notes
say which fraction of the outline they are.
"""

from __future__ import annotations

import numpy as np
from fcgrasp.api import PolygonShape


def loose_ends(seg: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The distinct points (P, 2) of directed segments (S, 2, 2), and the points that are
    loose ends (more edges in than out, repeated by the excess) and loose starts."""
    pts, idx = np.unique(seg.reshape(-1, 2), axis=0, return_inverse=True)
    idx = idx.reshape(-1, 2)
    balance = np.bincount(idx[:, 1], minlength=len(pts)) - np.bincount(
        idx[:, 0], minlength=len(pts)
    )
    ends = np.repeat(np.nonzero(balance > 0)[0], balance[balance > 0])
    starts = np.repeat(np.nonzero(balance < 0)[0], -balance[balance < 0])
    return pts, ends, starts


def join_across(seg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every loose end of the directed segments joined to a loose start by a straight cap,
    nearest pairs first, at any distance (a directed boundary has as many ends as starts,
    so every one is matched). Returns (the segments with the caps, the caps (K, 2, 2))."""
    from scipy.spatial import cKDTree

    pts, ends, starts = loose_ends(seg)
    if len(ends) == 0:
        return seg, np.zeros((0, 2, 2))
    a, b = pts[ends], pts[starts]
    free_e, free_s = np.arange(len(a)), np.arange(len(b))
    caps = []
    while len(free_e):  # each round matches at least the nearest free pair
        k = min(16, len(free_s))
        d, j = cKDTree(b[free_s]).query(a[free_e], k=k)
        d, j = d.reshape(len(free_e), k), j.reshape(len(free_e), k)
        order = np.lexsort((j.ravel(), np.repeat(np.arange(len(free_e)), k), d.ravel()))
        used_e = np.zeros(len(free_e), dtype=bool)
        used_s = np.zeros(len(free_s), dtype=bool)
        for flat in order.tolist():
            e, s = divmod(flat, k)
            s = int(j[e, s])
            if used_e[e] or used_s[s]:
                continue
            used_e[e] = used_s[s] = True
            caps.append((a[free_e[e]], b[free_s[s]]))
        free_e, free_s = free_e[~used_e], free_s[~used_s]
    cap = np.array(caps, dtype=np.float64).reshape(-1, 2, 2)
    cap = cap[np.any(cap[:, 0] != cap[:, 1], axis=1)]
    return np.concatenate([seg, cap]), cap


def largest_gap(seg: np.ndarray) -> float:
    """The longest cap :func:`join_across` would draw (0.0 if the boundary is closed)."""
    _, cap = join_across(seg)
    return float(np.hypot(*(cap[:, 1] - cap[:, 0]).T).max()) if len(cap) else 0.0


def _distance_to_segments(p: np.ndarray, caps: np.ndarray) -> np.ndarray:
    """Distance (P, K) of each point (P, 2) to each segment (K, 2, 2)."""
    a, d = caps[:, 0], caps[:, 1] - caps[:, 0]
    dd = np.einsum("kj,kj->k", d, d)
    w = p[:, None, :] - a[None, :, :]
    t = np.clip(np.einsum("pkj,kj->pk", w, d) / dd, 0.0, 1.0)
    q = a[None] + t[..., None] * d[None]
    return np.hypot(*(p[:, None, :] - q).transpose(2, 0, 1))


def cap_mask(shape: PolygonShape, caps: np.ndarray, tol: float) -> np.ndarray:
    """(E,) bool: the shape's edges that lie along a cap, both ends within ``tol`` of the
    same cap segment (the fill nodes a cap where it crosses material and the repairs move
    vertices by less than ``tol``, so an edge of a cap keeps to it)."""
    start = np.concatenate(shape.vertex_loops())
    end = np.concatenate([np.roll(v, -1, axis=0) for v in shape.vertex_loops()])
    out = np.zeros(len(start), dtype=bool)
    if len(caps) == 0:
        return out
    for lo in range(0, len(start), 2048):  # bounded memory: 2048 edges x K caps at a time
        near = (_distance_to_segments(start[lo : lo + 2048], caps) <= tol) & (
            _distance_to_segments(end[lo : lo + 2048], caps) <= tol
        )
        out[lo : lo + 2048] = near.any(axis=1)
    return out


def cap_note(shape: PolygonShape, source: str) -> str | None:
    """The note saying how much of the outline is cap (None when none of it is)."""
    caps = shape.caps()
    if len(caps) == 0:
        return None
    frac = 1.0 - shape.material_length / shape.perimeter
    return (
        f"{source}: closed across holes: {len(caps)} cap(s), {frac:.1%} of the outline's "
        "length (not material: no contact there)"
    )
