"""What a new user meets in the first hour (issue 23): flags where they are typed, one flag per
meaning, friction as an angle, clear words for a wrong file, ``validate`` on batch templates."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml
from fcgrasp import ConfigError
from fcgrasp._cli import main
from fcgrasp.plugins import reset

SMALL = {"contacts": {"count": 12}, "closure": {"enumerator": "bruteforce"}}


@pytest.fixture(autouse=True)
def fresh_plugins():
    reset()
    yield
    reset()


def write(tmp_path: Path, data, name: str = "cfg.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return p


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_before_or_after_the_subcommand_shows_the_traceback(tmp_path, where) -> None:
    bad = write(tmp_path, {"contacts": {"count": 2}})
    argv = ["--debug", "run", str(bad)] if where == "before" else ["run", str(bad), "--debug"]
    with pytest.raises(ConfigError, match="contacts.count"):
        main(argv)
    assert main(["run", str(bad)]) == 2  # without it: one line, status 2


@pytest.mark.parametrize("command", ["validate", "plugins", "example-echo"])
def test_debug_after_any_subcommand_is_accepted(tmp_path, capsys, command) -> None:
    cfg = write(tmp_path, SMALL)
    argv = {"validate": [str(cfg)], "plugins": [], "example-echo": ["hi"]}[command]
    assert main([command, *argv, "--debug"]) == 0
    assert "error" not in capsys.readouterr().err


@pytest.fixture
def little_memory(monkeypatch):
    """A machine of 1 kB: every run's memory estimate exceeds it."""
    monkeypatch.setattr("fcgrasp._budget.machine_memory", lambda: 1000)


def test_run_force_overwrites_the_log_but_keeps_the_memory_check(
    tmp_path, capsys, little_memory
) -> None:
    cfg, out = write(tmp_path, SMALL), tmp_path / "run.mcap"
    assert main(["run", str(cfg), "--quiet", "--out", str(out), "--force"]) == 2
    err = capsys.readouterr().err
    assert "more than this machine's" in err and "--ignore-memory to run anyway" in err
    assert not out.exists()


def test_run_ignore_memory_runs_but_does_not_overwrite(tmp_path, capsys, little_memory) -> None:
    cfg, out = write(tmp_path, SMALL), tmp_path / "run.mcap"
    assert main(["run", str(cfg), "--quiet", "--out", str(out), "--ignore-memory"]) == 0
    assert out.stat().st_size > 0
    capsys.readouterr()
    assert main(["run", str(cfg), "--quiet", "--out", str(out), "--ignore-memory"]) == 2
    assert "exists" in capsys.readouterr().err
    flags = ["--ignore-memory", "--force"]
    assert main(["run", str(cfg), "--quiet", "--out", str(out), *flags]) == 0


def test_validate_ignore_memory(tmp_path, capsys, little_memory) -> None:
    cfg = write(tmp_path, SMALL)
    assert main(["validate", str(cfg)]) == 2
    assert "--ignore-memory" in capsys.readouterr().err
    assert main(["validate", str(cfg), "--ignore-memory"]) == 0


def test_a_broken_yaml_file_is_file_line_col(tmp_path, capsys) -> None:
    bad = write(tmp_path, "name: x\nobject: {type: ellipse,\n  a: 1 b: 2}\n", "bad.yaml")
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    want = f"{bad}:3:9: expected ',' or '}}' (in the mapping opened at 2:9)"
    assert err == f"fcgrasp: error: {want}\n"
    assert "<unicode string>" not in err


@pytest.mark.parametrize(
    "text,want",
    [
        ('a: "abc\n', ":2:1: found unexpected end of stream (in the string opened at 1:4)"),
        ("object:\n  type: ellipse\n a: 1\n", ":3:2: this line's indentation does not match"),
        ("a: b: c\n", ":1:5: mapping values are not allowed here"),
    ],
)
def test_yaml_errors_point_at_the_place(tmp_path, text, want) -> None:
    from fcgrasp.config import load_config

    bad = write(tmp_path, text, "bad.yaml")
    with pytest.raises(ConfigError) as e:
        load_config(bad)
    assert str(e.value).startswith(f"{bad}{want}"), str(e.value)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("name,kind", [("can.stl", "a mesh"), ("key.svg", "a drawing")])
