"""Outlines from 2-D vector files: the filled area of an SVG, the closed loops of a DXF.

    object: {type: vector, file: logo.svg, scale: 0.01, body: largest}

SVG: every filled element (``path``, ``rect``, ``circle``, ``ellipse``, ``polygon``,
``polyline``; not those in ``defs``, ``clipPath``, ``mask``, ``symbol`` or with
``fill="none"``) is filled as a renderer fills it: each subpath closed (with or without
``Z``), overlaps and holes resolved by the element's ``fill-rule`` (``nonzero``, the
default, or ``evenodd``; attribute, ``style`` or inherited), with its ``transform``s. The
outline is the union of the elements (a white shape painted over is paint too: draw a
hole as a subpath). Bezier curves become ``CURVE_POINTS`` points, arcs and circles
``CIRCLE_POINTS`` per full turn.
SVG's y axis points down: ``flip_y`` (default true for SVG) mirrors it so the object looks
as in a viewer.

DXF (read by ``trimesh.load_path``): the entities' polylines, filled by the even-odd rule
(``fill_rule`` may say ``nonzero``), which is how CAD hatching alternates between nested
loops; ends of open chains within the gap tolerance are joined.

Both then go through the repairs and the ``body`` policy of ``outlines`` (largest, all,
or an index by decreasing area).
"""

from __future__ import annotations

import io
import re
from pathlib import Path
from typing import Any, Literal

import numpy as np
from fcgrasp import InputError, hookimpl
from fcgrasp.api import PolygonShape, read_input_file
from fcgrasp.options import NonNegativeInt, Positive, checked

from .outlines import (
    choose_bodies,
    fill_geometry,
    geometry_errors,
    region_of,
    segments_of_loops,
    size_of,
)

VECTOR_TYPES = ("svg", "dxf")
CURVE_POINTS = 16  # points per Bezier segment
CIRCLE_POINTS = 96  # points per full turn of an arc, circle or ellipse
SVG_SHAPES = ("path", "rect", "circle", "ellipse", "polygon", "polyline")
NOT_RENDERED = ("defs", "clipPath", "mask", "symbol", "marker", "pattern", "title", "metadata")


def _local(tag: Any) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _style(element: Any, key: str) -> str | None:
    """A presentation property of the element or its nearest ancestor that sets it."""
    while element is not None:
        style = element.attrib.get("style", "")
        m = re.search(rf"(?:^|;)\s*{key}\s*:\s*([^;]+)", style)
        if m:
            return m.group(1).strip()
        if key in element.attrib:
            return element.attrib[key].strip()
        element = element.getparent()
    return None


def _bezier(ctrl: np.ndarray) -> np.ndarray:
    """CURVE_POINTS points (after the start) of the Bezier curve with control points (k, 2),
    evenly spaced in the parameter (Bernstein form)."""
    from math import comb

    n = len(ctrl) - 1
    t = np.linspace(0.0, 1.0, CURVE_POINTS + 1)[1:, None]
    i = np.arange(n + 1)[None, :]
    basis = np.array([comb(n, k) for k in range(n + 1)]) * t**i * (1 - t) ** (n - i)
    return basis @ ctrl


def _xy(z: complex) -> list[float]:
    return [z.real, z.imag]


def _path_subpaths(d: str) -> list[np.ndarray]:
    """The subpaths of SVG path data as polylines (m, 2); each is filled as if closed."""
    from svg.path import Arc, Close, CubicBezier, Line, Move, QuadraticBezier, parse_path

    subpaths: list[list[Any]] = []
    for seg in parse_path(d):
        if isinstance(seg, Move):
            subpaths.append([np.array([_xy(seg.end)])])
            continue
        if not subpaths:
            subpaths.append([np.array([_xy(seg.start)])])
        if isinstance(seg, Line | Close):
            subpaths[-1].append(np.array([_xy(seg.end)]))
        elif isinstance(seg, CubicBezier):
            ctrl = np.array([_xy(seg.start), _xy(seg.control1), _xy(seg.control2), _xy(seg.end)])
            subpaths[-1].append(_bezier(ctrl))
        elif isinstance(seg, QuadraticBezier):
            subpaths[-1].append(_bezier(np.array([_xy(seg.start), _xy(seg.control), _xy(seg.end)])))
        elif isinstance(seg, Arc) and getattr(seg, "delta", None) is None:
            subpaths[-1].append(np.array([_xy(seg.end)]))  # a zero radius: a straight line
        elif isinstance(seg, Arc):
            k = max(2, int(np.ceil(abs(seg.delta) / 360.0 * CIRCLE_POINTS)))
            t = np.linspace(0.0, 1.0, k + 1)[1:]
            subpaths[-1].append(np.array([_xy(seg.point(float(u))) for u in t]))
        else:  # pragma: no cover - svg.path has no other segment types
            subpaths[-1].append(np.array([_xy(seg.end)]))
    return [np.concatenate(parts) for parts in subpaths]


def _num(element: Any, key: str, default: float = 0.0) -> float:
    raw = element.attrib.get(key)
    if raw is None:
        return default
    m = re.match(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)", raw)
    if not m:
        raise ValueError(f"{key}={raw!r} is not a number")
    return float(m.group(1))


