"""Planar outlines of 3-D meshes (STL, OBJ, PLY, GLB, ...) read by trimesh.

    object:
      type: mesh-section
      file: part.stl
      origin: center          # a point of the cutting plane: [x, y, z], center, centroid
      normal: [0, 0, 1]       # the plane's normal
      x_axis: [1, 0, 0]       # optional: the 2-D x direction (projected into the plane)
      body: largest           # largest (default), all, or an index (0 = the largest)
      close: caps             # caps (default) or none: how an open section is closed
      stitch: 1.0e-6          # seams closer than this x the mesh's size are welded first
      levels: 3               # optional: cut at 3 heights spread over the mesh (or:)
      heights: [-0.01, 0.02]  # optional: cut at these offsets from origin along the normal

    object: {type: mesh-silhouette, file: part.stl, normal: [0, 0, 1]}

``mesh-section`` is the cross-section by a plane: the union of the section loops of all
the mesh's parts (each section segment runs with the material on its left, from its
face's normal, and the region is where the winding number is not zero), so overlapping
parts merge and a hole stays where material surrounds it. ``mesh-silhouette`` is the
outline of the mesh projected along ``normal`` (the footprint a top-down gripper sees): the
union of the projected triangles, which needs no closed surface and keeps through-holes.
Both are repaired as ``outlines`` documents (near-duplicate vertices, short edges, tiny
loops; small gaps of open meshes for sections) and then validated exactly by PolygonShape.

An open section (a visual CAD mesh with holes: a bottle's open mouth, dropped inner
faces, seams whose sides share no vertex) is cut again from the mesh with its safe repairs
done (:func:`repaired_mesh`: vertices within ``stitch`` x the bounding-box diagonal
merged, degenerate faces dropped, the winding made consistent). What is still open is, with
``close: caps`` (the default), closed the way a user would: each loose end joined across
the hole to a loose start by a straight cap (``caps``); the caps are not material (no
contact is sampled there) and the notes give their share of the outline. ``close: none``
keeps the strict behaviour: the error names the loose ends and the largest gap.

Several cuts in one run: ``levels: N`` cuts the mesh at N heights spread evenly over its
extent along the normal (at 1/(N+1), 2/(N+1), ... of the way from its lowest vertex to its
highest), ``heights: [h, ...]`` at the given offsets from ``origin`` along the unit
normal. The result is a ``CutStack`` (``fcgrasp.shape``): one section per cut, each as
above with its own frame (the same x and y axes, the plane moved along the normal), and
the run samples, enumerates and ranks each cut apart and ranks their grasps together
(docs/objects.md).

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
from fcgrasp.api import CutStack, PolygonShape
from fcgrasp.options import (
    Finite,
    NonNegative,
    NonNegativeInt,
    Positive,
    PositiveInt,
    Vec3,
    checked,
)
from pydantic import AfterValidator

from .outlines import OpenBoundary, choose_bodies, fill, geometry_errors, region_of
from .silhouettes import point_ids, triangle_union

ORIGINS = ("center", "centroid")
#: ``stitch`` default: an open section's mesh has its vertices closer than this fraction of
#: the bounding-box diagonal merged before it is cut again
STITCH_TOL = 1e-6


def _nonzero(v: tuple[float, float, float]) -> tuple[float, float, float]:
    if not any(v):
        raise ValueError("must not be zero")
    return v


Direction = Annotated[Vec3, AfterValidator(_nonzero)]
"""A non-zero [x, y, z]."""
Origin = Vec3 | Literal["center", "centroid"] | None
Body = Literal["largest", "all"] | NonNegativeInt | None
Close = Literal["caps", "none"]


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


def to_mesh_frame(frame: np.ndarray, scale: float) -> np.ndarray:
    """The 4x4 transform taking plane points (x, y, 0, 1) of an outline made with
    ``plane_frame`` ``frame`` and ``scale`` back to the mesh's frame (``Shape.frame``)."""
    back = np.eye(4)
    back[:3, :3] = frame[:3, :3].T
    back[:3, 3] = -frame[:3, :3].T @ frame[:3, 3]
    return back @ np.diag([1.0 / scale, 1.0 / scale, 1.0, 1.0])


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
    close: Close = "caps",
    stitch: NonNegative = STITCH_TOL,
    levels: PositiveInt | None = None,
    heights: list[Finite] | None = None,
) -> PolygonShape | CutStack:
    """The cross-section of the mesh in ``file`` by a plane, as a planar polygon; an open
    section is repaired and closed across its holes (``close``, module docstring). With
    ``levels`` or ``heights``, the sections at several heights as a ``CutStack``."""
    source, n, x = _axes(file, normal, x_axis)
    if levels is not None and heights is not None:
        raise InputError(f"{source}: give levels or heights, not both")
    mesh = load_mesh(file)
    o = _origin(mesh, origin)
    name = Path(file).stem
    if levels is None and heights is None:
        with geometry_errors(source):
            return section_outline(
                mesh, o, n, x, scale, body, source, name, close=close, stitch=stitch
            )
    hs = cut_heights(mesh, o, n, levels, heights, source)
    cuts = []
    for k, h in enumerate(hs):
        try:
            with geometry_errors(source):
                cuts.append(
                    section_outline(
                        mesh, o + h * n, n, x, scale, body, source, name, close=close, stitch=stitch
                    )
                )
        except InputError as exc:
            why = str(exc).removeprefix(f"{source}: ").removeprefix(f"{source} (section): ")
            raise InputError(f"{source}: cut {k} at height {h:.6g}: {why}") from None
    return CutStack(tuple(cuts), tuple(hs), name)