def test_a_mesh_given_as_config_says_so(tmp_path, capsys, name, kind) -> None:
    mesh = tmp_path / name
    mesh.write_bytes(b"\x00\x01binary\xff" * 10)
    for command in ("run", "validate"):
        assert main([command, str(mesh)]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"fcgrasp: error: {mesh} is {kind}, not a YAML config: use it as ")
        assert "object.file" in err and "decode" not in err and err.count("\n") == 1


def test_a_batch_with_a_shape_that_reads_no_file_uses_the_source_for_each_extension() -> None:
    """The README's batch line with a copy of the default config (object.type: ellipse)."""
    from fcgrasp.batch import object_config
    from fcgrasp.config import default_config

    template = default_config()
    template["contacts"]["count"] = 40
    for file, otype in [("can.stl", "mesh-section"), ("k.svg", "vector"), ("p.csv", "polygon")]:
        cfg = object_config(template, f"/data/{file}", "log.mcap", source="my.yaml")
        assert cfg["object"] == {"type": otype, "file": f"/data/{file}"}  # no a, b
        assert cfg["contacts"]["count"] == 40 and cfg["name"] == f"default-{file[:-4]}"
    with pytest.raises(ConfigError, match=r"my.yaml: /data/x.xyz: no built-in source reads"):
        object_config(template, "/data/x.xyz", "log.mcap", source="my.yaml")


def test_the_readme_batch_line_with_the_default_config(tmp_path, capsys) -> None:
    import shutil

    from fcgrasp.config import packaged_config_path

    my = tmp_path / "my.yaml"
    my.write_text(packaged_config_path().read_text().replace("count: 200", "count: 30"))
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    here = Path(__file__).parents[1] / "examples" / "meshes"
    shutil.copy(here / "bread.stl", meshes)
    shutil.copy(here / "milk.stl", meshes)
    out = tmp_path / "runs" / "meshes"
    pattern = str(meshes / "*.stl")
    argv = ["batch", str(my), "--objects", pattern, "--out", str(out), "--quiet", "--workers", "1"]
    assert main(argv) == 0, capsys.readouterr().err
    assert "2 objects: 2 ok, 0 failed" in capsys.readouterr().out


def test_validate_checks_a_batch_template(tmp_path, capsys) -> None:
    examples = Path(__file__).parents[1] / "examples"
    assert main(["validate", str(examples / "batch.yaml")]) == 0
    out = capsys.readouterr().out
    assert "ok as a batch template (3 files: 3 .stl -> mesh-silhouette;" in out
    mixed = write(
        tmp_path,
        {"object": {"type": "ellipse"}, "batch": {"objects": [f"{examples}/*/*.s[tv][lg]"]}},
    )
    assert main(["validate", str(mixed)]) == 0
    assert "(5 files: 3 .stl -> mesh-section, 2 .svg -> vector;" in capsys.readouterr().out
    licence = str(examples / "meshes" / "LICENSE.robosuite")
    for otype in ("ellipse", "mesh-section"):
        bad = write(tmp_path, {"object": {"type": otype}, "batch": {"objects": [licence]}})
        assert main(["validate", str(bad)]) == 2
        err = capsys.readouterr().err
        assert f"{bad}: {licence}: " in err and "'.robosuite'" in err and err.count("\n") == 1
    meshes = str(examples / "meshes")
    wrong = write(
        tmp_path, {"object": {"type": "mesh-section", "colour": 1}, "batch": {"objects": [meshes]}}
    )
    assert main(["validate", str(wrong)]) == 2
    assert "object.colour" in capsys.readouterr().err


