"""Measure the baseline testers: disagreements with ``exact`` on degenerate lattice inputs,
and cost per query at n = 200 (docs/testers.md).

    .venv/bin/python docs/scripts/measure_testers.py lattice
    .venv/bin/python docs/scripts/measure_testers.py band
    .venv/bin/python docs/scripts/measure_testers.py cost [--lp-sample 3000]
    .venv/bin/python docs/scripts/measure_testers.py batch
    .venv/bin/python docs/scripts/measure_testers.py paths
    .venv/bin/python docs/scripts/measure_testers.py gjkcap
    .venv/bin/python docs/scripts/measure_testers.py bruteforce --tester nsc
"""

from __future__ import annotations

import argparse
import time

import fcgrasp
import numpy as np
from fcgrasp.api import all_triples
from fcgrasp.testing import lattice_polygon_contacts, lattice_square, random_lattice_polygon
from fcgrasp_builtin.testers import _lp

TESTERS = ["nsc", "bm", "llc", "gjk", "liu", "zw", "lp"]
SLOW = ("bm",)  # the per-triple scipy tester
SLOW_STEP = 8


def lattice_cases() -> list[tuple[str, fcgrasp.Fans]]:
    """The degenerate inputs of docs/testers.md, with exact integer wrenches."""
    cases = []
    for side, fr in ((8, "1120/6351"), (10, "1/2"), (12, "3/4")):
        p, n = lattice_square(side)
        cases.append((f"square {side}, {fr}", fcgrasp.build_fans(p, n, fr)))
    tri = np.array([[0, 0], [12, 0], [0, 9]])
    p, n = lattice_polygon_contacts(tri)
    cases.append(("triangle (0,0)(12,0)(0,9), 1120/6351", fcgrasp.build_fans(p, n, "1120/6351")))
    rng = np.random.default_rng(7)
    for k in range(10):
        v = random_lattice_polygon(rng, size=8, max_vertices=6)
        p, n = lattice_polygon_contacts(v)
        if len(p) >= 3:
            fr = ("1120/6351", "1/3")[k % 2]
            name = f"random polygon {k} (size 8, seed 7), {fr}"
            cases.append((name, fcgrasp.build_fans(p, n, fr)))
    # Large coordinates: the square of side 20 scaled by 5000 (torque ~ 1e5 x force).
    p, n = lattice_square(100_000, 5_000)
    cases.append(("square 100000 step 5000, 1120/6351", fcgrasp.build_fans(p, n, "1120/6351")))
    rng = np.random.default_rng(5)
    for k in range(8):
        v = random_lattice_polygon(rng, size=100_000, max_vertices=6)
        p, n = lattice_polygon_contacts(v)
        idx = np.unique(np.linspace(0, len(p) - 1, min(len(p), 40)).astype(int))
        if len(idx) >= 3:
            name = f"random polygon {k} (size 1e5, seed 5, <= 40 contacts), 1120/6351"
            cases.append((name, fcgrasp.build_fans(p[idx], n[idx], "1120/6351")))
    # Far frame origin: the square of side 12 translated, torque about a distant origin.
    p, n = lattice_square(12)
    for off in (10**4, 10**6, 10**8):
        name = f"square 12 translated by ({off + 7}, {off // 3}), 1120/6351"
        cases.append((name, fcgrasp.build_fans(p + [off + 7, off // 3], n, "1120/6351")))
    # Coincident contacts: every contact of the square of side 6 given twice.
    p, n = lattice_square(6)
    name = "square 6, each contact twice, 1120/6351"
    cases.append((name, fcgrasp.build_fans(np.repeat(p, 2, 0), np.repeat(n, 2, 0), "1120/6351")))
    return cases


def lattice() -> None:
    total = {t: [0, 0] for t in TESTERS}  # false positives, false negatives
    ntri = nfc = 0
    for name, fans in lattice_cases():
        tri = all_triples(len(fans))
        ex = fcgrasp.test_grasps(fans, tri, "exact")
        ntri += len(tri)
        nfc += int(ex.sum())
        row = []
        for t in TESTERS:
            if t in SLOW:  # per-triple scipy testers: every SLOW_STEP-th triple of big cases
                step = SLOW_STEP if len(tri) > 5000 else 1
                got = np.zeros(len(tri), dtype=bool)
                got[::step] = fcgrasp.test_grasps(fans, tri[::step], t)
                sel = np.zeros(len(tri), dtype=bool)
                sel[::step] = True
                fp, fn = int((got & ~ex & sel).sum()), int((~got & ex & sel).sum())
                total[t][0] += fp
                total[t][1] += fn
                row.append(f"{fp}/{fn}" + ("" if step == 1 else f" (1/{step})"))
                continue
            try:
                got = fcgrasp.test_grasps(fans, tri, t)
            except fcgrasp.InputError:  # outside the tester's domain (docs/testers.md)
                row.append("refused")
                continue
            fp, fn = int((got & ~ex).sum()), int((~got & ex).sum())
            total[t][0] += fp
            total[t][1] += fn
            row.append(f"{fp}/{fn}")
        print(f"| {name} | {len(fans)} | {len(tri)} | {int(ex.sum())} | " + " | ".join(row) + " |")
    print(f"| total | | {ntri} | {nfc} | " + " | ".join(f"{a}/{b}" for a, b in total.values()))


def real_cases() -> list[tuple[str, fcgrasp.Fans, np.ndarray]]:
    """Real objects of the gallery: (h) a key drawn in SVG, (j) a compound mesh's section,
    (k) an open mesh's silhouette; their n = 200 fans, 40,000 sampled triples each."""
    import tempfile
    from pathlib import Path

    gallery = Path(__file__).resolve().parents[2] / "configs" / "gallery"
    out = []
    for g, what in (
        ("h", "key.svg"),
        ("j", "blob807.obj section"),
        ("k", "blob099-top.obj silhouette"),
    ):
        with tempfile.TemporaryDirectory() as tmp:
            run = fcgrasp.run_pipeline(
                fcgrasp.load_config(gallery / f"{g}.yaml"), out=f"{tmp}/r.mcap"
            )
        tri = all_triples(len(run.fans))
        tri = tri[np.random.default_rng(0).choice(len(tri), 40_000, replace=False)]
        out.append((f"gallery ({g}) {what}, 200 contacts, 40000 sampled", run.fans, tri))
    return out


def band_cases() -> list[tuple[str, fcgrasp.Fans, np.ndarray]]:
    """Generic samples, the lattice inputs and the friction-boundary cases of the tests."""
    from fcgrasp.testing import boundary_test_cases, star_contacts

    p, n = star_contacts(200, 0.3, 5, seed=3)
    star = fcgrasp.build_fans(p, n, "1120/6351")
    tri = all_triples(200)
    out = [
        (
            "star 200, 1120/6351, 40000 sampled",
            star,
            tri[np.random.default_rng(0).choice(len(tri), 40_000, replace=False)],
        )
    ]
    for name, fans in lattice_cases():
        out.append((name, fans, all_triples(len(fans))))
    out += real_cases()
    fans, tri, _ = boundary_test_cases()
    out.append(("friction boundary cases (tests/test_tester_bands.py)", fans, tri))
    return out


def band() -> None:
    """Per tester and input: rows settled by the exact sign (in the band), rows whose float
    answer alone is unlike exact's, and rows outside the band whose certificate failed
    (exact sign too; ``_common.TALLY``); "OUTSIDE" counts float answers unlike exact's
    outside the band (each one's certificate must fail). The shipped tester is run too: any
    answer of it unlike exact's is printed as WRONG."""
    import importlib

    from fcgrasp_builtin.testers import _common

    kernels = {  # each float tester's kernel: raw (K, 6, 3) wrenches -> FloatDecision
        t: getattr(importlib.import_module(f"fcgrasp_builtin.testers.{t}"), f"{t}_decision")
        for t in TESTERS
    }
    total = {t: [0, 0, 0, 0, 0] for t in TESTERS}
    for name, fans, tri in band_cases():
        ex = fcgrasp.test_grasps(fans, tri, "exact")
        row = []
        for t in TESTERS:
            step = SLOW_STEP if t in SLOW and len(tri) > 5000 else 1
            sel, want = tri[::step], ex[::step]
            _common.TALLY.clear()
            try:
                got = fcgrasp.test_grasps(fans, sel, t)  # also the tester's domain checks
            except fcgrasp.InputError:
                row.append("refused")
                continue
            failed = _common.TALLY["exact"]
            d = kernels[t](_common.triple_wrenches(fans, sel))
            wrong = d.closure != want
            u, wr, out = int(d.unsure.sum()), int(wrong.sum()), int((wrong & ~d.unsure).sum())
            for k, v in enumerate((len(sel), u, wr, out, failed)):
                total[t][k] += v
            bad = int((got != want).sum())
            row.append(
                f"{u} / {wr} / {failed}"
                + (f" / {out} OUTSIDE" if out else "")
                + (f" / {bad} WRONG" if bad else "")
                + ("" if step == 1 else f" (1/{step})")
            )
        print(f"| {name} | {len(tri)} | {int(ex.sum())} | " + " | ".join(row) + " |", flush=True)
    print("| total rows tested | | | " + " | ".join(str(v[0]) for v in total.values()) + " |")
    print(
        "| total | | | "
        + " | ".join(
            f"{v[1]} / {v[2]} / {v[4]}" + (f" / {v[3]} OUTSIDE" if v[3] else "")
            for v in total.values()
        )
        + " |"
    )


def cost(lp_sample: int) -> None:
    p, n = fcgrasp.testing.star_contacts(200, 0.3, 5, seed=3)
    fans = fcgrasp.build_fans(p, n, "1120/6351")
    tri = all_triples(200)  # 1,313,400 triples
    rng = np.random.default_rng(0)
    sample = {"small": tri[np.sort(rng.choice(len(tri), lp_sample, replace=False))]}
    base = None
    # liu/lp "1 LP per call": the same testers with one LP per HiGHS call (no stacking).
    for t in ["exact"] + TESTERS + ["liu 1 LP per call", "lp 1 LP per call"]:
        name, per_call = t.split()[0], t.endswith("per call")
        batch = sample["small"] if name in SLOW or per_call else tri[::4]
        _lp.BATCH, saved = (1 if per_call else _lp.BATCH), _lp.BATCH
        t0 = time.perf_counter()
        fcgrasp.test_grasps(fans, batch, name)
        us = (time.perf_counter() - t0) / len(batch) * 1e6
        _lp.BATCH = saved
        base = base or us
        print(f"| {t} | {len(batch)} | {us:.2f} | {us / base:.1f} |")


def batch_sizes() -> None:
    """us per query of liu and lp against the number of LPs per stacked HiGHS call."""
    p, n = fcgrasp.testing.star_contacts(200, 0.3, 5, seed=3)
    fans = fcgrasp.build_fans(p, n, "1120/6351")
    tri = all_triples(200)
    tri = tri[np.sort(np.random.default_rng(0).choice(len(tri), 8192, replace=False))]
    saved = _lp.BATCH
    for b in (1, 64, 256, 512, 1024, 2048, 4096):
        row = []
        for t in ("liu", "lp"):
            batch = tri[:1024] if b == 1 else tri
            _lp.BATCH = b
            t0 = time.perf_counter()
            fcgrasp.test_grasps(fans, batch, t)
            row.append(f"{(time.perf_counter() - t0) / len(batch) * 1e6:.1f}")
        print(f"| {b} | " + " | ".join(row) + " |")
    _lp.BATCH = saved


def paths() -> None:
    """How gjk decides: by a GJK tetrahedron, or by the penetration-depth fallback; and how
    many rows the band of gjk and of zw leaves to the exact sign."""
    from fcgrasp_builtin.testers import _common
    from fcgrasp_builtin.testers._gjk import gjk_distance
    from fcgrasp_builtin.testers.gjk import TOL, WEIGHT_TOL, gjk_decision
    from fcgrasp_builtin.testers.zw import zw_decision

    p, n = fcgrasp.testing.star_contacts(200, 0.3, 5, seed=3)
    star = fcgrasp.build_fans(p, n, "1120/6351")
    tri = all_triples(200)
    tri = tri[np.random.default_rng(0).choice(len(tri), 40_000, replace=False)]
    square = fcgrasp.build_fans(*lattice_square(12), "3/4")
    for name, fans, t in (("star 200, 40000 sampled", star, tri), ("square 12, 3/4", square, None)):
        t = all_triples(len(fans)) if t is None else t
        raw = _common.triple_wrenches(fans, t)
        w = _common.conditioned(raw)
        tol = TOL * _common.scale_of(w)
        r = gjk_distance(w, np.zeros((len(w), 3)), tol)
        touching = r.dist <= tol
        tetra = touching & (r.size == 4) & (r.min_weight > WEIGHT_TOL)
        print(
            f"{name}: {len(t)} triples, origin in the hull (GJK) {int(touching.sum())}, "
            f"inside a GJK tetrahedron {int(tetra.sum())}, "
            f"penetration-depth fallback {int((touching & ~tetra).sum())}; band rows to the "
            f"exact sign: gjk {int(gjk_decision(raw).unsure.sum())}, "
            f"zw {int(zw_decision(raw).unsure.sum())}"
        )


def gjk_cap() -> None:
    """How many GJK distance rows (of gjk and of zw) reach the iteration cap and go to the
    enumeration fallback, at the shipped cap and at lower ones, and the answers' agreement."""
    from fcgrasp_builtin.testers import _gjk

    shipped, enumerate_rows, count = _gjk.MAX_ITER, _gjk.nearest_by_enumeration, [0]

    def counted(points: np.ndarray, query: np.ndarray) -> _gjk.GJKResult:
        count[0] += len(points)
        return enumerate_rows(points, query)

    p, n = fcgrasp.testing.star_contacts(200, 0.3, 5, seed=3)
    star = fcgrasp.build_fans(p, n, "1120/6351")
    tri = all_triples(200)
    tri = tri[np.random.default_rng(0).choice(len(tri), 40_000, replace=False)]
    square = fcgrasp.build_fans(*lattice_square(12), "3/4")
    _gjk.nearest_by_enumeration = counted
    try:
        for name, fans, t in (
            ("star 200, 40000 sampled", star, tri),
            ("square 12, 3/4", square, None),
        ):
            t = all_triples(len(fans)) if t is None else t
            ex = fcgrasp.test_grasps(fans, t, "exact")
            for cap in (shipped, 8, 4, 2):
                _gjk.MAX_ITER = cap
                row = []
                for tester in ("gjk", "zw"):
                    count[0] = 0
                    got = fcgrasp.test_grasps(fans, t, tester)
                    row.append(f"{tester}: {count[0]} rows to the fallback, "
                               f"{int((got != ex).sum())} answers unlike exact")  # fmt: skip
                print(f"{name}, cap {cap}: " + "; ".join(row))
    finally:
        _gjk.MAX_ITER, _gjk.nearest_by_enumeration = shipped, enumerate_rows


def bruteforce(tester: str) -> None:
    """A full bruteforce at n = 200 (the cost table's input): grasps, seconds, peak memory."""
    import resource

    p, n = fcgrasp.testing.star_contacts(200, 0.3, 5, seed=3)
    fans = fcgrasp.build_fans(p, n, "1120/6351")
    g = fcgrasp.enumerate_grasps(fans, "bruteforce", tester=tester)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
    print(f"| {tester} | {len(g)} | {g.stats['seconds']:.1f} | {rss} |")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "what", choices=["lattice", "band", "cost", "paths", "gjkcap", "bruteforce", "batch"]
    )
    ap.add_argument("--tester", default="exact")
    ap.add_argument("--lp-sample", type=int, default=3000)
    a = ap.parse_args()
    if a.what == "bruteforce":
        bruteforce(a.tester)
    else:
        run = {"lattice": lattice, "band": band, "paths": paths, "gjkcap": gjk_cap}
        run["batch"] = batch_sizes
        run.get(a.what, lambda: cost(a.lp_sample))()


if __name__ == "__main__":
    main()
