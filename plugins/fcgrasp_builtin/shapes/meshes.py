"""Planar outlines of 3-D meshes (STL, OBJ, PLY, GLB, ...) read by trimesh.

    object:
      type: mesh-section
      file: part.stl
      origin: center          # a point of the cutting plane: [x, y, z], center, centroid
      normal: [0, 0, 1]       # the plane's normal
      x_axis: [1, 0, 0]       # optional: the 2-D x direction (projected into the plane)
      body: largest           # largest (default), all, or an index (0 = the largest)

    object: {type: mesh-silhouette, file: part.stl, normal: [0, 0, 1]}

``mesh-section`` is the cross-section by a plane: the union of the section loops of all
the mesh's parts (each section segment runs with the material on its left, from its
face's normal, and the region is where the winding number is not zero), so overlapping
parts merge and a hole stays where material surrounds it. ``mesh-silhouette`` is the
outline of the mesh projected along ``normal`` (the footprint a top-down gripper sees): the
union of the projected triangles, which needs no closed surface and keeps through-holes.
Both are repaired as ``outlines`` documents (near-duplicate vertices, short edges, tiny
loops; small gaps of open meshes for sections) and then validated exactly by PolygonShape.

The 2-D frame has its origin at ``origin`` (default: the centre of the mesh's bounding
box; ``centroid``: trimesh's area-weighted surface centroid), x along ``x_axis``
(projected into the plane; default: the world axis least aligned with the normal) and
y = normal x x, so the outline is seen from the side the normal points to.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from fcgrasp import InputError, hookimpl
from fcgrasp.options import NonNegativeInt, Positive, Vec3, checked
from fcgrasp.polygon import PolygonShape
from pydantic import AfterValidator

from .outlines import choose_bodies, fill, geometry_errors, region_of
from .silhouettes import triangle_union

ORIGINS = ("center", "centroid")


def _nonzero(v: tuple[float, float, float]) -> tuple[float, float, float]:
    if not any(v):
        raise ValueError("must not be zero")
    return v


Direction = Annotated[Vec3, AfterValidator(_nonzero)]
"""A non-zero [x, y, z]."""
Origin = Vec3 | Literal["center", "centroid"] | None
Body = Literal["largest", "all"] | NonNegativeInt | None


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


def load_mesh(file: str) -> Any:
    """The trimesh.Trimesh in ``file`` (all its geometry as one mesh), or InputError."""
    import trimesh

    p = Path(file)
    if not p.is_file():
        raise InputError(f"{p}: mesh file not found")
    if p.stat().st_size == 0:
        raise InputError(f"{p}: the file is empty")
    try:
        mesh = trimesh.load(str(p), force="mesh")
    except Exception as exc:  # trimesh raises many types for malformed files
        raise InputError(f"{p}: cannot read mesh: {exc}".replace("\n", " ")) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"{p}: no triangles in the file")
    if not np.isfinite(mesh.vertices).all():
        raise InputError(f"{p}: the mesh has non-finite vertices")
    return mesh


def _axes(file: str, normal: Any, x_axis: Any) -> tuple[str, np.ndarray, np.ndarray | None]:
    """The unit normal and the x axis (the options' types are checked by ``checked``)."""
    source = str(Path(file))
    n = np.array(normal, dtype=np.float64)
    n /= np.linalg.norm(n)
    x = None if x_axis is None else np.array(x_axis, dtype=np.float64)
    if x is not None and np.linalg.norm(np.cross(x, n)) < 1e-12 * np.linalg.norm(x):
        raise InputError(f"{source}: x_axis must not be parallel to the plane normal")
    return source, n, x


def _origin(mesh: Any, origin: Origin) -> np.ndarray:
    if origin is None or origin == "center":
        return mesh.bounds.mean(axis=0)
    if origin == "centroid":
        return np.asarray(mesh.centroid, dtype=np.float64)
    return np.array(origin, dtype=np.float64)


def _to_plane(points: np.ndarray, frame: np.ndarray, scale: float) -> np.ndarray:
    return (points @ frame[:3, :3].T + frame[:3, 3])[..., :2] * scale


@checked("object")
def mesh_section(
    file: str,
    origin: Origin = None,
    normal: Direction = (0.0, 0.0, 1.0),
    x_axis: Direction | None = None,
    scale: Positive = 1.0,
    body: Body = "largest",
) -> PolygonShape:
    """The cross-section of the mesh in ``file`` by a plane, as a planar polygon."""
    source, n, x = _axes(file, normal, x_axis)
    mesh = load_mesh(file)
    o = _origin(mesh, origin)
    with geometry_errors(source):
        return section_outline(mesh, o, n, x, scale, body, source, Path(file).stem)


def section_outline(
    mesh: Any,
    origin: np.ndarray,
    normal: np.ndarray,
    x_axis: np.ndarray | None = None,
    scale: float = 1.0,
    body: Any = "largest",
    source: str = "mesh",
    name: str = "mesh",
) -> PolygonShape:
    """The section of a loaded trimesh.Trimesh by the plane (origin, unit normal)."""
    import trimesh

    lines, faces = trimesh.intersections.mesh_plane(
        mesh, plane_normal=normal, plane_origin=origin, return_faces=True
    )
    if len(lines) == 0:
        lo, hi = mesh.bounds
        raise InputError(
            f"{source}: the plane through {origin.tolist()} with normal {normal.tolist()} "
            f"misses the mesh (bounds {lo.tolist()} .. {hi.tolist()})"
        )
    # material on the left: the segment runs along normal x (the face's normal)
    along = np.cross(normal, mesh.face_normals[faces])
    flip = np.einsum("ij,ij->i", lines[:, 1] - lines[:, 0], along) < 0
    lines[flip] = lines[flip][:, ::-1]
    seg = _to_plane(lines, plane_frame(origin, normal, x_axis), scale)
    where = f"{source} (section)"
    region = fill(seg, "nonzero", where)
    return choose_bodies(region, body, where, name)


@checked("object")
def mesh_silhouette(
    file: str,
    normal: Direction = (0.0, 0.0, 1.0),
    x_axis: Direction | None = None,
    scale: Positive = 1.0,
    body: Body = "largest",
) -> PolygonShape:
    """The outline of the mesh in ``file`` projected along ``normal`` (module docstring)."""
    source, n, x = _axes(file, normal, x_axis)
    mesh = load_mesh(file)
    with geometry_errors(source):
        return silhouette_outline(mesh, n, x, scale, body, source, Path(file).stem)


def silhouette_outline(
    mesh: Any,
    normal: np.ndarray,
    x_axis: np.ndarray | None = None,
    scale: float = 1.0,
    body: Any = "largest",
    source: str = "mesh",
    name: str = "mesh",
) -> PolygonShape:
    """The silhouette of a loaded trimesh.Trimesh along the unit ``normal``: the union of
    its projected triangles (``silhouettes.triangle_union``: exact orientations, unfolded
    patches, hidden patches skipped), repaired and split into bodies as ``outlines``
    documents. The frame's origin is the bounding-box centre."""
    frame = plane_frame(mesh.bounds.mean(axis=0), normal, x_axis)
    v2 = _to_plane(np.asarray(mesh.vertices, dtype=np.float64), frame, scale)
    where = f"{source} (silhouette)"
    geom, size = triangle_union(v2, np.asarray(mesh.faces, dtype=np.int64), where)
    if geom is None:
        raise InputError(f"{where}: no closed area (every triangle is edge-on)")
    region = region_of(geom, size, {"vertices merged": 0, "short edges dropped": 0}, 0.0, where)
    return choose_bodies(region, body, where, name)


# the files both sources read (fcgrasp.hookspecs.FileSource); a batch gives a mesh file to
# mesh-section unless the template is a mesh-silhouette
MESH_EXTENSIONS = (".stl", ".obj", ".ply", ".off", ".glb", ".gltf", ".3mf")
mesh_section.extensions = MESH_EXTENSIONS  # type: ignore[attr-defined]
mesh_section.batch_default = True  # type: ignore[attr-defined]
mesh_silhouette.extensions = MESH_EXTENSIONS  # type: ignore[attr-defined]
mesh_silhouette.batch_default = False  # type: ignore[attr-defined]


@hookimpl
def register_shapes(register):
    register("mesh-section", mesh_section, "planar cross-section of a 3-D mesh (trimesh)")
    register("mesh-silhouette", mesh_silhouette, "outline of a 3-D mesh projected along a normal")
