"""Polygon objects from a vertex list in the config or a CSV file of x,y rows.

    object: {type: polygon, vertices: [[0, 0], [4, 0], [4, 3]], holes: [[[1, 1], ...]]}
    object: {type: polygon, file: outline.csv}

CSV: one ``x,y`` vertex per line; a blank line starts the next loop (the first loop is the
outer boundary, the others holes); ``#`` starts a comment; a first line that is not
numeric (a header) is skipped. Relative paths in a config file are relative to that file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
from fcgrasp import InputError, hookimpl
from fcgrasp.api import PolygonShape, read_input_file
from fcgrasp.options import Finite, Positive, Vec2, checked
from pydantic import Field


def read_csv_loops(path: str | Path) -> list[np.ndarray]:
    """Vertex loops (m, 2) float64 of a CSV file (format in the module docstring)."""
    p = Path(path)
    text = read_input_file(p, "polygon file")
    loops: list[list[tuple[float, float]]] = [[]]
    seen_data = False
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            if loops[-1]:
                loops.append([])
            continue
        fields = [f.strip() for f in line.replace(";", ",").split(",")]
        try:
            if len(fields) != 2:
                raise ValueError
            x, y = float(fields[0]), float(fields[1])
        except ValueError:
            if not seen_data:  # a header line
                seen_data = True
                continue
            raise InputError(f"{p}:{lineno}: expected 'x,y', got {raw.strip()!r}") from None
        seen_data = True
        if not (np.isfinite(x) and np.isfinite(y)):
            raise InputError(f"{p}:{lineno}: vertex is not finite: {raw.strip()!r}")
        loops[-1].append((x, y))
    loops = [loop for loop in loops if loop]
    if not loops:
        raise InputError(f"{p}: polygon file holds no vertices")
    return [np.array(loop, dtype=np.float64) for loop in loops]


@checked("object")
def polygon(
    vertices: Any = None,
    holes: Any = None,
    file: str | None = None,
    label: str = "polygon",
) -> PolygonShape:
    """A polygon, convex or not, with optional holes: ``vertices`` (a list of [x, y]) or
    ``file`` (CSV). ``holes``: a list of vertex lists. Any orientation is accepted.
    ``label`` names the object (in logs and pictures)."""
    if (vertices is None) == (file is None):
        raise InputError("object polygon: give exactly one of 'vertices' or 'file'")
    if file is not None:
        loops: list[Any] = list(read_csv_loops(file))
        source = str(file)
    else:
        loops, source = [vertices], "object.vertices"
    if holes is not None:
        if not isinstance(holes, list | tuple):
            raise InputError("object.holes: expected a list of vertex lists")
        loops += list(holes)
        if file is None:
            source = "object"  # loop 0 = vertices, loop k = holes[k - 1]
    return PolygonShape(loops, name=label, source=source)


@checked("object")
def regular_polygon(
    sides: Annotated[int, Field(ge=3)] = 6,
    r: Positive = 1.0,
    center: Vec2 = (0.0, 0.0),
    phase: Finite = 0.0,
) -> PolygonShape:
    """Regular polygon with ``sides`` vertices on the circle of radius r."""
    t = phase + 2 * np.pi * np.arange(sides) / sides
    c = np.asarray(center, dtype=np.float64)
    v = c + r * np.stack([np.cos(t), np.sin(t)], axis=1)
    return PolygonShape([v], name="regular-polygon", source="object regular-polygon")


polygon.extensions = (".csv",)  # type: ignore[attr-defined]  (hookspecs.FileSource)
polygon.batch_default = True  # type: ignore[attr-defined]


@hookimpl
def register_shapes(register):
    register("polygon", polygon, "vertex list or CSV file, convex or not, optional holes")
    register("regular-polygon", regular_polygon, "regular polygon with n sides")
