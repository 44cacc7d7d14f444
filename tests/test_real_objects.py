"""Outlines real inputs have: unions of overlapping parts, several bodies, open meshes,
near-duplicate vertices, mesh silhouettes (fcgrasp_builtin.shapes.outlines and meshes).

The real meshes are two of pybullet_data's random_urdfs objects, packaged with the gallery
(blob807.obj as shipped; blob099-top.obj keeps only the upward faces of 099.obj, an open
mesh), and two pybullet_data CAD parts in tests/data (a differential's motor cover, and a
microtaur leg whose silhouette has 29 holes), as shipped; licence:
tests/data/LICENSE-pybullet_data.txt.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
import trimesh
from fcgrasp import ConfigError, InputError, load_config, run_pipeline
from fcgrasp.config import packaged_config_path
from fcgrasp.plugins import lookup
from fcgrasp.polygon import PolygonShape
from fcgrasp_builtin.samplers import uniform
from fcgrasp_builtin.shapes import outlines
from shape_checks import assert_inward


def make(kind: str, **params):
    return lookup("shapes", kind, "object.type").impl(**params)


def polygon_area(loops) -> float:
    """Signed shoelace area of oriented loops (holes clockwise count negative)."""
    return sum(
        float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])) / 2
        for v in loops
    )


def _export(mesh: trimesh.Trimesh, tmp_path: Path, name: str = "part.stl") -> str:
    f = tmp_path / name
    mesh.export(str(f))
    return str(f)


def _union_of_boxes(*boxes: tuple[list[float], list[float]]) -> trimesh.Trimesh:
    """Boxes (extents, centre) concatenated into one mesh without any boolean: overlapping
    watertight parts, as compound CAD exports and the random_urdfs objects are."""
    parts = [
        trimesh.creation.box(extents=e, transform=trimesh.transformations.translation_matrix(c))
        for e, c in boxes
    ]
    return trimesh.util.concatenate(parts)


def test_section_of_overlapping_parts_is_their_union(tmp_path: Path) -> None:
    # a cross of two 4 x 1 bars (area 4 + 4 - 1) and a separate small square far away
    mesh = _union_of_boxes(
        ([4, 1, 1], [0, 0, 0]), ([1, 4, 1], [0, 0, 0]), ([0.5, 0.5, 1], [6, 0, 0])
    )
    f = _export(mesh, tmp_path)
    shape = make("mesh-section", file=f, origin=[0, 0, 0], x_axis=[1, 0, 0])
    (outer,) = shape.vertex_loops()
    assert len(outer) == 12  # the cross's 12 corners: the overlap is merged away
    assert polygon_area(shape.loops()) == pytest.approx(7.0)
    assert "2 bodies, took the largest" in shape.notes[0]
    assert_inward(uniform(shape, 60))
    both = make("mesh-section", file=f, origin=[0, 0, 0], body="all")
    assert both.parts == (1, 1)
    assert polygon_area(both.loops()) == pytest.approx(7.25)
    assert "all taken as one rigid object" in both.notes[0]
    small = make("mesh-section", file=f, origin=[0, 0, 0], body=1)
    assert polygon_area(small.loops()) == pytest.approx(0.25)
    with pytest.raises(InputError, match=r"body 2 does not exist: 2 bodies found"):
        make("mesh-section", file=f, origin=[0, 0, 0], body=2)
    with pytest.raises(ConfigError, match=r"object.body: expected one of largest, all or an"):
        make("mesh-section", file=f, body="biggest")


def test_section_keeps_holes_and_islands_in_them(tmp_path: Path) -> None:
    # a square frame (outer 6, hole 4) made of four overlapping bars, with a rod in the hole
    mesh = _union_of_boxes(
        ([6, 1.2, 1], [0, 2.4, 0]),
        ([6, 1.2, 1], [0, -2.4, 0]),
        ([1.2, 6, 1], [2.4, 0, 0]),
        ([1.2, 6, 1], [-2.4, 0, 0]),
        ([1, 1, 1], [0, 0, 0]),
    )
    f = _export(mesh, tmp_path)
    frame = make("mesh-section", file=f)
    assert frame.parts == (2,)
    assert polygon_area(frame.loops()) == pytest.approx(36 - (6 - 2.4) ** 2)
    both = make("mesh-section", file=f, body="all")
    assert both.parts == (2, 1)  # the rod is an island in the frame's hole
    assert polygon_area(both.loops()) == pytest.approx(36 - 3.6**2 + 1)
    assert_inward(uniform(both, 90, offset=0.3))


def test_origin_defaults_to_the_bounding_box_centre(tmp_path: Path) -> None:
    # a box far from the world origin: a section through (0, 0, 0) would miss it
    box = trimesh.creation.box(
        extents=[2, 2, 2], transform=trimesh.transformations.translation_matrix([5, 5, 5])
    )
    f = _export(box, tmp_path)
    assert polygon_area(make("mesh-section", file=f).loops()) == pytest.approx(4.0)
    # a cone: the centroid plane is lower (wider) than the bounding-box centre plane
    cone = trimesh.creation.cone(radius=1.0, height=2.0, sections=64)
    g = _export(cone, tmp_path, "cone.stl")
    centre = polygon_area(make("mesh-section", file=g, origin="center").loops())
    centroid = polygon_area(make("mesh-section", file=g, origin="centroid").loops())
    assert centroid > centre
    z = float(cone.centroid[2])
    assert centroid == pytest.approx(
        polygon_area(make("mesh-section", file=g, origin=[0, 0, z]).loops())
    )
    with pytest.raises(ConfigError, match="object.origin: expected a list or one of center"):
        make("mesh-section", file=g, origin="middle")


def test_section_repairs_unwelded_seams_and_closes_small_gaps(tmp_path: Path) -> None:
    # each face with its own vertices, moved by up to 1e-5 (an unwelded export): the
    # section's segment ends are near-duplicates and its loops have tiny gaps
    box = trimesh.creation.box(extents=[2.0, 1.0, 1.0])
    tri = box.triangles.copy()
    rng = np.random.default_rng(1)
    tri += rng.uniform(-1e-5, 1e-5, tri.shape)
    soup = trimesh.Trimesh(
        tri.reshape(-1, 3), np.arange(len(tri) * 3).reshape(-1, 3), process=False
    )
    f = tmp_path / "soup.ply"
    soup.export(str(f))
    shape = make("mesh-section", file=str(f), x_axis=[1, 0, 0])
    assert polygon_area(shape.loops()) == pytest.approx(2.0, rel=1e-4)
    (outer,) = shape.vertex_loops()
    # every vertex within the perturbation of the rectangle's boundary
    off = np.minimum(np.abs(np.abs(outer[:, 0]) - 1.0), np.abs(np.abs(outer[:, 1]) - 0.5))
    assert off.max() < 3e-5
    assert any("repaired:" in n and "gaps closed" in n for n in shape.notes)


def test_fill_rules_and_tolerances_on_segments() -> None:
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    inner = square * 0.5 + 0.25
    twice = outlines.segments_of_loops([square, inner])  # both counter-clockwise
    nonzero = outlines.fill(twice, "nonzero", "t")
    evenodd = outlines.fill(twice, "evenodd", "t")
    assert nonzero.bodies[0].area == pytest.approx(1.0)
    assert evenodd.bodies[0].area == pytest.approx(0.75)
    # a loop of area below AREA_TOL * size**2 is dropped
    speck = square * 1e-5 + 3
    tiny = outlines.fill(outlines.segments_of_loops([square, speck]), "nonzero", "t")
    assert len(tiny.bodies) == 1 and tiny.repairs["tiny or sliver loops dropped"] == 1
    with pytest.raises(InputError, match="no closed area"):
        outlines.fill(outlines.segments_of_loops([square[::-1], square]), "nonzero", "t")
    # an open chain with a gap wider than GAP_TOL is an error naming the loose ends
    chain = outlines.segments_of_loops([square], closed=False)
    with pytest.raises(InputError, match="open boundary: 1 loose end"):
        outlines.fill(chain, "nonzero", "t")


def test_a_hole_that_collapses_in_the_vertex_repair_is_dropped() -> None:
    # a union can leave a speck of a hole whose vertices lie closer than VERTEX_TOL: GEOS
    # refuses to shorten such a ring below three points, so the repair drops it instead
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    speck = [(0.5, 0.5), (0.5 + 1e-9, 0.5), (0.5, 0.5 + 1e-9)]
    poly = shapely.Polygon(square, [speck])
    with pytest.raises(shapely.errors.GEOSException):
        shapely.remove_repeated_points(poly, outlines.VERTEX_TOL)
    region = outlines.region_of(poly, 1.0, {"vertices merged": 0}, 0.0, "t")
    assert len(region.bodies) == 1 and len(region.bodies[0].interiors) == 0
    assert region.bodies[0].area == pytest.approx(1.0)


def test_winding_numbers_match_shapely_containment() -> None:
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0, 2 * np.pi, 40))
    r = 1 + 0.4 * rng.uniform(size=40)
    loop = np.stack([r * np.cos(t), r * np.sin(t)], 1)
    pts = rng.uniform(-1.5, 1.5, (500, 2))
    w = outlines.winding_numbers(pts, outlines.segments_of_loops([loop]))
    inside = shapely.contains_xy(shapely.Polygon(loop), pts[:, 0], pts[:, 1])
    assert np.array_equal(w == 1, inside) and set(np.unique(w)) <= {0, 1}


def test_silhouette_of_an_open_sheet_keeps_its_through_hole(tmp_path: Path) -> None:
    # an annulus sheet (no volume, open) tilted out of the projection plane
    ann = trimesh.creation.annulus(r_min=0.5, r_max=1.0, height=0.2, sections=48)
    top = ann.faces[ann.face_normals[:, 2] > 0.5]  # only the upper face: an open sheet
    sheet = trimesh.Trimesh(ann.vertices, top)
    f = _export(sheet, tmp_path)
    shape = make("mesh-silhouette", file=f, normal=[0, 0, 1])
    assert shape.parts == (2,)
    ring = polygon_area(shape.loops())
    assert ring == pytest.approx(math.pi * (1 - 0.25), rel=1e-2)
    # the whole torus from the gallery seen from above: an annulus with its through-hole
    torus = make("mesh-silhouette", file=str(packaged_config_path("gallery/torus.ply")))
    assert torus.parts == (2,)
    assert polygon_area(torus.loops()) == pytest.approx(math.pi * (1.4**2 - 0.6**2), rel=1e-2)
    assert_inward(uniform(torus, 60, offset=0.3))


def test_silhouette_equals_the_union_of_projected_triangles() -> None:
    f = str(packaged_config_path("gallery/blob807.obj"))
    mesh = trimesh.load(f, force="mesh")
    shape = make("mesh-silhouette", file=f, normal=[0, 0, 1], x_axis=[1, 0, 0], body="all")
    # the frame's origin is the bounding-box centre; x along x, y along y
    tri = mesh.triangles[:, :, :2] - mesh.bounds.mean(axis=0)[:2]
    union = shapely.union_all(shapely.polygons(tri))
    assert polygon_area(shape.loops()) == pytest.approx(union.area, rel=1e-9)


DATA = Path(__file__).parent / "data"
REAL_MESHES = {
    "blob807": packaged_config_path("gallery/blob807.obj"),  # 13 overlapping convex parts
    "blob099-top": packaged_config_path("gallery/blob099-top.obj"),  # an open sheet
    "diff_motor_cover": DATA / "pybullet-diff_motor_cover.stl",  # CAD: folded slivers
    "microtaur_leg": DATA / "pybullet-microtaur-fr13_s102_lowerscaled.stl",  # 29 holes
}


def _union_gap(got, want) -> float:
    """Area of the symmetric difference of two shapely geometries, relative to ``want``."""
    return float(got.symmetric_difference(want).area / want.area)


@pytest.mark.parametrize("name", sorted(REAL_MESHES))
def test_triangle_union_of_real_meshes_is_shapely_s_union(name: str) -> None:
    """silhouettes.triangle_union against shapely.union_all of every projected triangle, on
    the mesh as read, an unwelded copy with every other face turned over, and a scene of
    the mesh with smaller copies of itself stacked under it (most of them hidden)."""
    from fcgrasp_builtin.shapes.silhouettes import triangle_union

    mesh = trimesh.load(str(REAL_MESHES[name]), force="mesh")
    v2, faces = mesh.vertices[:, :2] - mesh.bounds.mean(axis=0)[:2], mesh.faces
    want = shapely.union_all(shapely.polygons(v2[faces]))
    got, size = triangle_union(v2, faces, name)
    # the only change allowed is the vertex repair of folded patches (VERTEX_TOL * size)
    assert _union_gap(got, want) < 1e-8
    assert size == pytest.approx(math.hypot(*np.ptp(v2[faces].reshape(-1, 2), axis=0)))
    soup = v2[faces].reshape(-1, 2)
    turned = np.arange(len(soup)).reshape(-1, 3)
    turned[::2] = turned[::2, ::-1]
    assert _union_gap(triangle_union(soup, turned, name)[0], want) < 1e-8
    rng = np.random.default_rng(7)
    copies = [v2] + [v2 * rng.uniform(0.2, 0.6) + rng.uniform(-0.2, 0.2, 2) for _ in range(12)]
    scene_v = np.concatenate(copies)
    scene_f = np.concatenate([faces + k * len(v2) for k in range(len(copies))])
    scene_want = shapely.union_all(shapely.polygons(scene_v[scene_f]))
    assert _union_gap(triangle_union(scene_v, scene_f, name)[0], scene_want) < 1e-8


@pytest.mark.parametrize("turns,steps", [(1.5, 12), (2.5, 90)])
def test_a_patch_that_overlaps_itself_is_filled_by_its_triangles(turns: float, steps: int) -> None:
    # a helicoid ramp: every edge joins two triangles side by side, yet the one patch
    # covers the annulus more than once (small: replaced by its triangles; large: filled
    # by the positive winding of its boundary)
    from fcgrasp_builtin.shapes.silhouettes import FOLDED_AS_TRIANGLES, triangle_union

    t = np.linspace(0, 2 * np.pi * turns, steps + 1)
    inner = np.stack([0.5 * np.cos(t), 0.5 * np.sin(t), t], 1)
    outer = np.stack([np.cos(t), np.sin(t), t], 1)
    v = np.concatenate([inner, outer])
    k = np.arange(steps)
    faces = np.concatenate(
        [np.stack([k, k + steps + 1, k + 1], 1), np.stack([k + 1, k + steps + 1, k + steps + 2], 1)]
    )
    assert (len(faces) <= FOLDED_AS_TRIANGLES) == (steps == 12)
    got, _ = triangle_union(v[:, :2], faces, "helicoid")
    want = shapely.union_all(shapely.polygons(v[:, :2][faces]))
    assert _union_gap(got, want) < 1e-9
    assert got.area == pytest.approx(want.area, rel=1e-12)
    mesh = trimesh.Trimesh(v, faces, process=False)
    from fcgrasp_builtin.shapes.meshes import silhouette_outline

    shape = silhouette_outline(mesh, np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    assert shape.parts == (2,)  # the through-hole is kept
    assert polygon_area(shape.loops()) == pytest.approx(want.area, rel=1e-9)


def test_silhouettes_of_real_meshes_keep_their_holes() -> None:
    # the repaired outline differs from the union of the triangles only by the documented
    # repairs: tiny or sliver holes dropped, touching vertices opened
    for name in ("microtaur_leg", "diff_motor_cover"):
        f = str(REAL_MESHES[name])
        mesh = trimesh.load(f, force="mesh")
        shape = make("mesh-silhouette", file=f, x_axis=[1, 0, 0], body="all")
        loops, parts, polys = shape.loops(), shape.parts, []
        for start, n in zip(np.cumsum((0,) + parts[:-1]), parts, strict=True):
            polys.append(shapely.Polygon(loops[start], loops[start + 1 : start + n]))
        want = shapely.union_all(
            shapely.polygons(mesh.triangles[:, :, :2] - mesh.bounds.mean(0)[:2])
        )
        assert _union_gap(shapely.union_all(polys), want) < 1e-6
        holes = sum(len(g.interiors) for g in shapely.get_parts(want))
        kept = sum(parts) - len(parts)
        assert kept == {"microtaur_leg": 29, "diff_motor_cover": 0}[name] and kept <= holes


@pytest.mark.parametrize(
    "kind,mesh",
    [
        ("mesh-section", "blob807.obj"),
        ("mesh-silhouette", "blob807.obj"),
        ("mesh-silhouette", "blob099-top.obj"),
    ],
)
def test_real_meshes_run_end_to_end(kind: str, mesh: str) -> None:
    """The compound mesh and the open one (upward faces only) through findfg, n = 60."""
    cfg = load_config(packaged_config_path("gallery/i.yaml"))
    cfg["object"] = {"type": kind, "file": str(packaged_config_path(f"gallery/{mesh}"))}
    cfg["contacts"]["count"] = 60
    cfg["closure"] = {"enumerator": "findfg"}
    result = run_pipeline(cfg)
    assert len(result.contacts) == 60 and len(result.grasps) > 0
    assert any("bod" in n for n in result.object_notes)


@pytest.mark.parametrize("kind", ["short", "long"])
def test_candidate_pairs_match_brute_force(kind: str) -> None:
    # short boxes take the sweep; long diagonal ones (overlapping along both axes) the tree
    from fcgrasp.polygon import _candidate_pairs

    rng = np.random.default_rng(5)
    m = 400 if kind == "short" else 1500
    a = rng.uniform(0, 100, (m, 2))
    b = a + rng.uniform(0, 3 if kind == "short" else 80, (m, 2))
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    lo[:7, 1] = hi[:7, 1]  # degenerate (horizontal) boxes too
    i, j = _candidate_pairs(lo, hi)
    got = {(min(p, q), max(p, q)) for p, q in zip(i.tolist(), j.tolist(), strict=True)}
    ii, jj = np.triu_indices(m, 1)
    want = np.all((lo[ii] <= hi[jj]) & (lo[jj] <= hi[ii]), axis=1)
    assert got == set(zip(ii[want].tolist(), jj[want].tolist(), strict=True))


def test_a_long_meander_validates() -> None:
    # 1,500 long parallel stripes joined at alternate ends: every edge overlaps every other
    # along x, so an x sweep alone would visit ~10**7 pairs
    pts = []
    for k in range(1500):
        a, b = (0.0, 2.0 * k), (100.0, 2.0 * k)
        pts += [a, b] if k % 2 == 0 else [b, a]
    outline = shapely.LineString(pts).buffer(0.4, cap_style="flat", join_style="mitre")
    shape = PolygonShape([np.asarray(outline.exterior.coords)])
    assert len(shape.vertex_loops()[0]) == 6000


def test_open_mesh_has_a_silhouette_and_a_capped_section() -> None:
    f = str(packaged_config_path("gallery/blob099-top.obj"))
    full = "/".join(f.split("/")[:-1]) + "/blob807.obj"
    assert make("mesh-silhouette", file=full).parts == (1,)
    top = make("mesh-silhouette", file=f)
    assert polygon_area(top.loops()) > 0
    with pytest.raises(
        InputError, match=r"\(section\): open boundary: \d+ loose end.*the largest gap is"
    ):
        make("mesh-section", file=f, close="none")
    capped = make("mesh-section", file=f)
    assert len(capped.caps()) > 0 and 0 < capped.material_length < capped.perimeter
    assert any("closed across holes" in n for n in capped.notes)


def test_real_icons_fill_by_their_rules() -> None:
    # bootstrap-icons bag-check-fill: even-odd, the handle and the check mark are holes
    bag = make("vector", file=str(DATA / "bootstrap-bag-check-fill.svg"))
    assert bag.parts == (3,)
    assert 0.5 * 14 * 14 < polygon_area(bag.loops()) < 14 * 16  # within its 14 x 16 box
    # simple-icons github: one non-zero subpath, a disc the cat cuts into from below
    cat = make("vector", file=str(DATA / "simple-icons-github.svg"))
    assert cat.parts == (1,)
    area = polygon_area(cat.loops())
    disc = math.pi * 12**2
    assert 0.4 * disc < area < 0.8 * disc
    assert_inward(uniform(cat, 60))


def test_real_icon_whose_holes_touch_its_outline() -> None:
    # simple-icons bmw: after the union, holes touch the outer boundary and each other at
    # vertices; each touch is opened by moving the hole's copy of the vertex into the hole
    bmw = make("vector", file=str(DATA / "simple-icons-bmw.svg"))
    assert any("touching vert" in n for n in bmw.notes)
    assert len(bmw.parts) == 1 and bmw.parts[0] > 1
    assert_inward(uniform(bmw, 60))
    outline = shapely.Polygon(bmw.loops()[0], bmw.loops()[1:])
    assert outline.is_valid and outline.area == pytest.approx(polygon_area(bmw.loops()))


def _dxf_lines(lines: list[tuple[float, float, float, float]]) -> str:
    body = "".join(
        f"0\nLINE\n8\n0\n10\n{x0}\n20\n{y0}\n30\n0.0\n11\n{x1}\n21\n{y1}\n31\n0.0\n"
        for x0, y0, x1, y1 in lines
    )
    return f"0\nSECTION\n2\nENTITIES\n{body}0\nENDSEC\n0\nEOF\n"


def test_dxf_open_chains_are_joined(tmp_path: Path) -> None:
    # a 10 x 4 plate of four LINE entities drawn in any direction, corners 5e-3 apart
    # (5e-4 of the size: within the gap tolerance)
    e = 5e-3
    f = tmp_path / "plate.dxf"
    f.write_text(_dxf_lines([(0, 0, 10, 0), (10, 4, 10, e), (10 - e, 4, 0, 4), (0, e, 0, 4 - e)]))
    shape = make("vector", file=str(f))
    assert polygon_area(shape.loops()) == pytest.approx(40, rel=1e-3)
    assert any("gaps closed" in n for n in shape.notes)
    f.write_text(_dxf_lines([(0, 0, 10, 0), (10, 0, 10, 4), (10, 4, 0, 4)]))
    with pytest.raises(InputError, match="open boundary: 2 loose end"):
        make("vector", file=str(f))
