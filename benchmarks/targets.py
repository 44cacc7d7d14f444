"""``fcgrasp bench findfg`` and ``fcgrasp bench rank``: speed and memory targets.

findfg, default object, friction "1120/6351":
  - n = 200: fans to sorted unique triples, median <= 0.1 s;
  - brute force with the fastest registered tester, same run: >= 10 times slower;
  - ``dense-float`` (plain dense float baseline), same run: not faster than findfg;
  - n = 1000 in a fresh process: <= 10 s and peak resident memory <= 2 GiB;
  - n = 1000 and 2000 in fresh processes, against the output write (filling a fresh (K, 3)
    int16 array after each run, same process): ratio <= 50 (aim 20); n = 2000 peak resident
    memory <= 1.6 GiB, and < 1 GiB streamed with ``iter_grasps``;
  - Case (b) overhead over ``findfg-no-case-b`` on inputs where Case (b) has work: <= 3
    times on a lattice square with 50 contacts a side, <= 30 % on the turned rectangle and
    L-shape (exact key ties of contacts on one edge and, on the rectangle, its opposite
    edge: the pairs of each class are scanned). 30 % is the chapter's own Case (b) cost (its
    Table 5.2: original / modified 1.27-1.35, 1.32 on average);
  - output sensitivity at about 2 degrees (see :func:`scaling.output_sensitivity`).
findfg against ``dense-float``, runs interleaved, n = 200 and 400: at most
1.0 times its time on straight-edged objects (turned rectangle, L, T; the rounded
rectangle; regular hexagon and octagon; the SVG and mesh-section outlines), at most 0.6
times on the curved gallery objects (a)-(d); each row with findfg's exact checks and
exact-stage time.
rank: ``epsilon`` over 500,000 force-closure grasps in <= 0.25 s (the grasps keep findfg's
proven mark; the time without it is reported too).
"""

from __future__ import annotations

from collections.abc import Sequence
from math import ceil, comb
from typing import Any

import numpy as np
from fcgrasp import Grasps
from fcgrasp.api import enumerate_grasps, rank_grasps, registry

from .defaults import LOW_FRICTION
from .harness import (
    Settings,
    count_missing,
    fmt_mib,
    fmt_seconds,
    is_registered,
    run_child,
    say,
    time_call,
)
from .inputs import BenchInput, make_input
from .measure import (
    NOT_REGISTERED,
    fastest_tester,
    measure_bruteforce,
    measure_enumerators,
)
from .report import Report, Table
from .scaling import measure_curve, output_sensitivity

__all__ = ["run_findfg", "run_rank", "draw_grasps"]

GIB = 1 << 30


def _row(
    t: Table, what: str, inp: BenchInput | tuple[str, int], cell: str, k: int | None, rec: dict
) -> None:
    """One measurement row; ``inp`` is the input or a (label, n) pair."""
    label, n = (inp.label, inp.n) if isinstance(inp, BenchInput) else inp
    t.rows.append([what, label, str(n), cell, f"{k:,}" if k is not None else "-"])
    t.records.append({"measurement": what, "input": label, "n": n, "K": k, **rec})


