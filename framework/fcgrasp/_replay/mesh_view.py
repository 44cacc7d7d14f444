"""The mesh view (3-D, ``/mesh``): for an object cut or projected from a mesh, the mesh in
its own frame with the outline and the selected grasp on it, so that a grasp can be seen
where a robot would take it. Only for logs that hold the mesh (format 4, a mesh section or
silhouette); the view is left out otherwise.

    /mesh/solid, /mesh/outline, /mesh/contacts              static
    /mesh/grasp/{contacts,normals,triangle,approach}       the selected grasp, on ``rank``

The contacts and normals are the log's 2-D contacts taken to the mesh frame by the logged
transform (``RunResult.contacts_3d``, the same map); the approach arrow (silhouettes)
comes in along the logged approach direction to the grasp's centroid. Display only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..types import to_frame
from .scene import BLUE, GREY, ORANGE, RED, WHITE, Scene, View, each, send_ranked

__all__ = ["VIEW", "vertex_normals"]

_SOLID = (175, 180, 190, 150)  # translucent: the grasp inside a section stays visible


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals (v, 3), for shading (zero for unused vertices)."""
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    out = np.zeros_like(v)
    for k in range(3):
        np.add.at(out, f[:, k], n)
    norm = np.linalg.norm(out, axis=1, keepdims=True)
    return out / np.where(norm > 0, norm, 1.0)


def _size(vertices: np.ndarray) -> float:
    return float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0))) or 1.0


def _cut_frames(log: Any) -> list[np.ndarray]:
    """The plane-to-mesh transform of each cut (one for a single outline)."""
    cuts = log.stages.get("object", {}).get("summary", {}).get("cut_frames") or []
    return [np.asarray(f, dtype=np.float64) for f in cuts] or [log.frame]


def _per_cut(frames: list[np.ndarray], log: Any, key: str, total: int) -> list[int]:
    """The cut of each of ``total`` items (loops: ``cut_loops`` in the object stage's
    summary; contacts: ``cut_counts`` in their metadata), all 0 for a single outline."""
    if len(frames) == 1:
        return [0] * total
    if key == "cut_counts":
        counts = (log.contacts.meta if log.contacts is not None else {}).get(key) or []
    else:
        counts = log.stages.get("object", {}).get("summary", {}).get(key) or []
    cut = [k for k, m in enumerate(counts) for _ in range(int(m))]
    return cut if len(cut) == total else [0] * total


def _log(rec: Any, scene: Scene) -> None:
    import rerun as rr

    log = scene.log
    if log.mesh is None or log.frame is None:
        return
    v, f = log.mesh
    size = _size(v) if len(v) else 1.0
    rec.log(
        "/mesh/solid",
        rr.Mesh3D(
            vertex_positions=v,
            triangle_indices=f,
            vertex_normals=vertex_normals(v, f),
            albedo_factor=_SOLID,
        ),
        static=True,
    )
    scene.counts["mesh_faces"] = len(f)
    frames = _cut_frames(log)
    per_loop = _per_cut(frames, log, "cut_loops", len(scene.loops))
    loops = [
        to_frame(frames[k], lp, np.ones_like(lp))[0]
        for lp, k in zip(scene.loops, per_loop, strict=True)
    ]
    if loops:
        rec.log(
            "/mesh/outline",
            rr.LineStrips3D(
                [np.vstack([lp, lp[:1]]) for lp in loops], colors=WHITE, radii=0.002 * size
            ),
            static=True,
        )
    c = log.contacts
    if c is None:
        return
    at = np.asarray(_per_cut(frames, log, "cut_counts", len(c)), dtype=np.int64)
    p3, n3 = np.zeros((len(c), 3)), np.zeros((len(c), 3))
    for k, frame in enumerate(frames):  # each cut's contacts by its own plane's transform
        p3[at == k], n3[at == k] = to_frame(frame, c.points[at == k], c.normals[at == k])
    rec.log("/mesh/contacts", rr.Points3D(p3, radii=0.003 * size, colors=GREY), static=True)
    if len(scene.ranked):
        _log_ranked(rec, scene, p3, n3, size)


def _log_ranked(rec: Any, scene: Scene, p3: np.ndarray, n3: np.ndarray, size: float) -> None:
    import rerun as rr

    t = scene.triples
    m = len(t)
    pts = p3[t].reshape(-1, 3)
    send_ranked(
        rec,
        scene,
        "/mesh/grasp/contacts",
        rr.Points3D.columns(
            positions=pts,
            radii=np.full(3 * m, 0.015 * size),
            colors=[RED] * (3 * m),
            labels=[str(i) for i in t.ravel().tolist()],
        ).partition(each(scene, 3)),
    )
    send_ranked(
        rec,
        scene,
        "/mesh/grasp/normals",
        rr.Arrows3D.columns(
            origins=pts,
            vectors=0.15 * size * n3[t].reshape(-1, 3),
            colors=[ORANGE] * (3 * m),
            radii=np.full(3 * m, 0.006 * size),
        ).partition(each(scene, 3)),
    )
    tri = p3[t]
    send_ranked(
        rec,
        scene,
        "/mesh/grasp/triangle",
        rr.LineStrips3D.columns(
            strips=list(np.concatenate([tri, tri[:, :1]], axis=1)),
            colors=[RED] * m,
            radii=np.full(m, 0.006 * size),
        ).partition(each(scene, 1)),
    )
    a = scene.log.approach
    if a is not None:
        a = np.asarray(a, dtype=np.float64) / (np.linalg.norm(a) or 1.0)
        length = 0.35 * size
        centre = tri.mean(axis=1)
        send_ranked(
            rec,
            scene,
            "/mesh/grasp/approach",
            rr.Arrows3D.columns(
                origins=centre - length * a,
                vectors=np.repeat(length * a[None, :], m, axis=0),
                colors=[BLUE] * m,
                radii=np.full(m, 0.006 * size),
                labels=["approach"] * m,
            ).partition(each(scene, 1)),
        )


def _blueprint(scene: Scene) -> Any:
    import rerun.blueprint as rrb

    log = scene.log
    if log.mesh is None or log.frame is None:
        return None
    src = Path(str((log.config.get("object") or {}).get("file", "the mesh"))).name
    what = "silhouette" if log.approach is not None else "section"
    v = log.mesh[0]
    centre = 0.5 * (v.min(axis=0) + v.max(axis=0)) if len(v) else np.zeros(3)
    size = _size(v) if len(v) else 1.0
    ex, ey, ez = (log.frame[:3, k] / (np.linalg.norm(log.frame[:3, k]) or 1.0) for k in range(3))
    # from the side the plane's normal points to (a silhouette's gripper comes from there),
    # turned a little so that the mesh reads as 3-D; the plane's y axis up
    eye = centre + 1.3 * size * (0.8 * ez + 0.45 * ex + 0.35 * ey)
    return rrb.Spatial3DView(
        name=f"Mesh {src} ({what}) with the selected grasp, in the mesh frame",
        origin="/mesh",
        eye_controls=rrb.EyeControls3D(
            position=tuple(eye), look_target=tuple(centre), eye_up=tuple(ey)
        ),
    )


VIEW = View("mesh", _log, _blueprint, column=1, share=1)
