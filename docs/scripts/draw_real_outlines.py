"""docs/img/real-*.png: raw input loops next to the outline fcgrasp builds from them.

    .venv/bin/python docs/scripts/draw_real_outlines.py [OUTDIR [FIGURE ...]]

Left: what the file gives (the section segments of every part, the projected triangles,
the SVG subpaths), each loop or triangle in its own colour. Right: the repaired outline
(PolygonShape loops: outer boundaries dark, holes red), as every later stage sees it.
Inputs: the gallery's real meshes, the real SVGs and the kuka iiwa link in tests/data
(real-capped.png: an open mesh's section closed across its holes, the caps dashed).
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import matplotlib
import numpy as np
import trimesh

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from fcgrasp.api import cap_pieces, packaged_config_path
from fcgrasp_builtin.shapes.meshes import mesh_section, mesh_silhouette, plane_frame  # noqa: E402
from fcgrasp_builtin.shapes.vectors import svg_filled_segments, vector  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def raw_section(file: str) -> list[np.ndarray]:
    """The section loops trimesh finds, part by part (mesh.split), in the shape's frame."""
    mesh = trimesh.load(file, force="mesh")
    o, n = mesh.bounds.mean(axis=0), np.array([0.0, 0.0, 1.0])
    frame = plane_frame(o, n, np.array([1.0, 0.0, 0.0]))
    loops = []
    for part in mesh.split(only_watertight=False):
        sec = part.section(plane_origin=o, plane_normal=n)
        if sec is None:
            continue
        planar, _ = sec.to_2D(to_2D=frame)
        loops += [np.asarray(v) for v in planar.discrete]
    return loops


def draw_outline(ax, shape, title: str) -> None:
    first = np.cumsum((0, *shape.parts))[:-1]
    for k, v in enumerate(shape.loops()):
        c = np.vstack([v, v[:1]])
        outer = k in set(first.tolist())
        ax.fill(c[:, 0], c[:, 1], color="0.85" if outer else "white", zorder=1 if outer else 2)
        ax.plot(c[:, 0], c[:, 1], color="0.15" if outer else "tab:red", lw=1.2, zorder=3)
    ax.set_title(title, fontsize=9)


