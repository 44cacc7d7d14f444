"""docs/img/scaling.png and docs/img/keep-growth.png, redrawn from docs/benchmarks.md.

    .venv/bin/python docs/scripts/bench_pictures.py [OUTDIR]

The benchmark runs that measured them take 16 minutes and hours; their tables are in
docs/benchmarks.md ("Figure 5.6 data", "Growth with n"). This script reads those tables
and draws them with the same functions ``fcgrasp bench scaling`` and ``fcgrasp bench
keep`` use (``scaling_figure``, ``keep_figure``), so a change of the pictures' labels or
layout does not need the runs again. The times are the tables' medians (3-4 digits).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from fcgrasp_bench.harness import Timing  # noqa: E402
from fcgrasp_bench.keep import keep_figure  # noqa: E402
from fcgrasp_bench.scaling import Point, scaling_figure  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
UNITS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
TIME = re.compile(r"([\d.,]+) (ns|us|ms|s)\b")


def seconds(cell: str) -> float:
    """The first time of a table cell (``3.3 ms [3.3 ms-3.5 ms, r=3], K = 2,319``)."""
    m = TIME.search(cell)
    if m is None:
        raise ValueError(f"no time in {cell!r}")
    return float(m[1].replace(",", "")) * UNITS[m[2]]


def table_after(text: str, heading: str) -> list[list[str]]:
    """The rows (cells) of the first markdown table after the line ``heading``."""
    rows = []
    for line in text.split(heading, 1)[1].lstrip("\n").splitlines():
        if not line.startswith("|"):
            if rows:
                break
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        if not set("".join(cells)) <= set("-: "):
            rows.append(cells)
    return rows


def scaling_points(text: str) -> tuple[list[Point], str, str]:
    """The points of the "Figure 5.6 data" table, the low friction and the object label."""
    heading = next(h for h in text.splitlines() if h.startswith("**Figure 5.6 data"))
    label = re.search(r"object (\([a-z]\))", heading)[1]
    head, *rows = table_after(text, heading)
    curves = [c.split(" @ ") for c in head[1:]]
    points = []
    for row in rows:
        n = int(row[0].replace(",", ""))
        for (method, friction), cell in zip(curves, row[1:], strict=True):
            if cell == "-":
                continue
            extrap = "(extrap.)" in cell
            k = None if extrap else int(re.search(r"K = ([\d,]+)", cell)[1].replace(",", ""))
            timing = Timing((seconds(cell),), sample=(1, 1) if extrap else None)
            points.append(Point(method, friction, n, timing, k))
    return points, curves[-1][1], label


def keep_points(text: str) -> tuple[list[dict], int]:
    """The rows of the "Growth with n" table, as ``fcgrasp bench keep`` records them."""
    heading = next(h for h in text.splitlines() if h.startswith("**Growth with n"))
    top = int(re.search(r"\(top (\d+)\)", heading)[1])
    head, *rows = table_after(text, heading)
    col = {name: i for i, name in enumerate(head)}
    return [
        {
            "mode": r[col["mode"]].removeprefix("keep: "),
            "n": int(r[col["n"]].replace(",", "")),
            "rank_s": seconds(r[col["rank"]]),
            "total_s": seconds(r[col["total"]]),
            "peak_rss_bytes": float(r[col["peak RSS"]].split()[0].replace(",", "")) * 2**20,
        }
        for r in rows
    ], top


def main() -> int:
    outdir = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "img"
    text = (ROOT / "docs" / "benchmarks.md").read_text()
    points, low_friction, label = scaling_points(text)
    fig = scaling_figure(points, low_friction, label)
    fig.savefig(outdir / "scaling.png", dpi=120)
    plt.close(fig)
    fig = keep_figure(*keep_points(text))
    fig.savefig(outdir / "keep-growth.png", dpi=110)
    plt.close(fig)
    print(outdir / "scaling.png", outdir / "keep-growth.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
