"""Shape sources: analytic outlines, polygons (YAML, CSV), SVG/DXF outlines, mesh sections,
the gallery configs, and the errors bad input gets."""

from __future__ import annotations

import importlib.util
import math
from fnmatch import fnmatch
from pathlib import Path

import fcgrasp
import numpy as np
import pytest
import tomllib
import trimesh
import yaml
from fcgrasp import ConfigError, InputError
from fcgrasp._cli import main
from fcgrasp.config import load_config, packaged_config_path
from fcgrasp.pipeline import build_shape, sample_contacts
from fcgrasp.plugins import lookup
from fcgrasp.polygon import PolygonShape
from fcgrasp_builtin.samplers import random as random_sampler
from fcgrasp_builtin.samplers import uniform
from shape_checks import assert_inward

ROOT = Path(__file__).resolve().parents[1]


def make(type_: str, **params):
    return lookup("shapes", type_, "object.type").impl(**params)


def polygon_area(loops) -> float:
    total = 0.0
    for v in loops:
        x, y = v[:, 0], v[:, 1]
        total += float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) / 2
    return total


# -- analytic outlines ----------------------------------------------------------------

ANALYTIC = [
    ("ellipse", {"a": 1.5, "b": 0.5}),
    ("circle", {"r": 2.0, "center": [1.0, -1.0]}),
    ("star", {"a": 0.3, "k": 5}),
    ("superellipse", {"a": 2.0, "b": 0.5, "p": 4.0}),
    ("superellipse", {"a": 1.0, "b": 1.0, "p": 1.5}),
    ("fourier", {"r": 1.0, "cos": [0.0, 0.25], "sin": [0.1, 0.0, 0.12]}),
    ("rounded-rectangle", {"width": 3.0, "height": 1.0, "radius": 0.3}),
]


@pytest.mark.parametrize("type_,params", ANALYTIC)
def test_analytic_contacts_are_on_the_curve_with_inward_unit_normals(type_, params) -> None:
    shape = make(type_, **params)
    c = uniform(shape, 150)
    assert np.allclose(np.hypot(*c.normals.T), 1.0)
    assert_inward(c)
    # the normal is perpendicular to the curve: compare with a finite-difference tangent
    s = (np.arange(150) + 0.3) * shape.perimeter / 150
    h = 1e-6 * shape.perimeter
    p1, _ = shape.at_arclength(s - h)
    p2, _ = shape.at_arclength(s + h)
    _, n = shape.at_arclength(s)
    tangent = (p2 - p1) / np.hypot(*(p2 - p1).T)[:, None]
    assert np.abs(np.einsum("ij,ij->i", tangent, n)).max() < 1e-6
    # arc length is arc length: the points are |ds| apart along the curve
    assert np.allclose(np.hypot(*(p2 - p1).T), 2 * h, rtol=1e-3)


def test_analytic_perimeters_match_closed_forms() -> None:
    assert math.isclose(make("circle", r=2.0).perimeter, 4 * math.pi, rel_tol=1e-10)
    rr = make("rounded-rectangle", width=3.0, height=1.0, radius=0.3)
    assert math.isclose(rr.perimeter, 2 * 2.4 + 2 * 0.4 + 2 * math.pi * 0.3, rel_tol=1e-10)
    assert math.isclose(make("superellipse", a=1, b=1, p=2.0).perimeter, 2 * math.pi, rel_tol=1e-9)
    # ellipse (a, b) = (1, 0.6): Ramanujan's second approximation, error ~1e-11 here
    a, b = 1.0, 0.6
    hh = ((a - b) / (a + b)) ** 2
    ram = math.pi * (a + b) * (1 + 3 * hh / (10 + math.sqrt(4 - 3 * hh)))
    assert math.isclose(make("ellipse", a=a, b=b).perimeter, ram, rel_tol=1e-9)


@pytest.mark.parametrize(
    "type_,params,message",
    [
        ("ellipse", {"a": float("nan")}, "object.a: must be > 0, got float nan"),
        ("ellipse", {"center": [0.0, float("nan")]}, "object.center[1]: expected a finite"),
        ("circle", {"r": -1}, "object.r: must be > 0, got int -1"),
        ("star", {"a": 1.2}, "object.a: must be < 1, got float 1.2"),
        ("star", {"k": 2.5}, "object.k: expected an integer, got float 2.5"),
        ("superellipse", {"p": 1.0}, "object.p: must be > 1, got float 1.0"),
        ("fourier", {"sin": [float("nan")]}, "object.sin[0]: expected a finite number"),
    ],
)
def test_analytic_bad_parameters(type_, params, message) -> None:
    with pytest.raises(ConfigError, match=_re(message)):
        make(type_, **params)


