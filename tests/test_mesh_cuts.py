"""Several cuts of one mesh in one run (``mesh-section`` with ``levels`` / ``heights``):
each cut sampled and enumerated alone, all grasps ranked together, each grasp's cut said.

On a real mesh from pybullet_data (pybullet 3.2.7 on PyPI, as shipped, renamed only;
licence: tests/data/LICENSE-pybullet_data.txt): ``kuka_iiwa/meshes/link_7.stl``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fcgrasp import ConfigError, InputError, read_run, read_run_log, run_pipeline
from fcgrasp.batch import COLUMNS
from fcgrasp.batch._job import run_object
from fcgrasp.config import resolve_config
from fcgrasp.plugins import lookup
from fcgrasp.shape import CutStack
from fcgrasp_builtin.shapes.meshes import load_mesh

DATA = Path(__file__).parent / "data"
LINK7 = str(DATA / "pybullet-kuka_iiwa-link_7.stl")
MUG = str(DATA / "pybullet-mug.obj")
N = np.array([0.0, 0.0, 1.0])


def _cut_loops(res) -> list[list[np.ndarray]]:
    """The outline's loops of each cut of a run (the CutStack again, from its config)."""
    obj = {k: v for k, v in res.config["object"].items() if k != "type"}
    return [list(c.loops()) for c in make(**obj).cuts]


def make(**params):
    return lookup("shapes", "mesh-section", "object.type").impl(**params)


def _config(obj: dict, count: int, keep: str = "all", top: int = 8) -> dict:
    return {
        "object": {"type": "mesh-section", "normal": N.tolist(), **obj},
        "contacts": {"sampler": "uniform", "count": count},
        "fans": {"friction": "1/4"},
        "rank": {"metric": "epsilon", "top": top, "keep": keep},
    }


def test_levels_spread_the_cuts_over_the_mesh_and_each_is_its_own_section() -> None:
    stack = make(file=LINK7, levels=3)
    assert isinstance(stack, CutStack) and len(stack.cuts) == 3
    mesh = load_mesh(LINK7)
    centre = mesh.bounds.mean(axis=0)
    h = np.asarray(mesh.vertices) @ N - centre @ N
    lo, hi = h.min(), h.max()
    assert np.allclose(stack.heights, [lo + (hi - lo) * k / 4 for k in (1, 2, 3)])
    for cut, height in zip(stack.cuts, stack.heights, strict=True):
        alone = make(file=LINK7, origin=(centre + height * N).tolist())
        assert len(cut.loops()) == len(alone.loops())
        for a, b in zip(cut.loops(), alone.loops(), strict=True):
            assert np.array_equal(a, b)
        assert np.allclose(cut.frame, alone.frame)
    # one Shape for display: the loops and arc length of all cuts in cut order
    assert stack.perimeter == pytest.approx(sum(c.perimeter for c in stack.cuts))
    assert np.bincount(stack.loop_cuts()).tolist() == [len(c.loops()) for c in stack.cuts]
    s = np.linspace(0, stack.perimeter, 50, endpoint=False)
    p, _ = stack.at_arclength(s)
    k = stack.cut_at(s)
    start = np.r_[0, np.cumsum([c.perimeter for c in stack.cuts])]
    for c in range(3):
        want, _ = stack.cuts[c].at_arclength(s[k == c] - start[c])
        assert np.allclose(p[k == c], want)


@pytest.mark.parametrize("keep", ["all", "top"])
def test_a_run_of_three_cuts_is_the_three_runs_of_one_cut_ranked_together(keep: str) -> None:
    count = 3 * 24
    res = run_pipeline(_config({"file": LINK7, "levels": 3}, count, keep))
    cut = res.contact_cuts()
    assert cut is not None and np.bincount(cut).tolist() == [24, 24, 24]
    t = res.grasps.triples.astype(np.int64)
    assert len(t) > 0 and np.all(cut[t[:, 0]] == cut[t[:, 2]])  # never across two planes
    centre = load_mesh(LINK7).bounds.mean(axis=0)
    rows, scores, unique = [], [], 0
    for k, h in enumerate(res.cut_heights):
        alone = run_pipeline(_config({"file": LINK7, "origin": (centre + h * N).tolist()}, 24))
        assert np.array_equal(alone.contacts.points, res.contacts.points[cut == k])
        unique += len(alone.grasps)
        rows.append(alone.grasps.triples.astype(np.int64) + 24 * k)
        scores.append(alone.grasps.scores)
    rows_all, scores_all = np.concatenate(rows), np.concatenate(scores)
    assert res.grasps.stats["unique"] == unique
    if keep == "all":
        assert np.array_equal(t, rows_all)
        assert np.array_equal(res.grasps.scores, scores_all)
    best = np.sort(scores_all)[::-1][: len(res.top)]
    assert np.array_equal(res.grasps.scores[res.top], best)
    # ties: the lower row first, as in one run
    want_rows = [tuple(r) for r in rows_all[np.argsort(-scores_all, kind="stable")[: len(res.top)]]]
    assert [tuple(r) for r in t[res.top]] == want_rows
    assert res.top_cuts() == [int(cut[t[r, 0]]) for r in res.top]


