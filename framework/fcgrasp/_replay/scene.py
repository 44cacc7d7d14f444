"""What every replay view reads: the run log, the ranked grasps and their robustness, the
scene's scale, and the ``rank`` timeline that all per-grasp entities share.

A view (:class:`View`) is one module: its entities (``log``) and its place in the layout
(``blueprint``). ``session.VIEWS`` lists them; a new view is a new module and one name there.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..api import top_k
from ..friction import critical_friction, friction_angle
from ..regions import MAX_DENSE_CONTACTS, MAX_STEPS, contact_regions
from ..runlog import RunLog

__all__ = [
    "DEFAULT_RANKED",
    "Scene",
    "View",
    "ranked_rows",
    "robust_of_ranked",
    "unit",
    "cone_strips",
    "send_ranked",
]

DEFAULT_RANKED = 100  # grasps put on the rank timeline unless told otherwise
FIRST_RANK = 1  # the best grasp is rank 1, as `fcgrasp run` prints it
GREY, LIGHT, BLUE = (150, 150, 150), (110, 110, 110), (70, 130, 230)
ORANGE, RED, GREEN, WHITE = (255, 150, 40), (235, 45, 45), (40, 190, 90), (235, 235, 235)


def ranked_rows(log: RunLog, count: int | None = DEFAULT_RANKED) -> np.ndarray:
    """Row indices into ``log.grasps.triples`` best first: the logged top-k, continued by score
    with the same tie rule (:func:`fcgrasp.top_k`); by row order when there are no scores.
    ``count`` None: every grasp."""
    g = log.grasps
    if g is None or len(g) == 0:
        return np.zeros(0, dtype=np.int64)
    k = len(g) if count is None else min(int(count), len(g))
    if g.scores is None:
        return np.arange(k, dtype=np.int64)
    return top_k(g.scores, max(k, 0 if log.top is None else len(log.top)))[: max(k, 0)]


def robust_of_ranked(log: RunLog, ranked: np.ndarray) -> dict[str, Any]:
    """Critical friction, friction margin and icr of the ranked grasps, from the log.

    Returns ``alpha`` (the fans' friction angle or None), ``alpha_star``, ``margin`` (m,)
    radians (None without contacts), ``icr`` (m,) int64 or None, ``max_steps`` and
    ``notes``: why a value is missing (no loops in an older log, a partial grasp set, ...).
    """
    c, f, g = log.contacts, log.fans, log.grasps
    out: dict[str, Any] = {"alpha": None, "alpha_star": None, "margin": None, "icr": None}
    opts = ((log.config.get("rank") or {}).get("options") or {}).get("icr") or {}
    steps = opts.get("max_steps", MAX_STEPS)  # the run's icr option, else icr's default
    out["max_steps"] = (
        steps if isinstance(steps, int) and not isinstance(steps, bool) else MAX_STEPS
    )
    out["notes"] = []
    if c is None or g is None or len(ranked) == 0:
        return out
    t = g.triples[ranked]
    out["alpha_star"] = critical_friction(c, t)
    if f is not None and f.friction is not None:
        out["alpha"] = friction_angle(f.friction)
        out["margin"] = out["alpha"] - out["alpha_star"]
    unique = g.stats.get("unique") if g.stats else None
    if c.loop is None:
        out["notes"].append("icr: the log's contacts carry no loops (an older log)")
    elif len(c) > MAX_DENSE_CONTACTS:
        out["notes"].append(f"icr: n > {MAX_DENSE_CONTACTS} contacts, not computed")
    elif isinstance(unique, int) and unique > len(g):
        out["notes"].append("icr: the log holds only the top grasps, not the whole set")
    else:
        out["icr"] = contact_regions(c, g.triples, t, out["max_steps"])
    return out


def unit(v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to length 1 (zero rows stay zero)."""
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(norm > 0, norm, 1.0)


def cone_strips(points: np.ndarray, dirs: np.ndarray, length: float) -> np.ndarray:
    """(m, 3, 2) V-shaped strips: left edge tip, contact, right edge tip."""
    return np.stack([points + length * dirs[:, 0], points, points + length * dirs[:, 1]], axis=1)


@dataclass
class Scene:
    """The run being replayed. ``ranked``: grasp rows on the ``rank`` timeline, best first
    (rank ``FIRST_RANK + r`` is row ``ranked[r]``); ``size``: the diagonal of the object's
    bounding box (arrows, radii and label spacing scale with it); ``all_fans``: draw every
    contact's fan in the wrench space too (off unless asked for)."""

    log: RunLog
    ranked: np.ndarray
    robust: dict[str, Any]
    all_fans: bool = False
    size: float = 1.0
    counts: dict[str, int] = field(default_factory=dict)

    @classmethod
    def of(cls, log: RunLog, ranked: np.ndarray, all_fans: bool = False) -> Scene:
        c = log.contacts
        loops = log.outline or (c.outline if c is not None else None) or ()
        if c is not None:
            lo, hi = c.points.min(axis=0), c.points.max(axis=0)
        elif loops:
            lo = np.min([lp.min(axis=0) for lp in loops], axis=0)
            hi = np.max([lp.max(axis=0) for lp in loops], axis=0)
        else:
            lo, hi = np.zeros(2), np.ones(2)
        size = float(np.linalg.norm(hi - lo)) or 1.0
        return cls(log, ranked, robust_of_ranked(log, ranked), all_fans, size)

    @property
    def loops(self) -> tuple[np.ndarray, ...]:
        c = self.log.contacts
        return tuple(self.log.outline or (c.outline if c is not None else None) or ())

    @property
    def triples(self) -> np.ndarray:
        """(m, 3) the ranked grasps' contacts."""
        g = self.log.grasps
        return np.zeros((0, 3), np.int64) if g is None else g.triples[self.ranked]

    @property
    def scores(self) -> np.ndarray | None:
        g = self.log.grasps
        return None if g is None or g.scores is None else g.scores[self.ranked]

    @property
    def metric(self) -> str | None:
        """The run's single ranking metric (None when it ranked by a weighted sum)."""
        rank = self.log.config.get("rank") or {}
        return None if rank.get("metrics") else rank.get("metric")


@dataclass(frozen=True)
class View:
    """One view of the replay: ``log(rec, scene)`` logs its entities; ``blueprint(scene)``
    returns its rerun blueprint view (or None to leave it out); ``column`` (0 left, 1 middle,
    2 right) and ``share`` place it in the layout."""

    name: str
    log: Callable[[Any, Scene], None]
    blueprint: Callable[[Scene], Any]
    column: int
    share: float = 1.0


def send_ranked(rec: Any, scene: Scene, entity: str, *columns: Any) -> None:
    """Columns of one entity on the ``rank`` timeline, one row per ranked grasp (one
    ``send_columns`` per entity, so even every grasp of a big run replays quickly)."""
    import rerun as rr

    m = len(scene.ranked)
    rank = [rr.TimeColumn("rank", sequence=np.arange(FIRST_RANK, FIRST_RANK + m))]
    rec.send_columns(entity, indexes=rank, columns=[col for cols in columns for col in cols])


def each(scene: Scene, k: int) -> np.ndarray:
    """Partition lengths: ``k`` instances per ranked grasp."""
    return np.full(len(scene.ranked), k, dtype=np.int64)


def rank_label(scene: Scene, r: int) -> str:
    """``rank R: (i, j, k) score s, margin m deg, icr r`` of the grasp at position r."""
    i, j, k = scene.triples[r].tolist()
    scores, rb = scene.scores, scene.robust
    margin, icr = rb.get("margin"), rb.get("icr")
    return (
        f"rank {FIRST_RANK + r}: ({i}, {j}, {k})"
        + ("" if scores is None else f" score {scores[r]:.6g}")
        + ("" if margin is None else f", margin {np.degrees(margin[r]):.3f} deg")
        + ("" if icr is None else f", icr {icr[r]}")
    )
