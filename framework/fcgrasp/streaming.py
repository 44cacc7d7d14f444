"""Grasps in chunks: ``iter_grasps`` and the ``keep: top`` ranking that holds only the best.

A dense contact sampling has far more force-closure grasps than anyone looks at; most
users want the count K, the best grasps and the statistics. ``iter_grasps`` yields the
grasp set as lexicographic chunks, and :func:`rank_top` scores chunk by chunk and keeps
only the ``top`` best, so memory is one chunk plus what the enumerator needs for itself
(for ``findfg`` its deduplication bitmap), never all K triples and scores.

An enumerator streams when its registered function has a ``chunks`` attribute
(:class:`fcgrasp.hookspecs.ChunkedEnumerator`; the built-in ``findfg`` and
``findfg-no-case-b`` do); any other is enumerated whole, then sliced. A single metric with
an ``upper_bound`` (:class:`fcgrasp.hookspecs.BoundedMetric`; ``epsilon``) lets ``keep:
top`` score only the triples that can still enter.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .api import (
    call_with_options,
    checked_grasps,
    enumerate_with,
    need,
    resolve_metrics,
    score_grasps,
    top_k,
)
from .config import default_config
from .hookspecs import BoundedMetric, ChunkedEnumerator
from .plan import Metric, Registered, Stage
from .plugins import lookup
from .types import Fans, Grasps

__all__ = ["iter_grasps", "rank_top", "TopResult"]


def iter_grasps(
    fans: Fans, method: str | None = None, chunk: int | None = None, **options: Any
) -> Iterator[Grasps]:
    """The force-closure grasps of ``fans`` as lexicographic chunks of at most ``chunk`` rows.

    Each chunk is a :class:`Grasps` whose ``stats`` are the whole run's (``stats["unique"]``
    is the total count K). Chained, the chunks are exactly ``enumerate_grasps(fans, method)``.

    >>> from fcgrasp import build_fans, enumerate_grasps
    >>> from fcgrasp.testing import lattice_square
    >>> fans = build_fans(*lattice_square(4), "1/5")
    >>> chunks = list(iter_grasps(fans, chunk=50))
    >>> [len(c) for c in chunks], chunks[0].stats["unique"]
    ([50, 14], 64)
    >>> whole = enumerate_grasps(fans).triples.tolist()
    >>> [t for c in chunks for t in c.triples.tolist()] == whole
    True
    """
    need(fans, Fans, "fans", "iter_grasps")
    method = method or default_config()["closure"]["enumerator"]
    chunk = chunk or default_config()["rank"]["chunk"]
    chunk = int(chunk)
    if chunk < 1:
        raise ValueError(f"chunk must be >= 1, got {chunk}")
    reg = lookup("enumerators", method, "closure.enumerator")
    if not isinstance(reg.impl, ChunkedEnumerator):
        whole = checked_grasps(
            reg, fans, call_with_options(reg.impl, "closure", method, fans, **options)
        )
        yield from _slices(whole, chunk)
        return
    yield from _stream(reg, fans, chunk, options)


def _stage_chunks(stage: Stage, fans: Fans, chunk: int) -> Iterator[Grasps]:
    """:func:`iter_grasps` of a run plan's closure stage: its options were checked when the
    plan was built (:attr:`fcgrasp.plan.Stage.chunk_options` for a streaming enumerator)."""
    if stage.chunk_options is None or not isinstance(stage.impl.impl, ChunkedEnumerator):
        yield from _slices(enumerate_with(stage.impl, fans, stage.options), chunk)
        return
    for part in stage.impl.impl.chunks(fans, chunk=int(chunk), **stage.chunk_options):
        yield checked_grasps(stage.impl, fans, part)


def _slices(whole: Grasps, chunk: int) -> Iterator[Grasps]:
    """A whole grasp set as chunks of ``chunk`` rows."""
    for s in range(0, len(whole), chunk):
        yield whole.replace(triples=whole.triples[s : s + chunk], scores=None)


def _stream(
    reg: Registered, fans: Fans, chunk: int, options: Mapping[str, Any]
) -> Iterator[Grasps]:
    """The chunks of an enumerator's ``chunks`` function (its options checked against its
    own signature), each checked against ``fans``."""
    assert isinstance(reg.impl, ChunkedEnumerator)
    stream = reg.impl.chunks
    for part in call_with_options(stream, "closure", reg.name, fans, chunk=chunk, **options):
        yield checked_grasps(reg, fans, part)


@dataclass(frozen=True)
class TopResult:
    """What :func:`rank_top` kept.

    grasps: the kept grasps (at most ``top``), lexicographic, scored; ``stats["unique"]``
            is the count K of all grasps, ``stats["kept"]`` how many are held.
    top:    (k,) row indices into ``grasps`` best first (ties: the lexicographically lower).
    closure_seconds, rank_seconds: time spent enumerating and scoring, summed over chunks.
    """

    grasps: Grasps
    top: np.ndarray
    closure_seconds: float
    rank_seconds: float


def _bound(metrics: Sequence[Metric]) -> tuple[Any, float, dict[str, Any]] | None:
    """The single metric's ``upper_bound`` (an attribute of its registered function, a
    proven bound of its score per triple), its weight and options; None if there is none."""
    if len(metrics) != 1:
        return None
    (m,) = metrics
    if not isinstance(m.impl.impl, BoundedMetric) or not m.weight > 0:
        return None
    return m.impl.impl.upper_bound, m.weight, dict(m.options)


def rank_top(
    fans: Fans,
    chunks: Iterator[Grasps],
    metric: str | Mapping[str, float] = "epsilon",
    options: Mapping[str, Mapping[str, Any]] | None = None,
    top: int = 10,
) -> TopResult:
    """Score every chunk and keep the ``top`` best grasps: the same K, grasps and scores as
    ranking the whole set and taking :func:`~fcgrasp.top_k` (ties keep the lower row).

    The kept rows are held in lexicographic (= global row) order, so the concatenation of
    the kept rows and a new chunk is in global order and ``top_k``'s lower-index tie rule
    is the whole set's. When the (single) metric's function has an ``upper_bound``
    attribute (``epsilon`` has), a full set of kept rows prunes each later chunk: only rows
    whose proven bound exceeds the lowest kept score are scored (``stats["scored"]``).

    >>> from fcgrasp import build_fans
    >>> from fcgrasp.testing import lattice_square
    >>> fans = build_fans(*lattice_square(4), "1/5")
    >>> kept = rank_top(fans, iter_grasps(fans, chunk=50), "triangle-area", top=2)
    >>> kept.grasps.triples[kept.top].tolist(), kept.grasps.stats["unique"]
    ([[0, 3, 8], [0, 4, 8]], 64)
    """
    need(fans, Fans, "fans", "rank_top")
    return _top_of(fans, chunks, resolve_metrics(metric, options), top)


def _top_of(
    fans: Fans, chunks: Iterator[Grasps], metrics: Sequence[Metric], top: int = 10
) -> TopResult:
    """:func:`rank_top` with the ranking's metrics resolved (a run plan's)."""
    top = max(0, int(top))
    bound = _bound(metrics)
    kept_t = np.zeros((0, 3), dtype=np.int64)
    kept_s = np.zeros(0)
    last: Grasps | None = None
    t_closure = t_rank = 0.0
    total = scored = 0
    first_pairs = None
    it = iter(chunks)
    while True:
        t0 = time.perf_counter()
        part = next(it, None)
        t1 = time.perf_counter()
        t_closure += t1 - t0
        if part is None:
            break
        last = part
        if first_pairs is None:
            first_pairs = part.pairs
        total += len(part)
        if bound is not None and top and len(kept_s) == top:
            # Rows scoring <= the k-th kept score cannot enter (kept rows come first in
            # row order, so they win ties): exact scores only where the bound is above it.
            fn, weight, opts = bound
            ub = weight * fn(fans, part.triples, hint=kept_t, proven=part.proven, **opts)
            part = part.replace(triples=part.triples[ub > kept_s.min()], pairs=None)
        scored += len(part)
        scores = score_grasps(fans, part, metrics)
        t_all = np.concatenate([kept_t, part.triples.astype(kept_t.dtype)])
        s_all = np.concatenate([kept_s, scores])
        pick = np.sort(top_k(s_all, top))
        kept_t, kept_s = t_all[pick], s_all[pick]
        t_rank += time.perf_counter() - t1
    stats = dict(last.stats) if last is not None else {}
    if "unique" in stats and int(stats["unique"]) != total:
        raise RuntimeError(f"chunks held {total} grasps, their stats say {stats['unique']}")
    stats.update(unique=total, kept=len(kept_t), keep="top", scored=scored)
    grasps = Grasps(
        kept_t,
        n=len(fans),
        scores=kept_s,
        pairs=first_pairs,
        stats=stats,
        proven=bool(last is not None and last.proven),
    )
    return TopResult(grasps, top_k(kept_s, top), t_closure, t_rank)
