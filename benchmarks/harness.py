"""Timing, sampling, fitting and machine description shared by every benchmark suite."""

from __future__ import annotations

import gc
import json
import os
import platform
import resource
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
from fcgrasp.api import registry, triple_keys

__all__ = [
    "Timing",
    "Settings",
    "time_call",
    "time_interleaved",
    "is_registered",
    "loglog_exponent",
    "crossover",
    "machine_info",
    "run_child",
    "say",
]


def say(message: str) -> None:
    """A progress line on stderr (stdout carries the report)."""
    print(f"[bench] {message}", file=sys.stderr, flush=True)


@dataclass(frozen=True)
class Settings:
    """How hard a suite measures.

    repeats:    timed runs per measurement (after ``warmup`` untimed ones).
    warmup:     untimed runs first (imports, caches, first-touch allocations).
    max_seconds: cap on the timed work of one measurement; repeats drop (to at least 1)
                when one run is long.
    budget:     brute force whose full run would take longer than this (estimated from a
                pilot) is timed on a fixed random sample of triples and extrapolated.
    seed:       seed of every random sample.
    quick:      fewer points and smaller budgets (``--quick``).
    """

    repeats: int = 5
    warmup: int = 1
    max_seconds: float = 60.0
    budget: float = 30.0
    seed: int = 0
    quick: bool = False


@dataclass(frozen=True)
class Timing:
    """Wall-clock seconds of repeated runs of one computation.

    seconds: (r,) timed runs in order, warm-up excluded, already multiplied by ``scale``.
    warmup:  number of untimed runs before them.
    sample:  (sampled triples, all triples) when the time is extrapolated from a sample,
             else None; then ``scale = all / sampled``.
    """

    seconds: tuple[float, ...]
    warmup: int = 0
    sample: tuple[int, int] | None = None

    @property
    def extrapolated(self) -> bool:
        return self.sample is not None

    @property
    def median(self) -> float:
        return float(np.median(self.seconds))

    @property
    def min(self) -> float:
        return float(np.min(self.seconds))

    @property
    def max(self) -> float:
        return float(np.max(self.seconds))

    @property
    def iqr(self) -> tuple[float, float]:
        q1, q3 = np.percentile(self.seconds, [25, 75])
        return float(q1), float(q3)

    @property
    def repeats(self) -> int:
        return len(self.seconds)

    def cell(self) -> str:
        """Markdown cell: median with min-max over the repeats, extrapolation marked."""
        s = f"{fmt_seconds(self.median)}"
        if self.repeats > 1:
            s += f" [{fmt_seconds(self.min)}-{fmt_seconds(self.max)}, r={self.repeats}]"
        if self.sample:
            s += " (extrap.)"
        return s

    def row(self) -> dict[str, Any]:
        """CSV columns."""
        q1, q3 = self.iqr
        return {
            "median_s": self.median,
            "min_s": self.min,
            "max_s": self.max,
            "q1_s": q1,
            "q3_s": q3,
            "repeats": self.repeats,
            "warmup": self.warmup,
            "extrapolated": self.extrapolated,
            "sampled_triples": self.sample[0] if self.sample else "",
            "all_triples": self.sample[1] if self.sample else "",
        }


def fmt_mib(nbytes: float) -> str:
    """Bytes as the reports write memory: ``1,332 MiB``."""
    return f"{nbytes / 2**20:,.0f} MiB"


def fmt_seconds(s: float) -> str:
    """Seconds in the unit that keeps 3-4 digits; nothing measured (an exact stage that
    did not run) reads ``0 s``, not ``0 ns``."""
    if s == 0:
        return "0 s"
    if s < 1e-6:
        return f"{s * 1e9:.0f} ns"
    if s < 1e-3:
        return f"{s * 1e6:.0f} us"
    if s < 1:
        return f"{s * 1e3:.1f} ms"
    return f"{s:.2f} s"


def time_call(
    fn: Callable[[], Any],
    settings: Settings,
    *,
    repeats: int | None = None,
    scale: float = 1.0,
    sample: tuple[int, int] | None = None,
) -> tuple[Timing, Any]:
    """Run ``fn`` ``warmup`` times untimed, then time up to ``repeats`` runs.

    Repeats are capped so the timed work stays within ``settings.max_seconds`` (judged
    from the warm-up, or the first timed run without warm-up); at least one run is timed.
    Returns the Timing (times multiplied by ``scale``) and the last run's result.
    """
    want = max(1, settings.repeats if repeats is None else repeats)
    one: float | None = None  # duration of one run, once known
    result = None
    for _ in range(settings.warmup):
        gc.collect()
        t0 = time.perf_counter()
        result = fn()
        one = time.perf_counter() - t0
    times: list[float] = []
    while len(times) < want:
        if times and one is not None and (len(times) + 1) * one > settings.max_seconds:
            break
        gc.collect()
        t0 = time.perf_counter()
        result = fn()
        dt = time.perf_counter() - t0
        times.append(dt * scale)
        one = dt if one is None else one
    return Timing(tuple(times), settings.warmup, sample), result