def run_findfg(
    report: Report,
    settings: Settings,
    n: int,
    friction: str,
    n_large: int,
    lattice_side: int,
    low_ns: Sequence[int],
    plugins: Sequence[str],
    straight_ns: Sequence[int],
    n_huge: int = 0,
) -> None:
    """The findfg targets; ``plugins`` are modules the child processes must load;
    ``n_huge`` (0: none) the n of the second output-write and memory run."""
    t = Table(
        "findfg", "Measurements (times from Fans)", ["measurement", "input", "n", "time", "K"]
    )
    inp = make_input("default", n, friction, settings)
    if inp.fan_timing:
        _row(
            t, "fan construction (coulomb)", inp, inp.fan_timing.cell(), None, inp.fan_timing.row()
        )
    say(f"findfg: default object n = {n}")
    pair = measure_enumerators(inp, ("findfg", "dense-float"), settings)  # interleaved
    ff, dense = pair["findfg"], pair["dense-float"]
    if ff is None:
        report.note(f"enumerator findfg: {NOT_REGISTERED}; every findfg target is SKIP")
        report.target(f"findfg n = {n} median", NOT_REGISTERED, "<= 0.1 s", None)
    else:
        _row(t, "findfg: fans to sorted unique triples", inp, ff[0].cell(), len(ff[1]), ff[0].row())
        report.target(
            f"findfg n = {n} fans to sorted unique triples",
            f"median {fmt_seconds(ff[0].median)}",
            "<= 0.1 s median",
            ff[0].median <= 0.1,
        )

    tester, rates = fastest_tester(inp, sorted(registry("testers")), settings)
    report.note(
        f"fastest tester by a pilot on a fixed sample: {tester} ("
        + ", ".join(f"{x} {r:,.0f} triples/s" for x, r in sorted(rates.items()))
        + ")"
    )
    say(f"findfg: brute force with {tester}")
    b = measure_bruteforce(
        inp, tester, settings, reference=ff[1] if ff else None, rate=rates[tester]
    )
    _row(
        t,
        f"bruteforce[{tester}]"
        + (" (extrapolated from a sample)" if b.timing.extrapolated else ""),
        inp,
        b.timing.cell()
        + (f"; {b.mismatches} of {b.checked:,} differ from findfg" if b.checked else ""),
        len(b.grasps) if b.grasps else None,
        b.timing.row(),
    )
    if ff is not None:
        ratio = b.timing.median / ff[0].median
        report.target(
            f"findfg vs bruteforce[{tester}] at n = {n}",
            f"brute force is {ratio:.1f} times slower"
            + (" (extrapolated)" if b.timing.extrapolated else ""),
            ">= 10 times",
            ratio >= 10,
        )
        if b.mismatches:
            report.note(f"bruteforce[{tester}] disagrees with findfg on {b.mismatches} triples")

    if dense is None:
        report.target("findfg vs dense-float", f"dense-float {NOT_REGISTERED}", ">= 1", None)
    else:
        differ = ""
        if ff is not None:
            d = count_missing(dense[1].triples, ff[1].triples, n)
            d += count_missing(ff[1].triples, dense[1].triples, n)
            differ = f"; {d} triples differ from findfg" if d else "; same set as findfg"
        _row(
            t,
            "dense-float (float, no exactness)",
            inp,
            dense[0].cell() + differ,
            len(dense[1]),
            dense[0].row(),
        )
        if ff is not None:
            ratio = dense[0].median / ff[0].median
            report.target(
                f"findfg vs dense-float at n = {n}",
                f"dense-float / findfg = {ratio:.2f}",
                ">= 1 (exactness costs no speed)",
                ratio >= 1.0,
            )

    _large(report, t, settings, n_large, friction, plugins)
    if n_huge:
        _huge(report, t, settings, n_huge, friction, plugins)
    _case_b(report, t, settings, n, friction, lattice_side)
    _against_dense(report, settings, straight_ns, friction)
    if low_ns:
        low = measure_curve(settings, "default", low_ns, LOW_FRICTION, ("findfg",))
        for p in low:
            _row(
                t,
                f"findfg @ {LOW_FRICTION}",
                ("default", p.n),
                p.timing.cell(),
                p.k,
                p.timing.row(),
            )
        output_sensitivity(report, low, f"output sensitivity at friction {LOW_FRICTION}")
    report.add(t)


def _child(settings: Settings, n: int, friction: str, plugins: Sequence[str], **extra) -> Any:
    """findfg on the default object in a fresh process, each run against the output write."""
    spec = {
        "input": "default",
        "n": n,
        "friction": friction,
        "method": "findfg",
        "warmup_n": 100 if settings.warmup else 0,
        "repeats": 1 if settings.quick else min(settings.repeats, 3),
        "plugins": list(plugins),
        "output_write": True,
        **extra,
    }
    return run_child(spec)


