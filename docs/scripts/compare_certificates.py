"""The testers before the certificates (commit cf688f4: outside its band a row got its float
method's answer) against the current ones (a float answer is kept only when an exact check
of a certificate confirms it), in one process.

    .venv/bin/python docs/scripts/compare_certificates.py [--triples 20000] [--rounds 3]

Needs the git history (the former package is read with ``git show``, ``_history``).
Prints, for both versions:

1. answers unlike ``exact`` where the float methods are made wrong outside their bands:
   ``BAND = 0`` on the friction-boundary cases of tests/test_tester_bands.py;
   ``ROUNDING_HEADROOM = 0`` on boundary cases 1e11 from the frame origin; the power-of-two
   scaling switched off on the issue's 1e-10 reproducer and on the same fans times 2^480;
2. us per query on random triples of the cost table's input (docs/testers.md), the two
   versions alternated, and whether their answers are the same;
3. the current testers' tally on that input (``_common.TALLY``): rows in the band, rows
   certified by the method's own certificate or by a chosen one, rows whose certificate
   failed (exact sign);
4. ``--parts``: instead of 2 and 3, the cost of the parts on blocks of 4,096 of those
   triples, alternated ``--rounds`` times: the float method (``{tester}_decision``), the
   certificate checks (``_common.settled`` on its decision) and, for scale, the exact sign
   of the same rows (``fcgrasp.closure.positively_spans``), us per row (median of rounds).
"""

from __future__ import annotations

import argparse
import importlib
import tempfile
import time
import warnings
from pathlib import Path

import fcgrasp
import numpy as np
from _history import package_at
from fcgrasp.api import all_triples
from fcgrasp.testing import (
    boundary_test_cases,
    closure_triples,
    friction_boundary_cases,
    star_contacts,
)

OLD = "cf688f4"
FOLDER = "plugins/fcgrasp_builtin/testers"
TESTERS = ["nsc", "bm", "llc", "gjk", "liu", "zw", "lp"]
SLOW = {"bm": 5, "liu": 5, "lp": 5}  # fewer triples for the per-triple and LP testers