@pytest.mark.parametrize(
    "type_,params,message",
    [
        ("fourier", {"cos": [1.5]}, "must stay positive"),
        ("rounded-rectangle", {"width": 1, "height": 1, "radius": 0.6}, "exceeds half"),
    ],
)
def test_analytic_bad_shapes(type_, params, message) -> None:
    with pytest.raises(InputError, match=f"object {type_}: .*" + _re(message)):
        make(type_, **params)


def _re(text: str) -> str:
    import re

    return re.escape(text)


# -- polygons -----------------------------------------------------------------------


def test_polygon_is_oriented_and_holes_normals_point_into_the_material() -> None:
    cw_outer = [[0, 0], [0, 10], [10, 10], [10, 0]]  # clockwise on purpose
    hole = [[4, 4], [6, 4], [6, 6], [4, 6]]  # counter-clockwise on purpose
    shape = make("polygon", vertices=cw_outer, holes=[hole])
    outer, inner = shape.vertex_loops()
    assert polygon_area([outer]) > 0 and polygon_area([inner]) < 0
    assert polygon_area(shape.loops()) == 100 - 4
    assert np.allclose(shape.centroid(), [5, 5])
    # a point on the hole's left side x = 4: the material is at x < 4
    s_hole = shape.perimeter - 4.0 + 1.0  # the hole's edges come last
    p, n = shape.at_arclength(np.array([s_hole]))
    assert p[0, 0] == 4 or p[0, 1] in (4, 6) or p[0, 0] == 6
    centre_dir = np.array([5.0, 5.0]) - p[0]
    assert float(centre_dir @ n[0]) < 0  # away from the hole's centre
    assert_inward(uniform(shape, 64))


def test_polygon_merges_collinear_vertices_and_closing_duplicate() -> None:
    shape = make("polygon", vertices=[[0, 0], [2, 0], [4, 0], [4, 4], [0, 4], [0, 0]])
    assert len(shape.vertex_loops()[0]) == 4
    assert shape.perimeter == 16


def test_polygon_csv_file_with_header_comment_and_hole(tmp_path: Path) -> None:
    f = tmp_path / "frame.csv"
    f.write_text("x,y\n0,0\n10,0  # corner\n10,10\n0,10\n\n3,3\n3,7\n7,7\n7,3\n")
    shape = make("polygon", file=str(f), label="frame")
    assert shape.name == "frame"
    assert len(shape.vertex_loops()) == 2
    assert polygon_area(shape.loops()) == 100 - 16


def test_polygon_config_file_is_relative_to_the_config(tmp_path: Path) -> None:
    (tmp_path / "tri.csv").write_text("0,0\n4,0\n0,3\n")
    cfg = tmp_path / "tri.yaml"
    cfg.write_text(yaml.safe_dump({"object": {"type": "polygon", "file": "tri.csv"}}))
    resolved = load_config(cfg)
    assert Path(resolved["object"]["file"]) == tmp_path / "tri.csv"
    shape = build_shape(resolved)
    contacts = sample_contacts(resolved, shape)
    assert shape.perimeter == 12 and len(contacts) == resolved["contacts"]["count"]


