"""``fcgrasp bench startup``: what a person meets before a run, and what each new process of
a batch pays again (issue 22): whole commands timed in fresh processes, each the median
of ``repeats`` runs, beside ``python -c "import numpy"`` measured in the same run.

Rows: ``import numpy`` (the yardstick), ``import fcgrasp``, ``fcgrasp --help``, a warm
``fcgrasp run`` (the default config, n = 200, kernels in numba's cache), the first run with
a cold numba cache (its own empty ``NUMBA_CACHE_DIR``: the first run after an install
without ``fcgrasp compile``), the per-process load cost of the kernels (the first closure
in a new process less a warm one in the same process), what a new batch worker's first
object costs over its later ones after the setup every executor runs once per worker
(``fcgrasp.batch._job.setup``, which preloads the kernels), and the per-object overhead of
a warm worker (a pipeline run's wall time less its stages' own time).

Commands run in turn with ``import numpy`` (A B A B ...) and each ratio is one pair's;
children run without PYTHONDONTWRITEBYTECODE, so that they find the bytecode cache a pip
install has. The cold run ignores the ahead-of-time module (``FCGRASP_NO_AOT``): it is what
a pip install meets before ``fcgrasp compile``. ``--doc FILE`` writes the table into
FILE's "Start-up" section.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .harness import Settings, say
from .report import Report, Table

__all__ = ["run_startup", "write_doc_section"]

# Prints the first and a warm closure's seconds, in a fresh process (kernels cached).
_FIRST_CLOSURE = """
import time, numpy as np, fcgrasp
th = np.linspace(0, 2 * np.pi, 200, endpoint=False)
pts = np.c_[np.cos(th), 0.6 * np.sin(th)]
nrm = -np.c_[0.6 * np.cos(th), np.sin(th)]
nrm /= np.linalg.norm(nrm, axis=1)[:, None]
fans = fcgrasp.build_fans(pts, nrm, "1120/6351")
t = [time.perf_counter()]
for _ in range(3):
    fcgrasp.enumerate_grasps(fans)
    t.append(time.perf_counter())
print(t[1] - t[0], min(t[2] - t[1], t[3] - t[2]))
"""

# Prints the first and a later object's wall time in a new batch worker, after the setup
# every executor runs once per worker (a Ray worker has no forkserver preload).
_FIRST_OBJECT = """
import time, fcgrasp
from fcgrasp.batch._job import setup
setup()
cfg = fcgrasp.load_config(None)
t = [time.perf_counter()]
for _ in range(3):
    fcgrasp.run_pipeline(cfg, out={out!r}, force=True)
    t.append(time.perf_counter())
print(t[1] - t[0], min(t[2] - t[1], t[3] - t[2]))
"""

# Prints a pipeline run's wall time and its stages' own time, in a warm process.
_PER_OBJECT = """
import time, fcgrasp
cfg = fcgrasp.load_config(None)
fcgrasp.run_pipeline(cfg, out={out!r}, force=True)
rows = []
for _ in range({repeats}):
    t0 = time.perf_counter()
    r = fcgrasp.run_pipeline(cfg, out={out!r}, force=True)
    rows.append((time.perf_counter() - t0, sum(r.timings.values())))
