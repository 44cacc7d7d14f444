"""Sweep fcgrasp's components against the independent rational oracle (issue 29).

    .venv/bin/python docs/scripts/sweep_exact.py [--quick] [--friction-only]
        [--testers-only] [--no-bands]

Families: the issue's reproducers; small integer contact sets with their points scaled by
2^k and, separately, their normals scaled by 2^k, k from -1000 to 1000; coincident
contacts; contacts far from the frame origin. For each fan set every component is run on
all C(n, 3) triples and compared with ``tests/rational_oracle.py`` (Fractions, no fcgrasp
code): findfg, findfg-no-case-b (the triples holding a positively spanning four-wrench
subset), findfg's two-finger pairs, and the bruteforce enumerator with every tester.
Printed per component: fan sets answered wrongly, refused (InputError), crashed (any
other exception), and the wrong triples in all. Then critical_friction on the same
triples: its documented check (closure at alpha* (1 + 1e-9), none at alpha* (1 - 1e-9),
decided by the rational oracle on exact edges) and "never" = exactly pi/2.

``--testers-only`` runs only the testers (no findfg, no critical_friction);
``--no-bands`` first sets every float tester's ``BAND`` and ``_common.ROUNDING_HEADROOM``
to 0, so that their float answers are taken outside any band: what then keeps a float
error from being an answer is the certificates alone (docs/testers.md, "Certificates").
"""

from __future__ import annotations

import math
import sys
import warnings
from collections import Counter
from fractions import Fraction
from itertools import combinations
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))

import fcgrasp  # noqa: E402
from fcgrasp import InputError
from rational_oracle import positively_spans_rational  # noqa: E402

TESTERS = ("exact", "nsc", "bm", "llc", "gjk", "liu", "zw", "lp")


def _frac_rows(w: np.ndarray) -> list[tuple[Fraction, ...]]:
    return [tuple(Fraction(float(x)) for x in row) for row in np.asarray(w).reshape(-1, 3)]


def oracle_sets(w: np.ndarray) -> tuple[set, set, set]:
    """(force-closure triples, four-wrench triples, two-finger pairs) of fans w (n, 2, 3)."""
    n = len(w)
    rows = [_frac_rows(w[i]) for i in range(n)]
    pairs = {
        (i, j) for i, j in combinations(range(n), 2) if positively_spans_rational(rows[i] + rows[j])
    }
    fc, four = set(), set()
    for t in combinations(range(n), 3):
        six = rows[t[0]] + rows[t[1]] + rows[t[2]]
        if positively_spans_rational(six):
            fc.add(t)
            if any(positively_spans_rational(list(s)) for s in combinations(six, 4)):
                four.add(t)
    return fc, four, pairs


def components(fans: fcgrasp.Fans):
    """name -> a function returning the component's answer as a set."""
    n = len(fans)
    everything = np.array(list(combinations(range(n), 3)), dtype=np.int64)

    def grasps(method):
        return lambda: {tuple(map(int, r)) for r in fcgrasp.enumerate_grasps(fans, method).triples}

    def pairs():
        return {tuple(map(int, r)) for r in fcgrasp.enumerate_grasps(fans, "findfg").pairs}

    def tester(name):
        def run():
            got = fcgrasp.test_grasps(fans, everything, tester=name)
            return {tuple(map(int, r)) for r in everything[got]}

        return run

    out = {"findfg": grasps("findfg"), "findfg-no-case-b": grasps("findfg-no-case-b")}
    out["findfg.pairs"] = pairs
    if "--testers-only" in sys.argv:
        out = {}
    out.update({f"tester {t}": tester(t) for t in TESTERS})
    return out