def fit_titles(fig, axes, gap: float = 12.0) -> None:
    """Break the titles of side-by-side axes into 2, 3, ... balanced lines until no two
    come within ``gap`` pixels (an equal-aspect panel of a tall object is narrower than
    its title)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    texts = [" ".join(ax.title.get_text().split()) for ax in axes]
    for lines in range(1, 6):
        for ax, text in zip(axes, texts, strict=True):
            width = max(12, -(-len(text) // lines) + 2)
            ax.set_title(textwrap.fill(text, width), fontsize=ax.title.get_fontsize())
        canvas.draw()
        r = canvas.get_renderer()
        boxes = [ax.title.get_window_extent(r).padded(gap / 2) for ax in axes]
        if not any(a.overlaps(b) for a, b in zip(boxes, boxes[1:], strict=False)):
            return


def finish(fig, axes, out: Path) -> Path:
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_axis_off()
    fig.tight_layout()
    fit_titles(fig, axes)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return out


def section_figure(outdir: Path) -> Path:
    f = str(packaged_config_path("gallery/blob807.obj"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(6.4, 4.2))
    colours = plt.cm.tab10.colors
    loops = raw_section(f)
    for k, v in enumerate(loops):
        c = np.vstack([v, v[:1]])
        a.plot(c[:, 0], c[:, 1], color=colours[k % 10], lw=1.2)
    a.set_title(f"raw: {len(loops)} section loops, one per convex part", fontsize=9)
    shape = mesh_section(f, x_axis=[1, 0, 0], body="all")
    draw_outline(b, shape, f"outline: union, {len(shape.parts)} bodies (body: all)")
    return finish(fig, (a, b), outdir / "real-section.png")


def silhouette_figure(outdir: Path) -> Path:
    f = str(packaged_config_path("gallery/blob099-top.obj"))
    mesh = trimesh.load(f, force="mesh")
    frame = plane_frame(mesh.bounds.mean(axis=0), np.array([0.0, 0.0, 1.0]), np.eye(3)[0])
    v2 = (mesh.vertices @ frame[:3, :3].T + frame[:3, 3])[:, :2]
    fig, (a, b) = plt.subplots(1, 2, figsize=(6.4, 4.2))
    for t in v2[mesh.faces]:
        c = np.vstack([t, t[:1]])
        a.fill(c[:, 0], c[:, 1], alpha=0.25, color="tab:blue", lw=0)
        a.plot(c[:, 0], c[:, 1], color="tab:blue", lw=0.4)
    a.set_title(f"raw: {len(mesh.faces)} projected triangles (open mesh)", fontsize=9)
    shape = mesh_silhouette(f, x_axis=[1, 0, 0])
    draw_outline(b, shape, f"silhouette: {sum(len(v) for v in shape.loops())} vertices")
    return finish(fig, (a, b), outdir / "real-silhouette.png")


def svg_figure(outdir: Path) -> Path:
    files = ["bootstrap-bag-check-fill.svg", "simple-icons-github.svg"]
    fig, axes = plt.subplots(1, 4, figsize=(10.4, 3.0))
    colours = plt.cm.tab10.colors
    for col, name in enumerate(files):
        f = ROOT / "tests" / "data" / name
        a, b = axes[2 * col], axes[2 * col + 1]
        elements = svg_filled_segments(f.read_bytes(), str(f))
        k = 0
        for seg, _rule in elements:
            # subpaths: consecutive segments whose ends meet
            breaks = np.nonzero(np.any(seg[1:, 0] != seg[:-1, 1], axis=1))[0] + 1
            for piece in np.split(seg, breaks):
                p = np.vstack([piece[:, 0], piece[-1:, 1]]) * [1, -1]
                a.plot(p[:, 0], p[:, 1], color=colours[k % 10], lw=1.0)
                k += 1
        a.set_title(f"raw: {k} subpaths ({elements[0][1]})", fontsize=9)
        draw_outline(b, vector(str(f)), "filled outline")
    return finish(fig, axes, outdir / "real-svg.png")


def capped_figure(outdir: Path) -> Path:
    """An open CAD mesh's section (kuka iiwa link 7, normal x): the open curves the cut
    gives, and the outline closed across the holes, its caps dashed (not material)."""
    f = str(ROOT / "tests" / "data" / "pybullet-kuka_iiwa-link_7.stl")
    mesh = trimesh.load(f, force="mesh")
    o, n = mesh.bounds.mean(axis=0), np.array([1.0, 0.0, 0.0])
    frame = plane_frame(o, n, np.array([0.0, 1.0, 0.0]))
    lines = trimesh.intersections.mesh_plane(mesh, n, o)
    seg = (lines @ frame[:3, :3].T + frame[:3, 3])[..., :2]
    fig, (a, b) = plt.subplots(1, 2, figsize=(6.4, 4.2))
    for p in seg:
        a.plot(p[:, 0], p[:, 1], color="tab:blue", lw=1.0)
    a.set_title(f"raw: {len(seg)} section segments (open mesh)", fontsize=9)
    shape = mesh_section(f, normal=n.tolist(), x_axis=[0, 1, 0])
    size = float(np.hypot(*np.ptp(np.concatenate(shape.loops()), axis=0)))
    material, dashes = cap_pieces(shape.loops(), shape.caps(), size / 60)
    for k, v in enumerate(shape.loops()):
        c = np.vstack([v, v[:1]])
        b.fill(c[:, 0], c[:, 1], color="0.85" if k == 0 else "white", zorder=1 if k == 0 else 2)
    for m in material:
        b.plot(m[:, 0], m[:, 1], color="0.15", lw=1.2, zorder=3)
    for d in dashes:
        b.plot(d[:, 0], d[:, 1], color="tab:orange", lw=1.6, zorder=4)
    frac = 1 - shape.material_length / shape.perimeter
    b.set_title(f"outline: {len(shape.caps())} caps (dashed), {frac:.1%} of it", fontsize=9)
    return finish(fig, (a, b), outdir / "real-capped.png")


def main() -> int:
    outdir = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "img"
    figures = (section_figure, silhouette_figure, svg_figure, capped_figure)
    only = sys.argv[2:]  # figure names (e.g. capped_figure): only those
    for fig in figures:
        if not only or fig.__name__ in only:
            print(fig(outdir))
    return 0


if __name__ == "__main__":
    sys.exit(main())
