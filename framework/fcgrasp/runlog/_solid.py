"""The object's mesh in the run log (``/fcgrasp/mesh``, format 4): the triangles of a
mesh section's or silhouette's source mesh, so that a replay on another machine shows the
object in 3-D without the mesh file. Display only: no grasp is computed from it.

Large meshes are decimated by vertex clustering (vertices snapped to a grid, merged per
cell, collapsed triangles dropped) to at most :data:`MAX_FACES` triangles, which keeps a
mesh run's log growth to a few tens of kilobytes (docs/log-format.md, "The object's
mesh").
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_FACES", "decimate", "mesh_message_fields"]

MAX_FACES = 4000  # triangles logged at most


def _cluster(v: np.ndarray, f: np.ndarray, cells: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertices snapped to a grid of ``cells`` cells along the longest side, merged per
    cell (their mean), triangles with two corners in one cell dropped, duplicates too."""
    lo, hi = v.min(axis=0), v.max(axis=0)
    step = float((hi - lo).max()) / cells or 1.0
    q = np.minimum(np.floor((v - lo) / step).astype(np.int64), cells)  # 0..cells per axis
    key = (q[:, 0] * (cells + 1) + q[:, 1]) * (cells + 1) + q[:, 2]  # one int64 per cell
    _, cluster = np.unique(key, return_inverse=True)
    cluster = cluster.reshape(-1)
    count = np.bincount(cluster)
    merged = np.stack([np.bincount(cluster, v[:, k]) for k in range(3)], axis=1) / count[:, None]
    g = cluster[f]
    g = g[(g[:, 0] != g[:, 1]) & (g[:, 1] != g[:, 2]) & (g[:, 0] != g[:, 2])]
    # one triangle per set of corners, keeping the first's orientation
    s = np.sort(g, axis=1)
    m = int(len(merged))
    if m < 1 << 21:  # three indices in one int64
        _, first = np.unique((s[:, 0] * m + s[:, 1]) * m + s[:, 2], return_index=True)
    else:
        _, first = np.unique(s, axis=0, return_index=True)
    g = g[np.sort(first)]
    used, g = np.unique(g, return_inverse=True)
    return merged[used], g.reshape(-1, 3)


def decimate(
    vertices: np.ndarray, faces: np.ndarray, max_faces: int = MAX_FACES
) -> tuple[np.ndarray, np.ndarray]:
    """The mesh with at most ``max_faces`` triangles: itself when small enough, else the
    finest vertex clustering (grid halved in cell size until it fits) that fits."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(f) <= max_faces or len(v) == 0:
        return v, f
    # a surface of area A on a grid of step h gets about 2 A / h^2 triangles
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * float(np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())
    side = float((v.max(axis=0) - v.min(axis=0)).max())
    h = np.sqrt(2.0 * area / max_faces) if area > 0 else side / 8
    cells = min(max(2, int(side / h) if h > 0 else 2), (1 << 21) - 2)  # cell keys fit int64
    while True:
        dv, df = _cluster(v, f, cells)
        if len(df) <= max_faces or cells <= 2:
            return dv, df
        cells = max(2, int(cells / 1.25))


def mesh_message_fields(solid: tuple[np.ndarray, np.ndarray]) -> dict[str, object]:
    """The ``fcgrasp.Mesh`` fields of ``Shape.solid`` (decimated when large)."""
    v, f = decimate(*solid)
    return {
        "vertices": v.astype(np.float32).ravel().tolist(),
        "faces": f.astype(np.uint32).ravel().tolist(),
        "source_vertices": len(solid[0]),
        "source_faces": len(solid[1]),
    }
