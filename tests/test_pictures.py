"""The pictures a user looks at (the benchmark plots, docs/img, ``--plot``): no text drawn
over another, no float noise or needless decimals in their labels."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from figure_checks import text_overlaps

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]

# the n and figures of docs/benchmarks.md's keep table (n, total s, rank s, peak MiB)
KEEP = {
    "all": [(200, 0.32, 0.12, 197), (400, 2.1, 0.95, 243), (700, 12.05, 6.42, 432),
            (1000, 37.56, 19.81, 838), (1500, 146.24, 77.96, 2403)],
    "top": [(200, 0.36, 0.14, 202), (400, 1.67, 0.35, 228), (700, 8.89, 2.10, 415),
            (1000, 20.25, 2.86, 601), (1500, 100.18, 13.16, 1097), (2000, 386.29, 43.28, 898)],
}  # fmt: skip


def test_the_keep_plot_labels_n_without_overlapping_ticks() -> None:
    """docs/img/keep-growth.png had the log axis' minor labels 3 x 10^2 and 4 x 10^2 drawn
    over each other: the n axes are labelled at the measured n, in plain numbers."""
    from fcgrasp_bench.keep import keep_figure

    points = [
        {"mode": mode, "n": n, "total_s": t, "rank_s": r, "peak_rss_bytes": mib * 2**20}
        for mode, rows in KEEP.items()
        for n, t, r, mib in rows
    ]
    fig = keep_figure(points, 100)
    assert text_overlaps(fig) == []
    a, b = fig.axes
    labels = [t.get_text() for t in a.get_xticklabels() if t.get_text()]
    assert labels == ["200", "400", "700", "1,000", "1,500", "2,000"]
    assert "2,000" in [t.get_text() for t in b.get_yticklabels()]


def test_the_scaling_plot_names_the_object_on_its_n_axis() -> None:
    """The crossover line's label once took the place of the object's on the n axis."""
    from fcgrasp_bench.harness import Timing
    from fcgrasp_bench.scaling import Point, scaling_figure

    points = [
        Point(m, "1120/6351", n, Timing((t * n / 100,)), 1)
        for m, t in (("findfg", 0.008), ("bruteforce[exact]", 0.08))
        for n in (50, 100, 200, 300, 500)
    ]
    fig = scaling_figure(points, "349/10000", "(d)")
    (ax,) = fig.axes
    assert ax.get_xlabel() == "n (contacts on object (d))"
    assert "crossover n ~ 220 (chapter)" in ax.get_legend_handles_labels()[1]
    assert text_overlaps(fig) == []


def test_the_real_outline_pictures_keep_their_titles_apart(tmp_path, monkeypatch) -> None:
    """docs/img/real-section.png: the two panels' titles ran into each other over the
    narrow panels of a tall object; they are wrapped until they do not."""
    pytest.importorskip("trimesh")
    spec = importlib.util.spec_from_file_location(
        "draw_real_outlines", ROOT / "docs" / "scripts" / "draw_real_outlines.py"
    )
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    figures = []
    monkeypatch.setattr(script.plt, "close", figures.append)
    for make in (script.section_figure, script.capped_figure):
        assert make(tmp_path).is_file()
    assert len(figures) == 2
    for fig in figures:
        assert text_overlaps(fig) == [], fig.axes[0].get_title()
    assert "\n" in figures[0].axes[0].get_title()  # the section's was wrapped


def test_whole_scores_print_without_decimals() -> None:
    """An integer triangle area reads 6, not 6.0000; a fraction keeps 4 decimals and no
    float noise (0.30000000000000004 reads 0.3000)."""
    import numpy as np
    from fcgrasp.plot import Picture, _figure, score_text

    assert [score_text(s) for s in (6.0, 1180.0, -2.0, 0.30000000000000004, 0.1683412)] == [
        "6",
        "1180",
        "-2",
        "0.3000",
        "0.1683",
    ]
    assert score_text(2.5e7) == "2.5e+07" and score_text(1.5e-7) == "1.5e-07"
    square = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    pic = Picture(
        name="square",
        loops=(square,),
        points=square,
        cones=None,
        triples=np.array([[0, 1, 2], [0, 1, 3]]),
        scores=np.array([8.0, 8.0]),
        total=4,
        metric="triangle-area",
    )
    fig = _figure(pic, 7.0, 4.0)
    legend = [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().texts]
    assert legend and all(t.endswith("triangle-area 8") for t in legend), legend
    assert text_overlaps(fig) == []
    big = _figure(Picture(**{**pic.__dict__, "total": 167802}), 7.0, 4.0)
    assert "top 2 of K = 167,802" in big.axes[0].get_title()  # as the docs write K


def test_the_benchmark_pictures_redraw_from_the_tables_of_the_docs(tmp_path) -> None:
    """docs/scripts/bench_pictures.py reads docs/benchmarks.md's tables (a changed table
    layout fails here, not when a picture is next redrawn)."""
    spec = importlib.util.spec_from_file_location(
        "bench_pictures", ROOT / "docs" / "scripts" / "bench_pictures.py"
    )
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    text = (ROOT / "docs" / "benchmarks.md").read_text()
    points, low, label = script.scaling_points(text)
    assert (low, label) == ("349/10000", "(d)")
    assert {p.method for p in points} == {"findfg-no-case-b", "findfg", "bruteforce[exact]"}
    assert any(p.timing.extrapolated for p in points) and min(p.n for p in points) == 50
    rows, top = script.keep_points(text)
    assert top == 100 and {r["mode"] for r in rows} == {"all", "top"}
    assert max(r["n"] for r in rows) == 2000
    assert text_overlaps(script.scaling_figure(points, low, label)) == []
    assert text_overlaps(script.keep_figure(rows, top)) == []
