"""Independent contact regions, discrete: how far each finger of a grasp may slide.

For a grasp (i, j, k) and r >= 0, finger i's window is the 2r + 1 contacts at most r steps
from i along i's own boundary loop (cyclically, in ``Contacts.order``). The grasp's
independent contact regions have radius r when every triple with one contact in each
window is in force closure and the three windows are disjoint; ``icr`` is the largest
such r (capped at ``max_steps``), -1 for a triple that is not in force closure itself.

Computed for all grasps at once from the complete force-closure set: its indicator on the
n x n x n grid of contact triples (every permutation of every force-closure triple; a
repeated contact is never in it, which is what keeps the windows disjoint) is eroded by
the unit cube {-1, 0, 1}^3 of loop steps, one axis at a time. After r erosions the grid
holds exactly the triples all of whose radius-r window triples are in the set (erosion by
a cube of radius r is r erosions by the unit cube), so a grasp's icr is the number of
erosions it survives. The grid is bit-packed (n^3 / 8 bytes, O(r n^3 / 64) word
operations; building it takes n^3 bytes once).
"""

from __future__ import annotations

import numpy as np

from .errors import InputError
from .types import Contacts

__all__ = [
    "contact_regions",
    "region_windows",
    "windows_of",
    "loop_neighbours",
    "MAX_DENSE_CONTACTS",
    "MAX_STEPS",
]

MAX_DENSE_CONTACTS = 1024  # building the grid takes n^3 bytes (1 GiB at this n)


def _require_loops(contacts: Contacts | None) -> Contacts:
    if contacts is None or contacts.loop is None:
        raise InputError(
            "icr: the contacts carry no loop and order (Contacts.loop, Contacts.order): "
            "sample them with a built-in sampler, or build Contacts(points, normals, "
            "loop=..., order=...)"
        )
    return contacts


def loop_neighbours(contacts: Contacts) -> tuple[np.ndarray, np.ndarray]:
    """(next, prev) (n,) int64: each contact's neighbours along its loop (cyclic).

    >>> from fcgrasp import Contacts
    >>> c = Contacts([[0, 0], [1, 0], [1, 1], [0, 1]], [[1, 1], [-1, 1], [-1, -1], [1, -1]],
    ...              loop=[0, 0, 0, 0], order=[0, 1, 2, 3])
    >>> nxt, prev = loop_neighbours(c)
    >>> nxt.tolist(), prev.tolist()
    ([1, 2, 3, 0], [3, 0, 1, 2])
    """
    c = _require_loops(contacts)
    n = len(c)
    key = np.lexsort((c.order, c.loop))  # canonical order: loop by loop, along each loop
    lp = c.loop[key]
    first = np.r_[True, lp[1:] != lp[:-1]]
    start = np.maximum.accumulate(np.where(first, np.arange(n), 0))
    size = np.bincount(np.cumsum(first) - 1)[np.cumsum(first) - 1]
    pos = np.arange(n) - start
    nxt = np.empty(n, dtype=np.int64)
    prv = np.empty(n, dtype=np.int64)
    nxt[key] = key[start + (pos + 1) % size]
    prv[key] = key[start + (pos - 1) % size]
    return nxt, prv


def region_windows(contacts: Contacts, triple: np.ndarray, r: int) -> list[np.ndarray]:
    """The three windows of a grasp at radius r: contact indices along each finger's loop
    from r steps back to r steps ahead, in loop order (fewer where the loop is shorter).

    Twelve contacts on the edges of a square, one loop, in loop order:

    >>> from fcgrasp.testing import lattice_square
    >>> from fcgrasp import Contacts
    >>> import numpy as np
    >>> c = Contacts(*lattice_square(4), loop=np.zeros(12, int), order=np.arange(12))
    >>> [w.tolist() for w in region_windows(c, [0, 4, 8], 1)]
    [[11, 0, 1], [3, 4, 5], [7, 8, 9]]
    """
    nxt, prv = loop_neighbours(contacts)
    out = []
    for c in np.asarray(triple, dtype=np.int64).tolist():
        back, ahead = [c], [c]
        for _ in range(max(int(r), 0)):
            back.append(int(prv[back[-1]]))
            ahead.append(int(nxt[ahead[-1]]))
        seq = back[::-1] + ahead[1:]
        _, first = np.unique(seq, return_index=True)  # a short loop: each contact once
        out.append(np.asarray(seq, dtype=np.int64)[np.sort(first)])
    return out