def _no_scaling(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(w, dtype=np.float64).copy(), np.ones(len(w), dtype=bool)


def families() -> list[tuple[str, str, object, fcgrasp.Fans, np.ndarray]]:
    """(name, what to patch, value, fans, triples)."""
    out = []
    fans, tri, _ = boundary_test_cases()
    out.append(("friction boundary cases, BAND = 0", "BAND", 0.0, fans, tri))
    p, n = star_contacts(40, 0.3, 5, seed=3)
    p = p + [1e11, -1e11 / 3]
    fans, tri, _ = friction_boundary_cases(p, n, closure_triples(p, n, 16, 2))
    out.append(
        ("boundary cases at 1e11, ROUNDING_HEADROOM = 0", "ROUNDING_HEADROOM", 0.0, fans, tri)
    )
    thin = [[1, 0], [2, 0], [6, 1]], np.array([[0, 1], [0, 1], [-1, 0]])
    for scale, label in ((1e-10, "1e-10"), (2.0**480, "2^480")):
        f = fcgrasp.build_fans(thin[0], thin[1] * scale, "3/4")
        out.append((f"issue reproducer x {label}, no scaling", "normalised_rows", _no_scaling, f,
                    np.array([[0, 1, 2]])))  # fmt: skip
    return out


def wrong_answers(pkg: str, name: str, attr: str, value: object, fans, tri, ex) -> str:
    """Answers of tester ``name`` of package ``pkg`` unlike ``ex`` with ``attr`` patched
    (or what it raised)."""
    mod = importlib.import_module(f"{pkg}.{name}")
    common = importlib.import_module(f"{pkg}._common")
    target = mod if attr == "BAND" else common
    saved = getattr(target, attr)
    setattr(target, attr, value)
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            got = getattr(mod, name)(fans, tri)
    except Exception as exc:  # noqa: BLE001 - a crash is reported, not hidden
        return f"raised {type(exc).__name__}"
    finally:
        setattr(target, attr, saved)
    return str(int((got != ex).sum()))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--triples", type=int, default=20_000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--parts", action="store_true")
    a = ap.parse_args()
    if a.parts:
        parts(a.rounds)
        return
    with tempfile.TemporaryDirectory() as tmp:
        old = package_at(OLD, FOLDER, Path(tmp), "old_testers")
        new = "fcgrasp_builtin.testers"
        print("| family | rows | " + " | ".join(TESTERS) + " |")
        for label, attr, value, fans, tri in families():
            ex = fcgrasp.test_grasps(fans, tri, "exact")
            cells = []
            for t in TESTERS:
                before = wrong_answers(old, t, attr, value, fans, tri, ex)
                after = wrong_answers(new, t, attr, value, fans, tri, ex)
                cells.append(f"{before} / {after}")
            print(f"| {label} | {len(tri)} | " + " | ".join(cells) + " |", flush=True)

        common = importlib.import_module(f"{new}._common")
        p, n = star_contacts(200, 0.3, 5, seed=3)
        fans = fcgrasp.build_fans(p, n, "1120/6351")
        tri = all_triples(200)
        tri = tri[np.sort(np.random.default_rng(0).choice(len(tri), a.triples, replace=False))]
        for name in TESTERS:
            fns = {tag: getattr(importlib.import_module(f"{pkg}.{name}"), name)
                   for tag, pkg in (("old", old), ("new", new))}  # fmt: skip
            t = tri[: a.triples // SLOW.get(name, 1)]
            times: dict[str, list[float]] = {"old": [], "new": []}
            same = True
            for _ in range(a.rounds):
                got = {}
                for tag, fn in fns.items():
                    common.TALLY.clear()
                    t0 = time.perf_counter()
                    got[tag] = fn(fans, t)
                    times[tag].append((time.perf_counter() - t0) / len(t) * 1e6)
                same &= bool((got["old"] == got["new"]).all())
            tally = {k: common.TALLY[k] for k in ("band", "native", "chosen", "exact")}
            fmt = " ".join
            print(
                f"{name}: {len(t)} triples, us per query before "
                f"{fmt(f'{x:.1f}' for x in times['old'])}, with certificates "
                f"{fmt(f'{x:.1f}' for x in times['new'])}; same answers {same}; {tally}",
                flush=True,
            )


def parts(rounds: int) -> None:
    """us per row of each tester's float method, of its certificate checks, and of the
    exact sign, on 4,096 random triples of the cost table's input, in one run."""
    from fcgrasp.api import normalised_rows, positively_spans
    from fcgrasp_builtin.testers import _common

    p, n = star_contacts(200, 0.3, 5, seed=3)
    fans = fcgrasp.build_fans(p, n, "1120/6351")
    tri = all_triples(200)
    tri = tri[np.sort(np.random.default_rng(1).choice(len(tri), 4096, replace=False))]
    w, _ = normalised_rows(_common.triple_wrenches(fans, tri))
    print("| tester | float method | certificate checks | exact sign | checks / exact |")
    for name in TESTERS:
        kernel = getattr(importlib.import_module(f"fcgrasp_builtin.testers.{name}"),
                         f"{name}_decision")  # fmt: skip
        ww = w[: len(w) // SLOW.get(name, 1)]
        times: dict[str, list[float]] = {"float": [], "check": [], "exact": []}
        for _ in range(rounds):
            t0 = time.perf_counter()
            d = kernel(ww)
            t1 = time.perf_counter()
            _common.settled(ww, d)
            t2 = time.perf_counter()
            positively_spans(ww)
            t3 = time.perf_counter()
            for k, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2), strict=True):
                times[k].append(dt / len(ww) * 1e6)
        med = {k: float(np.median(v)) for k, v in times.items()}
        print(
            f"| {name} | {med['float']:.2f} | {med['check']:.2f} | {med['exact']:.2f} | "
            f"{med['check'] / med['exact']:.1f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
