"""Measuring registered methods by name: enumerators from Fans, brute force per tester.

Every function returns None (or says so) when a name is not registered, so a suite can
print "not registered" in that column instead of failing.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from math import comb
from typing import Any

import numpy as np
from fcgrasp import Grasps
from fcgrasp.api import enumerate_grasps, lookup, registry, sample_triples, triple_keys

from .harness import (
    Settings,
    Timing,
    count_missing,
    is_registered,
    time_call,
    time_interleaved,
)
from .inputs import BenchInput

__all__ = [
    "NOT_REGISTERED",
    "Brute",
    "measure_enumerator",
    "measure_enumerators",
    "measure_bruteforce",
    "tester_rate",
    "fastest_tester",
    "read_stat",
    "SEED_TESTERS",
    "ordered_testers",
]

NOT_REGISTERED = "not registered"
# the chapter's Table 5.1 columns, in its order; other registered testers follow
SEED_TESTERS = ("nsc", "bm", "llc", "gjk", "liu", "zw")
PILOT_TRIPLES = 20_000
PILOT_SECONDS = 0.05


def ordered_testers(only: Sequence[str] | None = None) -> list[str]:
    """Tester names for a table: the chapter's six first, then every other registered one."""
    if only:
        return list(only)
    extra = sorted(t for t in registry("testers") if t not in SEED_TESTERS)
    return [*SEED_TESTERS, *extra]


def measure_enumerator(
    inp: BenchInput, name: str, settings: Settings, **options: Any
) -> tuple[Timing, Grasps] | None:
    """Time ``enumerate_grasps(fans, name)``: fans to sorted unique triples. None if absent."""
    if not is_registered("enumerators", name):
        return None
    return time_call(lambda: enumerate_grasps(inp.fans, name, **options), settings)


def measure_enumerators(
    inp: BenchInput, names: Sequence[str], settings: Settings
) -> dict[str, tuple[Timing, Grasps] | None]:
    """Time several enumerators on one input, runs interleaved (for steady ratios).

    Maps every name to its (Timing, Grasps), or None when it is not registered.
    """
    present = [m for m in names if is_registered("enumerators", m)]
    fns = [lambda m=m: enumerate_grasps(inp.fans, m) for m in present]
    timed = dict(zip(present, time_interleaved(fns, settings), strict=True))
    return {m: timed.get(m) for m in names}


@dataclass(frozen=True)
class Brute:
    """Brute force over all C(n, 3) triples with one tester.

    timing:     full run, or a sample's time scaled to all triples (``timing.sample``).
    grasps:     the full run's result (None when extrapolated).
    checked:    triples whose answer was compared with the reference set (0: none).
    mismatches: of those, how many disagree with the reference (e.g. findfg's set).
    """

    tester: str
    timing: Timing
    grasps: Grasps | None
    checked: int
    mismatches: int


def tester_rate(inp: BenchInput, tester: str, settings: Settings) -> float:
    """Triples per second of ``tester`` on a fixed random sample (after a warm-up call).

    The sample starts at 100 triples and grows 4-fold until it takes PILOT_SECONDS or
    holds PILOT_TRIPLES, so slow testers cost little and fast ones are timed long enough.
    """
    impl = lookup("testers", tester, "tester").impl
    total = comb(inp.n, 3)
    sample = sample_triples(inp.n, min(PILOT_TRIPLES, total), settings.seed + 1)
    impl(inp.fans, sample[:10])  # warm-up
    size = min(100, len(sample))
    while True:
        t0 = time.perf_counter()
        impl(inp.fans, sample[:size])
        dt = time.perf_counter() - t0
        if dt >= PILOT_SECONDS or size >= len(sample):
            return size / max(dt, 1e-9)
        size = min(4 * size, len(sample))


def measure_bruteforce(
    inp: BenchInput,
    tester: str,
    settings: Settings,
    reference: Grasps | None = None,
    rate: float | None = None,
) -> Brute | None:
    """Time brute force with ``tester``; extrapolate from a sample beyond the budget.

    A pilot estimates the full time; if (warm-up + one run) fits ``settings.budget`` the
    ``bruteforce`` enumerator runs in full, otherwise the tester is timed on a fixed
    random sample sized to the budget and the time is scaled by C(n,3) / sample (this
    leaves out brute force's triple generation, a small part). With ``reference``, the
    answers are compared with it (all triples, or the sample).
    """
    if not is_registered("testers", tester):
        return None
    n, total = inp.n, comb(inp.n, 3)
    rate = rate or tester_rate(inp, tester, settings)
    if total / rate * (settings.warmup + 1) <= settings.budget:
        timing, grasps = time_call(
            lambda: enumerate_grasps(inp.fans, "bruteforce", tester=tester), settings
        )
        mism = 0
        if reference is not None:
            mism = count_missing(grasps.triples, reference.triples, n)
            mism += count_missing(reference.triples, grasps.triples, n)
        return Brute(tester, timing, grasps, total if reference is not None else 0, mism)
    runs = settings.warmup + min(settings.repeats, 3)
    # at least 200 triples and 20 ms of work, so a tiny budget still times something
    size = int(min(total, max(200, rate * 0.02, rate * settings.budget / runs)))
    sample = sample_triples(n, size, settings.seed)
    impl = lookup("testers", tester, "tester").impl
    timing, answer = time_call(
        lambda: impl(inp.fans, sample),
        settings,
        repeats=min(settings.repeats, 3),
        scale=total / size,
        sample=(size, total),
    )
    mism = 0
    if reference is not None:
        inside = np.isin(triple_keys(sample, n), triple_keys(reference.triples, n))
        mism = int(np.count_nonzero(np.asarray(answer, dtype=bool) != inside))
    return Brute(tester, timing, None, size if reference is not None else 0, mism)


def fastest_tester(
    inp: BenchInput, testers: Sequence[str], settings: Settings
) -> tuple[str | None, dict[str, float]]:
    """The registered tester with the highest pilot rate on ``inp``, and every rate."""
    rates = {t: tester_rate(inp, t, settings) for t in testers if is_registered("testers", t)}
    if not rates:
        return None, rates
    return max(rates, key=lambda t: rates[t]), rates


def read_stat(stats: Mapping[str, Any], keys: Sequence[str]) -> tuple[Any, str | None]:
    """The first of ``keys`` present in ``stats``: (value, key), or (None, None)."""
    for k in keys:
        if k in stats and stats[k] is not None:
            return stats[k], k
    return None, None
