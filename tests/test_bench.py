"""``fcgrasp bench``: the harness's arithmetic, and every suite at tiny sizes.

Suites run on the installed plugins (the built-ins register every benchmarked name);
names nothing registers must be reported "not registered" and missing gallery configs
must fall back, marked. Counts in the tables are checked against the enumerators run
independently on the same input. No timing is asserted: only structure, counts and the
arithmetic of ratios.
"""

from __future__ import annotations

import csv
import itertools
from math import comb
from pathlib import Path

import numpy as np
import pytest
import yaml
from fcgrasp import enumerate_grasps, plugins, read_run
from fcgrasp._cli import main
from fcgrasp.triples import all_triples, sample_triples
from fcgrasp_bench import inputs, preset
from fcgrasp_bench.harness import (
    Settings,
    Timing,
    count_missing,
    crossover,
    loglog_exponent,
    time_call,
    time_interleaved,
)
from fcgrasp_bench.scaling import nonneg_fit


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_time_call_excludes_warmup_and_caps_repeats():
    calls = []
    timing, result = time_call(lambda: calls.append(1) or len(calls), Settings(repeats=4, warmup=2))
    assert len(calls) == 6 and result == 6
    assert timing.repeats == 4 and timing.warmup == 2 and not timing.extrapolated
    # a run longer than max_seconds: exactly one timed run after the warm-up
    import time

    timing, _ = time_call(lambda: time.sleep(0.02), Settings(repeats=5, warmup=1, max_seconds=0.01))
    assert timing.repeats == 1


def test_time_interleaved_alternates_runs():
    order = []
    out = time_interleaved(
        [lambda: order.append("a") or "A", lambda: order.append("b") or "B"],
        Settings(repeats=3, warmup=1),
    )
    assert order == ["a", "b"] + ["a", "b"] * 3  # warm-ups, then rounds
    assert [res for _, res in out] == ["A", "B"]
    assert all(t.repeats == 3 and t.warmup == 1 for t, _ in out)
    assert time_interleaved([], Settings()) == []


def test_timing_statistics_and_scaling():
    t = Timing((3.0, 1.0, 2.0, 10.0), warmup=1, sample=(10, 1000))
    assert t.median == 2.5 and t.min == 1.0 and t.max == 10.0
    assert t.extrapolated and "(extrap.)" in t.cell()
    q1, q3 = t.iqr
    assert q1 == pytest.approx(1.75) and q3 == pytest.approx(4.75)
    timing, _ = time_call(lambda: None, Settings(repeats=2, warmup=0), scale=1000.0)
    assert timing.repeats == 2 and all(s >= 0 for s in timing.seconds)


def test_sample_triples_are_distinct_sorted_and_seeded():
    s = sample_triples(40, 500, seed=3)
    assert s.shape == (500, 3)
    assert np.all(s[:, 0] < s[:, 1]) and np.all(s[:, 1] < s[:, 2])
    assert len(np.unique(s, axis=0)) == 500
    assert np.array_equal(s, sample_triples(40, 500, seed=3))
    assert not np.array_equal(s, sample_triples(40, 500, seed=4))
    everything = sample_triples(9, 10_000, seed=0)  # more than C(9,3): all of them
    assert np.array_equal(everything, np.array(list(itertools.combinations(range(9), 3))))
    assert len(all_triples(13)) == comb(13, 3)


def test_count_missing_is_a_set_difference():
    a = np.array([[0, 1, 2], [0, 1, 3], [1, 2, 3]])
    b = np.array([[0, 1, 3]])
    assert count_missing(a, b, 4) == 2 and count_missing(b, a, 4) == 0