def cut_heights(
    mesh: Any,
    origin: np.ndarray,
    normal: np.ndarray,
    levels: int | None,
    heights: list[float] | None,
    source: str,
) -> list[float]:
    """The cuts' offsets from ``origin`` along the unit ``normal``: ``levels`` spread
    evenly strictly inside the mesh's extent, or ``heights`` checked to lie strictly
    inside it (InputError saying where the mesh lies)."""
    h = np.asarray(mesh.vertices, dtype=np.float64) @ normal - float(origin @ normal)
    lo, hi = float(h.min()), float(h.max())
    if levels is not None:
        return [lo + (hi - lo) * (k + 1) / (levels + 1) for k in range(levels)]
    assert heights is not None
    if not heights:
        raise InputError(f"{source}: heights: give at least one height")
    for k, v in enumerate(heights):
        if not lo < v < hi:
            raise InputError(
                f"{source}: heights[{k}] = {v:.6g} is outside the mesh: along the normal "
                f"{normal.tolist()} the mesh lies from {lo:.6g} to {hi:.6g} (offsets from "
                f"the origin {origin.tolist()})"
            )
    if len(set(heights)) != len(heights):
        raise InputError(f"{source}: heights: each height once (got {list(heights)})")
    return [float(v) for v in heights]


def _section_segments(
    mesh: Any,
    origin: np.ndarray,
    normal: np.ndarray,
    x_axis: np.ndarray | None,
    scale: float,
    source: str,
) -> np.ndarray:
    """The directed section segments (S, 2, 2) in the plane's frame, material on the left."""
    import trimesh

    lines, faces = trimesh.intersections.mesh_plane(
        mesh, plane_normal=normal, plane_origin=origin, return_faces=True
    )
    if len(lines) == 0:
        lo, hi = mesh.bounds
        h = np.asarray(mesh.vertices, dtype=np.float64) @ normal
        raise InputError(
            f"{source}: the plane through {origin.tolist()} with normal {normal.tolist()} "
            f"misses the mesh: along the normal the plane is at {float(origin @ normal):.6g} "
            f"and the mesh lies from {float(h.min()):.6g} to {float(h.max()):.6g} "
            f"(bounds {lo.tolist()} .. {hi.tolist()})"
        )
    # material on the left: the segment runs along normal x (the face's normal)
    along = np.cross(normal, mesh.face_normals[faces])
    flip = np.einsum("ij,ij->i", lines[:, 1] - lines[:, 0], along) < 0
    lines[flip] = lines[flip][:, ::-1]
    return _to_plane(lines, plane_frame(origin, normal, x_axis), scale)


def repaired_mesh(mesh: Any, stitch: float) -> Any:
    """A copy of the trimesh.Trimesh with its safe repairs done: vertices closer than
    ``stitch`` times the bounding-box diagonal merged (duplicate vertices and seams whose
    sides do not share vertices), degenerate faces dropped, and the faces' winding made
    consistent across each connected surface (``trimesh.repair.fix_winding``), so that
    the section's segments of one surface run one way."""
    import trimesh

    out = mesh.copy()
    radius = stitch * float(np.linalg.norm(out.extents))
    if radius > 0:
        from scipy.spatial import cKDTree

        v = np.asarray(out.vertices, dtype=np.float64)
        pairs = cKDTree(v).query_pairs(radius, output_type="ndarray")
        if len(pairs):
            from scipy.sparse import coo_matrix
            from scipy.sparse.csgraph import connected_components

            g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(v),) * 2)
            _, comp = connected_components(g, directed=False)
            first = np.full(comp.max() + 1, len(v))
            np.minimum.at(first, comp, np.arange(len(v)))
            out = trimesh.Trimesh(v, first[comp][out.faces], process=False)
    out.merge_vertices()
    out.update_faces(out.nondegenerate_faces())
    out.remove_unreferenced_vertices()
    if len(out.faces):
        out = trimesh.Trimesh(out.vertices, consistent_winding(out.faces), process=False)
    return out