def _against_write(report: Report, t: Table, child: Any, n: int, what: str) -> None:
    """The row and target of one child: closure + triples against the output write."""
    secs, writes = child.result["seconds"], child.result["output_write_seconds"]
    ratios = [a / max(b, 1e-9) for a, b in zip(secs, writes, strict=True)]
    med, wmed, ratio = (float(np.median(x)) for x in (secs, writes, ratios))
    peak = child.peak_rss_bytes
    t.rows.append(
        [
            f"findfg {what} against the output write (fresh process)",
            "default",
            str(n),
            f"{fmt_seconds(med)} [r={len(secs)}]; output write {fmt_seconds(wmed)}; "
            f"ratio {ratio:.1f}; peak RSS {fmt_mib(peak)}",
            f"{child.result['K']:,}",
        ]
    )
    t.records.append(
        {
            "measurement": f"findfg {what} against the output write",
            "n": n,
            "K": child.result["K"],
            "median_s": med,
            "output_write_median_s": wmed,
            "ratio_median": ratio,
            "repeats": len(secs),
            "peak_rss_bytes": peak,
        }
    )
    report.target(
        f"findfg n = {n} {what} against the output write",
        f"median ratio {ratio:.1f} ({fmt_seconds(med)} / {fmt_seconds(wmed)}, r = {len(secs)})",
        "<= 50 (aim 20)",
        ratio <= 50,
    )


def _large(
    report: Report, t: Table, settings: Settings, n: int, friction: str, plugins: Sequence[str]
) -> None:
    if not is_registered("enumerators", "findfg"):
        report.target(
            f"findfg n = {n} time and peak memory", NOT_REGISTERED, "<= 10 s, <= 2 GiB", None
        )
        return
    say(f"findfg: n = {n} in a child process")
    child = _child(settings, n, friction, plugins)
    secs = child.result["seconds"]
    med = float(np.median(secs))
    peak = child.peak_rss_bytes
    t.rows.append(
        [
            "findfg in a fresh process (peak RSS of that process)",
            "default",
            str(n),
            f"{fmt_seconds(med)} [r={len(secs)}]; peak RSS {fmt_mib(peak)} "
            f"(after imports {fmt_mib(child.result['rss_before_kib'] * 1024)})",
            f"{child.result['K']:,}",
        ]
    )
    t.records.append(
        {
            "measurement": "findfg child",
            "n": n,
            "K": child.result["K"],
            "median_s": med,
            "repeats": len(secs),
            "peak_rss_bytes": peak,
            "rss_before_bytes": child.result["rss_before_kib"] * 1024,
            "rusage_children_max_bytes": child.children_peak_rss_bytes,
        }
    )
    report.target(
        f"findfg n = {n} time", f"median {fmt_seconds(med)} (r = {len(secs)})", "<= 10 s", med <= 10
    )
    report.target(
        f"findfg n = {n} peak resident memory",
        f"{fmt_mib(peak)} (ru_maxrss of the child)",
        "<= 2 GiB",
        peak <= 2 * GIB,
    )
    _against_write(report, t, child, n, "dense")


def _huge(
    report: Report, t: Table, settings: Settings, n: int, friction: str, plugins: Sequence[str]
) -> None:
    """n = 2000: against the output write and peak memory, whole and streamed."""
    if not is_registered("enumerators", "findfg"):
        report.target(f"findfg n = {n} against the output write", NOT_REGISTERED, "", None)
        return
    say(f"findfg: n = {n} in a child process")
    child = _child(settings, n, friction, plugins)
    _against_write(report, t, child, n, "dense")
    peak = child.peak_rss_bytes
    report.target(
        f"findfg n = {n} dense peak resident memory",
        f"{fmt_mib(peak)} (ru_maxrss of the child; the triples alone "
        f"{fmt_mib(6 * child.result['K'])})",
        "<= 1.6 GiB",
        peak <= 1.6 * GIB,
    )
    say(f"findfg: n = {n} streamed (iter_grasps) in a child process")
    # memory only: no output write here (its (K, 3) array would be the peak)
    child = _child(settings, n, friction, plugins, stream=True, repeats=1, output_write=False)
    peak = child.peak_rss_bytes
    t.rows.append(
        [
            "findfg streamed with iter_grasps (fresh process)",
            "default",
            str(n),
            f"{fmt_seconds(child.result['seconds'][0])}; peak RSS {fmt_mib(peak)}",
            f"{child.result['K']:,}",
        ]
    )
    t.records.append(
        {
            "measurement": "findfg streamed",
            "n": n,
            "K": child.result["K"],
            "median_s": child.result["seconds"][0],
            "peak_rss_bytes": peak,
        }
    )
    report.target(
        f"findfg n = {n} streamed peak resident memory",
        f"{fmt_mib(peak)} (ru_maxrss of the child)",
        "< 1 GiB",
        peak < GIB,
    )