def _shape_subpaths(kind: str, element: Any) -> list[np.ndarray]:
    if kind == "path":
        return _path_subpaths(element.attrib.get("d", ""))
    if kind in ("polygon", "polyline"):
        raw = element.attrib.get("points", "").replace(",", " ").split()
        v = np.array([float(x) for x in raw[: len(raw) // 2 * 2]]).reshape(-1, 2)
        return [v]
    if kind == "rect":
        x, y = _num(element, "x"), _num(element, "y")
        w, h = _num(element, "width"), _num(element, "height")
        return [np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]])]
    cx, cy = _num(element, "cx"), _num(element, "cy")
    if kind == "circle":
        rx = ry = _num(element, "r")
    else:
        rx, ry = _num(element, "rx"), _num(element, "ry")
    t = np.linspace(0, 2 * np.pi, CIRCLE_POINTS, endpoint=False)
    return [np.stack([cx + rx * np.cos(t), cy + ry * np.sin(t)], axis=1)]


def svg_filled_segments(data: bytes, source: str) -> list[tuple[np.ndarray, str]]:
    """Per filled SVG element: its directed, transformed subpath segments and fill rule."""
    from lxml import etree
    from trimesh.path.exchange.svg_io import element_transform

    try:
        tree = etree.fromstring(data, parser=etree.XMLParser(huge_tree=True))
    except etree.XMLSyntaxError as exc:
        raise InputError(f"{source}: cannot parse SVG: {exc}") from None
    out = []
    for element in tree.iter():
        kind = _local(element.tag)
        if kind not in SVG_SHAPES:
            continue
        if any(_local(a.tag) in NOT_RENDERED for a in element.iterancestors()):
            continue
        if (_style(element, "fill") or "black") == "none":
            continue
        if (_style(element, "display") or "") == "none":
            continue
        rule = _style(element, "fill-rule") or "nonzero"
        if rule not in ("nonzero", "evenodd"):
            rule = "nonzero"  # the SVG default for an unknown value
        try:
            loops = _shape_subpaths(kind, element)
            matrix = element_transform(element)
        except (ValueError, IndexError, KeyError) as exc:
            raise InputError(f"{source}: cannot parse SVG {kind}: {exc}") from None
        loops = [v @ matrix[:2, :2].T + matrix[:2, 2] for v in loops if len(v) >= 3]
        seg = segments_of_loops(loops)
        if len(seg):
            out.append((seg, rule))
    return out


def dxf_segments(data: bytes, source: str) -> np.ndarray:
    """The directed segments of every entity polyline of a DXF file (trimesh.load_path)."""
    import trimesh

    try:
        path = trimesh.load_path(io.BytesIO(data), file_type="dxf")
    except Exception as exc:  # trimesh raises many types for malformed files
        raise InputError(f"{source}: cannot parse DXF: {exc}".replace("\n", " ")) from None
    if len(getattr(path, "entities", ())) == 0:
        raise InputError(f"{source}: no 2-D outline in the file")
    lines = [np.asarray(e.discrete(path.vertices), dtype=np.float64) for e in path.entities]
    return segments_of_loops([v[:, :2] for v in lines if len(v) >= 2], closed=False)


@checked("object")
def vector(
    file: str,
    scale: Positive = 1.0,
    flip_y: bool | None = None,
    body: Literal["largest", "all"] | NonNegativeInt | None = "largest",
    fill_rule: Literal["nonzero", "evenodd"] | None = None,
) -> PolygonShape:
    """The filled outline of an SVG or DXF file, scaled by ``scale`` (module docstring).
    ``fill_rule`` overrides the file's (SVG) or the even-odd default (DXF)."""
    import shapely

    p = Path(file)
    source = str(p)
    kind = p.suffix.lower().lstrip(".")
    if kind not in VECTOR_TYPES:
        raise InputError(f"{p}: unsupported vector file type {p.suffix!r} (use .svg or .dxf)")
    data = read_input_file(p, "vector file", binary=True)
    if not data.strip():
        raise InputError(f"{p}: the file is empty")
    if flip_y is None:
        flip_y = kind == "svg"
    m = np.array([scale, -scale if flip_y else scale])
    if kind == "svg":
        elements = svg_filled_segments(data, source)
        if not elements:
            raise InputError(f"{source}: no filled area (no filled path or shape in the SVG)")
        elements = [(seg * m, fill_rule or rule) for seg, rule in elements]
    else:
        elements = [(dxf_segments(data, source) * m, fill_rule or "evenodd")]
    with geometry_errors(source):
        size = size_of(np.concatenate([seg for seg, _ in elements]))
        pieces, repairs, gap = [], {}, 0.0
        for seg, rule in elements:
            # SVG subpaths are closed by construction; DXF chains may need their gaps closed
            geom, rep, g = fill_geometry(
                seg, rule, source, gaps="directed" if kind == "svg" else "undirected", size=size
            )
            if geom is not None:
                pieces.append(geom)
            for key, v in rep.items():
                repairs[key] = repairs.get(key, 0) + v
            gap = max(gap, g)
        if not pieces:
            raise InputError(f"{source}: no closed area")
        geom = pieces[0] if len(pieces) == 1 else shapely.union_all(pieces)
        region = region_of(geom, size, repairs, gap, source)
        return choose_bodies(region, body, source, p.stem)


vector.extensions = (".svg", ".dxf")  # type: ignore[attr-defined]  (hookspecs.FileSource)
vector.batch_default = True  # type: ignore[attr-defined]


@hookimpl
def register_shapes(register):
    register("vector", vector, "filled outline of an SVG or DXF file (fill rules, unions)")
