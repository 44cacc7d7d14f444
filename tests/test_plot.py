"""`fcgrasp run --plot` and fcgrasp.plot_run: a picture of a run with matplotlib."""

from __future__ import annotations

import os

import fcgrasp
import numpy as np
import pytest
from fcgrasp._cli import main
from fcgrasp.plot import picture_of, render_png
from PIL import Image

SMALL = {"name": "small", "contacts": {"count": 24}}


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("plot") / "small.mcap"
    return out, fcgrasp.run_pipeline(SMALL, out=str(out))


def test_plot_run_from_a_result_and_from_its_log(small, tmp_path) -> None:
    log, result = small
    png = fcgrasp.plot_run(result, tmp_path / "run.png", top=3)
    with Image.open(png) as img:
        assert img.format == "PNG" and img.size == (1050, 600)  # 7 x 4 in at 150 dpi
    svg = fcgrasp.plot_run(fcgrasp.read_run_log(log), tmp_path / "run.svg")
    text = svg.read_text()
    assert "rank 1: (" in text and "rank 5: (" in text and "rank 6" not in text
    assert sorted(os.listdir(tmp_path)) == ["run.png", "run.svg"]  # no temporary files


def test_the_picture_draws_the_top_grasps_best_first(small) -> None:
    _, result = small
    pic = picture_of(result, top=4)
    assert np.array_equal(pic.triples, result.grasps.triples[result.top[:4]])
    assert np.array_equal(pic.scores, result.grasps.scores[result.top[:4]])
    assert pic.total == len(result.grasps) and pic.metric == "epsilon"
    assert len(pic.loops) == len(result.contacts.outline) and pic.cones.shape == (24, 2, 2)
    assert render_png(pic)[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_run_plot_and_its_bad_input(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / "small.yaml"
    cfg.write_text("contacts: {count: 12}\n")
    assert main(["run", str(cfg), "--quiet", "--out", "a.mcap", "--plot", "a.png"]) == 0
    assert "plot: a.png" in capsys.readouterr().out
    assert (tmp_path / "a.png").read_bytes()[:4] == b"\x89PNG"
    before = sorted(os.listdir(tmp_path))
    for bad, said in [
        ("a.jpeg", "a.jpeg: --plot: unknown picture format '.jpeg'; use one of .pdf, .png, .svg"),
        ("a.png", "a.png: --plot: file exists; use --force to overwrite"),
    ]:
        assert main(["run", str(cfg), "--quiet", "--out", "b.mcap", "--plot", bad]) == 2
        err = capsys.readouterr().err
        assert err == f"fcgrasp: error: {said}\n"
        assert sorted(os.listdir(tmp_path)) == before  # checked before the run: no log either
    assert main(["run", str(cfg), "--quiet", "--out", "b.mcap", "--plot", "a.png", "--force"]) == 0


def test_a_failed_runs_log_plots_what_it_holds(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(fcgrasp.pipeline, "build_fans_of", lambda *a, **k: 1 / 0)
    log = tmp_path / "failed.mcap"
    with pytest.raises(fcgrasp.RunFailed):
        fcgrasp.run_pipeline({"contacts": {"count": 12}}, out=str(log))
    pic = picture_of(fcgrasp.read_run_log(log))
    assert len(pic.triples) == 0 and pic.total == 0 and len(pic.points) == 12
    fcgrasp.plot_run(fcgrasp.read_run_log(log), tmp_path / "failed.png")
    assert (tmp_path / "failed.png").stat().st_size > 0
