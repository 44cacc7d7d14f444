"""A picture of a run without a viewer: the object, its contacts and the top grasps, drawn
with matplotlib (``fcgrasp run ... --plot run.png``, :func:`plot_run`; the run log's
``/foxglove/picture`` is the same drawing, made cheaply with Pillow by ``fcgrasp._preview``).

What is drawn: the outline loops (outer boundary and holes) over thin grey contact marks;
the top grasps' contact triangles, ranked 2 and below thin and pale, rank 1 in strong red
with its three contacts and friction cones; a legend naming each drawn grasp's rank,
contacts and score, so no label is written into the drawing where it could collide.

Display only: nothing here decides force closure. matplotlib is imported by the functions
that draw (``matplotlib.figure.Figure``, no pyplot: no window, no global state).
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._atomic import replacing
from .errors import InputError

__all__ = [
    "Picture",
    "picture_of",
    "draw_run",
    "plot_run",
    "render_png",
    "score_text",
    "PLOT_TOP",
]

PLOT_TOP = 5  # grasps drawn unless told otherwise
_FORMATS = {".png", ".svg", ".pdf"}
_BEST = "#d62728"  # rank 1
_OTHERS = ("#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2")


@dataclass(frozen=True)
class Picture:
    """What a picture of a run needs, from a :class:`~fcgrasp.RunResult` or a run log.

    loops: the outline loops (may be empty); points, normals (n, 2) or None; cones (n, 2, 2)
    unit force directions of each contact's left and right cone edge, or None; triples
    (m, 3) and scores (m,) or None of the grasps to draw, best first; total: K.
    """

    name: str
    loops: tuple[np.ndarray, ...]
    points: np.ndarray | None
    cones: np.ndarray | None
    triples: np.ndarray
    scores: np.ndarray | None
    total: int
    metric: str


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(norm > 0, norm, 1.0)


def _metric_name(config: Any) -> str:
    rank = (config or {}).get("rank") or {}
    metrics = rank.get("metrics")
    if isinstance(metrics, dict) and metrics:
        return " + ".join(f"{w} {m}" for m, w in metrics.items())
    return str(rank.get("metric") or "score")


def picture_of(run: Any, top: int = PLOT_TOP, rows: Sequence[int] | None = None) -> Picture:
    """The :class:`Picture` of ``run``: anything with ``contacts``, ``fans``, ``grasps`` and
    ``top`` (a RunResult, a RunLog); ``outline`` and ``config`` are used when present.

    rows: the grasp rows to draw, best first (default: the first ``top`` of ``run.top``).

    >>> from fcgrasp import run_pipeline
    >>> pic = picture_of(run_pipeline({"contacts": {"count": 12}}), top=3)
    >>> pic.name, pic.metric, pic.triples.tolist(), pic.total, pic.cones.shape
    ('default', 'epsilon', [[0, 5, 7], [1, 6, 11], [0, 6, 7]], 40, (12, 2, 2))
    """
    if top < 0:
        raise InputError(f"plot: top must be >= 0, got {top}")
    c, f, g = run.contacts, run.fans, run.grasps
    loops = getattr(run, "outline", None) or (c.outline if c is not None else None) or ()
    config = getattr(run, "config", None) or {}
    if rows is None:
        best = getattr(run, "top", None)
        rows = [] if best is None or g is None else list(best[:top])
    rows = np.asarray(rows, dtype=np.int64)[:top]
    triples = np.zeros((0, 3), np.int64) if g is None else g.triples[rows].astype(np.int64)
    scores = None if g is None or g.scores is None else g.scores[rows]
    cones = None if f is None else _unit(f.wrenches[:, :, :2])
    return Picture(
        name=str(config.get("name") or getattr(run, "name", "") or "run"),
        loops=tuple(np.asarray(lp, dtype=np.float64) for lp in loops if len(lp)),
        points=None if c is None else c.points,
        cones=cones if c is not None else None,
        triples=triples,
        scores=scores,
        total=0 if g is None else len(g),
        metric=_metric_name(config),
    )


def score_text(s: float) -> str:
    """A score as the pictures print it: 4 decimals, no float noise; a whole number (the
    area of an integer triangle) without decimals.

    >>> score_text(0.30000000000000004), score_text(1.5e-07), score_text(0.1683412)
    ('0.3000', '1.5e-07', '0.1683')
    >>> score_text(6.0), score_text(1180.0), score_text(2.5e7)
    ('6', '1180', '2.5e+07')
    """
    if float(s).is_integer() and abs(s) < 1e6:
        return f"{s:.0f}"
    return f"{s:.4f}" if 1e-3 <= abs(s) < 1e4 else f"{s:.4g}"


def _extent(pic: Picture) -> float:
    pts = [*pic.loops, *(() if pic.points is None else (pic.points,))]
    if not pts:
        return 1.0
    allp = np.concatenate(pts)
    return float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0))) or 1.0


def draw_run(ax: Any, pic: Picture) -> None:
    """Draw ``pic`` on the matplotlib Axes ``ax`` (equal aspect, no axes frame).

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> from fcgrasp import run_pipeline
    >>> fig, ax = plt.subplots()
    >>> draw_run(ax, picture_of(run_pipeline({"contacts": {"count": 12}}), top=2))
    >>> len(ax.lines) > 0, ax.get_aspect()
    (True, 1.0)
    >>> plt.close(fig)
    """
    from matplotlib.patches import Polygon

    size = _extent(pic)
    for k, loop in enumerate(pic.loops):
        ax.add_patch(
            Polygon(loop, closed=True, facecolor="#f0f0f0" if k == 0 else "white", zorder=1)
        )
        closed = np.vstack([loop, loop[:1]])
        ax.plot(closed[:, 0], closed[:, 1], color="black", lw=0.8, zorder=3)
    if pic.points is not None:
        ax.plot(pic.points[:, 0], pic.points[:, 1], "o", ms=2.0, color="#9a9a9a", mew=0, zorder=2)
    for r in range(len(pic.triples) - 1, -1, -1):  # rank 1 drawn last, on top
        p = pic.points[pic.triples[r]]
        closed = np.vstack([p, p[:1]])
        score = "" if pic.scores is None else f", {pic.metric} {score_text(pic.scores[r])}"
        label = f"rank {r + 1}: ({', '.join(map(str, pic.triples[r].tolist()))}){score}"
        if r == 0:
            ax.fill(closed[:, 0], closed[:, 1], color=_BEST, alpha=0.12, zorder=4)
            ax.plot(closed[:, 0], closed[:, 1], color=_BEST, lw=2.2, zorder=7, label=label)
            ax.plot(p[:, 0], p[:, 1], "o", ms=6, color=_BEST, mec="white", zorder=8)
            if pic.cones is not None:
                length = 0.09 * size
                for i, q in zip(pic.triples[r].tolist(), p, strict=True):
                    left, right = q + length * pic.cones[i, 0], q + length * pic.cones[i, 1]
                    ax.add_patch(
                        Polygon([left, q, right], closed=True, color=_BEST, alpha=0.3, zorder=6)
                    )
        else:
            color = _OTHERS[(r - 1) % len(_OTHERS)]
            ax.plot(closed[:, 0], closed[:, 1], color=color, lw=1.0, alpha=0.8, zorder=5,
                    label=label)  # fmt: skip
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.06)
    ax.set_axis_off()
    if len(pic.triples):
        handles, labels = ax.get_legend_handles_labels()
        order = np.argsort([int(s.split(":")[0].split()[1]) for s in labels])
        ax.legend(
            [handles[i] for i in order],
            [labels[i] for i in order],
            loc="upper left",
            bbox_to_anchor=(1.0, 1.0),
            fontsize=8,
            frameon=False,
        )
    shown = f"top {len(pic.triples)} of K = {pic.total:,}" if pic.total else "no grasps"
    n = 0 if pic.points is None else len(pic.points)
    ax.set_title(f"{pic.name}: n = {n} contacts, {shown}", fontsize=10)


def _figure(pic: Picture, width: float, height: float) -> Any:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    draw_run(fig.add_subplot(), pic)
    return fig


def render_png(pic: Picture, width: float = 7.0, height: float = 4.0, dpi: int = 100) -> bytes:
    """``pic`` as PNG bytes (the run log's picture).

    >>> from fcgrasp import run_pipeline
    >>> png = render_png(picture_of(run_pipeline({"contacts": {"count": 12}})), dpi=50)
    >>> png[:4]
    b'\\x89PNG'
    """
    buf = io.BytesIO()
    _figure(pic, width, height).savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _check_plot_target(path: str | os.PathLike[str], force: bool = False) -> None:
    """InputError unless ``path`` can become a picture: a known format (.png, .svg, .pdf),
    not a folder, not an existing file (unless ``force``)."""
    out = Path(path)
    if out.suffix.lower() not in _FORMATS:
        raise InputError(
            f"{out}: --plot: unknown picture format {out.suffix or '(none)'!r}; "
            f"use one of {', '.join(sorted(_FORMATS))}"
        )
    if out.is_dir():
        raise InputError(f"{out}: --plot: is a folder; name the picture file")
    if out.exists() and not force:
        raise InputError(f"{out}: --plot: file exists; use --force to overwrite")


def plot_run(
    run: Any,
    path: str | os.PathLike[str],
    *,
    top: int = PLOT_TOP,
    width: float = 7.0,
    height: float = 4.0,
    dpi: int = 150,
) -> Path:
    """Draw ``run`` (a RunResult or RunLog) to ``path`` (.png, .svg or .pdf), written to a
    temporary file and renamed (an existing file is replaced); returns the path. Bad
    arguments raise InputError before anything is drawn.

    >>> import os, tempfile, fcgrasp
    >>> d = tempfile.TemporaryDirectory()
    >>> log = os.path.join(d.name, "run.mcap")
    >>> result = fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=log)
    >>> png = plot_run(result, os.path.join(d.name, "run.png"), top=3)
    >>> png.name, png.read_bytes()[:4]
    ('run.png', b'\\x89PNG')
    >>> plot_run(fcgrasp.read_run_log(log), os.path.join(d.name, "log.svg")).name
    'log.svg'
    >>> d.cleanup()
    """
    out = Path(path)
    _check_plot_target(out, force=True)
    fig = _figure(picture_of(run, top), width, height)
    with replacing(out) as tmp:
        fig.savefig(tmp, format=out.suffix.lower()[1:], dpi=dpi)
    return out