def test_fits_and_crossover():
    x = np.array([50, 100, 200, 400, 800.0])
    assert loglog_exponent(x, 3 * x**2.5) == pytest.approx(2.5)
    assert np.isnan(loglog_exponent([1.0], [1.0]))
    ns = [100, 200, 300]
    assert crossover(ns, [1, 1, 1], [2, 3, 4]).startswith("faster at every measured n")
    assert crossover(ns, [5, 5, 5], [2, 3, 4]).startswith("not faster")
    # ours 2x slower at 100, as fast at 200 (not faster), 2x faster at 300
    assert crossover(ns, [2.0, 1.0, 0.5], [1.0, 1.0, 1.0]).startswith("n ~ 200 ")
    # log ratios 0.405 at 200 and -0.693 at 300: zero at 200 + 100 * 0.405 / 1.099
    assert crossover(ns, [2.0, 1.5, 0.5], [1.0, 1.0, 1.0]).startswith("n ~ 237 ")
    n = np.arange(100, 1700, 100.0)
    k = n**3 / 1000
    cols = np.stack([n**2 * np.log2(n), k, np.ones_like(n)], axis=1)
    coef, r2 = nonneg_fit(cols, 2e-7 * cols[:, 0] + 1e-6 * k + 0.01)
    assert coef == pytest.approx([2e-7, 1e-6, 0.01], rel=1e-6) and r2 == pytest.approx(1.0)


def test_preset_overrides():
    assert preset(True).quick and preset(True).budget < preset(False).budget


TRIANGLE = {
    "object": {"type": "polygon", "vertices": [[0, 0], [6, 0], [0, 6]]},
    "contacts": {"sampler": "lattice", "count": 12},
}


@pytest.fixture
def gallery(monkeypatch, tmp_path):
    """Gallery configs d and e (ellipses) and t, a lattice triangle whose 12 contacts at
    friction 1 have force-closure grasps that only Case (b) finds; other letters are the
    packaged ones (x: none)."""
    plugins.reset()
    folder = tmp_path / "gallery"
    folder.mkdir()
    (folder / "d.yaml").write_text("object: {type: ellipse, a: 1.0, b: 0.4}\n")
    (folder / "e.yaml").write_text("object: {type: ellipse, a: 1.0, b: 0.8}\n")
    (folder / "t.yaml").write_text(yaml.safe_dump(TRIANGLE))
    real = inputs._gallery_path

    def fake_path(letter):
        p = folder / f"{letter}.yaml"
        return p if p.is_file() else real(letter)

    monkeypatch.setattr(inputs, "_gallery_path", fake_path)
    yield
    plugins.reset()


def _run(argv: list[str], capsys) -> str:
    """The report a bench command prints; its exit status is 1 exactly when a target FAILs
    (timing targets may fail on a loaded machine)."""
    code = main(argv)
    out = capsys.readouterr().out
    failing = [line for line in out.splitlines() if line.startswith("- **FAIL**")]
    assert code == (1 if failing else 0), (code, failing)
    return out