rows.sort()
wall, own = rows[len(rows) // 2]
print(wall, own)
"""


def _child_env(env: dict[str, str] | None = None) -> dict[str, str]:
    """The children's environment: as given (else this process's), without
    PYTHONDONTWRITEBYTECODE, so the warm-up run leaves the bytecode cache a pip install
    has (without it every run would compile fcgrasp's sources again: about 70 ms)."""
    import os

    out = dict(os.environ if env is None else env)
    out.pop("PYTHONDONTWRITEBYTECODE", None)
    return out


def _wall(cmd: list[str], env: dict[str, str] | None = None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=_child_env(env))
    return time.perf_counter() - t0


_NUMPY = [sys.executable, "-c", "import numpy"]


def _paired(
    cmd: list[str], repeats: int, env: dict[str, str] | None = None
) -> tuple[float, float, list[float]]:
    """(median wall seconds, median ratio to ``import numpy``, the numpy runs): ``cmd`` and
    ``python -c "import numpy"`` in turn, A B A B ..., after one warm-up of each (the page
    cache, numba's cache, the bytecode cache); each ratio is one pair's, so a drift of the
    machine's speed during the run moves both sides of it."""
    _wall(cmd, env)
    _wall(_NUMPY)
    walls, numpy_walls, ratios = [], [], []
    for _ in range(repeats):
        a = _wall(cmd, env)
        b = _wall(_NUMPY)
        walls.append(a)
        numpy_walls.append(b)
        ratios.append(a / b)
    return statistics.median(walls), statistics.median(ratios), numpy_walls


def _fcgrasp() -> list[str]:
    return [sys.executable, "-m", "fcgrasp"]


def run_startup(rep: Report, st: Settings, cold_repeats: int, doc: Path | None) -> None:
    """Measure the start-up table (module doc) into ``rep``; ``doc``: also write it there."""
    import os

    py = sys.executable
    n = max(st.repeats, 5) if not st.quick else st.repeats
    rows: list[tuple[str, float, float | None, str]] = []  # what, seconds, x numpy, note
    numpy_runs: list[float] = []

    def paired(what: str, cmd: list[str], note: str = "") -> None:
        say(f"startup: {what}, {n} runs beside import numpy")
        sec, ratio, base = _paired(cmd, n)
        numpy_runs.extend(base)
        rows.append((what, sec, ratio, note))

    paired("`import fcgrasp`", [py, "-c", "import fcgrasp"])
    paired("`fcgrasp --help`", [*_fcgrasp(), "--help"])
    with tempfile.TemporaryDirectory(prefix="fcgrasp-bench-startup-") as tmp:
        out = str(Path(tmp) / "run.mcap")
        run = [*_fcgrasp(), "run", "--quiet", "--force", "--out", out]
        paired("warm `fcgrasp run` (default config, n = 200)", run)
        say(f"startup: first fcgrasp run with a cold numba cache, {cold_repeats} runs")
        cold = []
        for i in range(cold_repeats):
            env = dict(
                os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / f"numba-{i}"), FCGRASP_NO_AOT="1"
            )
            cold.append(_wall(run, env))
        rows.append(
            (
                "first `fcgrasp run` without `fcgrasp compile` (numba compiles)",
                statistics.median(cold),
                None,
                f"median of {cold_repeats}",
            )
        )
        say("startup: first closure per process")
        first, warm = [], []
        for _ in range(n):
            res = subprocess.run(
                [py, "-c", _FIRST_CLOSURE], check=True, capture_output=True, env=_child_env()
            )
            a, b = (float(x) for x in res.stdout.split())
            first.append(a)
            warm.append(b)
        load = statistics.median(f - w for f, w in zip(first, warm, strict=True))
        rows.append(
            (
                "kernel load in a new process (first closure less a warm one)",
                load,
                None,
                f"warm closure {statistics.median(warm) * 1e3:.0f} ms",
            )
        )
        say("startup: first object of a new batch worker, after its setup")
        first, later = [], []
        for _ in range(n):
            res = subprocess.run(
                [py, "-c", _FIRST_OBJECT.format(out=out)],
                check=True,
                capture_output=True,
                env=_child_env(),
            )
            a, b = (float(x) for x in res.stdout.split())
            first.append(a)
            later.append(b)
        rows.append(
            (
                "first object of a new batch worker after its setup, less a later one",
                statistics.median(f - w for f, w in zip(first, later, strict=True)),
                None,
                f"later object {statistics.median(later) * 1e3:.0f} ms",
            )
        )
        say("startup: per-object overhead in a warm process")
        res = subprocess.run(
            [py, "-c", _PER_OBJECT.format(out=out, repeats=n)],
            check=True,
            capture_output=True,
            env=_child_env(),
        )
        wall, own = (float(x) for x in res.stdout.split())
        rows.append(
            (
                "per-object overhead of a warm worker (run wall less its stages)",
                wall - own,
                None,
                f"run {wall * 1e3:.0f} ms, stages {own * 1e3:.0f} ms",
            )
        )
    numpy_s = statistics.median(numpy_runs)
    rows.insert(0, ('`python -c "import numpy"`', numpy_s, 1.0, "the yardstick"))
    table = Table(
        "startup",
        f"Start-up (medians of {n} fresh processes unless noted; x import numpy: the median "
        "of the ratios of runs taken in turn with it, else of the medians)",
        ["what", "time", "x import numpy", "note"],
    )
    for what, sec, ratio, note in rows:
        x = sec / numpy_s if ratio is None else ratio
        table.rows.append([what, f"{sec * 1e3:.0f} ms", f"{x:.2f}x", note])
        table.records.append({"what": what, "seconds": sec, "x_numpy": x})
    rep.add(table)
    if doc is not None:
        write_doc_section(doc, table.markdown(), rep)


def _aot_in_use() -> bool:
    """Whether the runs measured load the kernels from a current ahead-of-time module."""
    res = subprocess.run(
        [
            sys.executable,
            "-c",
            "from fcgrasp.jit import _aot_module; print(_aot_module()[0] is not None)",
        ],
        capture_output=True,
        text=True,
    )
    return res.stdout.strip() == "True"


_BEGIN = "<!-- bench startup: begin -->"
_END = "<!-- bench startup: end -->"


def write_doc_section(doc: Path, table_md: str, rep: Report) -> None:
    """Replace the text between the start-up markers of ``doc`` by the table (the markers
    are added at the end of the file the first time); written through a temp file."""
    text = doc.read_text()
    m = rep.machine
    where = (
        f"at {m.get('git', '?')}, {m.get('date_utc', '?')} UTC, {m.get('logical_cores', '?')} "
        f"cores, load average {m.get('load_average_1_5_15', '?')} at the start; ahead-of-time "
        "module: " + ("used" if _aot_in_use() else "none (numba's cache)")
    )
    block = f"{_BEGIN}\n`{rep.command}` ({where})\n\n{table_md}\n{_END}"
    if _BEGIN in text and _END in text:
        head, rest = text.split(_BEGIN, 1)
        text = head + block + rest.split(_END, 1)[1]
    else:
        text = text.rstrip("\n") + "\n\n## Start-up (`fcgrasp bench startup`)\n\n" + block + "\n"
    tmp = doc.with_name(doc.name + ".tmp")
    try:
        tmp.write_text(text)
        tmp.replace(doc)
    finally:
        tmp.unlink(missing_ok=True)
    say(f"startup: wrote the table into {doc}")
