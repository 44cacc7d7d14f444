"""Planar outlines as cross-sections of 3-D meshes (STL, OBJ, PLY, GLB, ...) by trimesh.

    object:
      type: mesh-section
      file: part.stl
      origin: [0, 0, 0.5]     # a point of the cutting plane
      normal: [0, 0, 1]       # the plane's normal
      x_axis: [1, 0, 0]       # optional: the 2-D x direction (projected into the plane)

The 2-D frame has its origin at ``origin``, x along ``x_axis`` (projected into the plane;
default: the world axis least aligned with the normal) and y = normal x x, so the outline
is seen from the side the normal points to. A plane that misses the mesh, or a section that
is not closed loops (an open mesh), is an error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
from fcgrasp import InputError, hookimpl
from fcgrasp.options import NonNegativeInt, Positive, Vec3, checked
from fcgrasp.polygon import PolygonShape
from pydantic import AfterValidator

from .vectors import polygon_from_path


def _nonzero(v: tuple[float, float, float]) -> tuple[float, float, float]:
    if not any(v):
        raise ValueError("must not be zero")
    return v


Direction = Annotated[Vec3, AfterValidator(_nonzero)]


def plane_frame(origin: np.ndarray, normal: np.ndarray, x_axis: np.ndarray | None) -> np.ndarray:
    """4x4 rigid transform taking the plane (origin, unit normal) to z = 0."""
    if x_axis is None:
        x_axis = np.eye(3)[int(np.argmin(np.abs(normal)))]
    u = x_axis - normal * float(x_axis @ normal)
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    rot = np.stack([u, v, normal])
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = -rot @ origin
    return t


@checked("object")
def mesh_section(
    file: str,
    origin: Vec3 = (0.0, 0.0, 0.0),
    normal: Direction = (0.0, 0.0, 1.0),
    x_axis: Direction | None = None,
    scale: Positive = 1.0,
    body: NonNegativeInt | None = None,
) -> PolygonShape:
    """The cross-section of the mesh in ``file`` by a plane, as a planar polygon."""
    import trimesh

    p = Path(file)
    source = str(p)
    o = np.array(origin, dtype=np.float64)
    n = np.array(normal, dtype=np.float64)
    n /= np.linalg.norm(n)
    x = None if x_axis is None else np.array(x_axis, dtype=np.float64)
    if x is not None and np.linalg.norm(np.cross(x, n)) < 1e-12 * np.linalg.norm(x):
        raise InputError(f"{source}: x_axis must not be parallel to the plane normal")
    if not p.is_file():
        raise InputError(f"{source}: mesh file not found")
    if p.stat().st_size == 0:
        raise InputError(f"{source}: the file is empty")
    try:
        mesh = trimesh.load(str(p), force="mesh")
    except Exception as exc:  # trimesh raises many types for malformed files
        raise InputError(f"{source}: cannot read mesh: {exc}".replace("\n", " ")) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"{source}: no triangles in the file")
    if not np.isfinite(mesh.vertices).all():
        raise InputError(f"{source}: the mesh has non-finite vertices")
    section = mesh.section(plane_origin=o, plane_normal=n)
    if section is None or len(section.entities) == 0:
        lo, hi = mesh.bounds
        raise InputError(
            f"{source}: the plane through {o.tolist()} with normal {n.tolist()} misses the "
            f"mesh (bounds {lo.tolist()} .. {hi.tolist()})"
        )
    planar, _ = section.to_2D(to_2D=plane_frame(o, n, x))
    planar.apply_scale(scale)
    return polygon_from_path(planar, f"{source} (section)", p.stem, body)


@hookimpl
def register_shapes(register):
    register("mesh-section", mesh_section, "planar cross-section of a 3-D mesh (trimesh)")