@pytest.mark.parametrize("spec", ["10deg", "10 deg", {"degrees": 10}, {"degrees": 10.0}])
def test_friction_as_an_angle_in_degrees(tmp_path, capsys, spec) -> None:
    import math

    from fcgrasp.config import load_config
    from fcgrasp.types import Friction

    cfg = write(tmp_path, {"fans": {"friction": spec}, **SMALL})
    f = Friction.parse(load_config(cfg)["fans"]["friction"])
    assert f.mu == math.tan(math.radians(10)) and f.ratio is None and f.text == "10deg"
    out = tmp_path / "run.mcap"
    assert main(["run", str(cfg), "--quiet", "--out", str(out)]) == 0
    assert "warning" not in capsys.readouterr().err
    import fcgrasp

    assert fcgrasp.read_run(out).fans.friction.text == "10deg"


@pytest.mark.parametrize(
    "spec,error",
    [
        ("95deg", "half-angle must be > 0 and < 90 degrees"),
        ({"degrees": 0}, "half-angle must be > 0 and < 90 degrees"),
        ({"degree": 10}, "a mapping must be {degrees: ANGLE}"),
        ("tendeg", "is not an angle like '10deg'"),
    ],
)
def test_bad_angles_are_one_line(tmp_path, capsys, spec, error) -> None:
    cfg = write(tmp_path, {"fans": {"friction": spec}, **SMALL})
    assert main(["validate", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert f"{cfg}: fans.friction: " in err and error in err and err.count("\n") == 1


@pytest.mark.parametrize("spec,angle", [(10, "84.3"), (1.6, "58.0"), ("2", "63.4")])
def test_a_bare_mu_above_1_5_warns_naming_the_angle(tmp_path, capsys, spec, angle) -> None:
    cfg = write(tmp_path, {"fans": {"friction": spec}, **SMALL})
    assert main(["validate", str(cfg)]) == 0
    err = capsys.readouterr().err
    assert err.startswith(f"fcgrasp: warning: {cfg}: fans.friction: mu = {spec} is a friction ")
    assert f"half-angle of {angle} degrees" in err and f"write {spec}deg" in err


@pytest.mark.parametrize("spec", [1.5, 0.2, "1120/6351", "3/1", "60deg"])
def test_no_warning_for_a_small_mu_a_ratio_or_an_angle(tmp_path, capsys, spec) -> None:
    cfg = write(tmp_path, {"fans": {"friction": spec}, **SMALL})
    assert main(["validate", str(cfg)]) == 0
    assert capsys.readouterr().err == ""


def _make_dry_run(target: str, tmp_path: Path) -> str:
    import subprocess

    root = Path(__file__).parents[1]
    venv = tmp_path / "venv"  # not there: make shows every install step it would take
    r = subprocess.run(
        ["make", "-n", "-s", target, f"VENV={venv}"], cwd=root, capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_make_run_installs_only_what_running_needs(tmp_path) -> None:
    run = _make_dry_run("run", tmp_path)
    installs = [line for line in run.splitlines() if "pip install" in line and "-c " in line]
    assert installs and all("[dev]" not in i and "example_plugin" not in i for i in installs)
    assert run.rstrip().endswith("fcgrasp run")
    test = _make_dry_run("test", tmp_path)
    assert "'.[dev]'" in test and "tests/plugins/example_plugin" in test
    assert test.rstrip().endswith("pytest")


def test_counts_of_one_are_singular(tmp_path, capsys) -> None:
    from fcgrasp._cli import plural

    assert [plural(n, "grasp") for n in (0, 1, 2)] == ["0 grasps", "1 grasp", "2 grasps"]
    cfg = write(tmp_path, {**SMALL, "rank": {"top": 1}})
    assert main(["run", str(cfg), "--quiet", "--out", str(tmp_path / "r.mcap")]) == 0
    out = capsys.readouterr().out
    assert "top 1 grasp (rank, contacts i j k, score):" in out and "1 grasps" not in out


def test_plugins_lists_descriptions_in_one_column(capsys) -> None:
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out.split("run events:")[0]
    starts = set()
    for line in out.splitlines():
        if line.startswith("  ") and "(fcgrasp " in line and not line.rstrip().endswith(")"):
            starts.add(re.match(r"  \S+\s+\S+ \(fcgrasp \S+\)\s+", line).end())
    assert len(starts) == 1, starts
