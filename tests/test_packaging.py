"""The wheel built from this checkout works on its own, outside the checkout.

A wheel is built from the repository (``pip wheel``, isolated build, so packaging warnings
and missing package data show up as they would for a user), installed with ``--no-deps
--no-index`` into a fresh venv, and that venv's ``fcgrasp`` runs the default config and a
gallery config that reads a mesh file shipped as package data. The fresh venv gets the
dependencies by links to the test venv's installed distributions (everything except
fcgrasp's own, editable, install), so nothing is downloaded and the checkout is never on
``sys.path``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
OWN = ("fcgrasp", "__editable__", "_fcgrasp", "fcgrasp_example", "__pycache__")


def _run(cmd: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    tmp = tmp_path_factory.mktemp("wheel")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    build = _run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-v", str(ROOT), "-w", str(tmp)],
        cwd=tmp,
        env=env,
    )
    assert build.returncode == 0, build.stderr
    (wheel,) = tmp.glob("fcgrasp-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    site = Path(
        subprocess.run(
            [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    )
    ours = Path(sysconfig.get_paths()["purelib"])
    for entry in ours.iterdir():
        if entry.name.lower().startswith(OWN) or entry.suffix == ".pth":
            continue
        (site / entry.name).symlink_to(entry)
    inst = _run(
        [sys.executable, "-m", "pip", "--python", str(py), "install", "-q", "--no-deps"]
        + ["--no-index", str(wheel)],
        cwd=tmp,
        env=env,
    )
    assert inst.returncode == 0, inst.stderr
    return venv, build.stdout + build.stderr


def test_wheel_builds_without_packaging_warnings(wheel_venv: tuple[Path, str]) -> None:
    _, build_log = wheel_venv  # pip -v shows the build backend's output
    assert "Building wheel for fcgrasp" in build_log
    warnings = [line for line in build_log.splitlines() if re.search(r"\w+Warning\b", line)]
    assert not warnings, "\n".join(warnings)


def test_installed_wheel_runs_default_and_gallery_configs(
    wheel_venv: tuple[Path, str], tmp_path: Path
) -> None:
    venv, _ = wheel_venv
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    where = _run(
        [str(venv / "bin" / "python"), "-c"]
        + [
            "import fcgrasp.config as c;print(c.__file__, c.packaged_config_path('gallery/i.yaml'))"
        ],
        cwd=tmp_path,
        env=env,
    )
    assert where.returncode == 0, where.stderr
    module, gallery = where.stdout.split()
    assert Path(module).is_relative_to(venv) and not Path(module).is_relative_to(ROOT)
    assert Path(gallery).is_relative_to(venv)

    fcgrasp = str(venv / "bin" / "fcgrasp")
    run = _run([fcgrasp, "run", "--quiet", "--out", "default.mcap"], cwd=tmp_path, env=env)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "default.mcap").stat().st_size > 0
    # gallery (i) sections a mesh (torus.ply) shipped as package data of the wheel
    run = _run([fcgrasp, "run", "--quiet", gallery, "--out", "i.mcap"], cwd=tmp_path, env=env)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "i.mcap").stat().st_size > 0
    # the same answer as the checkout's own install gives on the checkout's copy of (i)
    here = _run(
        [str(Path(sys.executable).with_name("fcgrasp")), "run", "--quiet"]
        + [str(ROOT / "configs" / "gallery" / "i.yaml"), "--out", "here.mcap"],
        cwd=tmp_path,
        env=env,
    )
    assert here.returncode == 0, here.stderr
    assert run.stdout.splitlines()[0] == here.stdout.splitlines()[0]
    assert "K = " in run.stdout.splitlines()[0]
