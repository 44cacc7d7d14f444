"""``fcgrasp bench keep``: ranking against enumeration, and large n with ``keep: top``.

Every point is one ``run_pipeline`` of the default config (the ellipse, epsilon) in a
fresh process (``fcgrasp_bench.child``), so its peak resident memory is that run's alone:

- rank / closure: the default run's rank and closure stage times, medians over repeats in
  one process after a warm-up run at the same n (target at n = 200: rank <= closure);
- growth: time and peak RSS against n with ``keep: all`` (every grasp held and scored)
  and ``keep: top`` (``top`` kept, chunked), plotted to ``keep.png``;
- target: n = 2000 with ``keep: top``, top 100, peak RSS <= 4 GiB (time reported).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .harness import Settings, fmt_mib, fmt_seconds, run_child, say
from .report import Report, Table

__all__ = ["run_keep"]

GIB = 2**30


def _child(n: int, rank: dict[str, Any], friction: str, repeats: int, warmup_n: int) -> Any:
    spec = {
        "pipeline": {"fans": {"friction": friction}, "rank": rank},
        "n": n,
        "repeats": repeats,
        "warmup_n": warmup_n,
    }
    return run_child(spec, timeout=4 * 3600.0)


def _median(runs: list[dict], key: str) -> float:
    return float(np.median([r[key] for r in runs]))


def run_keep(
    report: Report,
    settings: Settings,
    friction: str,
    ratio_ns: Sequence[int],
    ns_all: Sequence[int],
    ns_top: Sequence[int],
    top: int,
    big_n: int,
    out: Path | None,
) -> None:
    """Measure rank / closure at ``ratio_ns`` and the growth of both modes (see module)."""
    ratio = Table(
        "keep_ratio",
        "Default run (keep: all, epsilon, top 10): stage times, one process each n",
        ["n", "K", "closure", "rank", "rank / closure"],
    )
    for n in ratio_ns:
        say(f"keep: rank / closure at n = {n}")
        reps = settings.repeats if n <= 400 else min(settings.repeats, 3)
        child = _child(n, {"metric": "epsilon", "top": 10}, friction, reps, n)
        runs = child.result["runs"]
        c, r = _median(runs, "closure"), _median(runs, "rank")
        ratio.rows.append(
            [
                str(n),
                f"{child.result['K']:,}",
                f"{fmt_seconds(c)} [r={len(runs)}]",
                fmt_seconds(r),
                f"{r / c:.2f}",
            ]
        )
        ratio.records.append({"n": n, "K": child.result["K"], "closure_s": c, "rank_s": r})
        if n == 200:
            report.target(
                "default run (n = 200): rank time <= closure time",
                f"rank {fmt_seconds(r)} / closure {fmt_seconds(c)} = {r / c:.2f} "
                f"(medians, r = {len(runs)}, one process)",
                "<= 1",
                r <= c,
            )
    report.add(ratio)

    growth = Table(
        "keep_growth",
        f"Growth with n: keep: all against keep: top (top {top}); one fresh process per row",
        ["mode", "n", "K", "held", "closure", "rank", "total", "peak RSS"],
    )
    points: list[dict[str, Any]] = []
    for mode, ns in (("all", ns_all), ("top", ns_top)):
        for n in ns:
            say(f"keep: keep {mode}, n = {n}")
            rank = {"metric": "epsilon", "top": top, "keep": mode}
            reps = 1 if n >= 1000 or settings.quick else min(settings.repeats, 3)
            child = _child(n, rank, friction, reps, 60)
            runs = child.result["runs"]
            p = {
                "mode": mode,
                "n": n,
                "K": child.result["K"],
                "held": runs[-1]["held"],
                "closure_s": _median(runs, "closure"),
                "rank_s": _median(runs, "rank"),
                "total_s": _median(runs, "total"),
                "repeats": len(runs),
                "peak_rss_bytes": child.peak_rss_bytes,
                "rss_before_bytes": child.result["rss_before_kib"] * 1024,
            }
            points.append(p)
            growth.records.append(p)
            growth.rows.append(
                [
                    f"keep: {mode}",
                    str(n),
                    f"{p['K']:,}",
                    f"{p['held']:,}",
                    fmt_seconds(p["closure_s"]),
                    fmt_seconds(p["rank_s"]),
                    f"{fmt_seconds(p['total_s'])} [r={len(runs)}]",
                    fmt_mib(p["peak_rss_bytes"]),
                ]
            )
            if mode == "top" and n == big_n:
                report.target(
                    f"n = {big_n}, keep: top, top {top}: peak resident memory",
                    f"{fmt_mib(p['peak_rss_bytes'])} (ru_maxrss of the child); "
                    f"K = {p['K']:,}, time {fmt_seconds(p['total_s'])} "
                    f"(closure {fmt_seconds(p['closure_s'])}, rank {fmt_seconds(p['rank_s'])})",
                    "<= 4 GiB",
                    p["peak_rss_bytes"] <= 4 * GIB,
                )
    report.add(growth)
    report.note(
        "total = run_pipeline wall time (object to rank, no log); closure and rank under "
        "keep: top are the time spent enumerating (incl. turning ranks into triples) and "
        "scoring + merging, summed over chunks (chunk = 2^20 grasps)."
    )
    if out is not None and points:
        name = _plot(points, Path(out) / "keep.png", top)
        if name:
            report.files.append(name)


def _plot(points: list[dict[str, Any]], path: Path, top: int) -> str | None:
    """Time and peak RSS against n, one line per mode (log-log), to ``path``."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig = keep_figure(points, top)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


def keep_figure(points: list[dict[str, Any]], top: int) -> Any:
    """The figure of :func:`_plot`. The n axes are labelled at the measured n in plain
    numbers (log axes label 3, 4, 6 x 10^2 with minor labels that run into each other)."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    for mode, style in (("all", "o-"), ("top", "s--")):
        pts = sorted((p for p in points if p["mode"] == mode), key=lambda p: p["n"])
        if not pts:
            continue
        n = [p["n"] for p in pts]
        label = "keep: all" if mode == "all" else f"keep: top (top {top})"
        a.plot(n, [p["total_s"] for p in pts], style, label=f"{label}, total")
        a.plot(n, [p["rank_s"] for p in pts], style, alpha=0.45, label=f"{label}, rank stage")
        b.plot(n, [p["peak_rss_bytes"] / 2**20 for p in pts], style, label=label)
    b.axhline(4 * 1024, color="grey", lw=0.8, ls=":", label="4 GiB (the n = 2000 target)")
    plain = FuncFormatter(lambda v, _: f"{v:,.0f}")
    ns = sorted({p["n"] for p in points})
    for ax, ylabel in ((a, "seconds"), (b, "peak RSS (MiB)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(ns)
        ax.xaxis.set_major_formatter(plain)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("contacts n")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    b.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    b.yaxis.set_major_formatter(plain)
    b.yaxis.set_minor_formatter(NullFormatter())
    a.set_title("time (default object, epsilon)")
    b.set_title("peak resident memory of the run's process")
    fig.tight_layout()
    return fig