@pytest.mark.parametrize(
    "params,message",
    [
        ({"vertices": [[0, 0], [2, 2], [2, 0], [0, 2]]}, "self-intersecting: edge 0"),
        ({"vertices": [[0, 0], [4, 0], [4, 4], [2, 0], [0, 4]]}, "self-intersecting"),
        ({"vertices": [[0, 0], [4, 0], [2, 0], [0, 4]]}, "fold back"),
        ({"vertices": [[0, 0], [1, 0]]}, "at least three vertices, got 2"),
        ({"vertices": [[0, 0], [1, 0], [1, 0], [0, 1]]}, "zero-length edge from vertex 1"),
        ({"vertices": [[0, 0], [1, 1], [2, 2]]}, "collinear"),
        ({"vertices": [[0, 0], [1, 0], [float("nan"), 1]]}, "vertex 2 is not finite"),
        ({"vertices": [[0, 0], [1, 0], [1, float("inf")]]}, "vertex 2 is not finite"),
        ({"vertices": "square"}, r"list of \[x, y\] vertices"),
        ({"vertices": [[0, 0], [4, 0], [0, 4]], "file": "x.csv"}, "exactly one of"),
        ({}, "exactly one of"),
        (
            {"vertices": [[0, 0], [4, 0], [4, 4], [0, 4]], "holes": [[[5, 5], [6, 5], [6, 6]]]},
            "loop 1 is not inside the outer boundary",
        ),
        (
            {"vertices": [[0, 0], [4, 0], [4, 4], [0, 4]], "holes": [[[0, 1], [2, 1], [2, 2]]]},
            "loop 0 edge 3 .* meets loop 1 edge 0",
        ),
        (
            {
                "vertices": [[0, 0], [9, 0], [9, 9], [0, 9]],
                "holes": [[[1, 1], [8, 1], [8, 8], [1, 8]], [[3, 3], [5, 3], [5, 5]]],
            },
            "loop 2 lies inside a hole",
        ),
    ],
)
def test_polygon_bad_input(params, message) -> None:
    with pytest.raises(InputError, match=message):
        make("polygon", **params)


@pytest.mark.parametrize(
    "text,message",
    [
        ("", "holds no vertices"),
        ("x,y\n# nothing\n", "holds no vertices"),
        ("0,0\n1,0\nfoo,1\n", r":3: expected 'x,y'"),
        ("0,0\n1,0,5\n0,1\n", r":2: expected 'x,y'"),
        ("0,0\n1,0\nnan,1\n", r":3: vertex is not finite"),
        ("0,0\n2,2\n2,0\n0,2\n", "self-intersecting"),
        ("0,0\n1,0\n", "at least three vertices"),
    ],
)
def test_polygon_csv_bad_input(tmp_path: Path, text: str, message: str) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(InputError, match=f"{_re(str(f))}.*{message}"):
        make("polygon", file=str(f))


def test_polygon_csv_unreadable(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="polygon file not found"):
        make("polygon", file=str(tmp_path / "missing.csv"))
    with pytest.raises(InputError, match="cannot read polygon file"):
        make("polygon", file=str(tmp_path))  # a directory
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(InputError, match="cannot read polygon file"):
        make("polygon", file=str(tmp_path / "bin.csv"))


def test_regular_polygon() -> None:
    hexagon = make("regular-polygon", sides=6, r=1.0)
    assert math.isclose(hexagon.perimeter, 6.0)
    assert len(hexagon.corners()[0]) == 7  # six corners, the first listed again at the end
    with pytest.raises(ConfigError, match=r"object.sides: must be >= 3, got int 2"):
        make("regular-polygon", sides=2)


def test_large_polygon_validation_is_fast_enough() -> None:
    # 20,000 vertices on a circle: the sweep meets only neighbouring edges
    t = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    shape = PolygonShape([np.stack([np.cos(t), np.sin(t)], 1)])
    assert math.isclose(shape.perimeter, 2 * np.pi, rel_tol=1e-6)


# -- vector files -------------------------------------------------------------------

SVG_FRAME = """<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">
<path d="M 10 10 L 90 10 L 90 90 L 10 90 Z M 30 30 L 30 70 L 70 70 L 70 30 Z"/>
</svg>"""


def test_svg_outline_with_hole(tmp_path: Path) -> None:
    f = tmp_path / "frame.svg"
    f.write_text(SVG_FRAME)
    shape = make("vector", file=str(f), scale=0.1)
    assert len(shape.vertex_loops()) == 2
    assert math.isclose(polygon_area(shape.loops()), 64 - 16)
    assert_inward(uniform(shape, 100))
    # SVG's y axis points down: flipped by default
    assert shape.vertex_loops()[0][:, 1].max() == pytest.approx(-1.0)
    assert make("vector", file=str(f), flip_y=False).vertex_loops()[0][:, 1].max() == 90


