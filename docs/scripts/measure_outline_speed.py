"""Time outline construction and validation on large meshes: docs/objects.md's speed table.

    .venv/bin/python docs/scripts/measure_outline_speed.py [--repeat 3] [MESH ...]

Times ``section_outline`` (the plane through the bounding-box centre, normal z) and
``silhouette_outline`` (normal z) from a loaded mesh to the validated PolygonShape: the
directed segments or projected triangles, the fill, the repairs and the exact validation.
Reading the file is not included. Each call gets a fresh copy of the mesh (no trimesh
caches from an earlier call); the two sources alternate, ``--repeat`` rounds, and the
table gives each one's median and largest time.

Meshes: a torus of 102,000 triangles (trimesh.creation), the gallery's compound
random_urdfs 807 subdivided to 190,464 triangles, and any MESH files given.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import trimesh
from fcgrasp.config import packaged_config_path
from fcgrasp_builtin.shapes.meshes import section_outline, silhouette_outline


def meshes(extra: list[Path]) -> dict[str, trimesh.Trimesh]:
    out = {"torus (synthetic)": trimesh.creation.torus(1.0, 0.4, 300, 170)}
    blob = trimesh.load(packaged_config_path("gallery/blob807.obj"), force="mesh")
    while len(blob.faces) < 100_000:
        v, f = trimesh.remesh.subdivide(blob.vertices, blob.faces)
        blob = trimesh.Trimesh(v, f)
    out["random_urdfs 807, subdivided"] = blob
    for p in extra:
        out[p.name] = trimesh.load(p, force="mesh")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh", nargs="*", type=Path)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    z = np.array([0.0, 0.0, 1.0])
    runs = {
        "section": lambda m: section_outline(m, m.bounds.mean(axis=0), z),
        "silhouette": lambda m: silhouette_outline(m, z),
    }
    print("| mesh | triangles | outline | vertices | median s | max s |")
    print("| --- | ---: | --- | ---: | ---: | ---: |")
    for name, mesh in meshes(args.mesh).items():
        times: dict[str, list[float]] = {k: [] for k in runs}
        size: dict[str, int | str] = {}
        for _ in range(args.repeat):
            for kind, fn in runs.items():
                fresh = trimesh.Trimesh(mesh.vertices.copy(), mesh.faces.copy(), process=False)
                t0 = time.perf_counter()
                try:
                    shape = fn(fresh)
                    size[kind] = sum(len(v) for v in shape.loops())
                except Exception as exc:  # noqa: BLE001 - reported in the table
                    size[kind] = f"error: {str(exc).split(': ', 1)[-1][:40]}"
                times[kind].append(time.perf_counter() - t0)
        for kind in runs:
            t = times[kind]
            print(
                f"| {name} | {len(mesh.faces):,} | {kind} | {size[kind]} | "
                f"{statistics.median(t):.3f} | {max(t):.3f} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
