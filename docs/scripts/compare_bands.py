"""Time the float testers before the tolerance bands (commit 176b1c9) against the current
ones, alternated in one process, on random triples of the cost table's input (or of a
gallery object's run: ``--gallery h``).

    .venv/bin/python docs/scripts/compare_bands.py [--triples 20000] [--rounds 3] [--gallery h]

Needs the git history: the former baselines package is read with ``git show`` into a
temporary directory and imported under another name. Prints us per query of each round
and whether the answers are the same.
"""

from __future__ import annotations

import argparse
import importlib
import tempfile
import time
from pathlib import Path

import fcgrasp
import numpy as np
from _history import package_at
from fcgrasp.api import all_triples
from fcgrasp.testing import star_contacts

OLD = "176b1c9"
BASELINES = "plugins/fcgrasp_builtin/baselines"  # the package at OLD, before testers/
TESTERS = ["nsc", "bm", "llc", "gjk", "liu", "zw", "lp"]
SLOW = {"bm": 5, "liu": 5, "lp": 5}  # fewer triples for the per-triple and LP testers


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--triples", type=int, default=20_000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--gallery", help="a gallery letter (e.g. h: the key drawn in SVG) instead")
    a = ap.parse_args()
    if a.gallery:
        cfg = Path(__file__).resolve().parents[2] / "configs" / "gallery" / f"{a.gallery}.yaml"
        with tempfile.TemporaryDirectory() as tmp:
            fans = fcgrasp.run_pipeline(fcgrasp.load_config(cfg), out=f"{tmp}/r.mcap").fans
    else:
        p, n = star_contacts(200, 0.3, 5, seed=3)
        fans = fcgrasp.build_fans(p, n, "1120/6351")
    tri = all_triples(len(fans))
    tri = tri[np.sort(np.random.default_rng(0).choice(len(tri), a.triples, replace=False))]
    with tempfile.TemporaryDirectory() as tmp:
        old_pkg = package_at(OLD, BASELINES, Path(tmp), "old_baselines")
        for name in TESTERS:
            old = getattr(importlib.import_module(f"{old_pkg}.{name}"), name)
            new = getattr(importlib.import_module(f"fcgrasp_builtin.testers.{name}"), name)
            t = tri[: a.triples // SLOW.get(name, 1)]
            times: dict[str, list[float]] = {"old": [], "new": []}
            same = True
            for _ in range(a.rounds):
                got = {}
                for tag, fn in (("old", old), ("new", new)):
                    t0 = time.perf_counter()
                    got[tag] = fn(fans, t)
                    times[tag].append((time.perf_counter() - t0) / len(t) * 1e6)
                same &= bool((got["old"] == got["new"]).all())
            fmt = " ".join
            print(
                f"{name}: {len(t)} triples, us per query before "
                f"{fmt(f'{x:.1f}' for x in times['old'])}, with bands "
                f"{fmt(f'{x:.1f}' for x in times['new'])}; same answers {same}",
                flush=True,
            )


if __name__ == "__main__":
    main()
