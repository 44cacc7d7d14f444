"""``fcgrasp batch``: the pipeline over a data set of object files (docs/batch.md).

Added through the ``register_commands`` hook like any plugin's command. Flags override the
config's ``batch:`` section (its defaults: ``configs/default.yaml``), and
:class:`fcgrasp.options.BatchSection` checks the result. Exit status: 0 when every object
is ok, 1 when any failed, 2 for a bad config or command line, 130 on Ctrl-C (the summary
keeps every finished row), 143 on SIGTERM (the same: a ``kill``, a job scheduler stopping it).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from fcgrasp import hookimpl


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is: the running jobs stopped, the summary complete."""


_TERMINATED: list[int] = []  # SIGTERM came in this batch (the exception may lose its type)


def _terminate(signum, frame):
    # Ray turns a KeyboardInterrupt raised while it waits in compiled code into a plain one
    # (a Ray batch then said "interrupted", exit 130), so the signal is also noted here
    _TERMINATED.append(signum)
    raise _Terminated


def _batch(args: argparse.Namespace) -> int:
    from fcgrasp.api import set_quiet
    from fcgrasp.batch import run_batch

    set_quiet(args.quiet)
    result = None
    progress = {"every": args.progress_every, "seconds": args.progress_seconds}
    main_thread = threading.current_thread() is threading.main_thread()
    _TERMINATED.clear()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        result = run_batch(
            args.config,
            args.objects,
            args.out,
            executor=args.executor,
            workers=args.workers,
            timeout=args.timeout,
            max_file_mb=args.max_file_mb,
            force=True if args.force else None,
            address=args.address,
            show_progress=not args.quiet,
            progress=progress,
        )
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, _Terminated) or bool(_TERMINATED)
        what = "terminated" if terminated else "interrupted"
        print(
            f"fcgrasp: {what} (the summary keeps every finished object; "
            "run the same command again to go on)",
            file=sys.stderr,
        )
        return 143 if terminated else 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    ok, failed = result.ok, result.failed
    line = (
        f"batch: {len(result.rows)} object{'' if len(result.rows) == 1 else 's'}: "
        f"{ok} ok, {failed} failed "
        f"({result.ran} run, {result.skipped} already ok); summary: {result.summary}"
    )
    if result.plot:
        line += f"; plot: {result.plot}"
    print(line)
    for warning in result.warnings:
        print(f"fcgrasp: warning: {warning}", file=sys.stderr)
    for row in result.rows:
        if row["status"] != "ok":
            err = row["error"]
            print(
                f"  failed: {err}"
                if err.startswith(row["object"])
                else f"  failed: {row['object']}: {err}"
            )
    return result.exit_code


@hookimpl
def register_commands(cli):
    p = cli.add_command(
        "batch",
        _batch,
        help="run the pipeline over many object files (local processes or Ray)",
    )
    p.add_argument("config", nargs="?", help="YAML config whose object: is the template")
    p.add_argument(
        "--objects",
        nargs="+",
        metavar="PATTERN",
        help="object files: globs (** recurses), files or folders (default: batch.objects)",
    )
    p.add_argument("--out", help="output folder: summary.parquet, summary.png, logs/")
    p.add_argument("--executor", help="registered executor: local, ray, ... (batch.executor)")
    p.add_argument(
        "--workers", type=int, help="jobs at once (default: batch.workers, else the usable cores)"
    )
    p.add_argument("--timeout", type=float, help="seconds per object (default: batch.timeout)")
    p.add_argument(
        "--max-file-mb", type=float, help="larger files fail their row (default: batch.max_file_mb)"
    )
    p.add_argument("--address", help="Ray cluster address (default: $FCGRASP_RAY_ADDRESS)")
    p.add_argument("--force", action="store_true", help="run objects already ok again")
    p.add_argument("--quiet", action="store_true", help="no progress bar or lines")
    p.add_argument(
        "--progress-every",
        type=int,
        metavar="N",
        help="off a terminal: a progress line every N objects (default: a tenth of them)",
    )
    p.add_argument(
        "--progress-seconds",
        type=float,
        default=30.0,
        metavar="S",
        help="off a terminal: a progress line at least every S seconds (default 30)",
    )