def time_interleaved(
    fns: Sequence[Callable[[], Any]], settings: Settings
) -> list[tuple[Timing, Any]]:
    """Like :func:`time_call` for several computations, their timed runs interleaved.

    Round-robin order (A B A B ...) spreads slow drifts of a shared machine's load over
    all of them, so their ratio is steadier than from back-to-back blocks. Repeats are
    capped so one round times ``max_seconds / repeats`` at most (at least one round).
    """
    if not fns:
        return []
    results: list[Any] = [None] * len(fns)
    one = [0.0] * len(fns)
    for i, fn in enumerate(fns):
        for _ in range(settings.warmup):
            gc.collect()
            t0 = time.perf_counter()
            results[i] = fn()
            one[i] = time.perf_counter() - t0
    times: list[list[float]] = [[] for _ in fns]
    for r in range(max(1, settings.repeats)):
        if r and (r + 1) * sum(one) > settings.max_seconds:
            break
        for i, fn in enumerate(fns):
            gc.collect()
            t0 = time.perf_counter()
            results[i] = fn()
            dt = time.perf_counter() - t0
            times[i].append(dt)
            one[i] = one[i] or dt
    return [(Timing(tuple(t), settings.warmup), res) for t, res in zip(times, results, strict=True)]


def is_registered(kind: str, name: str) -> bool:
    return name in registry(kind)


def count_missing(a: np.ndarray, b: np.ndarray, n: int) -> int:
    """Rows of ``a`` that are not rows of ``b``."""
    return int(np.count_nonzero(~np.isin(triple_keys(a, n), triple_keys(b, n))))


def loglog_exponent(x: Sequence[float], y: Sequence[float]) -> float:
    """Least-squares slope p of log y = p log x + c (the growth exponent); nan if < 2 points."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = (x > 0) & (y > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])


def crossover(ns: Sequence[float], ours: Sequence[float], theirs: Sequence[float]) -> str:
    """Where ``ours`` becomes faster than ``theirs`` (both times over ``ns``), in words.

    The crossover is the last change from slower to faster, interpolated linearly in
    (n, log time ratio); ``ours`` must stay faster beyond it.
    """
    ns = np.asarray(ns, dtype=float)
    d = np.log(np.asarray(ours, dtype=float)) - np.log(np.asarray(theirs, dtype=float))
    if len(d) == 0:
        return "no points"
    if np.all(d < 0):
        return f"faster at every measured n ({int(ns[0])}..{int(ns[-1])})"
    if d[-1] >= 0:
        return f"not faster at n = {int(ns[-1])} (largest measured)"
    last = int(np.nonzero(d >= 0)[0][-1])  # last point where ours is not faster
    x0, x1, d0, d1 = ns[last], ns[last + 1], d[last], d[last + 1]
    n_cross = x0 + (x1 - x0) * d0 / (d0 - d1)
    changes = int(np.count_nonzero(np.diff(np.sign(d)) != 0))
    note = f" (time ratio changes sign {changes} times: noisy)" if changes > 1 else ""
    return f"n ~ {n_cross:.0f} (faster for every measured n >= {int(x1)}){note}"


def _blas() -> str:
    try:
        deps = np.show_config(mode="dicts").get("Build Dependencies", {})  # numpy >= 1.26
        b = deps.get("blas", {})
        conf = b.get("openblas configuration", "")
        return f"{b.get('name', '?')} {b.get('version', '')}" + (f" ({conf})" if conf else "")
    except Exception:  # older numpy: no dict mode
        return "unknown (numpy.show_config has no dict mode)"


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _git_commit() -> str:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "describe", "--always", "--dirty"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        return out.stdout.strip() if out.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        return ""


def machine_info() -> dict[str, Any]:
    """The machine and software a run measured: CPU, cores, Python, numpy, BLAS, load."""
    from fcgrasp import __version__

    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    threads = {
        k: os.environ[k]
        for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
        if k in os.environ
    }
    return {
        "date_utc": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S"),
        "cpu": _cpu_model(),
        "logical_cores": os.cpu_count(),
        "usable_cores": usable,
        "load_average_1_5_15": [round(x, 2) for x in os.getloadavg()],
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "blas": _blas(),
        "thread_env": threads or "unset",
        "fcgrasp": __version__,
        "git": _git_commit(),
    }


@dataclass
class ChildRun:
    """A computation run in a fresh interpreter (peak memory of that process alone)."""

    result: dict[str, Any]
    peak_rss_bytes: int
    children_peak_rss_bytes: int
    notes: list[str] = field(default_factory=list)


def run_child(spec: dict[str, Any], timeout: float = 3600.0) -> ChildRun:
    """Run ``python -m fcgrasp_bench.child SPEC`` and read its time and peak memory.

    The child reports its own ``getrusage(RUSAGE_SELF).ru_maxrss``; the parent also reads
    ``getrusage(RUSAGE_CHILDREN).ru_maxrss`` after it ends (the largest child so far, a
    cross-check). Linux reports ru_maxrss in KiB.
    """
    proc = subprocess.run(
        [sys.executable, "-m", "fcgrasp_bench.child", json.dumps(spec)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"benchmark child failed (exit {proc.returncode}): {tail}")
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    return ChildRun(result, int(result["peak_rss_kib"]) * 1024, children)
