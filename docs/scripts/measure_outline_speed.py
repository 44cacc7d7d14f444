"""Time outline construction and validation on large meshes: docs/objects.md's speed table.

    .venv/bin/python docs/scripts/measure_outline_speed.py [--repeat 5] [--to 100000] [MESH ...]

Times ``section_outline`` (the plane through the bounding-box centre, normal z) and
``silhouette_outline`` (normal z) from a loaded mesh to the validated PolygonShape: the
directed segments or projected triangles, the fill, the repairs and the exact validation.
Reading the file is not included. Each call gets a fresh copy of the mesh (no trimesh
caches from an earlier call); the two sources alternate, ``--repeat`` rounds, after one
untimed warm-up call of each (imports, compiled predicates). The table gives each one's
median and largest wall time, and its median CPU time (``time.process_time``, this
process only: on a machine shared with other jobs it is the better guide to what the
call costs on an idle one). The load average before and after is printed.

Meshes: a torus of 102,000 triangles (trimesh.creation), the gallery's compound
random_urdfs 807 subdivided to 190,464 triangles, and any MESH files given; a MESH of
fewer than ``--to`` triangles also appears subdivided (trimesh.remesh.subdivide, each
triangle into four, the same surface) until it has at least that many.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np
import trimesh
from fcgrasp.api import packaged_config_path
from fcgrasp_builtin.shapes.meshes import section_outline, silhouette_outline


def subdivided(mesh: trimesh.Trimesh, to: int) -> trimesh.Trimesh:
    while len(mesh.faces) < to:
        v, f = trimesh.remesh.subdivide(mesh.vertices, mesh.faces)
        mesh = trimesh.Trimesh(v, f, process=False)
    return mesh


def meshes(extra: list[Path], to: int) -> dict[str, trimesh.Trimesh]:
    out = {"torus (synthetic)": trimesh.creation.torus(1.0, 0.4, 300, 170)}
    blob = trimesh.load(packaged_config_path("gallery/blob807.obj"), force="mesh")
    out["random_urdfs 807, subdivided"] = subdivided(blob, to)
    for p in extra:
        mesh = trimesh.load(p, force="mesh")
        out[p.name] = mesh
        if len(mesh.faces) < to:
            out[f"{p.name}, subdivided"] = subdivided(mesh, to)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh", nargs="*", type=Path)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--to", type=int, default=100_000)
    args = ap.parse_args()
    z = np.array([0.0, 0.0, 1.0])
    runs = {
        "section": lambda m: section_outline(m, m.bounds.mean(axis=0), z),
        "silhouette": lambda m: silhouette_outline(m, z),
    }
    warm = trimesh.creation.icosphere(2)
    for fn in runs.values():
        fn(warm)
    print(f"load average before: {os.getloadavg()[0]:.2f}\n")
    print("| mesh | triangles | outline | vertices | median s | max s | median CPU s |")
    print("| --- | ---: | --- | ---: | ---: | ---: | ---: |")
    for name, mesh in meshes(args.mesh, args.to).items():
        wall: dict[str, list[float]] = {k: [] for k in runs}
        cpu: dict[str, list[float]] = {k: [] for k in runs}
        size: dict[str, int | str] = {}
        for _ in range(args.repeat):
            for kind, fn in runs.items():
                fresh = trimesh.Trimesh(mesh.vertices.copy(), mesh.faces.copy(), process=False)
                t0, c0 = time.perf_counter(), time.process_time()
                try:
                    shape = fn(fresh)
                    size[kind] = sum(len(v) for v in shape.loops())
                except Exception as exc:  # noqa: BLE001 - reported in the table
                    size[kind] = f"error: {str(exc).split(': ', 1)[-1][:40]}"
                wall[kind].append(time.perf_counter() - t0)
                cpu[kind].append(time.process_time() - c0)
        for kind in runs:
            t = wall[kind]
            print(
                f"| {name} | {len(mesh.faces):,} | {kind} | {size[kind]} | "
                f"{statistics.median(t):.3f} | {max(t):.3f} | {statistics.median(cpu[kind]):.3f} |"
            )
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