# findfg against the plain dense float reference: at most this ratio of its time.
STRAIGHT = ("shape:rect", "shape:L", "shape:T", "gallery:e", "shape:hexagon", "shape:octagon")
OUTLINES = ("gallery:h", "gallery:i")  # SVG and mesh-section outlines
CURVED = ("gallery:a", "gallery:b", "gallery:c", "gallery:d")
STRAIGHT_BOUND, CURVED_BOUND = 1.0, 0.6


def _against_dense(report: Report, settings: Settings, ns: Sequence[int], friction: str) -> None:
    """findfg / dense-float, runs interleaved, on straight-edged objects and outlines
    (<= 1.0) and curved objects (<= 0.6), with findfg's exact-stage work."""
    t = Table(
        "findfg_vs_dense",
        "findfg against the dense float reference (runs interleaved; times from Fans)",
        ["input", "n", "findfg", "dense-float", "ratio", "exact checks", "exact stage", "sets"],
    )
    if not (is_registered("enumerators", "findfg") and is_registered("enumerators", "dense-float")):
        report.target("findfg vs dense-float on straight-edged objects", NOT_REGISTERED, "", None)
        return
    for spec in STRAIGHT + OUTLINES + CURVED:
        bound = CURVED_BOUND if spec in CURVED else STRAIGHT_BOUND
        for n in ns:
            inp = make_input(spec, n, friction)
            say(f"findfg vs dense-float: {inp.label} n = {n}")
            pair = measure_enumerators(inp, ("findfg", "dense-float"), settings)
            (tf, ff), (td, dd) = pair["findfg"], pair["dense-float"]
            d = count_missing(dd.triples, ff.triples, n) + count_missing(ff.triples, dd.triples, n)
            ratio = tf.median / td.median
            checks, exact_s = ff.stats.get("exact_checks"), ff.stats.get("seconds_exact")
            t.rows.append(
                [
                    inp.label,
                    str(n),
                    tf.cell(),
                    td.cell(),
                    f"{ratio:.2f}",
                    f"{checks:,}" if checks is not None else "-",
                    fmt_seconds(exact_s) if exact_s is not None else "-",
                    "same" if d == 0 else f"{d} triples differ",
                ]
            )
            t.records.append(
                {
                    "input": inp.label,
                    "source": inp.source,
                    "n": n,
                    "K": len(ff),
                    "findfg_median_s": tf.median,
                    "dense_median_s": td.median,
                    "ratio": ratio,
                    "exact_checks": checks,
                    "seconds_exact": exact_s,
                    "differ": d,
                }
            )
            report.target(
                f"findfg / dense-float on {inp.label} at n = {n}",
                f"{ratio:.2f} ({fmt_seconds(tf.median)} / {fmt_seconds(td.median)}; "
                f"{checks:,} exact checks in {fmt_seconds(exact_s or 0.0)})",
                f"<= {bound:g}",
                ratio <= bound,
            )
    report.add(t)


def _case_b(report: Report, t: Table, settings: Settings, n: int, friction: str, side: int) -> None:
    # Inputs where Case (b) has work: exact key ties (contacts on one straight edge share
    # their edge forces) and lattice inputs; on generic curved objects it has none.
    cases = [(f"lattice-square:{side}", 3.0), ("shape:rect", 1.3), ("shape:L", 1.3)]
    for spec, bound in cases:
        inp = make_input(spec, n, friction)
        say(f"findfg: Case (b) overhead on {inp.label}")
        both = measure_enumerators(inp, ("findfg", "findfg-no-case-b"), settings)
        with_b, without = both["findfg"], both["findfg-no-case-b"]
        if with_b is None or without is None:
            report.target(
                f"Case (b) overhead on {inp.label}",
                f"findfg / findfg-no-case-b {NOT_REGISTERED}",
                f"<= {bound:g}",
                None,
            )
            continue
        _row(t, "findfg", inp, with_b[0].cell(), len(with_b[1]), with_b[0].row())
        _row(t, "findfg-no-case-b", inp, without[0].cell(), len(without[1]), without[0].row())
        ratio = with_b[0].median / without[0].median
        excl = len(with_b[1]) - len(without[1])
        report.target(
            f"Case (b) overhead on {inp.label} (n = {inp.n})",
            f"findfg / findfg-no-case-b = {ratio:.3f}; {excl} Case-(b)-exclusive grasps",
            f"<= {bound:g}",
            ratio <= bound,
        )