def windows_of(
    contacts: Contacts, triples: np.ndarray, radii: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The windows of many grasps at once: grasp g's three windows at radius radii[g]
    (negative: 0), as flat contact indices (each window in loop order, as
    :func:`region_windows`) and the (3 K,) window sizes.

    Twelve contacts on the edges of a square, one loop, in loop order:

    >>> from fcgrasp.testing import lattice_square
    >>> from fcgrasp import Contacts
    >>> import numpy as np
    >>> c = Contacts(*lattice_square(4), loop=np.zeros(12, int), order=np.arange(12))
    >>> flat, sizes = windows_of(c, np.array([[0, 4, 8], [1, 5, 9]]), np.array([1, 0]))
    >>> flat.tolist(), sizes.tolist()
    ([11, 0, 1, 3, 4, 5, 7, 8, 9, 1, 5, 9], [3, 3, 3, 1, 1, 1])
    """
    c = _require_loops(contacts)
    n = len(c)
    key = np.lexsort((c.order, c.loop))
    lp = c.loop[key]
    first = np.r_[True, lp[1:] != lp[:-1]]
    seg = np.cumsum(first) - 1
    start = np.flatnonzero(first)[seg]  # canonical start of each canonical contact's loop
    size = np.bincount(seg)[seg]
    label = np.empty(n, dtype=np.int64)
    label[key] = np.arange(n)
    f = label[np.asarray(triples, dtype=np.int64).reshape(-1, 3)].ravel()  # (3K,) canonical
    r = np.repeat(np.maximum(np.asarray(radii, dtype=np.int64), 0), 3)
    lo = -r
    hi = np.minimum(r, size[f] - 1 - r)  # a window never holds a contact twice
    sizes = hi - lo + 1
    offs = np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    owner = np.repeat(np.arange(len(f)), sizes)
    pos = f[owner] - start[f[owner]] + lo[owner] + offs
    canon = start[f[owner]] + pos % size[f[owner]]
    return key[canon], sizes


def _erode_rows(x: np.ndarray, axis: int, segments: list[tuple[int, int]]) -> None:
    """In place: x[..., c, ...] &= its two loop neighbours along ``axis`` (0 or 1, unpacked)."""
    v = np.moveaxis(x, axis, 0)
    for s, e in segments:
        seg = v[s:e]
        old = seg.copy()
        seg[1:] &= old[:-1]
        seg[0] &= old[-1]
        seg[:-1] &= old[1:]
        seg[-1] &= old[0]


_ONE = np.uint64(1)


def _bit(x: np.ndarray, k: int) -> np.ndarray:
    return (x[..., k >> 6] >> np.uint64(k & 63)) & _ONE


def _set_bit(x: np.ndarray, k: int, value: np.ndarray) -> None:
    w, b = k >> 6, np.uint64(k & 63)
    x[..., w] = (x[..., w] & ~(_ONE << b)) | (value << b)


def _erode_bits(x: np.ndarray, segments: list[tuple[int, int]]) -> None:
    """In place, along the packed last axis (bit c of word c // 64 is contact c): each bit
    &= its two loop neighbours, cyclic within each segment."""
    nxt = x >> _ONE  # bit c <- bit c + 1
    nxt[..., :-1] |= x[..., 1:] << np.uint64(63)
    prv = x << _ONE  # bit c <- bit c - 1
    prv[..., 1:] |= x[..., :-1] >> np.uint64(63)
    for s, e in segments:  # the loop's ends wrap to each other
        _set_bit(nxt, e - 1, _bit(x, s))
        _set_bit(prv, s, _bit(x, e - 1))
    x &= nxt
    x &= prv


MAX_STEPS = 16  # icr's default cap on r (the icr metric's and the replay's)


def contact_regions(
    contacts: Contacts, closure: np.ndarray, triples: np.ndarray, max_steps: int = MAX_STEPS
) -> np.ndarray:
    """icr (K,) int64 of each of ``triples`` (K, 3), given every force-closure triple of the
    contacts in ``closure`` (M, 3): the largest r <= max_steps whose windows are disjoint
    and all of whose window triples are in ``closure``; -1 where the triple is not.

    Twelve contacts on the edges of a square, one loop, in loop order:

    >>> from fcgrasp import Contacts, build_fans, enumerate_grasps
    >>> from fcgrasp.testing import lattice_square
    >>> import numpy as np
    >>> c = Contacts(*lattice_square(4), loop=np.zeros(12, int), order=np.arange(12))
    >>> closure = enumerate_grasps(build_fans(c, "1/5")).triples
    >>> contact_regions(c, closure, np.array([[0, 4, 8], [0, 1, 2]])).tolist()
    [0, -1]
    """
    c = _require_loops(contacts)
    n = len(c)
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer):
        raise InputError(f"icr: max_steps must be an integer, got {max_steps!r}")
    if max_steps < 0:
        raise InputError(f"icr: max_steps must be >= 0, got {max_steps}")
    if n > MAX_DENSE_CONTACTS:
        raise InputError(
            f"icr: {n} contacts; the dense closure grid (n^3 bytes) is limited to "
            f"n <= {MAX_DENSE_CONTACTS}"
        )
    q = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    g = np.asarray(closure, dtype=np.int64).reshape(-1, 3)
    # canonical labels: loops contiguous, each in order, so neighbours are slices
    key = np.lexsort((c.order, c.loop))
    label = np.empty(n, dtype=np.int64)
    label[key] = np.arange(n)
    lp = c.loop[key]
    cuts = np.r_[0, np.flatnonzero(lp[1:] != lp[:-1]) + 1, n]
    segments = [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    # the indicator, bit-packed along the last axis: 64 contacts per uint64 word
    words = (n + 63) // 64
    x = np.zeros((n, n, words * 64), dtype=bool)
    lg = label[g]
    for p in ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)):
        x[lg[:, p[0]], lg[:, p[1]], lg[:, p[2]]] = True
    x = np.packbits(x, axis=2, bitorder="little").view("<u8")  # (n, n, words)
    lq = label[q]

    def member(t: np.ndarray) -> np.ndarray:
        word = x[t[:, 0], t[:, 1], t[:, 2] >> 6]
        return ((word >> (t[:, 2] & 63).astype(np.uint64)) & _ONE).astype(bool)

    level = np.where(member(lq), 0, -1).astype(np.int64)
    alive = np.flatnonzero(level == 0)
    for r in range(1, int(max_steps) + 1):
        if len(alive) == 0:
            break
        _erode_rows(x, 0, segments)
        _erode_rows(x, 1, segments)
        _erode_bits(x, segments)
        alive = alive[member(lq[alive])]
        level[alive] = r
    return level