def test_svg_curves_and_circle_hole_from_the_gallery() -> None:
    shape = make("vector", file=str(packaged_config_path("gallery/key.svg")), scale=0.01)
    assert len(shape.vertex_loops()) == 2
    # area of head (circle r 0.4 minus the overlap with the shaft) + shaft + teeth - hole
    head = math.pi * 0.16
    seg = 0.16 * math.acos(0.387298 / 0.4) - 0.387298 * math.sqrt(0.16 - 0.387298**2)
    rect = (2.0 - 0.887298) * 0.2
    expected = head - seg + rect + 0.15 * 0.15 + 0.15 * 0.10 - math.pi * 0.15**2
    assert polygon_area(shape.loops()) == pytest.approx(expected, rel=3e-3)


def test_dxf_outline(tmp_path: Path) -> None:
    svg = tmp_path / "plate.svg"
    svg.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 5 0 L 5 3 L 0 3 Z '
        'M 1 1 L 2 1 L 2 2 Z"/></svg>'
    )
    path = trimesh.load_path(str(svg))
    f = tmp_path / "plate.dxf"
    path.export(str(f))
    shape = make("vector", file=str(f))
    assert polygon_area(shape.loops()) == pytest.approx(15 - 0.5)


def test_vector_several_bodies_largest_by_default(tmp_path: Path) -> None:
    f = tmp_path / "two.svg"
    f.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 10 0 L 10 10 L 0 10 Z"/>'
        '<path d="M 20 0 L 24 0 L 24 4 Z"/></svg>'
    )
    largest = make("vector", file=str(f))
    assert polygon_area(largest.loops()) == 100
    assert "2 bodies, took the largest" in largest.notes[0]
    assert polygon_area(make("vector", file=str(f), body=1).loops()) == 8
    both = make("vector", file=str(f), body="all")
    assert both.parts == (1, 1) and polygon_area(both.loops()) == 108
    with pytest.raises(InputError, match="body 2 does not exist: 2 bodies found"):
        make("vector", file=str(f), body=2)


def test_svg_fill_rules_overlaps_and_unclosed_subpaths(tmp_path: Path) -> None:
    def svg(body: str) -> str:
        f = tmp_path / "t.svg"
        f.write_text(f'<svg xmlns="http://www.w3.org/2000/svg">{body}</svg>')
        return str(f)

    same_way = "M 0 0 L 10 0 L 10 10 L 0 10 Z M 3 3 L 7 3 L 7 7 L 3 7 Z"
    assert polygon_area(make("vector", file=svg(f'<path d="{same_way}"/>')).loops()) == 100
    evenodd = make("vector", file=svg(f'<path fill-rule="evenodd" d="{same_way}"/>'))
    assert evenodd.parts == (2,) and polygon_area(evenodd.loops()) == 100 - 16
    styled = svg(f'<g style="fill-rule:evenodd"><path d="{same_way}"/></g>')
    assert polygon_area(make("vector", file=styled).loops()) == 84
    assert polygon_area(make("vector", file=styled, fill_rule="nonzero").loops()) == 100
    # overlapping subpaths and elements merge; a subpath without Z is filled as closed
    overlap = svg(
        '<path d="M 0 0 L 4 0 L 4 1 L 0 1 M 1 -1 L 2 -1 L 2 3 L 1 3"/>'
        '<rect x="3" y="0" width="2" height="1"/><circle cx="9" cy="9" r="1" fill="none"/>'
    )
    shape = make("vector", file=overlap, flip_y=False)
    assert shape.parts == (1,) and polygon_area(shape.loops()) == 4 + 4 - 1 + 1
    assert_inward(uniform(shape, 40))
    # a bow tie fills two triangles that touch at a point: one body, or both with the
    # smaller one's copy of the point moved into it
    bow = svg('<path d="M 0 0 L 10 10 L 10 0 L 0 10 Z"/>')
    assert polygon_area(make("vector", file=bow).loops()) == 25
    both = make("vector", file=bow, body="all")
    assert both.parts == (1, 1) and polygon_area(both.loops()) == pytest.approx(50, rel=1e-5)
    assert any("1 touching vertex opened" in n for n in both.notes)


