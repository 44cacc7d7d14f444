"""Start-up: the commands that answer without computing import no heavy library, and the
compiled kernels are loaded on first use (fcgrasp.jit): issue 22, docs/benchmarks.md."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("trimesh", "rerun", "ray", "matplotlib", "shapely", "numba", "scipy", "pyarrow")

# Runs the command line in-process, then prints which heavy libraries it imported.
PROBE = """
import json, sys
from fcgrasp._cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as exc:
    code = exc.code
heavy = {heavy!r}
print("LOADED=" + json.dumps([h for h in heavy if h in sys.modules]), file=sys.stderr)
sys.exit(code)
"""


def loaded_after(*argv: str) -> tuple[int, list[str], str]:
    proc = subprocess.run(
        [sys.executable, "-c", PROBE.format(heavy=HEAVY), *argv],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    line = [x for x in proc.stderr.splitlines() if x.startswith("LOADED=")]
    assert line, proc.stderr
    return proc.returncode, json.loads(line[-1][len("LOADED=") :]), proc.stdout


@pytest.mark.parametrize(
    "argv",
    [
        ("--help",),
        ("plugins",),
        ("validate", "configs/default.yaml"),
        ("validate", "configs/gallery/c.yaml"),
        ("run", "--help"),
    ],
    ids=lambda a: " ".join(a),
)
def test_commands_that_compute_nothing_import_no_heavy_library(argv):
    """(validate of a mesh or SVG object reads its file, with trimesh: that is its check.)"""
    code, loaded, out = loaded_after(*argv)
    assert code == 0
    assert out  # the command did answer
    assert loaded == []


def test_import_fcgrasp_imports_no_heavy_library():
    code = f"import sys, fcgrasp; print(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == []


def test_a_bad_config_still_fails_in_one_line_without_heavy_imports(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("contacts: {count: -3}\n")
    code, loaded, _ = loaded_after("validate", str(bad))
    assert code == 2
    assert loaded == []


def test_a_run_does_import_numba_when_it_needs_a_kernel():
    """The probe can see a heavy import (so the tests above can fail)."""
    code = (
        "import sys, numpy as np, fcgrasp\n"
        "from fcgrasp.predicates import orient3d\n"
        "assert 'numba' not in sys.modules\n"
        "a = np.array([[1 + 2.0**-52, 1.0, 0.0]]); b = np.array([[1.0, 1 - 2.0**-53, 0.0]])\n"
        "c = np.array([[0.0, 0.0, 1.0]])  # det = 2**-53 - 2**-105: past the float filter\n"
        "print(int(orient3d(a, b, c)[0]), 'numba' in sys.modules)\n"
    )
    env = dict(os.environ, FCGRASP_NO_AOT="1")  # numba's JIT (no ahead-of-time module)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["1", "True"]


def test_kernels_are_lazy_objects_until_called():
    from fcgrasp import jit
    from fcgrasp.predicates import _expansion as expansion

    k = expansion._rows_sign_kernel
    assert isinstance(k, jit.Kernel)
    assert k.name == "fcgrasp.predicates._expansion:_rows_sign_kernel"
    a = np.array([[2.0**-60, 1.0, 0.0]])
    b = np.array([[1.0, 2.0**-60, 0.0]])
    c = np.array([[0.0, 0.0, 1.0]])
    out = np.empty(1, dtype=np.int8)
    k(a, b, c, out)
    # det = 2**-120 - 1 < 0, decided by the compiled stage
    assert out[0] == -1
    assert k.dispatcher().py_func.__code__ is k.py_func.__code__


COMPILE_ONE = """
import sys, numpy as np
from fcgrasp.triples import mark_ranks
seen = np.zeros(16, dtype=np.uint8)
mark_ranks(seen, 1, np.array([3, 5], dtype=np.int64))
print(seen.nonzero()[0].tolist())
"""


def test_a_compile_prints_one_line_first_and_a_cache_hit_prints_nothing(tmp_path):
    """A cold numba cache (its own folder): the first process compiles and says so on
    stderr before it does; the next one loads the kernel and prints nothing."""
    from fcgrasp.jit import NOTICE

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"), FCGRASP_NO_AOT="1")
    first = subprocess.run(
        [sys.executable, "-c", COMPILE_ONE], capture_output=True, text=True, env=env
    )
    assert first.returncode == 0, first.stderr
    assert first.stdout.split() == ["[3,", "5]"]
    assert first.stderr.splitlines() == [NOTICE]  # stderr is no terminal: no count
    again = subprocess.run(
        [sys.executable, "-c", COMPILE_ONE], capture_output=True, text=True, env=env
    )
    assert again.returncode == 0, again.stderr
    assert again.stdout == first.stdout
    assert again.stderr == ""


def test_bench_startup_writes_its_table_between_markers(tmp_path):
    from fcgrasp_bench.report import Report
    from fcgrasp_bench.startup import write_doc_section

    doc = tmp_path / "bench.md"
    doc.write_text("# Benchmarks\n\nkept\n")
    rep = Report("startup", "fcgrasp bench startup", {})
    write_doc_section(doc, "| a |\n|---|\n| 1 |", rep)
    first = doc.read_text()
    assert first.startswith("# Benchmarks\n\nkept\n")
    assert "## Start-up" in first and "| 1 |" in first
    write_doc_section(doc, "| a |\n|---|\n| 2 |", rep)
    again = doc.read_text()
    assert "| 2 |" in again and "| 1 |" not in again
    assert again.count("## Start-up") == 1 and again.startswith("# Benchmarks\n\nkept\n")
    assert not list(tmp_path.glob("*.tmp"))


# A small ahead-of-time module (one kernel): built with numba.pycc as `fcgrasp compile` does.
BUILD_ONE = """
import numpy as np
from fcgrasp import jit
from fcgrasp.triples import TripleIndex, _pair_ranks
import sys
TripleIndex(9).with_pair(np.array([[1, 4], [7, 2]]))  # numba meets the argument types
print("-- build --", file=sys.stderr, flush=True)  # (a cold numba cache compiles above)
path, count = jit.build_aot([_pair_ranks])
print(count, path.name)
"""

USE_ONE = """
import sys, numpy as np
from fcgrasp.triples import TripleIndex
index = TripleIndex(9)
print(index.with_pair(np.array([[1, 4], [7, 2], [0, 8]])).tolist())
print(index.with_pair(np.array([[1, 4]], dtype=np.int32)).tolist())  # cast inside: same types
print("numba" in sys.modules)
"""


@pytest.fixture(scope="module")
def aot_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("kernels")
    env = dict(os.environ, FCGRASP_KERNEL_DIR=str(folder), FCGRASP_NO_AOT="")
    proc = subprocess.run(
        [sys.executable, "-c", BUILD_ONE], capture_output=True, text=True, env=env, timeout=900
    )
    assert proc.returncode == 0, proc.stderr
    count, name = proc.stdout.split()
    assert int(count) == 1 and name.startswith("_fcgrasp_kernels-")
    # the build is the announced step itself: no compile notice from it (the call before it
    # may compile, on a cold numba cache)
    assert "compiling" not in proc.stderr.split("-- build --\n", 1)[1]
    return folder


def use_one(folder, **extra):
    env = dict(os.environ, FCGRASP_KERNEL_DIR=str(folder))
    env.update({"FCGRASP_NO_AOT": ""}, **extra)
    proc = subprocess.run(
        [sys.executable, "-c", USE_ONE], capture_output=True, text=True, env=env, timeout=600
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.splitlines()


def test_the_ahead_of_time_kernel_gives_the_jit_result_without_numba(aot_dir):
    aot = use_one(aot_dir)
    jit = use_one(aot_dir, FCGRASP_NO_AOT="1")
    assert aot[:2] == jit[:2]  # the same ranks, from the extension module and from numba
    assert aot[2] == "False" and jit[2] == "True"


def test_a_stale_ahead_of_time_module_is_not_used(aot_dir, tmp_path):
    stale = tmp_path / "stale"
    stale.mkdir()
    manifest = json.loads((aot_dir / "_fcgrasp_kernels.json").read_text())
    (stale / manifest["file"]).write_bytes((aot_dir / manifest["file"]).read_bytes())
    first = next(iter(manifest["sources"]))
    manifest["sources"][first] = "0" * 64  # as if that source had changed since the build
    (stale / "_fcgrasp_kernels.json").write_text(json.dumps(manifest))
    out = use_one(stale)
    assert out[:2] == use_one(aot_dir)[:2]
    assert out[2] == "True"  # numba's JIT, not the stale module


def test_arguments_of_other_types_go_to_numba_not_to_the_extension(aot_dir):
    from fcgrasp.jit import _matches, _np_spec

    manifest = json.loads((aot_dir / "_fcgrasp_kernels.json").read_text())
    [[_, spec]] = manifest["kernels"]["fcgrasp.triples:_pair_ranks"]
    spec = [_np_spec(s) for s in spec]
    index_pairs = np.zeros((2, 2), dtype=np.int64)
    u8 = np.zeros(0, dtype=np.uint8)
    out = np.zeros(14, dtype=np.int32)
    f, s = np.zeros(9, dtype=np.int64), np.zeros(9, dtype=np.int64)
    assert _matches((index_pairs, 9, f, s, u8, 0, out), spec)
    assert not _matches((index_pairs.astype(np.int32), 9, f, s, u8, 0, out), spec)
    assert not _matches((np.asfortranarray(np.zeros((2, 3)))[:, :2], 9, f, s, u8, 0, out), spec)
    assert not _matches((index_pairs, 9.0, f, s, u8, 0, out), spec)
    assert not _matches((index_pairs, True, f, s, u8, 0, out), spec)
    assert not _matches((index_pairs, 9, f, s, u8, 0, out.astype(np.int64)), spec)
    assert not _matches((index_pairs, 9, f, s, u8, 0), spec)


CURRENT = """
import sys, numpy as np
from fcgrasp import jit
from fcgrasp.triples import TripleIndex, _pair_ranks
TripleIndex(9).with_pair(np.array([[1, 4], [7, 2]]))  # the type the module was built for
print(jit.aot_is_current([_pair_ranks]))
"""


def test_compile_skips_a_current_ahead_of_time_module_and_rebuilds_a_stale_one(aot_dir, tmp_path):
    """``fcgrasp compile`` builds again only when a build would change something: it skips
    a module that matches the sources and holds every signature numba has for the kernels."""
    env = dict(os.environ, FCGRASP_KERNEL_DIR=str(aot_dir), FCGRASP_NO_AOT="1")
    run = subprocess.run(
        [sys.executable, "-c", CURRENT], capture_output=True, text=True, env=env, timeout=600
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["True"]
    stale = tmp_path / "stale"
    stale.mkdir()
    manifest = json.loads((aot_dir / "_fcgrasp_kernels.json").read_text())
    (stale / manifest["file"]).write_bytes((aot_dir / manifest["file"]).read_bytes())
    manifest["sources"][next(iter(manifest["sources"]))] = "0" * 64
    (stale / "_fcgrasp_kernels.json").write_text(json.dumps(manifest))
    env["FCGRASP_KERNEL_DIR"] = str(stale)
    run = subprocess.run(
        [sys.executable, "-c", CURRENT], capture_output=True, text=True, env=env, timeout=600
    )
    assert run.stdout.split() == ["False"]  # a changed source: build again
