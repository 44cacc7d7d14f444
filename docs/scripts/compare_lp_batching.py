"""Time the former liu / lp (commit bc91b57: one dense linprog call per triple) against
the current stacked ones, in one run, on 3,000 random triples of the cost table's input.

    .venv/bin/python docs/scripts/compare_lp_batching.py

Needs the git history (reads the old package with ``git show``, ``_history``).
"""

from __future__ import annotations

import importlib
import tempfile
import time
from pathlib import Path

import fcgrasp
import numpy as np
from _history import package_at
from fcgrasp.api import triples_in_chunks
from fcgrasp.testing import star_contacts

OLD = "bc91b57"


def old_tester(name: str, tmp: Path):
    """The tester ``name`` as committed in OLD (its whole baselines package, so that it
    imports OLD's ``_common``)."""
    pkg = package_at(OLD, "plugins/fcgrasp_builtin/baselines", tmp, "old_baselines")  # at OLD
    return getattr(importlib.import_module(f"{pkg}.{name}"), name)


def main() -> None:
    p, n = star_contacts(200, 0.3, 5, seed=3)
    fans = fcgrasp.build_fans(p, n, "1120/6351")
    tri = np.concatenate(list(triples_in_chunks(200)))
    tri = tri[np.sort(np.random.default_rng(0).choice(len(tri), 3000, replace=False))]
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("liu", "lp"):
            old = old_tester(name, Path(tmp))
            t0 = time.perf_counter()
            a = old(fans, tri)
            t_old = (time.perf_counter() - t0) / len(tri) * 1e6
            t0 = time.perf_counter()
            b = fcgrasp.test_grasps(fans, tri, name)
            t_new = (time.perf_counter() - t0) / len(tri) * 1e6
            same = bool((a == b).all())
            print(f"| `{name}` | {t_old:.1f} | {t_new:.1f} | {t_old / t_new:.1f} | {same} |")


if __name__ == "__main__":
    main()