def base_sets(count: int, seed: int = 29) -> list[tuple[np.ndarray, np.ndarray]]:
    """Small integer contact sets (n = 5): points in [-6, 6]^2, normals in [-3, 3]^2."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        p = rng.integers(-6, 7, size=(5, 2)).astype(float)
        nrm = rng.integers(-3, 4, size=(5, 2)).astype(float)
        if np.all(np.any(nrm != 0, axis=1)):
            out.append((p, nrm))
    return out


def families(quick: bool):
    """(family, label, points, normals, friction) inputs."""
    yield (
        "reproducers",
        "item 1 (2^-560)",
        [[1, 0], [2, 0], [5, 6]],
        np.array([[0, 1], [0, 1], [0, -1]]) * 2.0**-560,
        "3/4",
    )
    yield (
        "reproducers",
        "item 2 (2^600)",
        [[1, 0], [2, 0], [5, 6]],
        np.array([[0, 1], [0, 1], [0, -1]]) * 2.0**600,
        "3/4",
    )
    yield (
        "reproducers",
        "item 3 (1e-10)",
        [[1, 0], [2, 0], [6, 1]],
        np.array([[0, 1], [0, 1], [-1, 0]]) * 1e-10,
        "3/4",
    )
    yield (
        "reproducers",
        "item 3 (2^480)",
        [[1, 0], [2, 0], [6, 1]],
        np.array([[0, 1], [0, 1], [-1, 0]]) * 2.0**480,
        "3/4",
    )
    step = 250 if quick else 100
    bases = base_sets(2 if quick else 4)
    for b, (p, nrm) in enumerate(bases):
        for fr in ("3/4", 0.5):
            for k in range(-1000, 1001, step):
                yield "points x 2^k", f"base {b} {fr} k={k}", p * 2.0**k, nrm, fr
                yield "normals x 2^k", f"base {b} {fr} k={k}", p, nrm * 2.0**k, fr
    for b, (p, nrm) in enumerate(bases):
        q = p.copy()
        q[1] = q[0]
        q[3] = q[2]
        yield "coincident", f"base {b}", q, nrm, "3/4"
        for s in (2.0**30, 2.0**52, 1e15, 2.0**80):
            yield "far", f"base {b} shift {s:g}", p + s, nrm, "3/4"
            yield "far", f"base {b} shift {s:g} float", p + s, nrm, 0.5


def sweep(quick: bool) -> None:
    wrong: Counter = Counter()
    refused: Counter = Counter()
    crashed: Counter = Counter()
    bad_rows: Counter = Counter()
    sets: Counter = Counter()
    messages: dict = {}
    for fam, label, p, nrm, fr in families(quick):
        try:
            fans = fcgrasp.build_fans(np.asarray(p, float), np.asarray(nrm, float), fr)
        except InputError as exc:
            refused["build_fans"] += 1
            messages.setdefault("build_fans", f"{label}: {exc}")
            continue
        fc, four, pairs = oracle_sets(fans.wrenches)
        want = {"findfg": fc, "findfg-no-case-b": four, "findfg.pairs": pairs}
        for name, run in components(fans).items():
            sets[name] += 1
            try:
                got = run()
            except InputError as exc:
                refused[name] += 1
                messages.setdefault(name, f"{label}: {exc}")
                continue
            except Exception as exc:  # noqa: BLE001 - counted, that is the point
                crashed[name] += 1
                messages.setdefault(name, f"{label}: {type(exc).__name__}: {exc}")
                continue
            ref = want.get(name, fc)
            if got != ref:
                wrong[name] += 1
                bad_rows[name] += len(got ^ ref)
                messages.setdefault(name + " wrong", f"{fam} {label}")
    print("component | fan sets | wrong | wrong triples | refused | crashed")
    for name in sets:
        print(
            f"{name} | {sets[name]} | {wrong[name]} | {bad_rows[name]} | {refused[name]} | "
            f"{crashed[name]}"
        )
    print(f"build_fans refused: {refused['build_fans']}")
    for k, v in messages.items():
        print(f"  first {k}: {v}")


def _edges(p, nrm, mu: Fraction) -> list[tuple[Fraction, ...]]:
    rows = []
    for (x, y), (nx, ny) in zip(p, nrm, strict=True):
        x, y, nx, ny = (Fraction(float(v)) for v in (x, y, nx, ny))
        for s in (1, -1):
            fx, fy = nx - s * mu * ny, ny + s * mu * nx
            rows.append((fx, fy, x * fy - y * fx))
    return rows


def sweep_friction(quick: bool) -> None:
    """critical_friction's documented check, decided on exact edges n +- mu t."""
    checked = fails = never_bad = refused = crashed = 0
    first = None
    inputs = list(families(quick))
    inputs.append(
        ("item 4", "coincident", [[2, 3], [-2, 2], [2, 3]], [[-3, -1], [0, 3], [2, 0]], "3/4")
    )
    for fam, label, p, nrm, _ in inputs:
        p, nrm = np.asarray(p, float), np.asarray(nrm, float)
        tri = np.array(list(combinations(range(len(p)), 3)), dtype=np.int64)
        try:
            a = fcgrasp.critical_friction(fcgrasp.Contacts(p, nrm), tri)
        except InputError:
            refused += 1
            continue
        except Exception as exc:  # noqa: BLE001
            crashed += 1
            first = first or f"{label}: {type(exc).__name__}: {exc}"
            continue
        for t, al in zip(tri, a, strict=True):
            checked += 1
            pp, nn = p[t], nrm[t]
            ok = True
            if al == math.pi / 2:
                ok = not positively_spans_rational(_edges(pp, nn, Fraction(2) ** 300))
            elif al >= math.pi / 2 or al < 0:
                never_bad += 1
                ok = False
            else:
                up = al * (1 + 1e-9) if al > 0 else 1e-9
                ok = positively_spans_rational(_edges(pp, nn, Fraction(math.tan(up))))
                if al > 0:
                    ok &= not positively_spans_rational(
                        _edges(pp, nn, Fraction(math.tan(al * (1 - 1e-9))))
                    )
                # "never" answered below pi/2: no closure even at a huge friction
                if not positively_spans_rational(_edges(pp, nn, Fraction(2) ** 300)):
                    never_bad += 1
                    ok = False
            if not ok:
                fails += 1
                first = first or f"{fam} {label} triple {t.tolist()}: {al!r}"
    print(
        f"critical_friction: {checked} triples, {fails} fail the check "
        f"({never_bad} 'never' not exactly pi/2), {refused} sets refused, {crashed} crashed"
    )
    if first:
        print(f"  first: {first}")


def no_bands() -> None:
    """Every float tester's band (and the conditioning's rounding headroom) set to 0."""
    import importlib

    from fcgrasp_builtin.testers import _common

    _common.ROUNDING_HEADROOM = 0.0
    for t in TESTERS[1:]:
        mod = importlib.import_module(f"fcgrasp_builtin.testers.{t}")
        mod.BAND = 0.0


if __name__ == "__main__":
    warnings.simplefilter("ignore")  # overflow warnings of the float methods, rounded p/q
    np.seterr(all="ignore")
    quick = "--quick" in sys.argv
    if "--no-bands" in sys.argv:
        no_bands()
    if "--friction-only" not in sys.argv:
        sweep(quick)
    if "--testers-only" not in sys.argv:
        sweep_friction(quick)
