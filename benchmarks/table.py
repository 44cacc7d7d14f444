"""``fcgrasp bench table``: the chapter's Tables 5.1-5.3 on the gallery objects, in one run.

Table 5.1: ``findfg`` time and, in the same run, each tester's brute-force time as a
percentage of it (100 % = as fast as findfg, below 100 % faster). Table 5.2: ``findfg``
against ``findfg-no-case-b`` (runs interleaved), ratio = without / with, and the
Case-(b)-exclusive grasps (set difference). Table 5.3: grasps found with repeats and
unique, read from ``Grasps.stats``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from fcgrasp import Grasps

from .chapter import chapter_tables
from .harness import Settings, Timing, count_missing, fmt_seconds, say
from .inputs import BenchInput, gallery_inputs
from .measure import (
    NOT_REGISTERED,
    Brute,
    measure_bruteforce,
    measure_enumerators,
    ordered_testers,
    read_stat,
)
from .report import Report, Table

__all__ = ["run_table", "FOUND_KEYS", "UNIQUE_KEYS", "CASE_B_KEYS"]

# Grasps.stats keys read (first present wins), as enumerators may name them
FOUND_KEYS = ("found", "found_with_repeats", "reported", "found_total")
UNIQUE_KEYS = ("unique",)
CASE_B_KEYS = ("case_b_exclusive", "case_b_only")


@dataclass
class ObjectRun:
    inp: BenchInput
    findfg: tuple[Timing, Grasps] | None
    no_case_b: tuple[Timing, Grasps] | None
    brute: dict[str, Brute | None] = field(default_factory=dict)


def _pct(x: float) -> str:
    return f"{x:,.2f}"


def run_table(
    report: Report,
    settings: Settings,
    n: int,
    friction: str,
    objects: Sequence[str],
    testers: Sequence[str] | None,
) -> list[ObjectRun]:
    inputs, notes = gallery_inputs(tuple(objects), n, friction, settings)
    for x in notes:
        report.note(x)
    names = ordered_testers(testers)
    runs: list[ObjectRun] = []
    for inp in inputs:
        report.note(inp.note)
        say(f"table: object {inp.label} ({inp.source}), n = {inp.n}: findfg")
        both = measure_enumerators(inp, ("findfg", "findfg-no-case-b"), settings)
        f = both["findfg"]
        run = ObjectRun(inp, f, both["findfg-no-case-b"])
        for t in names:
            say(f"table: object {inp.label}: brute force with tester {t}")
            run.brute[t] = measure_bruteforce(inp, t, settings, reference=f[1] if f else None)
        runs.append(run)
    _table_5_1(report, runs, names, friction)
    _table_5_2(report, runs)
    _table_5_3(report, runs)
    for t in chapter_tables():
        report.add(t)
    return runs


def _table_5_1(report: Report, runs: list[ObjectRun], names: list[str], friction: str) -> None:
    pct = Table(
        "table5_1",
        f"Table 5.1: findfg time and brute-force time of each tester as % of it "
        f"(n = {runs[0].inp.n if runs else '?'}, friction {friction})",
        ["Object", "fans (build)", "findfg", *(f"{t} %" for t in names)],
    )
    absolute = Table(
        "table5_1_seconds",
        "Table 5.1, absolute brute-force times (and agreement with findfg's set)",
        ["Object", *names],
    )
    sums: dict[str, list[float]] = {t: [] for t in ["findfg", *names]}
    for r in runs:
        ff = r.findfg[0] if r.findfg else None
        row = [
            r.inp.label,
            r.inp.fan_timing.cell() if r.inp.fan_timing else "-",
            ff.cell() if ff else f"findfg {NOT_REGISTERED}",
        ]
        arow = [r.inp.label]
        rec: dict[str, Any] = {
            "object": r.inp.label,
            "source": r.inp.source,
            "n": r.inp.n,
            "fans_median_s": r.inp.fan_timing.median if r.inp.fan_timing else "",
            "findfg_median_s": ff.median if ff else "",
        }
        if ff:
            sums["findfg"].append(ff.median)
        for t in names:
            b = r.brute.get(t)
            if b is None:
                row.append(NOT_REGISTERED)
                arow.append(NOT_REGISTERED)
                continue
            ratio = 100.0 * b.timing.median / ff.median if ff else None
            mark = " (extrap.)" if b.timing.extrapolated else ""
            row.append(_pct(ratio) + mark if ratio is not None else "n/a (no findfg)")
            check = ""
            if b.checked:
                check = (
                    f"; {b.mismatches} of {b.checked:,} differ"
                    if b.mismatches
                    else f"; agrees on {b.checked:,}"
                )
            arow.append(b.timing.cell() + check)
            if ratio is not None:
                sums[t].append(ratio)
            rec.update(
                {
                    f"{t}_median_s": b.timing.median,
                    f"{t}_min_s": b.timing.min,
                    f"{t}_max_s": b.timing.max,
                    f"{t}_repeats": b.timing.repeats,
                    f"{t}_pct_of_findfg": ratio if ratio is not None else "",
                    f"{t}_extrapolated": b.timing.extrapolated,
                    f"{t}_sample": b.timing.sample[0] if b.timing.sample else "",
                    f"{t}_checked": b.checked,
                    f"{t}_mismatches": b.mismatches,
                }
            )
            if b.mismatches:
                report.note(
                    f"object {r.inp.label}: tester {t} disagrees with findfg on "
                    f"{b.mismatches} of {b.checked:,} triples checked"
                )
        pct.rows.append(row)
        absolute.rows.append(arow)
        pct.records.append(rec)
    if len(runs) > 1:
        avg = ["avg", "", fmt_seconds(float(np.mean(sums["findfg"]))) if sums["findfg"] else "-"]
        avg += [_pct(float(np.mean(sums[t]))) if sums[t] else "-" for t in names]
        pct.rows.append(avg)
    report.add(pct)
    report.add(absolute)
    if any(b is not None and b.timing.extrapolated for r in runs for b in r.brute.values()):
        report.note(
            "(extrap.): the tester was timed on a fixed random sample of distinct triples "
            "(seeded) and its time scaled by C(n,3) / sample; the brute-force enumerator's "
            "own triple generation is not included in that estimate."
        )


def _table_5_2(report: Report, runs: list[ObjectRun]) -> None:
    t = Table(
        "table5_2",
        "Table 5.2: findfg with Case (b) (original) and without (findfg-no-case-b, modified)",
        ["Object", "findfg", "findfg-no-case-b", "ratio % (without / with)", "Case (b) exclusive"],
    )
    ratios = []
    for r in runs:
        if r.findfg is None or r.no_case_b is None:
            missing = [
                name
                for name, x in (("findfg", r.findfg), ("findfg-no-case-b", r.no_case_b))
                if x is None
            ]
            t.rows.append([r.inp.label, *(["-"] * 3), f"{', '.join(missing)} {NOT_REGISTERED}"])
            continue
        (tf, gf), (tm, gm) = r.findfg, r.no_case_b
        n = r.inp.n
        exclusive = count_missing(gf.triples, gm.triples, n)
        extra = count_missing(gm.triples, gf.triples, n)  # must be 0: without Case (b) is a subset
        stat, key = read_stat(gf.stats, CASE_B_KEYS)
        ratio = 100.0 * tm.median / tf.median
        ratios.append(ratio)
        cell = str(exclusive)
        if key is not None and stat != exclusive:
            cell += f" (stats[{key!r}] says {stat})"
        if extra:
            cell += f"; {extra} found ONLY without Case (b)"
            report.note(
                f"object {r.inp.label}: findfg-no-case-b reports {extra} triples findfg does not"
            )
        t.rows.append([r.inp.label, tf.cell(), tm.cell(), _pct(ratio), cell])
        t.records.append(
            {
                "object": r.inp.label,
                "findfg_median_s": tf.median,
                "no_case_b_median_s": tm.median,
                "ratio_pct": ratio,
                "case_b_exclusive": exclusive,
                "no_case_b_extra": extra,
                "stats_case_b_exclusive": stat if key else "",
            }
        )
    if len(ratios) > 1:
        t.rows.append(["avg", "", "", _pct(float(np.mean(ratios))), ""])
    report.add(t)


def _table_5_3(report: Report, runs: list[ObjectRun]) -> None:
    t = Table(
        "table5_3",
        "Table 5.3: findfg's grasps found with repeats and unique (ratio = unique / found)",
        ["Object", "found (with repeats)", "unique", "ratio %"],
    )
    for r in runs:
        if r.findfg is None:
            t.rows.append([r.inp.label, f"findfg {NOT_REGISTERED}", "-", "-"])
            continue
        g = r.findfg[1]
        found, fkey = read_stat(g.stats, FOUND_KEYS)
        unique, ukey = read_stat(g.stats, UNIQUE_KEYS)
        if unique is None:
            unique = len(g)
        if unique != len(g):
            report.note(
                f"object {r.inp.label}: stats[{ukey!r}] = {unique} but findfg returned {len(g)}"
            )
        ratio = 100.0 * unique / found if found else None
        t.rows.append(
            [
                r.inp.label,
                f"{found:,}" if found is not None else f"n/a (no stats key {'/'.join(FOUND_KEYS)})",
                f"{unique:,}",
                _pct(ratio) if ratio is not None else "-",
            ]
        )
        t.records.append(
            {
                "object": r.inp.label,
                "found_with_repeats": found if found is not None else "",
                "unique": unique,
                "ratio_pct": ratio if ratio is not None else "",
                "found_key": fkey or "",
            }
        )
    report.add(t)
