"""Every bad input gets one line naming the file and the full field, exit 2, no traceback:
each case runs the installed ``fcgrasp`` command in a subprocess (all cases at once)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXE = str(Path(sys.executable).parent / "fcgrasp")
SMALL = "contacts: {count: 12}\nclosure: {enumerator: bruteforce}\n"

# case -> (config text, extra CLI arguments, what the one line must say after the file name)
# Bad inputs, each through `validate` and `run` in a subprocess.
CASES: dict[str, tuple[str, list[str], str]] = {
    "object without type": ("object: {a: 1.0}\n", [], "object.type: missing (required)"),
    "NaN metric weight": (
        "rank: {metrics: {epsilon: .nan, volume: 1}}\n",
        [],
        "rank.metrics.epsilon: expected a finite number, got float nan",
    ),
    "infinite metric weight": (
        "rank: {metrics: {epsilon: .inf}}\n",
        [],
        "rank.metrics.epsilon: expected a finite number, got float inf",
    ),
}
# More bad input, through the CLI in this process (cheaper than a subprocess each).
MORE: dict[str, tuple[str, list[str], str]] = {
    "all weights zero": (
        "rank: {metrics: {epsilon: 0, volume: 0.0}}\n",
        [],
        "rank.metrics: every weight is 0",
    ),
}
CASES |= {
    "empty file": ("", [], "the config file is empty"),
    "duplicate key": (
        "contacts: {count: 12}\nfans: {friction: 0.2}\ncontacts: {count: 30}\n",
        [],
        "contacts: duplicate key (lines 1 and 3",
    ),
    "negative seed": ("contacts: {seed: -1}\n", [], "contacts.seed: must be >= 0, got int -1"),
    "count 1e9": (
        "contacts: {count: 1e9}\n",
        [],
        "contacts.count: expected an integer, got str '1e9' (YAML reads '1e9' as a string, "
        "not a number: write 1000000000)",
    ),
}
MORE |= {
    "comments only": ("# nothing here\n", [], "the config file is empty"),
    "duplicate nested key": (
        "contacts:\n  count: 12\n  count: 13\n",
        [],
        "contacts.count: duplicate key (lines 2 and 3",
    ),
    "bad friction": ("fans: {friction: '3/0'}\n", [], "fans.friction: '3/0' needs p > 0"),
    "unknown tester": (
        "closure: {enumerator: bruteforce, tester: nosuch}\n",
        [],
        "closure.tester: unknown tester 'nosuch' (available: ",
    ),
    "bad sampler option": (
        "contacts: {offset: .nan}\n",
        [],
        "contacts.offset: expected a finite number",
    ),
    "bad metric option": (
        "rank: {metric: epsilon, options: {epsilon: {length: -2}}}\n",
        [],
        "rank.options.epsilon.length: must be > 0, got int -2",
    ),
    "options of an unused metric": (
        "rank: {metric: epsilon, options: {volume: {length: 2}}}\n",
        [],
        "rank.options.volume: options of a metric that rank does not use",
    ),
    "object parameter": ("object: {type: circle, r: 0}\n", [], "object.r: must be > 0, got int 0"),
    "polygon not simple": (
        "object: {type: polygon, vertices: [[0, 0], [2, 2], [2, 0], [0, 2]]}\n",
        [],
        "object.vertices: self-intersecting: edge 0",
    ),
    "missing object file": (
        "object: {type: polygon, file: nope.csv}\n",
        [],
        "nope.csv: polygon file not found",
    ),
}
CASES |= {
    "count beyond memory": (
        "contacts: {count: 1000000000}\n",
        [],
        "contacts.count: 1000000000 contacts need an estimated",
    ),
}
RUN_CASES: dict[str, tuple[str, list[str], str]] = {
    "out is a folder": (SMALL, ["--out", "{tmp}"], "--out {tmp}: is a folder"),
    "out in a read-only place": (
        SMALL,
        ["--out", "{ro}/run.mcap"],
        "--out {ro}/run.mcap: cannot write the log file in {ro}: Permission denied",
    ),
}


def _read_only_dir(tmp_path: Path) -> str:
    if os.geteuid() == 0:  # root writes through permission bits: /sys refuses new files
        return "/sys"
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    return str(ro)


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[str, int, str, str]]:
    tmp = tmp_path_factory.mktemp("bad")
    ro = _read_only_dir(tmp)
    procs = {}
    for command, cases in (("validate", CASES), ("run", CASES), ("run", RUN_CASES)):
        for case, (text, extra, want) in cases.items():
            folder = tmp / f"{command}-{len(procs)}"
            folder.mkdir()
            cfg = folder / "cfg.yaml"
            cfg.write_text(text)
            args = [a.format(tmp=folder, ro=ro) for a in extra]
            procs[f"{command}: {case}"] = (
                str(cfg),
                want.format(tmp=folder, ro=ro),
                folder,
                subprocess.Popen(
                    [EXE, command, str(cfg), *args, *(["--quiet"] if command == "run" else [])],
                    cwd=folder,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.PIPE,
                    text=True,
                ),
            )
    out = {}
    for key, (cfg, want, folder, p) in procs.items():
        _, err = p.communicate(timeout=120)
        leftovers = sorted(str(f.relative_to(folder)) for f in folder.rglob("*") if f.is_file())
        out[key] = (cfg, p.returncode, err, want, leftovers)
    return out


@pytest.mark.parametrize(
    "key",
    [f"validate: {c}" for c in CASES]
    + [f"run: {c}" for c in CASES]
    + [f"run: {c}" for c in RUN_CASES],
)
def test_bad_input_is_one_line_naming_file_and_field(outcomes, key: str) -> None:
    cfg, code, err, want, leftovers = outcomes[key]
    assert code == 2, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    line = err.strip()
    assert line.startswith("fcgrasp: error: "), line
    if want.startswith("--out"):
        assert want in line
    else:
        assert f"{cfg}: " in line and want in line, line
    assert [f for f in leftovers if f.endswith(".part")] == []  # nothing half-written
    if key.startswith("validate") or "count" in key or "out" in key:
        assert leftovers == ["cfg.yaml"]  # refused before anything was written


def test_validate_force_accepts_the_memory_estimate(tmp_path: Path) -> None:
    cfg = tmp_path / "big.yaml"
    cfg.write_text("contacts: {count: 1000000000}\n")
    r = subprocess.run([EXE, "validate", str(cfg), "--force"], capture_output=True, text=True)
    assert r.returncode == 0 and "estimated peak memory" in r.stdout, r.stderr


@pytest.mark.parametrize("command", ["validate", "run"])
@pytest.mark.parametrize("case", list(MORE))
def test_more_bad_input_in_process(tmp_path: Path, monkeypatch, capsys, command, case) -> None:
    from fcgrasp._cli import main
    from fcgrasp.plugins import reset

    reset()
    monkeypatch.chdir(tmp_path)
    text, extra, want = MORE[case]
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(text)
    code = main([command, str(cfg), *extra, *(["--quiet"] if command == "run" else [])])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1, err
    assert err.startswith(f"fcgrasp: error: {cfg}: ") and want in err, err
    assert not list(tmp_path.rglob("*.part"))
