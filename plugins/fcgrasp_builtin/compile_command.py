"""``fcgrasp compile``: compile the exact kernels once, as a visible step (issue 22).

The kernels (``fcgrasp.jit``) are numba functions cached on disk. This command runs the
embedded default pipeline and every gallery config (``configs/gallery``), in both keep
modes, each into a throw-away log, so that numba compiles every kernel specialisation
those runs use and writes it to its cache. Then it builds one ahead-of-time extension
module of every kernel those runs called, for the argument types they met
(:func:`fcgrasp.jit.build_aot`): ``fcgrasp run`` and the workers of ``fcgrasp batch``
(the same pipeline, one object per job) load the kernels from it without importing
numba; a type it lacks, or a changed source, falls back to numba's cache. The README's
``make run`` calls it first. Without a C compiler only numba's cache is filled (one line).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from fcgrasp import hookimpl


def workloads() -> list[tuple[str, dict]]:
    """(label, config) of every run the command makes: default and gallery, keep all/top."""
    from fcgrasp.api import load_config, packaged_config_path

    paths = [None] + sorted(packaged_config_path("gallery").glob("*.yaml"))
    runs = []
    for path in paths:
        cfg = load_config(path)
        label = "default" if path is None else f"gallery/{Path(path).name}"
        runs.append((label, cfg))
        top = dict(cfg, rank=dict(cfg["rank"], keep="top"))
        runs.append((f"{label} (keep: top)", top))
    return runs


def _compile(args: argparse.Namespace) -> int:
    import os

    from fcgrasp import jit, run_pipeline
    from fcgrasp.api import set_quiet

    set_quiet(args.quiet)
    os.environ["FCGRASP_NO_AOT"] = "1"  # these runs go through numba, to see every type
    runs = workloads()
    print(
        f"fcgrasp compile: numba compiles the exact kernels for {len(runs)} runs "
        "(the default pipeline and the gallery); cached on disk for later runs",
        file=sys.stderr,
        flush=True,
    )
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="fcgrasp-compile-") as tmp:
        for i, (label, cfg) in enumerate(runs):
            before = jit.compiles_seen()
            t0 = time.perf_counter()
            run_pipeline(cfg, out=str(Path(tmp) / f"{i}.mcap"), force=True, source=label)
            if not args.quiet:
                done = jit.compiles_seen() - before
                print(
                    f"  {label}: {done} kernels compiled, {time.perf_counter() - t0:.1f} s",
                    file=sys.stderr,
                    flush=True,
                )
    total = jit.compiles_seen()
    print(
        f"compile: {total} kernels compiled in {time.perf_counter() - start:.1f} s"
        + (" (all were in numba's cache already)" if total == 0 else "")
    )
    if args.no_aot:
        return 0
    used = [k for k in jit.registered() if k._impl is not None and k._jit is not None]
    if jit.aot_is_current(used):
        print(f"compile: the ahead-of-time module is current: {jit.aot_dir()}")
        return 0
    print(
        f"fcgrasp compile: building the ahead-of-time module of {len(used)} kernels "
        "(numba.pycc, a C compiler): later processes load them without numba",
        file=sys.stderr,
        flush=True,
    )
    t0 = time.perf_counter()
    try:
        path, count = jit.build_aot(used)
    except Exception as exc:  # no C compiler, no setuptools, ...: numba's cache stays
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        print(
            f"compile: no ahead-of-time module ({type(exc).__name__}: {first}); "
            "the kernels load from numba's cache",
        )
        return 0
    print(f"compile: {count} functions ahead of time in {time.perf_counter() - t0:.1f} s: {path}")
    return 0


@hookimpl
def register_commands(cli):
    p = cli.add_command(
        "compile",
        _compile,
        help="compile the exact kernels now (numba, cached): later runs start at once",
    )
    p.add_argument("--quiet", action="store_true", help="no line per run")
    p.add_argument(
        "--no-aot", action="store_true", help="only numba's cache, no ahead-of-time module"
    )
