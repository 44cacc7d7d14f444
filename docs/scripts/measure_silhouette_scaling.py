"""Silhouette time against face count, real and subdivided meshes: docs/objects.md's table.

    .venv/bin/python docs/scripts/measure_silhouette_scaling.py [--max 1500000] MESH ...

For each MESH (pybullet_data's, from ``pip download --no-deps pybullet``, not in the
repository) and its subdivisions (trimesh.remesh.subdivide: each triangle into four, the
same surface) up to ``--max`` faces, times ``silhouettes.triangle_union`` along z, the
projected points given (no file reading, no validation), once as ``mesh-silhouette`` calls
it (a surface closed in space, its vertices compared by 3-D position, from one side of
its faces) and once with ``one_side=False`` (both sides: the
union of every projected triangle as before), after one untimed warm-up. Wall time and
CPU time (``time.process_time``: on a shared machine the better guide to an idle one's
cost) are printed, with the relative area difference of the two unions and, up to
``--reference`` faces, against shapely's union of all the projected triangles.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import shapely
import trimesh
from fcgrasp_builtin.shapes.meshes import load_mesh, plane_frame
from fcgrasp_builtin.shapes.silhouettes import is_cycle, triangle_union


def timed(fn, *args, **kw):
    w, c = time.perf_counter(), time.process_time()
    out = fn(*args, **kw)
    return out, time.perf_counter() - w, time.process_time() - c


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh", nargs="+", type=Path)
    ap.add_argument("--max", type=int, default=1_500_000)
    ap.add_argument("--reference", type=int, default=60_000)
    args = ap.parse_args()
    triangle_union(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), np.array([[0, 1, 2]]), "w")
    print(f"load average before: {os.getloadavg()[0]:.1f}")
    print(
        "| mesh | faces | closed | one side: wall s | CPU s | both sides: wall s | CPU s "
        "| area rel. diff | vs. union of all |"
    )
    print("| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for p in args.mesh:
        mesh = load_mesh(str(p))
        v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        level = 0
        while len(f) <= args.max:
            frame = plane_frame(v.min(axis=0) / 2 + v.max(axis=0) / 2, np.eye(3)[2], None)
            v2 = (v @ frame[:3, :3].T + frame[:3, 3])[:, :2]
            same = np.unique(v, axis=0, return_inverse=True)[1].reshape(-1)
            (g1, _), w1, c1 = timed(triangle_union, v2, f, "m", same_3d=same)
            (g2, _), w2, c2 = timed(triangle_union, v2, f, "m", one_side=False)
            diff = abs(g1.area - g2.area) / g2.area
            ref = "-"
            if len(f) <= args.reference:
                full = shapely.union_all(shapely.polygons(v2[f]))
                ref = f"{abs(g1.area - full.area) / full.area:.1e}"
            name = p.name + (f", subdivided x{4**level}" if level else "")
            print(
                f"| {name} | {len(f):,} | {'yes' if is_cycle(same[f]) else 'no'} | {w1:.2f} | "
                f"{c1:.2f} | {w2:.2f} | {c2:.2f} | {diff:.1e} | {ref} |",
                flush=True,
            )
            v, f = trimesh.remesh.subdivide(v, f)
            level += 1
    print(f"load average after: {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
