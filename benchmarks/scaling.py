"""``fcgrasp bench scaling``: the chapter's Figure 5.6, time against n on object (d).

Curves: ``findfg-no-case-b`` (the chapter plotted its "modified" version), ``findfg`` and
brute force with the fastest registered tester (chosen by a pilot, or ``--tester``);
the crossover n and log-log growth exponents. A second curve at low friction (about
2 degrees: few grasps) shows output sensitivity: time against n^2 log n + K.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .chapter import FIG_5_6_CROSSOVER
from .harness import (
    Settings,
    Timing,
    crossover,
    fmt_seconds,
    is_registered,
    loglog_exponent,
    say,
)
from .inputs import make_input
from .measure import NOT_REGISTERED, fastest_tester, measure_bruteforce, measure_enumerator
from .report import Report, Table

__all__ = ["run_scaling", "Point", "output_sensitivity"]

ENUMERATORS = ("findfg-no-case-b", "findfg")


@dataclass(frozen=True)
class Point:
    """One measured point of a curve: method at n contacts and one friction."""

    method: str
    friction: str
    n: int
    timing: Timing
    k: int | None  # unique grasps found (None when extrapolated)

    def record(self) -> dict[str, Any]:
        return {"method": self.method, "friction": self.friction, "n": self.n, "K": self.k}


def _curve(points: list[Point], method: str, friction: str) -> list[Point]:
    return [p for p in points if p.method == method and p.friction == friction]


def nonneg_fit(columns: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float]:
    """Least squares ``y ~ columns @ c`` with c >= 0 (best over column subsets), and R^2."""
    best, best_res = np.zeros(columns.shape[1]), float(np.sum(y**2))
    for r in range(1, columns.shape[1] + 1):
        for cols in itertools.combinations(range(columns.shape[1]), r):
            c, *_ = np.linalg.lstsq(columns[:, cols], y, rcond=None)
            if np.all(c >= 0):
                res = float(np.sum((columns[:, cols] @ c - y) ** 2))
                if res < best_res:
                    best_res, best = res, np.zeros(columns.shape[1])
                    best[list(cols)] = c
    ss = float(np.sum((y - y.mean()) ** 2))
    return best, (1 - best_res / ss) if ss > 0 else float("nan")


def output_sensitivity(report: Report, points: list[Point], name: str) -> None:
    """Fit time against n^2 log n + K and state the growth target.

    Growth exponents p are log-log least-squares slopes over the measured n. The target
    "grows no faster than n^2 log n + K" is judged by the exponent of the normalised cost
    t / (n^2 log2 n + K): PASS if it is at most 0.15 (flat within the noise).
    """
    pts = [p for p in points if p.k is not None]
    if len(pts) < 3:
        report.target(name, f"{len(pts)} points measured, need 3", "3+ points", None)
        return
    n = np.array([p.n for p in pts], dtype=float)
    k = np.array([p.k for p in pts], dtype=float)
    t = np.array([p.timing.median for p in pts])
    work = n**2 * np.log2(n)
    coef, r2 = nonneg_fit(np.stack([work, k, np.ones_like(n)], axis=1), t)
    p_t, p_work, p_k = loglog_exponent(n, t), loglog_exponent(n, work), loglog_exponent(n, k)
    p_cost = loglog_exponent(n, t / (work + k))
    report.add(
        f"Output sensitivity ({pts[0].method}, friction {pts[0].friction}, n = "
        f"{int(n[0])}..{int(n[-1])}): time grows as n^{p_t:.2f} (n^2 log2 n alone: "
        f"n^{p_work:.2f}; K grows as n^{p_k:.2f}, K = {int(k[0]):,}..{int(k[-1]):,}). "
        f"Non-negative least squares t = a n^2 log2 n + b K + c: a = {coef[0]:.3g} s, "
        f"b = {coef[1]:.3g} s per grasp, c = {coef[2]:.3g} s, R^2 = {r2:.4f}. "
        f"Normalised cost t / (n^2 log2 n + K) grows as n^{p_cost:.2f}."
    )
    report.target(
        name,
        f"time ~ n^{p_t:.2f}; t / (n^2 log2 n + K) ~ n^{p_cost:.2f} (R^2 of the fit {r2:.3f})",
        "normalised-cost exponent <= 0.15",
        bool(p_cost <= 0.15),
    )


def measure_curve(
    settings: Settings, spec: str, ns: Sequence[int], friction: str, methods: Sequence[str]
) -> list[Point]:
    """Time each registered enumerator of ``methods`` on input ``spec`` at every n."""
    points = []
    for n in ns:
        inp = make_input(spec, n, friction)
        for m in methods:
            got = measure_enumerator(inp, m, settings)
            if got is not None:
                say(f"scaling: {m} n = {n} friction {friction}: {fmt_seconds(got[0].median)}")
                points.append(Point(m, friction, n, got[0], len(got[1])))
    return points


def run_scaling(
    report: Report,
    settings: Settings,
    ns: Sequence[int],
    friction: str,
    low_ns: Sequence[int],
    low_friction: str,
    tester: str | None,
    out_dir: Path | None,
) -> list[Point]:
    spec = "gallery:d"
    probe = make_input(spec, min(200, max(ns)), friction)
    report.note(probe.note)
    report.note(f"object: {probe.label} from {probe.source}")
    for m in ENUMERATORS:
        if not is_registered("enumerators", m):
            report.note(f"enumerator {m}: {NOT_REGISTERED}, its curve is missing")
    if tester is None:
        from fcgrasp.api import registry

        tester, rates = fastest_tester(probe, sorted(registry("testers")), settings)
        report.note(
            f"fastest tester by a pilot at n = {probe.n}: {tester} ("
            + ", ".join(f"{t} {r:,.0f} triples/s" for t, r in sorted(rates.items()))
            + ")"
        )
    points = measure_curve(settings, spec, ns, friction, ENUMERATORS)
    brute_name = f"bruteforce[{tester}]"
    for n in ns:
        b = measure_bruteforce(make_input(spec, n, friction), tester, settings)
        if b is None:
            report.note(f"tester {tester}: {NOT_REGISTERED}")
            break
        say(f"scaling: {brute_name} n = {n}: {fmt_seconds(b.timing.median)}")
        points.append(Point(brute_name, friction, n, b.timing, len(b.grasps) if b.grasps else None))
    low = measure_curve(settings, spec, low_ns, low_friction, ("findfg",))
    if not low:
        report.note(f"low-friction curve: findfg {NOT_REGISTERED}")
    points += low
    _tables(report, points, friction, brute_name, probe.label)
    output_sensitivity(report, low, f"output sensitivity at friction {low_friction}")
    if out_dir is not None:
        plot = _plot(points, low_friction, probe.label, out_dir / "scaling.png")
        if plot:
            report.files.append(plot)
        else:
            report.note(
                "scaling.png not written: matplotlib is not installed (it is in the dev extra)"
            )
    return points


def _tables(
    report: Report, points: list[Point], friction: str, brute_name: str, label: str
) -> None:
    methods = list(dict.fromkeys((p.method, p.friction) for p in points))
    t = Table(
        "scaling",
        f"Figure 5.6 data: time against n (object {label})",
        ["n", *(f"{m} @ {f}" for m, f in methods)],
    )
    for n in sorted({p.n for p in points}):
        row = [str(n)]
        for m, f in methods:
            hit = [p for p in points if p.method == m and p.friction == f and p.n == n]
            row.append(
                hit[0].timing.cell() + (f", K = {hit[0].k:,}" if hit[0].k is not None else "")
                if hit
                else "-"
            )
        t.rows.append(row)
    t.records = [{**p.record(), **p.timing.row()} for p in points]
    report.add(t)

    fit = Table(
        "scaling_fit",
        "Growth exponents (log-log least squares) and crossover against brute force",
        ["method", "friction", "points", "exponent (all n)", "exponent (n >= 200)", "crossover"],
    )
    brute = _curve(points, brute_name, friction)
    for m, f in methods:
        c = _curve(points, m, f)
        ns = [p.n for p in c]
        ts = [p.timing.median for p in c]
        big = [(p.n, p.timing.median) for p in c if p.n >= 200]
        e_all = loglog_exponent(ns, ts)
        e_big = loglog_exponent(*zip(*big, strict=True)) if len(big) >= 2 else float("nan")
        cross = "-"
        if m != brute_name and f == friction and brute:
            common = sorted(set(ns) & {p.n for p in brute})
            mine = {p.n: p.timing.median for p in c}
            theirs = {p.n: p.timing.median for p in brute}
            cross = crossover(common, [mine[x] for x in common], [theirs[x] for x in common])
        fit.rows.append([m, f, str(len(c)), f"{e_all:.2f}", f"{e_big:.2f}", cross])
        fit.records.append(
            {
                "method": m,
                "friction": f,
                "points": len(c),
                "exponent_all": e_all,
                "exponent_n_ge_200": e_big,
                "crossover": cross,
            }
        )
    report.add(fit)
    report.note(
        f"chapter's Figure 5.6: its modified NSC-AF (no Case (b)) became faster than NSC at "
        f"n ~ {FIG_5_6_CROSSOVER}."
    )


def _plot(points: list[Point], low_friction: str, label: str, path: Path) -> str | None:
    """Log-log time against n, one line per (method, friction); hollow = extrapolated."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig = scaling_figure(points, low_friction, label)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path.name


