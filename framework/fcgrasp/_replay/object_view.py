"""The object view (2-D, ``/object``): the outline drawn over thin contact marks, and the
selected grasp in strong colours on top: its contact triangle, three contacts, friction
cones and independent contact regions, with labels only where they do not collide.

    /object/outline, /object/contacts                  static
    /object/caps                                       a closed outline's caps, dashed
    /object/all/{normals,cones}                        every contact's (hidden by default)
    /object/grasp/{triangle,contacts,cones,caption}    the selected grasp, on ``rank``
    /object/grasp/regions{,/contacts}                  its independent contact regions
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..regions import windows_of
from ..shape import cap_pieces
from .scene import (
    BLUE,
    GREEN,
    LIGHT,
    ORANGE,
    RED,
    WHITE,
    Scene,
    View,
    cone_strips,
    each,
    rank_label,
    send_ranked,
    unit,
)

__all__ = ["VIEW", "grasp_labels"]

# draw order: higher is drawn on top
_CONTACTS, _ALL, _OUTLINE, _REGIONS, _TRIANGLE, _CONES, _GRASP, _CAPTION = (
    10,
    12,
    20,
    24,
    30,
    32,
    35,
    40,
)
LABEL_GAP = 0.06  # labels closer than this fraction of the object's size are merged


def grasp_labels(points: np.ndarray, idx: np.ndarray, gap: float) -> list[tuple[np.ndarray, str]]:
    """Labels of one grasp's contacts that do not collide: contacts closer than ``gap`` to
    an earlier label share it (``"101, 102"``), placed at the first of them."""
    out: list[tuple[np.ndarray, list[str]]] = []
    for p, i in zip(points, idx.tolist(), strict=True):
        for q, names in out:
            if np.hypot(*(p - q)) < gap:
                names.append(str(i))
                break
        else:
            out.append((p, [str(i)]))
    return [(q, ", ".join(names)) for q, names in out]


def _log(rec: Any, scene: Scene) -> None:
    import rerun as rr

    log, size = scene.log, scene.size
    c, f = log.contacts, log.fans
    arrow, radius = 0.08 * size, 0.004 * size
    caps = log.stages.get("object", {}).get("summary", {}).get("caps")
    if scene.loops:
        closed = [np.vstack([lp, lp[:1]]) for lp in scene.loops]
        dashes: list[np.ndarray] = []
        if caps:  # caps are not material: the material drawn solid, the caps dashed
            closed, dashes = cap_pieces(tuple(scene.loops), np.asarray(caps), size / 100)
        rec.log(
            "/object/outline",
            rr.LineStrips2D(closed, colors=WHITE, radii=radius / 2, draw_order=_OUTLINE),
            static=True,
        )
        scene.counts["outline_loops"] = len(scene.loops)
        if dashes:
            rec.log(
                "/object/caps",
                rr.LineStrips2D(dashes, colors=WHITE, radii=radius / 4, draw_order=_OUTLINE),
                static=True,
            )
            scene.counts["cap_dashes"] = len(dashes)
    if c is not None:
        rec.log(
            "/object/contacts",
            rr.Points2D(
                c.points,
                radii=radius,
                colors=LIGHT,
                labels=[str(i) for i in range(len(c))],
                show_labels=False,  # on hover only: 200 labels are one grey smear
                draw_order=_CONTACTS,
            ),
            static=True,
        )
        rec.log(
            "/object/all/normals",
            rr.Arrows2D(
                origins=c.points,
                vectors=arrow * unit(c.normals),
                colors=BLUE,
                radii=radius / 3,
                draw_order=_ALL,
            ),
            static=True,
        )
        scene.counts["contacts"] = len(c)
        if f is not None:
            rec.log(
                "/object/all/cones",
                rr.LineStrips2D(
                    cone_strips(c.points, unit(f.wrenches[:, :, :2]), arrow),
                    colors=ORANGE,
                    radii=radius / 3,
                    draw_order=_ALL,
                ),
                static=True,
            )
    if c is not None and len(scene.ranked):
        _log_ranked(rec, scene, arrow, radius)


def _log_ranked(rec: Any, scene: Scene, arrow: float, radius: float) -> None:
    import rerun as rr

    c, f = scene.log.contacts, scene.log.fans
    t = scene.triples
    m = len(t)
    p = c.points[t]  # (m, 3, 2)
    send_ranked(
        rec,
        scene,
        "/object/grasp/triangle",
        rr.LineStrips2D.columns(
            strips=np.concatenate([p, p[:, :1]], axis=1),
            colors=[RED] * m,
            radii=np.full(m, 1.2 * radius),
            draw_order=np.full(m, _TRIANGLE, dtype=np.float32),
        ).partition(each(scene, 1)),
    )
    send_ranked(
        rec,
        scene,
        "/object/grasp/contacts",
        rr.Points2D.columns(
            positions=p.reshape(-1, 2),
            colors=[RED] * (3 * m),
            radii=np.full(3 * m, 3 * radius),
            draw_order=np.full(3 * m, _GRASP, dtype=np.float32),
        ).partition(each(scene, 3)),
    )
    labels = [grasp_labels(p[r], t[r], LABEL_GAP * scene.size) for r in range(m)]
    flat = [lab for per in labels for lab in per]
    send_ranked(
        rec,
        scene,
        "/object/grasp/labels",
        rr.Points2D.columns(
            positions=np.array([q for q, _ in flat]).reshape(-1, 2),
            radii=np.zeros(len(flat)),
            labels=[s for _, s in flat],
            show_labels=np.ones(len(flat), dtype=bool),
            colors=[WHITE] * len(flat),
            draw_order=np.full(len(flat), _CAPTION, dtype=np.float32),
        ).partition(np.array([len(per) for per in labels], dtype=np.int64)),
    )
    # the grasp described beyond the object (below it: rerun draws y downward)
    lo = np.min([lp.min(axis=0) for lp in scene.loops], axis=0) if scene.loops else p.min((0, 1))
    hi = np.max([lp.max(axis=0) for lp in scene.loops], axis=0) if scene.loops else p.max((0, 1))
    top = np.array([(lo[0] + hi[0]) / 2, hi[1] + 0.08 * scene.size])
    send_ranked(
        rec,
        scene,
        "/object/grasp/caption",
        rr.Points2D.columns(
            positions=np.tile(top, (m, 1)),
            radii=np.zeros(m),
            labels=[rank_label(scene, r) for r in range(m)],
            show_labels=np.ones(m, dtype=bool),
            colors=[RED] * m,
            draw_order=np.full(m, _CAPTION, dtype=np.float32),
        ).partition(each(scene, 1)),
    )
    icr = scene.robust.get("icr")
    if icr is not None:
        _log_regions(rec, scene, t, icr, radius)
    if f is not None:
        strips = cone_strips(p.reshape(-1, 2), unit(f.wrenches[:, :, :2])[t.ravel()], 1.6 * arrow)
        send_ranked(
            rec,
            scene,
            "/object/grasp/cones",
            rr.LineStrips2D.columns(
                strips=strips,
                colors=[ORANGE] * (3 * m),
                radii=np.full(3 * m, radius),
                draw_order=np.full(3 * m, _CONES, dtype=np.float32),
            ).partition(each(scene, 3)),
        )
    scene.counts["ranked"] = m


def _log_regions(rec: Any, scene: Scene, t: np.ndarray, icr: np.ndarray, radius: float) -> None:
    """Each ranked grasp's three windows of radius icr: thick strips through the window
    contacts along the outline, and the window contacts themselves."""
    import rerun as rr

    c = scene.log.contacts
    idx, sizes = windows_of(c, t, icr)
    m = len(t)
    pts = c.points[idx]
    per_rank = sizes.reshape(m, 3).sum(axis=1)
    send_ranked(
        rec,
        scene,
        "/object/grasp/regions",
        rr.LineStrips2D.columns(
            strips=np.split(pts, np.cumsum(sizes)[:-1]),
            colors=[GREEN] * (3 * m),
            radii=np.full(3 * m, 2.5 * radius),
            labels=[f"icr {r}" for r in icr.tolist() for _ in range(3)],
            show_labels=np.zeros(3 * m, dtype=bool),
            draw_order=np.full(3 * m, _REGIONS, dtype=np.float32),
        ).partition(np.full(m, 3, dtype=np.int64)),
    )
    send_ranked(
        rec,
        scene,
        "/object/grasp/regions/contacts",
        rr.Points2D.columns(
            positions=pts,
            colors=[GREEN] * len(pts),
            radii=np.full(len(pts), 1.8 * radius),
            draw_order=np.full(len(pts), _REGIONS, dtype=np.float32),
        ).partition(per_rank),
    )


def _blueprint(scene: Scene) -> Any:
    import rerun.blueprint as rrb

    return rrb.Spatial2DView(
        name="Object, contacts, selected grasp",
        origin="/object",
        # every contact's cone drowns the selected grasp's at n = 200: hidden, one click in
        # the blueprint panel shows them
        overrides={"/object/all": rrb.EntityBehavior(visible=False)},
    )


VIEW = View("object", _log, _blueprint, column=0, share=3)
