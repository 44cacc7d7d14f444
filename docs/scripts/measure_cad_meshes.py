"""How many CAD meshes give an outline: sections and silhouettes along z and x.

    .venv/bin/python docs/scripts/measure_cad_meshes.py DIR [--exclude random_urdfs]
        [--close caps|none] [--json OUT]

Every ``*.obj``/``*.stl``/``*.ply``/``*.glb`` under DIR (docs/objects.md used pybullet
3.2.7's ``pybullet_data`` without ``random_urdfs``: robot links, grippers, household and
scene meshes; ``pip download --no-deps pybullet`` and unzip) is cut through its
bounding-box centre with normal z and with normal x (``mesh-section``) and projected along
z and x (``mesh-silhouette``), each built as the object stage builds it (the outline and
its exact validation, no contacts). A failure is the error's one line, classed by its
wording; anything but an ``FcgraspError`` is counted as a crash.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from collections import Counter
from pathlib import Path

from fcgrasp import FcgraspError
from fcgrasp_builtin.shapes.meshes import mesh_section, mesh_silhouette

SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb")
AXES = {"z": [0.0, 0.0, 1.0], "x": [1.0, 0.0, 0.0]}


def failure_class(message: str, file: Path) -> str:
    text = message.replace(str(file), "FILE")
    text = re.sub(r"\[[^\]]*\]", "[..]", text)
    text = re.sub(r"-?\d+(\.\d+)?(e-?\d+)?", "#", text)
    return text[:100]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", type=Path)
    ap.add_argument("--exclude", action="append", default=[])
    ap.add_argument("--close", default=None, help="mesh-section's close option")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    files = sorted(
        p
        for p in args.dir.rglob("*")
        if p.suffix.lower() in SUFFIXES and not any(x in str(p) for x in args.exclude)
    )
    report = {}
    for kind in ("mesh-section", "mesh-silhouette"):
        fails: Counter[str] = Counter()
        example: dict[str, str] = {}
        caps, seconds, slow, cases = [], [], [], 0
        for f in files:
            for axis, n in AXES.items():
                cases += 1
                t0 = time.perf_counter()
                try:
                    if kind == "mesh-section":
                        extra = {} if args.close is None else {"close": args.close}
                        shape = mesh_section(file=str(f), normal=n, **extra)
                    else:
                        shape = mesh_silhouette(file=str(f), normal=n)
                except FcgraspError as exc:
                    why = failure_class(str(exc), f)
                    fails[why] += 1
                    example.setdefault(why, f"{f.name} {axis}")
                    continue
                except Exception as exc:  # noqa: BLE001 - counted, not hidden
                    why = f"CRASH {type(exc).__name__}: {exc}"[:100]
                    fails[why] += 1
                    example.setdefault(why, f"{f.name} {axis}")
                    continue
                seconds.append(time.perf_counter() - t0)
                slow.append((seconds[-1], f"{f.name} {axis}"))
                caps.append(
                    1.0 - getattr(shape, "material_length", shape.perimeter) / shape.perimeter
                )
        ok = cases - sum(fails.values())
        capped = [c for c in caps if c > 0]
        report[kind] = {
            "cases": cases,
            "ok": ok,
            "capped": len(capped),
            "cap_fraction_median": sorted(capped)[len(capped) // 2] if capped else 0.0,
            "median_s": sorted(seconds)[len(seconds) // 2] if seconds else None,
            "max_s": max(seconds) if seconds else None,
            "slowest": [f"{name} {t:.2f} s" for t, name in sorted(slow)[::-1][:3]],
            "failures": [
                {"count": c, "reason": r, "example": example[r]} for r, c in fails.most_common()
            ],
        }
        r = report[kind]
        print(
            f"{kind}: {ok} / {cases} = {ok / max(cases, 1):.1%} give an outline "
            f"({len(capped)} with caps, median cap fraction {r['cap_fraction_median']:.3f}; "
            f"median {r['median_s']:.3f} s, max {r['max_s']:.3f} s; slowest {r['slowest']})"
        )
        for x in r["failures"]:
            print(f"  {x['count']:4d}  {x['reason']}  (e.g. {x['example']})")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