def test_table_falls_back_and_says_not_registered(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(inputs, "_gallery_path", lambda letter: None)  # no gallery installed
    argv = ["bench", "table", "--quick", "-n", "10", "--testers", "no-such-tester,exact"]
    out = _run([*argv, "--out", str(tmp_path)], capsys)
    assert "| not registered |" in out
    assert "DEFAULT object" in out and "default*" in out  # the marked fallback
    assert "Seed Table 5.1" in out and "1,369.87" in out
    assert (tmp_path / "table.md").read_text() == out
    assert "--plugins" not in out  # empty options are not spelled out
    rows = read_csv(tmp_path / "table5_1.csv")
    assert len(rows) == 1 and float(rows[0]["exact_median_s"]) > 0


def test_table_with_every_name(gallery, tmp_path, capsys):
    out = _run(
        ["bench", "table", "--quick", "-n", "12", "--objects", "d,e,t,x", "--out", str(tmp_path)]
        + ["--testers", "nsc,exact,no-such", "--budget", "0.0001", "--friction", "1/1"],
        capsys,
    )
    assert "gallery configs missing, rows skipped: x" in out
    t1 = read_csv(tmp_path / "table5_1.csv")
    assert [r["object"] for r in t1] == ["(d)", "(e)", "(t)"]
    for r in t1:
        # the percentage is the tester's time over findfg's, both from this run
        pct = 100 * float(r["nsc_median_s"]) / float(r["findfg_median_s"])
        assert float(r["nsc_pct_of_findfg"]) == pytest.approx(pct)
        assert r["nsc_extrapolated"] == "True" and int(r["nsc_sample"]) >= 200
        assert int(r["nsc_mismatches"]) == 0  # nsc agrees with exact on the sample
    assert "no-such %" in out and "not registered" in out  # a name nothing registers
    t2 = {r["object"]: r for r in read_csv(tmp_path / "table5_2.csv")}
    t3 = {r["object"]: r for r in read_csv(tmp_path / "table5_3.csv")}
    assert sorted(t2) == sorted(t3) == ["(d)", "(e)", "(t)"]
    for letter in "det":
        fans = inputs.make_input(f"gallery:{letter}", 12, "1/1").fans
        with_b = enumerate_grasps(fans, "findfg")
        without = enumerate_grasps(fans, "findfg-no-case-b")
        brute = enumerate_grasps(fans, "bruteforce")
        exclusive = count_missing(with_b.triples, without.triples, 12)
        r2, r3 = t2[f"({letter})"], t3[f"({letter})"]
        assert int(r2["case_b_exclusive"]) == exclusive == with_b.stats["case_b_exclusive"]
        assert int(r2["no_case_b_extra"]) == 0
        assert float(r2["ratio_pct"]) > 0
        assert int(r3["unique"]) == len(brute) == len(with_b)
        assert int(r3["found_with_repeats"]) == with_b.stats["found"] >= len(brute)
        assert float(r3["ratio_pct"]) == pytest.approx(
            100 * int(r3["unique"]) / int(r3["found_with_repeats"])
        )
    assert int(t2["(t)"]["case_b_exclusive"]) > 0  # the table meets Case (b) grasps


def test_scaling_with_every_name(gallery, tmp_path, capsys):
    out = _run(
        ["bench", "scaling", "--quick", "--ns", "12,16,20", "--low-ns", "12,16,20"]
        + ["--out", str(tmp_path)],
        capsys,
    )
    rows = read_csv(tmp_path / "scaling.csv")
    methods = {r["method"] for r in rows}
    assert {"findfg", "findfg-no-case-b"} <= methods
    assert any(m.startswith("bruteforce[") for m in methods)
    assert {r["friction"] for r in rows} == {"1120/6351", "349/10000"}
    fit = read_csv(tmp_path / "scaling_fit.csv")
    assert any(r["crossover"] not in ("", "-") for r in fit if r["method"] == "findfg")
    assert "Output sensitivity" in out and "output sensitivity at friction 349/10000" in out
    assert "object (d)" in out  # the gallery config, not the fallback
    try:
        import matplotlib  # noqa: F401

        assert (tmp_path / "scaling.png").stat().st_size > 1000
    except ImportError:
        assert "matplotlib is not installed" in out


def test_findfg_targets(tmp_path, capsys):
    out = _run(
        ["bench", "findfg", "--quick", "-n", "12", "--n-large", "24", "--lattice-side", "5"]
        + ["--n-huge", "30", "--low-ns", "12,16,20", "--out", str(tmp_path)],
        capsys,
    )
    targets = read_csv(tmp_path / "findfg_targets.csv")
    names = " ".join(t["target"] for t in targets)
    for part in (
        "fans to sorted unique triples",
        "bruteforce[",
        "dense-float",
        "n = 24 time",
        "peak resident",
        "Case (b)",
        "n = 24 dense against the output write",
        "n = 30 dense against the output write",
        "n = 30 dense peak resident memory",
        "n = 30 streamed peak resident memory",
    ):
        assert part in names
    assert all(t["status"] in ("PASS", "FAIL", "SKIP") for t in targets)
    assert sum(t["status"] != "SKIP" for t in targets) >= 7
    child = [r for r in read_csv(tmp_path / "findfg.csv") if r["measurement"] == "findfg child"]
    assert len(child) == 1 and int(child[0]["peak_rss_bytes"]) > 10 * 2**20
    assert int(child[0]["n"]) == 24
    rows = read_csv(tmp_path / "findfg.csv")
    write = [r for r in rows if r["measurement"] == "findfg dense against the output write"]
    assert [int(r["n"]) for r in write] == [24, 30]
    for r in write:  # the ratio is the median of this run's own ratios, each > 0
        assert float(r["ratio_median"]) > 0 and float(r["output_write_median_s"]) > 0
    (streamed,) = [r for r in rows if r["measurement"] == "findfg streamed"]
    assert int(streamed["K"]) == int(write[1]["K"])  # the chunks add up to the whole set
    assert "PASS" in out or "FAIL" in out


def test_rank_target(tmp_path, capsys):
    out = _run(["bench", "rank", "--grasps", "300", "--quick", "--out", str(tmp_path)], capsys)
    assert "force-closure grasps (findfg)" in out
    rows = {r["metric"]: r for r in read_csv(tmp_path / "rank.csv")}
    assert "epsilon" in rows and int(rows["epsilon"]["grasps"]) == 300
    (target,) = read_csv(tmp_path / "rank_targets.csv")
    assert target["status"] == "SKIP" and "linear estimate" in target["measured"]


def test_log_runs_the_pipeline_once(tmp_path, capsys):
    log = tmp_path / "run.mcap"
    argv = ["bench", "table", "--quick", "-n", "10", "--testers", "exact", "--objects", "a"]
    out = _run([*argv, "--out", str(tmp_path), "--log", str(log)], capsys)
    assert "run log (" in out and str(log) in out  # the built-in MCAP logger wrote it
    assert len(read_run(log).grasps) > 0


def test_bad_grid_is_a_clear_error(capsys):
    with pytest.raises(SystemExit):
        main(["bench", "scaling", "--ns", "50,abc"])
    assert "start:stop:step" in capsys.readouterr().err


def test_seed_figures_are_self_consistent():
    """The copied seed tables agree with their own ratio columns (catches copying typos)."""
    from fcgrasp_bench.chapter import TABLE_5_1, TABLE_5_2, TABLE_5_3

    for _, (total, unique, ratio) in TABLE_5_3.items():
        assert 100 * unique / total == pytest.approx(ratio, abs=0.006)
    rows2 = np.array([v for k, v in TABLE_5_2.items() if k != "avg"])
    for original, modified, ratio in rows2:
        assert 100 * modified / original == pytest.approx(ratio, abs=0.06)  # times rounded
    assert rows2.mean(axis=0) == pytest.approx(TABLE_5_2["avg"], abs=0.006)  # mean of rows
    rows = np.array([v for k, v in TABLE_5_1.items() if k != "avg"])
    # the chapter averaged unrounded values: its avg row is the mean of the rows to rounding
    assert rows.mean(axis=0) == pytest.approx(TABLE_5_1["avg"], rel=1e-4, abs=0.006)
    assert TABLE_5_2["(a)"][0] == pytest.approx(TABLE_5_1["(a)"][0], abs=0.005)


def test_bench_table_unknown_object_is_one_line(capsys) -> None:
    assert main(["bench", "table", "--objects", "z"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("fcgrasp: error: bench table --objects: no gallery config for 'z'")


def test_keep_suite(tmp_path, capsys):
    argv = ["bench", "keep", "--quick", "--ratio-ns", "40", "--ns-all", "40", "--ns-top", "40"]
    out = _run([*argv, "--top", "5", "--repeats", "1", "--out", str(tmp_path)], capsys)
    ratio = read_csv(tmp_path / "keep_ratio.csv")
    growth = {r["mode"]: r for r in read_csv(tmp_path / "keep_growth.csv")}
    k = len(enumerate_grasps(inputs.make_input("default", 40, "1120/6351").fans))
    assert int(ratio[0]["K"]) == k
    assert int(growth["all"]["K"]) == int(growth["top"]["K"]) == k
    assert int(growth["all"]["held"]) == k and int(growth["top"]["held"]) == 5
    assert int(growth["top"]["peak_rss_bytes"]) > 10 * 2**20
    assert (tmp_path / "keep.png").stat().st_size > 1000 and "keep.png" in out


def test_a_failing_target_is_a_non_zero_exit(tmp_path, capsys, monkeypatch):
    import fcgrasp_bench.report as report

    real = report.Report.target

    def failing(self, name, measured, bound, passed):
        real(self, name, measured, bound, False)  # every target FAILs

    monkeypatch.setattr(report.Report, "target", failing)
    argv = ["bench", "rank", "--grasps", "300", "--quick", "--out", str(tmp_path)]
    assert main(argv) == 1
    captured = capsys.readouterr()
    assert "- **FAIL**" in captured.out and "FAIL: rank: " in captured.err