def consistent_winding(faces: np.ndarray) -> np.ndarray:
    """The faces (F, 3) with some reversed so that across every edge shared by exactly two
    faces the edge runs opposite ways (one orientation per connected surface; the first
    face of each keeps its own). Faces that cannot all agree (a Moebius strip) keep the
    orientation their spanning tree gives. What ``trimesh.repair.fix_winding`` does, in
    array operations: a breadth-first tree of the face adjacency and the parity along it."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    faces = np.asarray(faces, dtype=np.int64)
    m = len(faces)
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    face = np.tile(np.arange(m), 3)
    lo, hi = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    order = np.lexsort((hi, lo))
    key_lo, key_hi = lo[order], hi[order]
    start = np.nonzero(np.r_[True, (key_lo[1:] != key_lo[:-1]) | (key_hi[1:] != key_hi[:-1])])[0]
    two = start[np.diff(np.r_[start, len(order)]) == 2]
    a, b = order[two], order[two + 1]
    a, b = a[face[a] != face[b]], b[face[a] != face[b]]
    if len(a) == 0:
        return faces
    # the two uses run the same way: one of the two faces must be reversed
    same = e[a, 0] == e[b, 0]
    fa, fb = face[a], face[b]
    # a virtual root (face m) joined to the first face of every surface: one tree for all
    _, comp = connected_components(coo_matrix((np.ones(len(a)), (fa, fb)), shape=(m, m)))
    firsts = np.unique(comp, return_index=True)[1]
    u, v = np.r_[fa, firsts], np.r_[fb, np.full(len(firsts), m)]
    g = coo_matrix((np.ones(len(u)), (u, v)), shape=(m + 1, m + 1)).tocsr()
    nodes, pred = breadth_first_order(g, m, directed=False, return_predecessors=True)
    # whether each tree edge (face, its predecessor) asks for a reversal
    key = np.r_[fa * (m + 1) + fb, fb * (m + 1) + fa]
    val = np.r_[same, same]
    srt = np.argsort(key, kind="stable")
    child = nodes[1:]
    parent = pred[child]
    at = np.searchsorted(key[srt], child * (m + 1) + parent)
    at = np.minimum(at, len(srt) - 1)
    hit = key[srt][at] == child * (m + 1) + parent  # False under the virtual root
    reverse = np.where(hit, val[srt][at], False).tolist()
    flip_of = {m: False}
    for f, p, r in zip(child.tolist(), parent.tolist(), reverse, strict=True):
        flip_of[f] = flip_of[p] ^ r
    flip = np.zeros(m, dtype=bool)
    flip[child] = [flip_of[f] for f in child.tolist()]
    out = faces.copy()
    out[flip] = out[flip][:, ::-1]
    return out


def section_outline(
    mesh: Any,
    origin: np.ndarray,
    normal: np.ndarray,
    x_axis: np.ndarray | None = None,
    scale: float = 1.0,
    body: Any = "largest",
    source: str = "mesh",
    name: str = "mesh",
    *,
    close: str = "caps",
    stitch: float = STITCH_TOL,
) -> PolygonShape:
    """The section of a loaded trimesh.Trimesh by the plane (origin, unit normal).

    A closed section is filled as cut. An open one (loose ends beyond the gap tolerance)
    is cut again from :func:`repaired_mesh`; what stays open is an error with
    ``close: none``, and with ``close: caps`` is closed across its holes by caps that are
    not material (``caps``)."""
    seg = _section_segments(mesh, origin, normal, x_axis, scale, source)
    where = f"{source} (section)"
    try:
        region = fill(seg, "nonzero", where)
    except OpenBoundary:
        fixed = repaired_mesh(mesh, stitch)
        if len(fixed.faces) == 0:
            raise
        seg = _section_segments(fixed, origin, normal, x_axis, scale, source)
        region = fill(seg, "nonzero", where, caps=close == "caps")
    shape = choose_bodies(region, body, where, name)
    shape.frame = to_mesh_frame(plane_frame(origin, normal, x_axis), scale)
    shape.solid = _solid(mesh)
    return shape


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
    same = point_ids(np.asarray(mesh.vertices, dtype=np.float64))[1]  # welded in 3-D
    geom, size = triangle_union(v2, np.asarray(mesh.faces, dtype=np.int64), where, same_3d=same)
    if geom is None:
        raise InputError(f"{where}: no closed area (every triangle is edge-on)")
    region = region_of(geom, size, {"vertices merged": 0, "short edges dropped": 0}, 0.0, where)
    shape = choose_bodies(region, body, where, name)
    # the plane through the bounding-box centre; seen from the side the normal points to,
    # so a gripper comes in along -normal
    shape.frame = to_mesh_frame(frame, scale)
    shape.approach = -np.asarray(normal, dtype=np.float64)
    shape.solid = _solid(mesh)
    return shape


def _solid(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """The mesh as loaded (``Shape.solid``): vertices (v, 3) and triangles (f, 3)."""
    return (
        np.array(mesh.vertices, dtype=np.float64).reshape(-1, 3),
        np.array(mesh.faces, dtype=np.int64).reshape(-1, 3),
    )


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
