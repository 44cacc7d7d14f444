"""FINDFG (NSC-AF): every force-closure triple, exact and output-sensitive.

Enumerators registered here:

- ``findfg``: anchor passes (docs/algorithm.md section 3, Lemma 5.5 as 2-D dominance) plus the
  complete Case (b) of section 4. Returns exactly the set of the ``exact`` tester.
- ``findfg-no-case-b``: the anchor passes only: exactly the triples holding a positively
  spanning four-wrench subset (the chapter's "modified version").
- ``dense-float``: a benchmark baseline, NOT exact (:mod:`.dense`).

The passes (:mod:`.anchors`, :mod:`.dominance`) mark every triple they find in one bit
per triple (:mod:`.rankset`); Case (b) (:mod:`.case_b`) adds its grasps to the same set,
which is then read out in lexicographic order. See docs/findfg.md.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from fcgrasp import Fans, Grasps, hookimpl
from fcgrasp.api import TripleIndex, index_dtype, normalised, progress
from fcgrasp.options import PositiveInt

from .anchors import BATCH_POINTS as _BATCH_POINTS
from .anchors import PassResult, anchor_batches, exact_anchor_pass
from .case_b import PAIR_CHUNK, case_b_grasps
from .dense import dense_float
from .rankset import RankSet, concat, mark_pairs, unique_pairs

__all__ = [
    "RankSet",
    "dense_float",
    "enumerate_findfg",
    "findfg",
    "findfg_no_case_b",
    "iter_findfg",
]


@dataclass
class Enumerated:
    """What :func:`enumerate_findfg` found: the triple ranks (a RankSet), pairs and stats."""

    index: TripleIndex
    found: RankSet
    pairs: np.ndarray
    stats: dict


def enumerate_findfg(
    fans: Fans, case_b: bool = True, batch_points: int = _BATCH_POINTS
) -> Enumerated:
    """The anchor passes, two-finger pairs and Case (b): every force-closure triple's rank.

    The ranks stay in their deduplicating RankSet (one bit per triple), so callers can
    turn them into triples all at once (:func:`findfg`) or chunk by chunk (:func:`iter_findfg`).
    The wrenches are first scaled by one power of two to a largest component in [1/2, 1)
    (exact, no sign changes; :mod:`fcgrasp.scaling`), which keeps the float filters'
    error bounds valid at every magnitude; a set whose range forbids it is refused.
    """
    w = normalised(np.asarray(fans.wrenches, dtype=np.float64), "fans.wrenches")
    n = len(w)
    t0 = time.perf_counter()
    index = TripleIndex(max(n, 0))
    res = PassResult(RankSet(index.total))
    if case_b:
        res.signs = np.zeros((n, 2 * n), dtype=np.int8)
        forces = w[:, :, :2].reshape(n, 4) + 0.0  # + 0.0: -0.0 and 0.0 are one force
        res.cone = np.unique(forces, axis=0, return_inverse=True)[1].reshape(-1)
        res.sidebits = np.full((n, n), 3, dtype=np.uint8)
    if n >= 3:
        with progress(n, "findfg" if case_b else "findfg-no-case-b", unit="anchor") as bar:
            for batch in anchor_batches(w, batch_points):
                exact_anchor_pass(w, batch, res, index, case_b)
                bar.update(len(batch.anchors) + len(batch.degenerate))
    t1 = time.perf_counter()
    pairs = concat(res.pairs, 2)
    pairs = unique_pairs(pairs[:, 0], pairs[:, 1], n) if len(pairs) else pairs
    found = res.found
    for s in range(0, len(pairs), PAIR_CHUNK):
        found.added += mark_pairs(
            found.seen, pairs[s : s + PAIR_CHUNK], n, index.first, index.second
        )
    reported = found.added
    t2 = time.perf_counter()
    touched = tested = exclusive = 0
    if case_b and n >= 3:
        touched, tested, exclusive = case_b_grasps(w, index, res, found)
    t3 = time.perf_counter()
    stats = {
        "method": "findfg" if case_b else "findfg-no-case-b",
        "found": int(reported),
        "unique": len(found),
        "two_finger_pairs": int(len(pairs)),
        "exact_checks": int(res.exact_checks),
        "seconds_exact": float(res.exact_seconds),
        "case_b_candidates": int(touched),
        "case_b_tested": int(tested),
        "case_b_exclusive": int(exclusive),
        "dedup_bytes": found.nbytes,
        "seconds_anchor_passes": t1 - t0,
        "seconds_dedup": t2 - t1,
        "seconds_case_b": t3 - t2,
    }
    stats["seconds"] = time.perf_counter() - t0
    return Enumerated(index, found, pairs, stats)


def findfg(fans: Fans, case_b: bool = True, batch_points: PositiveInt = _BATCH_POINTS) -> Grasps:
    """Every force-closure triple of ``fans`` (exact); ``case_b=False`` gives Lemma 5.5 only.

    batch_points: (anchor, wrench) points processed together; bounds the working memory.
    The triples are read out of the found bitmap straight into one array of the compact
    index dtype.
    """
    t0 = time.perf_counter()
    e = enumerate_findfg(fans, case_b, batch_points)
    n = len(fans)
    triples = e.found.triples(e.index, index_dtype(max(n, 1)))
    e.found = None  # free the bitmap before the result is built
    stats = {**e.stats, "seconds": time.perf_counter() - t0}
    return Grasps(triples, n=n, pairs=e.pairs, stats=stats, proven=True)


def iter_findfg(
    fans: Fans, chunk: int = 1 << 20, case_b: bool = True, batch_points: int = _BATCH_POINTS
) -> Iterator[Grasps]:
    """:func:`findfg`'s triples as lexicographic chunks of at most about ``chunk`` rows.

    The enumeration runs to its end before the first chunk (every chunk carries the same
    stats, whose "unique" is the whole count K); then only the deduplication bitmap and one
    chunk are held, never all K triples.
    """
    e = enumerate_findfg(fans, case_b, batch_points)
    dtype = index_dtype(max(len(fans), 1))
    for tri in e.found.triple_chunks(e.index, dtype, max(1, int(chunk))):
        yield Grasps(tri, n=len(fans), pairs=e.pairs, stats=e.stats, proven=True)


def _findfg_memory(n: int, case_b: bool = True, batch_points: int = _BATCH_POINTS) -> int:
    """Bytes findfg needs whatever it finds: the triple bitmap (one bit per triple), each
    batch's contact-pair matrix (one bit per pair of contacts), Case (b)'s (n, 2n) int8
    sign and (n, n) side tables; the other batch arrays are bounded by ``batch_points``."""
    bitmap = (n * (n - 1) * (n - 2) // 6 + 63) // 64 * 8
    return bitmap + n * n // 8 + (3 * n * n if case_b else 0) + 1000 * batch_points


findfg.memory_estimate = _findfg_memory  # read by fcgrasp._budget


def findfg_no_case_b(fans: Fans) -> Grasps:
    """Lemma 5.5 only: exactly the triples holding a positively spanning four-wrench subset."""
    return findfg(fans, case_b=False)


findfg_no_case_b.memory_estimate = lambda n: _findfg_memory(n, case_b=False)


def iter_findfg_no_case_b(fans: Fans, chunk: int = 1 << 20) -> Iterator[Grasps]:
    """:func:`findfg_no_case_b` in chunks (see :func:`iter_findfg`)."""
    return iter_findfg(fans, chunk, case_b=False)


findfg.chunks = iter_findfg  # type: ignore[attr-defined]
findfg_no_case_b.chunks = iter_findfg_no_case_b  # type: ignore[attr-defined]


@hookimpl
def register_enumerators(register):
    register("findfg", findfg, "FINDFG with Case (b): exact, output-sensitive (default)")
    register(
        "findfg-no-case-b",
        findfg_no_case_b,
        "FINDFG anchor passes only (Lemma 5.5): may miss degenerate grasps",
    )
    register(
        "dense-float",
        dense_float,
        "benchmark baseline, NOT exact: dense float anchor passes, bitmap dedup",
    )
