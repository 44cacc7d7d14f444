"""Runs of an object cut at several heights (``Shape.cuts``: a mesh section's ``levels``).

A grasp across two cutting planes is not planar, so the cuts never mix: each cut gets its
own contacts (``contacts.count`` split evenly between the cuts, the first ones taking the
remainder), its own fans (the slice of the fans built on all contacts: a fan depends on
its contact alone) and its own enumeration; each cut's grasps are scored against that
cut's fans and outline (a metric's centroid and length are the cut's own), so a grasp
scores what it would in a run of its cut alone. The grasps of all cuts are then ranked
together: one :class:`~fcgrasp.types.Grasps` whose contact indices run over the cuts'
contacts in cut order (``contacts.meta["cut_counts"]``), every triple within one cut.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .api import enumerate_with, score_grasps, top_k
from .errors import InputError
from .plan import Metric, Stage
from .shape import Shape
from .streaming import TopResult, _stage_chunks, _top_of
from .types import Contacts, Fans, Grasps

__all__ = [
    "check_count",
    "split_count",
    "sample_cuts",
    "cut_fans",
    "enumerate_cuts",
    "score_cuts",
    "top_of_cuts",
]


def split_count(count: int, cuts: int) -> list[int]:
    """``count`` contacts split evenly between ``cuts`` cuts (the first take the remainder)."""
    q, r = divmod(int(count), int(cuts))
    return [q + (k < r) for k in range(cuts)]


def check_count(shape: Shape, count: int) -> None:
    """InputError unless ``count`` gives every cut of ``shape`` at least 3 contacts (a cut
    with fewer has no grasp; ``fcgrasp validate`` and the run check it)."""
    if shape.cuts and count < 3 * len(shape.cuts):
        raise InputError(
            f"contacts.count: {count} contacts for {len(shape.cuts)} cuts: each cut needs at "
            f"least 3 (give contacts.count >= {3 * len(shape.cuts)}, or fewer cuts)"
        )


def sample_cuts(
    sample: Callable[[Shape, int], Contacts], shape: Shape, count: int
) -> tuple[Contacts, list[Contacts]]:
    """Each cut of ``shape`` sampled by ``sample(cut, n)`` with its share of ``count``; the
    contacts of all cuts as one :class:`Contacts` (cut order; loops numbered over all the
    cuts' loops, as ``shape.loops()``) and each cut's own."""
    check_count(shape, count)
    parts = [
        sample(cut, n)
        for cut, n in zip(shape.cuts, split_count(count, len(shape.cuts)), strict=True)
    ]
    counts = [len(c) for c in parts]
    loops_before = np.r_[0, np.cumsum([len(cut.loop_lengths()) for cut in shape.cuts])]
    has_loops = all(c.loop is not None for c in parts)
    meta = dict(parts[0].meta)
    meta.update(
        count=int(count),
        cut_counts=counts,
        cut_heights=[float(h) for h in shape.heights],
    )
    merged = Contacts(
        np.concatenate([c.points for c in parts]).reshape(-1, 2),
        np.concatenate([c.normals for c in parts]).reshape(-1, 2),
        outline=shape.loops(),
        meta=meta,
        loop=np.concatenate([c.loop + b for c, b in zip(parts, loops_before, strict=False)])
        if has_loops
        else None,
        order=np.concatenate([c.order for c in parts]) if has_loops else None,
    )
    return merged, parts


def cut_fans(fans: Fans, parts: Sequence[Contacts]) -> list[Fans]:
    """The fans of each cut: the slice of ``fans`` (built on all cuts' contacts) that
    belongs to it, with the cut's own contacts (its outline for the metrics)."""
    starts = np.r_[0, np.cumsum([len(c) for c in parts])]
    return [
        Fans(fans.wrenches[a:b], fans.friction, c)
        for c, a, b in zip(parts, starts[:-1], starts[1:], strict=True)
    ]


def _offsets(per_cut: Sequence[Fans]) -> np.ndarray:
    return np.r_[0, np.cumsum([len(f) for f in per_cut])].astype(np.int64)


def _merged_stats(stats: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Counts (integers) and times (``*seconds``) summed over the cuts; each cut's own
    statistics under ``cuts``."""
    out: dict[str, Any] = {}
    common = set(stats[0]).intersection(*stats[1:]) if stats else set()
    for key in sorted(common):
        vals = [s[key] for s in stats]
        if all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
            out[key] = sum(vals)
        elif key.endswith("seconds") and all(isinstance(v, int | float) for v in vals):
            out[key] = float(sum(vals))
        elif all(v == vals[0] for v in vals) and isinstance(vals[0], str | bool):
            out[key] = vals[0]
    out["cuts"] = [dict(s) for s in stats]
    return out


def merge_grasps(parts: Sequence[Grasps], per_cut: Sequence[Fans]) -> Grasps:
    """The grasps of every cut as one set over all contacts (each cut's indices shifted by
    the contacts before it; the rows stay lexicographic), scores and pairs kept."""
    off = _offsets(per_cut)
    tri = np.concatenate(
        [g.triples.astype(np.int64) + o for g, o in zip(parts, off, strict=False)]
    ).reshape(-1, 3)
    scores = None
    if all(g.scores is not None for g in parts):
        scores = np.concatenate([g.scores for g in parts])
    pairs = None
    if all(g.pairs is not None for g in parts):
        pairs = np.concatenate([g.pairs + o for g, o in zip(parts, off, strict=False)]).reshape(
            -1, 2
        )
    return Grasps(
        tri,
        n=int(off[-1]),
        scores=scores,
        pairs=pairs,
        stats=_merged_stats([g.stats for g in parts]),
        proven=all(g.proven for g in parts),
    )


def enumerate_cuts(closure: Stage, per_cut: Sequence[Fans]) -> Grasps:
    """The closure stage on each cut apart, merged (:func:`merge_grasps`)."""
    return merge_grasps(
        [enumerate_with(closure.impl, f, closure.options) for f in per_cut], per_cut
    )


def score_cuts(per_cut: Sequence[Fans], grasps: Grasps, metrics: Sequence[Metric]) -> np.ndarray:
    """The scores (K,) of merged grasps, each cut's rows scored against its own fans."""
    off = _offsets(per_cut)
    bounds = np.searchsorted(grasps.triples[:, 0].astype(np.int64), off)
    out = np.zeros(len(grasps))
    for k, f in enumerate(per_cut):
        a, b = int(bounds[k]), int(bounds[k + 1])
        if b > a:
            part = Grasps(
                grasps.triples[a:b].astype(np.int64) - off[k],
                n=len(f),
                stats=grasps.stats,
                proven=grasps.proven,
            )
            out[a:b] = score_grasps(f, part, metrics)
    return out


def top_of_cuts(
    closure: Stage, per_cut: Sequence[Fans], metrics: Sequence[Metric], top: int, chunk: int
) -> TopResult:
    """``keep: top`` over the cuts: each cut's best ``top`` kept chunk by chunk, then the
    best ``top`` of them all (ties: the lower row, as in one run)."""
    kept = [_top_of(f, _stage_chunks(closure, f, chunk), metrics, top) for f in per_cut]
    grasps = merge_grasps([t.grasps for t in kept], per_cut)
    assert grasps.scores is not None
    return TopResult(
        grasps,
        top_k(grasps.scores, top),
        sum(t.closure_seconds for t in kept),
        sum(t.rank_seconds for t in kept),
    )