@pytest.mark.parametrize(
    "name,content,message",
    [
        ("empty.svg", "", "the file is empty"),
        ("blank.svg", '<svg xmlns="http://www.w3.org/2000/svg"></svg>', "no filled area"),
        (
            "strokes.svg",
            '<svg xmlns="http://www.w3.org/2000/svg"><path fill="none" d="M 0 0 L 1 1"/></svg>',
            "no filled area",
        ),
        (
            "line.svg",
            '<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 10 0 L 20 0"/></svg>',
            "no closed area",
        ),
        ("broken.svg", "<svg <path", "cannot parse SVG"),
        ("shape.eps", "%!PS", "unsupported vector file type"),
    ],
)
def test_vector_bad_input(tmp_path: Path, name: str, content: str, message: str) -> None:
    f = tmp_path / name
    f.write_text(content)
    with pytest.raises(InputError, match=f"{_re(str(f))}.*{message}"):
        make("vector", file=str(f))


def test_vector_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="vector file not found"):
        make("vector", file=str(tmp_path / "none.svg"))


# -- mesh cross-sections --------------------------------------------------------------


def test_mesh_section_of_a_box_is_its_rectangle(tmp_path: Path) -> None:
    f = tmp_path / "box.stl"
    trimesh.creation.box(extents=[4.0, 2.0, 4.0]).export(str(f))
    shape = make(
        "mesh-section", file=str(f), origin=[0, 0, 0.1], normal=[0, 0, 1], x_axis=[1, 0, 0]
    )
    (outer,) = shape.vertex_loops()
    assert np.allclose(np.sort(np.abs(outer), axis=0)[-1], [2.0, 1.0])
    assert polygon_area(shape.loops()) == pytest.approx(8.0)
    # a plane tilted about the x axis: the y extent grows by 1 / cos(30 deg)
    n = [0, math.sin(math.pi / 6), math.cos(math.pi / 6)]
    tilted = make("mesh-section", file=str(f), normal=n, x_axis=[1, 0, 0])
    assert polygon_area(tilted.loops()) == pytest.approx(8.0 / math.cos(math.pi / 6))


def test_mesh_section_with_hole_from_the_gallery_torus() -> None:
    torus = str(packaged_config_path("gallery/torus.ply"))
    ring = make("mesh-section", file=torus, normal=[0, 0, 1])
    assert len(ring.vertex_loops()) == 2
    # polygonal torus (64 sections): the annulus between radii 0.6 and 1.4, slightly less
    assert polygon_area(ring.loops()) == pytest.approx(math.pi * (1.4**2 - 0.6**2), rel=5e-3)
    assert_inward(uniform(ring, 80, offset=0.3))


@pytest.mark.parametrize(
    "case,message",
    [
        (
            "miss",
            r"misses the mesh: along the normal the plane is at 3 and the mesh lies "
            r"from -0.5 to 0.5",
        ),
        ("open", r"open boundary: 1 loose end.*; the largest gap is 1\b"),
        ("empty", "the file is empty"),
        ("garbage", "cannot read mesh|no triangles"),
        ("missing", "mesh file not found"),
        ("zero-normal", r"object.normal: must not be zero"),
        ("nan-origin", r"object.origin\[1\]: expected a finite number"),
    ],
)
def test_mesh_section_bad_input(tmp_path: Path, case: str, message: str) -> None:
    f = tmp_path / "part.stl"
    box = trimesh.creation.box(extents=[1.0, 1.0, 1.0])
    params: dict = {"file": str(f), "normal": [0, 0, 1]}
    if case == "open":  # a box missing its faces on the x = 0.5 side: the section is open
        keep = ~np.all(box.vertices[box.faces][:, :, 0] > 0.49, axis=1)
        box = trimesh.Trimesh(box.vertices, box.faces[keep], process=False)
        params["close"] = "none"  # the strict behaviour; the default closes it (below)
    if case == "miss":
        params["origin"] = [0, 0, 3.0]
    if case == "zero-normal":
        params["normal"] = [0, 0, 0]
    if case == "nan-origin":
        params["origin"] = [0, float("nan"), 0]
    box.export(str(f))
    if case == "empty":
        f.write_bytes(b"")
    if case == "garbage":
        f.write_bytes(b"solid nonsense\nfacet what\n")
    if case == "missing":
        f.unlink()
    if message.startswith("object."):  # the declared option types, before the file is read
        with pytest.raises(ConfigError, match=message):
            make("mesh-section", **params)
        return
    with pytest.raises(InputError, match=f"{_re(str(f))}.*({message})"):
        make("mesh-section", **params)


