"""Time PolygonShape validation on outlines with many vertices: docs/objects.md.

    .venv/bin/python docs/scripts/measure_polygon_validation.py

A circle (the sweep meets only neighbouring edges) and a meander of long parallel stripes
joined at alternate ends (every edge overlaps every other along x).
"""

from __future__ import annotations

import time

import numpy as np
import shapely
from fcgrasp.api import PolygonShape


def meander(stripes: int) -> np.ndarray:
    pts = []
    for k in range(stripes):
        a, b = (0.0, 2.0 * k), (100.0, 2.0 * k)
        pts += [a, b] if k % 2 == 0 else [b, a]
    outline = shapely.LineString(pts).buffer(0.4, cap_style="flat", join_style="mitre")
    return np.asarray(outline.exterior.coords)[:-1]


def circle(n: int) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.stack([np.cos(t), np.sin(t)], 1)


def main() -> None:
    cases = {
        "circle": circle(20_000),
        "circle ": circle(100_000),
        "meander of 1,000 stripes": meander(1000),
        "meander of 3,000 stripes": meander(3000),
    }
    for name, v in cases.items():
        t = []
        for _ in range(3):
            t0 = time.perf_counter()
            PolygonShape([v])
            t.append(time.perf_counter() - t0)
        print(f"{name.strip()}: {len(v):,} vertices, validation median {sorted(t)[1]:.3f} s")


if __name__ == "__main__":
    main()
