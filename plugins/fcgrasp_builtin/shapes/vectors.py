"""Outlines from 2-D vector files (SVG, DXF) through ``trimesh.path``.

    object: {type: vector, file: part.svg, scale: 0.01, body: 0}

Curves (arcs, Beziers) are discretised by trimesh into polylines; every path must be
closed. Nested loops become an outer boundary and its holes; a file holding several
separate bodies needs ``body:`` (0 = the largest). SVG's y axis points down: ``flip_y``
(default true for SVG) mirrors it so the object looks as in an SVG viewer.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from fcgrasp import InputError, hookimpl
from fcgrasp.errors import read_input_file
from fcgrasp.options import NonNegativeInt, Positive, checked
from fcgrasp.polygon import PolygonShape, split_bodies

VECTOR_TYPES = ("svg", "dxf")


def polygon_from_path(path: Any, source: str, name: str, body: int | None) -> PolygonShape:
    """The PolygonShape of a trimesh ``Path2D``'s closed loops (one body of them)."""
    if len(path.entities) == 0:
        raise InputError(f"{source}: no outline in the file")
    if len(path.dangling):
        raise InputError(
            f"{source}: open path: {len(path.dangling)} of {len(path.entities)} entities do "
            "not form a closed loop"
        )
    loops = []
    for loop in path.discrete:
        loop = np.asarray(loop, dtype=np.float64)
        keep = np.r_[True, np.any(loop[1:] != loop[:-1], axis=1)]  # repeated points
        loops.append(loop[keep])
    bodies = split_bodies(loops, source)
    if body is None:
        if len(bodies) > 1:
            raise InputError(
                f"{source}: {len(bodies)} separate bodies; choose one with object.body "
                f"(0 = the largest .. {len(bodies) - 1})"
            )
        body = 0
    if isinstance(body, bool) or not isinstance(body, int) or not 0 <= body < len(bodies):
        raise InputError(f"{source}: body must be an integer in 0..{len(bodies) - 1}, got {body!r}")
    return PolygonShape(bodies[body], name=name, source=source)


@checked("object")
def vector(
    file: str,
    scale: Positive = 1.0,
    flip_y: bool | None = None,
    body: NonNegativeInt | None = None,
) -> PolygonShape:
    """The outline in an SVG or DXF file, scaled by ``scale``."""
    import trimesh

    p = Path(file)
    kind = p.suffix.lower().lstrip(".")
    if kind not in VECTOR_TYPES:
        raise InputError(f"{p}: unsupported vector file type {p.suffix!r} (use .svg or .dxf)")
    data = read_input_file(p, "vector file", binary=True)
    if not data.strip():
        raise InputError(f"{p}: the file is empty")
    import io

    try:
        path = trimesh.load_path(io.BytesIO(data), file_type=kind)
    except Exception as exc:  # trimesh raises many types for malformed files
        raise InputError(f"{p}: cannot parse {kind.upper()}: {exc}".replace("\n", " ")) from None
    if len(getattr(path, "entities", ())) == 0 or not hasattr(path, "dangling"):
        raise InputError(f"{p}: no 2-D outline in the file")
    if flip_y is None:
        flip_y = kind == "svg"
    m = np.diag([scale, -scale if flip_y else scale, 1.0])
    path = path.copy()
    path.apply_transform(m)
    return polygon_from_path(path, str(p), p.stem, body)


@hookimpl
def register_shapes(register):
    register("vector", vector, "closed outline of an SVG or DXF file (trimesh.path)")