def draw_grasps(count: int, friction: str, seed: int) -> tuple[BenchInput, Grasps, str]:
    """``count`` force-closure grasps of the default object, and how they were drawn.

    Every FC grasp of the default object (``findfg``, else ``bruteforce`` with the exact
    tester) at the smallest n found that has at least ``count`` (K grows about as n^3:
    n is raised by (count / K)^(1/3) with 5 % to spare), then a seeded uniform subset.
    """
    method = "findfg" if is_registered("enumerators", "findfg") else "bruteforce"
    n = 20
    while comb(n, 3) < 3 * count:
        n += 1
    while True:
        inp = make_input("default", n, friction)
        g = enumerate_grasps(inp.fans, method)
        if len(g) >= count:
            break
        n = max(n + 1, ceil(n * 1.05 * (count / max(len(g), 1)) ** (1 / 3)))
    rng = np.random.default_rng(seed)
    pick = np.sort(rng.choice(len(g), size=count, replace=False))
    how = (
        f"a seeded uniform subset of the {len(g):,} force-closure grasps ({method}) of the "
        f"default object with n = {n}, friction {friction}"
    )
    # A subset of a proven set is proven: the metric skips the oracle as in a run.
    return inp, Grasps(g.triples[pick], n=n, proven=g.proven), how


def run_rank(
    report: Report,
    settings: Settings,
    count: int,
    friction: str,
    metrics: Sequence[str] | None,
) -> None:
    """Time ``metrics`` (default: epsilon and every other registered metric) over grasps."""
    say(f"rank: drawing {count:,} grasps")
    inp, grasps, how = draw_grasps(count, friction, settings.seed)
    report.note(f"grasps: {how}")
    t = Table(
        "rank",
        f"Metric time over {len(grasps):,} grasps (rank_grasps, from Fans)",
        ["metric", "time", "per grasp"],
    )
    names = list(metrics or ["epsilon", *sorted(m for m in registry("metrics") if m != "epsilon")])
    for m in names:
        if not is_registered("metrics", m):
            t.rows.append([m, NOT_REGISTERED, "-"])
            report.target("epsilon over 500,000 grasps", NOT_REGISTERED, "<= 0.25 s median", None)
            continue
        say(f"rank: metric {m}")
        timing, _ = time_call(lambda m=m: rank_grasps(inp.fans, grasps, m), settings)
        t.rows.append([m, timing.cell(), fmt_seconds(timing.median / max(1, len(grasps)))])
        t.records.append({"metric": m, "grasps": len(grasps), "n": inp.n, **timing.row()})
        if m == "epsilon":
            full = len(grasps) == 500_000
            measured = f"median {fmt_seconds(timing.median)}"
            if not full:  # a smaller run (tests): no verdict, a linear estimate
                scaled = timing.median * 500_000 / max(1, len(grasps))
                measured += f" over {len(grasps):,} only (linear estimate {fmt_seconds(scaled)})"
            report.target(
                "epsilon over 500,000 grasps",
                measured,
                "<= 0.25 s median",
                (timing.median <= 0.25) if full else None,
            )
            # the same grasps without the proven mark: the exact oracle re-decides closure
            say("rank: metric epsilon on grasps not marked proven")
            bare = grasps.replace(proven=False)
            timing, _ = time_call(lambda b=bare: rank_grasps(inp.fans, b, "epsilon"), settings)
            t.rows.append(
                ["epsilon (not proven)", timing.cell(), fmt_seconds(timing.median / len(grasps))]
            )
            t.records.append({"metric": "epsilon-unproven", "grasps": len(grasps), **timing.row()})
    report.add(t)
