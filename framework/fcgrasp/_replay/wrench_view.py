"""The wrench-space view (3-D, ``/wrench_space``): the selected grasp only. Its six
primitive wrenches, their convex hull (a translucent solid and its edges), the origin
marked, and, when the run ranked by ``epsilon``, the largest ball around the origin inside
the hull: the epsilon score. Every contact's fan only on request (``--all-fans``).

    /wrench_space/{axes,origin}                              static
    /wrench_space/all/{fans,fan_edges}                       with --all-fans
    /wrench_space/grasp/{wrenches,hull,hull_edges,epsilon}   the selected grasp, on ``rank``

The wrenches are drawn as the ranking metrics see them (docs/ranking.md, "The wrench
space"): unit force, torque about the object's centroid c divided by the length L (the
run's ``rank.options.epsilon`` centroid and length when it set them), so the ball's radius
is the logged epsilon score. Display only: the force-closure decisions were made exactly by
the run and are what the log holds; the hull here is floating point.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from ..shape import loops_centroid
from .scene import GREY, ORANGE, RED, WHITE, Scene, View, each, send_ranked

__all__ = ["VIEW", "hull_triangles", "metric_frame", "display_wrenches", "inner_radius"]

_TRIANGLES = np.array(list(itertools.combinations(range(6), 3)), dtype=np.int64)  # (20, 3)
_BALL = (90, 200, 255)


def hull_triangles(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex hulls of m sets of 6 points (m, 6, 3), for display: of the 20 candidate
    triangles, those with every other point on one side, oriented outward.

    Returns faces (F, 3) (indices 0..5 into each set, the sets' faces one after another)
    and counts (m,) faces per set.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 6, 3)
    a, b, c = (pts[:, _TRIANGLES[:, i]] for i in range(3))  # (m, 20, 3)
    normal = np.cross(b - a, c - a)
    side = np.einsum("mtk,mpk->mtp", normal, pts) - np.einsum("mtk,mtk->mt", normal, a)[..., None]
    tol = 1e-9 * np.maximum(1.0, np.abs(pts).max(axis=(1, 2)))[:, None, None]
    behind = (side <= tol).all(axis=2)  # (m, 20): every point behind: outward as is
    front = (side >= -tol).all(axis=2)
    flat = np.linalg.norm(normal, axis=2) <= tol[..., 0]
    keep = (behind | front) & ~flat
    faces = np.broadcast_to(_TRIANGLES, keep.shape + (3,))[keep]
    flip = ~behind[keep]
    faces = np.where(flip[:, None], faces[:, ::-1], faces)
    return faces, keep.sum(axis=1)


def inner_radius(points: np.ndarray, faces: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Per set, the distance from the origin to the nearest plane of its hull's faces
    (outward faces, origin inside: the largest origin ball in the hull)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 6, 3)
    owner = np.repeat(np.arange(len(pts)), counts)
    a, b, c = (pts[owner, faces[:, i]] for i in range(3))
    normal = np.cross(b - a, c - a)
    dist = np.einsum("ij,ij->i", normal, a) / np.linalg.norm(normal, axis=1)
    out = np.full(len(pts), np.inf)
    np.minimum.at(out, owner, dist)
    return out


def metric_frame(scene: Scene) -> tuple[np.ndarray, float]:
    """The torque frame (centroid c, length L) the metrics use for this run's object
    (docs/ranking.md: the run's epsilon options, else the outline's area centroid and the
    largest distance from it to an outline vertex; the contact points without an outline)."""
    c = scene.log.contacts
    opts = ((scene.log.config.get("rank") or {}).get("options") or {}).get("epsilon") or {}
    loops = tuple(lp for lp in (c.outline or ()) if len(lp))
    if opts.get("centroid") is not None:
        centre = np.asarray(opts["centroid"], dtype=np.float64)
    else:
        centre = loops_centroid(loops) if loops else np.full(2, np.nan)
        if not np.isfinite(centre).all():
            centre = c.points.mean(axis=0)
    if opts.get("length") is not None:
        return centre, float(opts["length"])
    far = np.concatenate(loops) if loops else c.points
    return centre, float(np.max(np.hypot(far[:, 0] - centre[0], far[:, 1] - centre[1])))


def display_wrenches(scene: Scene) -> np.ndarray:
    """(n, 2, 3) every fan edge as the metrics see it: unit force, torque about c over L."""
    w = scene.log.fans.wrenches
    if scene.log.contacts is None:  # no frame to move to: unit edges
        return w / np.linalg.norm(w, axis=2, keepdims=True)
    (cx, cy), length = metric_frame(scene)
    f = w[:, :, :2]
    fnorm = np.hypot(f[:, :, 0], f[:, :, 1])
    tau = (w[:, :, 2] - (cx * f[:, :, 1] - cy * f[:, :, 0])) / length
    return np.concatenate([f, tau[:, :, None]], axis=2) / fnorm[:, :, None]


def _log(rec: Any, scene: Scene) -> None:
    import rerun as rr

    f = scene.log.fans
    if f is None:
        return
    rec.log(
        "/wrench_space/axes",
        rr.Arrows3D(
            vectors=np.eye(3) * 1.2,
            colors=GREY,
            radii=0.004,
            labels=["f_x", "f_y", "torque / L"],
        ),
        static=True,
    )
    rec.log(
        "/wrench_space/origin",
        rr.Points3D([[0.0, 0.0, 0.0]], radii=0.02, colors=WHITE),
        static=True,
    )
    w = display_wrenches(scene)
    scene.counts["fans"] = len(f)
    if scene.all_fans:
        n = len(w)
        verts = np.concatenate([np.zeros((1, 3)), w.reshape(-1, 3)])
        tris = np.stack([np.zeros(n, np.int64), 1 + 2 * np.arange(n), 2 + 2 * np.arange(n)], 1)
        rec.log(
            "/wrench_space/all/fans",
            rr.Mesh3D(
                vertex_positions=verts, triangle_indices=tris, albedo_factor=(255, 150, 40, 40)
            ),
            static=True,
        )
        strips = np.stack([w[:, 0], np.zeros((n, 3)), w[:, 1]], axis=1)
        rec.log(
            "/wrench_space/all/fan_edges",
            rr.LineStrips3D(strips, colors=ORANGE, radii=0.003),
            static=True,
        )
    if len(scene.ranked):
        _log_ranked(rec, scene, w)


def _hull_edges(faces: np.ndarray, counts: np.ndarray, six: np.ndarray) -> tuple[list, list]:
    """Each set's hull edges as 2-point strips, and how many per set."""
    strips, per = [], []
    for s, f in enumerate(np.split(faces, np.cumsum(counts)[:-1])):
        edges = {
            tuple(sorted((int(u), int(v)))) for t in f for u, v in itertools.pairwise([*t, t[0]])
        }
        strips += [six[s, list(e)] for e in sorted(edges)]
        per.append(len(edges))
    return strips, per