def test_open_mesh_section_is_closed_by_a_cap_that_gets_no_contact(tmp_path: Path) -> None:
    # the unit box without its two faces on x = 0.5: the section is a U closed by a cap
    f = tmp_path / "open.stl"
    box = trimesh.creation.box(extents=[1.0, 1.0, 1.0])
    keep = ~np.all(box.vertices[box.faces][:, :, 0] > 0.49, axis=1)
    trimesh.Trimesh(box.vertices, box.faces[keep], process=False).export(str(f))
    shape = make("mesh-section", file=str(f), normal=[0, 0, 1], x_axis=[1, 0, 0])
    assert polygon_area(shape.loops()) == pytest.approx(1.0, rel=1e-12)
    caps = shape.caps()
    assert len(caps) == 1 and caps[0, 1] - caps[0, 0] == pytest.approx(1.0, rel=1e-12)
    assert shape.material_length == pytest.approx(3.0, rel=1e-12)
    assert any("1 cap(s), 25.0% of the outline" in n for n in shape.notes)
    # the cap lies on x = 0.5 (the plane's x is the mesh's x): no contact there
    for c in (uniform(shape, 101), random_sampler(shape, 101, seed=3)):
        assert np.all(c.points[:, 0] < 0.5 - 1e-9)
        assert_inward(c)
    p = uniform(shape, 30, offset=0.5).points  # evenly spread on the 3 material sides
    on = [np.isclose(p[:, 1], -0.5), np.isclose(p[:, 0], -0.5), np.isclose(p[:, 1], 0.5)]
    assert [int(np.count_nonzero(m)) for m in on] == [10, 10, 10]


# -- the gallery ----------------------------------------------------------------------


def test_gallery_has_eleven_runnable_configs_and_valid_contacts() -> None:
    configs = sorted(packaged_config_path("gallery").glob("*.yaml"))
    assert [c.stem for c in configs] == list("abcdefghijk")
    kinds = set()
    for path in configs:
        cfg = load_config(path)
        assert cfg["contacts"]["count"] == 200 and cfg["fans"]["friction"] == "1120/6351"
        contacts = sample_contacts(cfg, build_shape(cfg))  # the pipeline's first two stages
        kinds.add(cfg["object"]["type"])
        assert len(contacts) == 200, path.name
        # the two bodies of (j) are 4e-4 apart (3e-5 of its size) in places: a small step
        # there (not on the analytic outlines, whose display loops are polylines)
        assert_inward(contacts, rel_step=1e-5 if path.stem == "j" else 1e-3)
        if cfg["contacts"]["sampler"] == "lattice":
            assert np.all(contacts.points == np.round(contacts.points))
            assert np.all(contacts.normals == np.round(contacts.normals))
    assert {"polygon", "vector", "mesh-section", "mesh-silhouette"} <= kinds
    assert any(len(load_config(p)["object"].get("holes", [])) for p in configs)


def test_gallery_config_runs_through_the_pipeline() -> None:
    cfg = load_config(packaged_config_path("gallery/g.yaml"))
    cfg["contacts"]["count"] = 24  # small, for the brute-force default enumerator
    result = fcgrasp.run_pipeline(cfg)
    assert len(result.contacts) == 24
    w = result.fans.wrenches
    assert np.all(w == np.round(w))  # lattice contacts + "p/q": exact integer wrenches
    exact = fcgrasp.test_grasps(result.fans, result.grasps.triples, "exact")
    assert exact.all()


def test_gallery_files_are_packaged() -> None:
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = data["tool"]["setuptools"]["package-data"]["fcgrasp.configs.gallery"]
    for f in (ROOT / "configs" / "gallery").iterdir():
        assert any(fnmatch(f.name, g) for g in globs), f"{f.name} is not covered by package-data"


def test_gallery_picture_renders(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    spec = importlib.util.spec_from_file_location("gallery", ROOT / "docs/scripts/gallery.py")
    gallery = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gallery)

    out = gallery.render_config(
        load_config(packaged_config_path("gallery/c.yaml")), tmp_path / "c.png"
    )
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_reports_bad_object_in_one_line(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # the CLI logs every run under ./runs
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(
        yaml.safe_dump(
            {"object": {"type": "polygon", "vertices": [[0, 0], [2, 2], [2, 0], [0, 2]]}}
        )
    )
    assert main(["run", str(cfg)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "self-intersecting" in err