def scaling_figure(points: list[Point], low_friction: str, label: str) -> Any:
    """The figure of :func:`_plot` (``label``: the object's, for the n axis)."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for m, f in dict.fromkeys((p.method, p.friction) for p in points):
        c = _curve(points, m, f)
        style = "--" if f == low_friction else "-"
        (line,) = ax.plot([p.n for p in c], [p.timing.median for p in c], style, lw=1.5)
        ax.plot([], [], style, marker="o", color=line.get_color(), label=f"{m} @ {f}")
        for p in c:
            ax.plot(
                p.n,
                p.timing.median,
                "o",
                ms=4,
                color=line.get_color(),
                mfc="white" if p.timing.extrapolated else line.get_color(),
            )
    ns = [p.n for p in points]
    if min(ns) <= FIG_5_6_CROSSOVER <= max(ns):
        crossover = "crossover n ~ 220 (chapter)"
        ax.axvline(FIG_5_6_CROSSOVER, color="grey", ls=":", lw=1, label=crossover)
    if any(p.timing.extrapolated for p in points):
        ax.plot([], [], "o", mfc="white", color="black", label="extrapolated from a sample")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ticks = sorted(set(ns))
    if len(ticks) > 10:
        ticks = [x for x in ticks if x in (50, 100, 200, 300, 500, 700, 1000, 1500)] or ticks
    ax.set_xticks(ticks)
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(f"n (contacts on object {label})")
    ax.set_ylabel("time from fans, median (s)")
    ax.set_title("fcgrasp bench scaling (the chapter's Figure 5.6)")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig
