"""How many real meshes and drawings give an outline, end to end: docs/objects.md's rates.

    .venv/bin/python docs/scripts/measure_real_inputs.py meshes DIR [--limit N] [--json OUT]
    .venv/bin/python docs/scripts/measure_real_inputs.py svgs DIR [--limit N] [--json OUT]

``meshes``: every ``*.obj``/``*.stl``/``*.ply`` under DIR (docs/objects.md used pybullet
3.2.7's ``pybullet_data/random_urdfs``: 1,000 objects, ``pip download pybullet`` and unzip)
through ``mesh-section`` (the plane through the bounding-box centre, normal z) and through
``mesh-silhouette`` (normal z). ``svgs``: every ``*.svg`` under DIR (simple-icons and
bootstrap-icons from npm: ``npm pack simple-icons``) through ``vector``.

Each file is run end to end as a user would: ``run_pipeline`` with 60 uniform contacts,
friction "1120/6351", the ``findfg`` enumerator, default ranking, no log. A failure is the
error's one line, classed by its wording (file names and numbers removed); anything but
an ``FcgraspError`` is counted as a crash (a traceback would reach the user).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from collections import Counter
from pathlib import Path

from fcgrasp import FcgraspError, run_pipeline

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb")


def config(obj: dict) -> dict:
    return {
        "name": "measure",
        "object": obj,
        "contacts": {"sampler": "uniform", "count": 60},
        "fans": {"builder": "coulomb", "friction": "1120/6351"},
        "closure": {"enumerator": "findfg"},
    }


def failure_class(message: str, file: Path) -> str:
    text = message.replace(str(file), "FILE")
    text = re.sub(r"\[[^\]]*\]", "[..]", text)
    text = re.sub(r"-?\d+(\.\d+)?(e-?\d+)?", "#", text)
    return text[:110]


def run_one(obj: dict, file: Path) -> tuple[str | None, float, dict]:
    t0 = time.perf_counter()
    try:
        result = run_pipeline(config(obj))
    except FcgraspError as exc:
        return failure_class(str(exc), file), time.perf_counter() - t0, {}
    except Exception as exc:  # noqa: BLE001 - counted, not hidden
        return f"CRASH {type(exc).__name__}: {exc}"[:110], time.perf_counter() - t0, {}
    info = {
        "object_s": result.timings["object"],
        "K": len(result.grasps),
        "notes": list(result.object_notes),
    }
    return None, time.perf_counter() - t0, info


def measure(kind: str, files: list[Path]) -> dict:
    sources = {
        "meshes": [("mesh-section", {}), ("mesh-silhouette", {})],
        "svgs": [("vector", {})],
    }[kind]
    report = {}
    for otype, extra in sources:
        fails: Counter[str] = Counter()
        example: dict[str, str] = {}
        bodies: Counter[str] = Counter()
        repaired = 0
        object_s = []
        t0 = time.perf_counter()
        for i, f in enumerate(files):
            why, _, info = run_one({"type": otype, "file": str(f), **extra}, f)
            if why is not None:
                fails[why] += 1
                example.setdefault(why, f.name)
            else:
                object_s.append(info["object_s"])
                m = re.search(r"(\d+) bod", info["notes"][0]) if info["notes"] else None
                bodies["1" if m is None or m.group(1) == "1" else ">1"] += 1
                repaired += any("repaired" in n for n in info["notes"])
            if (i + 1) % 100 == 0:
                print(f"  {otype}: {i + 1}/{len(files)}", file=sys.stderr)
        ok = len(files) - sum(fails.values())
        report[otype] = {
            "files": len(files),
            "ok": ok,
            "rate": ok / len(files) if files else 0.0,
            "several_bodies": bodies[">1"],
            "repaired": repaired,
            "object_stage_median_s": sorted(object_s)[len(object_s) // 2] if object_s else None,
            "object_stage_max_s": max(object_s) if object_s else None,
            "seconds": time.perf_counter() - t0,
            "failures": [
                {"count": c, "reason": r, "example": example[r]} for r, c in fails.most_common()
            ],
        }
    return report


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("kind", choices=["meshes", "svgs"])
    ap.add_argument("dir", type=Path)
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    suffixes = MESH_SUFFIXES if args.kind == "meshes" else (".svg",)
    files = sorted(p for p in args.dir.rglob("*") if p.suffix.lower() in suffixes)
    files = files[: args.limit]
    report = measure(args.kind, files)
    for otype, r in report.items():
        print(
            f"{otype}: {r['ok']} / {r['files']} = {r['rate']:.1%} end to end "
            f"({r['several_bodies']} with several bodies, {r['repaired']} repaired; object "
            f"stage median {r['object_stage_median_s']:.4f} s, max "
            f"{r['object_stage_max_s']:.4f} s; {r['seconds']:.0f} s in all)"
        )
        for f in r["failures"]:
            print(f"  {f['count']:5d}  {f['reason']}  (e.g. {f['example']})")
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