def test_each_top_grasp_lies_on_its_own_cutting_plane_in_the_mesh_frame(tmp_path: Path) -> None:
    res = run_pipeline(
        _config({"file": MUG, "heights": [-0.02, 0.0, 0.02]}, 90), out=str(tmp_path / "r.mcap")
    )
    centre = load_mesh(MUG).bounds.mean(axis=0)
    assert res.cut_heights == (-0.02, 0.0, 0.02) and len(res.cut_frames) == 3
    p3, _ = res.contacts_3d()
    cut = res.contact_cuts()
    assert np.allclose(p3 @ N, centre @ N + np.asarray(res.cut_heights)[cut], atol=1e-12)
    top = res.top_3d()
    assert top and all(c["cut"] == cut[c["contact"]] for g in top for c in g)
    assert [g[0]["cut"] for g in top] == res.top_cuts()
    summary = read_run_log(res.log_path).stages["object"]["summary"]
    assert summary["cut_heights"] == list(res.cut_heights)
    assert summary["cut_loops"] == [len(c) for c in _cut_loops(res)]
    back = read_run(res.log_path)  # the log keeps the cuts
    assert back.cut_heights == res.cut_heights
    assert back.top_3d() == top and back.top_cuts() == res.top_cuts()


def test_the_batch_row_says_each_top_grasp_s_cut(tmp_path: Path) -> None:
    cfg = resolve_config(_config({"file": LINK7, "levels": 2}, 40))
    row = run_object({"object": LINK7, "config": cfg, "log": str(tmp_path / "l.mcap")})
    assert row["status"] == "ok" and row["top_cut"] == read_run(row["log"]).top_cuts()
    assert set(row["top_cut"]) <= {0, 1} and len(row["top_cut"]) == len(row["top"])
    one = run_object(
        {
            "object": LINK7,
            "config": resolve_config(_config({"file": LINK7}, 40)),
            "log": str(tmp_path / "m.mcap"),
        }
    )
    assert one["top_cut"] is None
    assert "top_cut" in COLUMNS


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        ({"levels": 0}, r"object\.levels: must be > 0"),
        (
            {"heights": [0.0, 5.0]},
            r"heights\[1\] = 5 is outside the mesh: .* the mesh lies from -0\.\d+ to 0\.\d+",
        ),
        ({"heights": []}, r"heights: give at least one height"),
        ({"heights": [0.0, 0.0]}, r"heights: each height once"),
        ({"levels": 2, "heights": [0.0]}, r"give levels or heights, not both"),
        ({"levels": 11}, r"contacts\.count: 30 contacts for 11 cuts: each cut needs at least 3"),
    ],
)
def test_bad_cuts_are_one_clear_line(obj: dict, match: str) -> None:
    with pytest.raises((InputError, ConfigError), match=match) as err:
        run_pipeline(_config({"file": LINK7, **obj}, 30))
    assert "\n" not in str(err.value)


def test_the_cli_refuses_a_height_off_the_mesh_in_one_line(tmp_path: Path) -> None:
    cfg = tmp_path / "c.yaml"
    cfg.write_text(
        f"object: {{type: mesh-section, file: {LINK7}, heights: [1.0]}}\ncontacts: {{count: 30}}\n"
    )
    out = subprocess.run(
        [sys.executable, "-m", "fcgrasp", "validate", str(cfg)], capture_output=True, text=True
    )
    assert out.returncode != 0 and "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "heights[0] = 1 is outside the mesh" in lines[0], out.stderr


def test_a_cut_that_fails_is_named_with_its_height() -> None:
    """Each cut is a section of its own (its close policy and errors): the error names it."""
    cfg = _config({"file": LINK7, "normal": [1, 0, 0], "heights": [0.0], "close": "none"}, 30)
    with pytest.raises(InputError, match=r"cut 0 at height 0: open boundary: \d+ loose end") as e:
        run_pipeline(cfg)
    assert "\n" not in str(e.value)
    cfg["object"]["close"] = "caps"  # the default closes it: its caps are no contacts' place
    res = run_pipeline(cfg)
    assert res.cut_heights == (0.0,) and res.contact_cuts().tolist() == [0] * 30