def _log_ranked(rec: Any, scene: Scene, w: np.ndarray) -> None:
    import rerun as rr

    t = scene.triples
    m = len(t)
    six = w[t].reshape(m, 6, 3)
    send_ranked(
        rec,
        scene,
        "/wrench_space/grasp/wrenches",
        rr.Arrows3D.columns(
            vectors=six.reshape(-1, 3),
            colors=[RED] * (6 * m),
            radii=np.full(6 * m, 0.008),
            labels=[f"{i}{s}" for i in t.ravel().tolist() for s in "lr"],
        ).partition(each(scene, 6)),
    )
    faces, per_set = hull_triangles(six)
    send_ranked(
        rec,
        scene,
        "/wrench_space/grasp/hull",
        rr.Mesh3D.columns(vertex_positions=six.reshape(-1, 3)).partition(each(scene, 6)),
        rr.Mesh3D.columns(triangle_indices=faces).partition(per_set),
        rr.Mesh3D.columns(albedo_factor=[(235, 45, 45, 70)] * m).partition(each(scene, 1)),
    )
    strips, per_edges = _hull_edges(faces, per_set, six)
    send_ranked(
        rec,
        scene,
        "/wrench_space/grasp/hull_edges",
        rr.LineStrips3D.columns(
            strips=strips, colors=[(255, 190, 190)] * len(strips), radii=np.full(len(strips), 0.003)
        ).partition(np.array(per_edges, dtype=np.int64)),
    )
    scores = scene.scores
    if scene.metric == "epsilon" and scores is not None:
        send_ranked(
            rec,
            scene,
            "/wrench_space/grasp/epsilon",
            rr.Ellipsoids3D.columns(
                centers=np.zeros((m, 3)),
                half_sizes=np.repeat(scores[:, None], 3, axis=1),
                colors=[(*_BALL, 110)] * m,
                fill_mode=["solid"] * m,
                labels=[f"epsilon ball, radius {s:.4g}" for s in scores.tolist()],
            ).partition(each(scene, 1)),
        )
        scene.counts["epsilon_balls"] = m


def _blueprint(scene: Scene) -> Any:
    import rerun.blueprint as rrb

    what = "six wrenches, hull, origin" + (", epsilon ball" if scene.metric == "epsilon" else "")
    return rrb.Spatial3DView(
        name=f"Wrench space of the selected grasp ({what})",
        origin="/wrench_space",
        eye_controls=rrb.EyeControls3D(
            position=(1.7, -2.0, 1.35), look_target=(0.0, 0.0, 0.0), eye_up=(0.0, 0.0, 1.0)
        ),
    )


VIEW = View("wrench space", _log, _blueprint, column=1, share=1)
