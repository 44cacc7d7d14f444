"""Silhouette time against face count, real and subdivided meshes: docs/objects.md's table.

    nice -n 10 .venv/bin/python docs/scripts/measure_silhouette_scaling.py [--max 1500000] MESH ...

For each MESH (the repository's real meshes, or pybullet_data's from ``pip download
--no-deps pybullet``) and its subdivisions (trimesh.remesh.subdivide: each triangle into
four, the same surface) up to ``--max`` faces, along z, after untimed warm-ups (the exact
orientation stage included, so that loading the compiled kernels is not counted):

- **union**: ``silhouettes.triangle_union`` from the projected points, as
  ``mesh-silhouette`` calls it (vertices compared by 3-D position, one side of a closed
  surface);
- **outline**: ``meshes.silhouette_outline`` from the loaded mesh, the whole object stage
  but reading the file: projection, union, repairs, bodies and the exact validation of
  ``PolygonShape``.

Wall time and CPU time (``time.process_time``: on a shared machine the better guide to an
idle one's cost) are printed, the CPU time per 100,000 faces, and the relative area
difference of the union against ``shapely.union_all`` of every projected triangle of the
unsubdivided mesh (the same surface: subdividing keeps the union), computed once per mesh
when it has at most ``--reference`` faces. The targets (issue 25): at most 1 s per
100,000 faces, at most 5 s at 1,000,000, linear in faces; areas within 1e-9 relative.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import shapely
import trimesh
from fcgrasp_builtin.shapes.meshes import load_mesh, plane_frame, silhouette_outline
from fcgrasp_builtin.shapes.silhouettes import is_cycle, point_ids, triangle_union

Z = np.eye(3)[2]


def timed(fn, *args, **kw):
    w, c = time.perf_counter(), time.process_time()
    out = fn(*args, **kw)
    return out, time.perf_counter() - w, time.process_time() - c


def warm_up() -> None:
    """One call of every path (the exact orientation stage: collinear points)."""
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.1, 0.1], [0.3, 0.3]])
    triangle_union(pts, np.array([[0, 1, 2], [0, 3, 4]]), "warm-up")
    box = trimesh.creation.box()
    silhouette_outline(box, Z)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh", nargs="+", type=Path)
    ap.add_argument("--max", type=int, default=1_500_000)
    ap.add_argument("--reference", type=int, default=130_000)
    args = ap.parse_args()
    warm_up()
    print(f"load average before: {os.getloadavg()[0]:.1f}")
    print(
        "| mesh | faces | closed | union: wall s | CPU s | CPU s per 100k faces "
        "| outline: wall s | CPU s | vs. union of all |"
    )
    print("| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for p in args.mesh:
        mesh = load_mesh(str(p))
        v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        level, full = 0, None
        while len(f) <= args.max:
            frame = plane_frame(v.min(axis=0) / 2 + v.max(axis=0) / 2, Z, None)
            v2 = (v @ frame[:3, :3].T + frame[:3, 3])[:, :2]
            same = point_ids(v)[1]
            (g, _), w1, c1 = timed(triangle_union, v2, f, "m", same_3d=same)
            m = trimesh.Trimesh(v, f, process=False)
            _, w2, c2 = timed(silhouette_outline, m, Z)
            if level == 0 and len(f) <= args.reference:
                try:
                    full = shapely.union_all(shapely.polygons(v2[f])).area
                except shapely.errors.GEOSException:  # GEOS cannot union them all
                    full = "GEOS failed"
            ref = "-" if full is None else full
            if isinstance(full, float):
                ref = f"{abs(g.area - full) / full:.1e}"
            name = p.name + (f", subdivided x{4**level}" if level else "")
            print(
                f"| {name} | {len(f):,} | {'yes' if is_cycle(same[f]) else 'no'} | {w1:.2f} | "
                f"{c1:.2f} | {c1 / len(f) * 1e5:.2f} | {w2:.2f} | {c2:.2f} | {ref} |",
                flush=True,
            )
            v, f = trimesh.remesh.subdivide(v, f)
            level += 1
    print(f"load average after: {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
