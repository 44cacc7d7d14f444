"""``rank: {keep: top}`` and ``iter_grasps``: chunked enumeration that keeps only the best.

keep: top must give exactly what keep: all gives for the count K and the top grasps and
scores (ties included: the symmetric ellipse has many equal scores), and the log must
hold the kept grasps with K.
"""

from __future__ import annotations

from math import comb

import fcgrasp
import numpy as np
import pytest
from fcgrasp import ConfigError, iter_grasps, read_run, run_pipeline
from fcgrasp.triples import TripleIndex
from fcgrasp_builtin.findfg import enumerators as E

SMALL = {"contacts": {"count": 70}, "log": {"output": None}}


def _fans(n=70):
    cfg = fcgrasp.config.resolve_config({"contacts": {"count": n}})
    from fcgrasp.pipeline import build_shape, sample_contacts

    return fcgrasp.api.build_fans_for(sample_contacts(cfg, build_shape(cfg)), "1120/6351")


@pytest.mark.parametrize("metric", ["epsilon", {"triangle-area": 1.0, "epsilon": 2.0}])
def test_keep_top_same_count_grasps_and_scores_as_keep_all(metric, tmp_path):
    rank = {"top": 25, "metrics" if isinstance(metric, dict) else "metric": metric}
    all_ = run_pipeline({**SMALL, "rank": rank})
    out = tmp_path / "top.mcap"
    top = run_pipeline(
        {**SMALL, "rank": {**rank, "keep": "top", "chunk": 777}, "log": {"output": str(out)}}
    )
    g_all, g_top = all_.grasps, top.grasps
    assert g_top.stats["unique"] == len(g_all) == g_all.stats["unique"] > 1000
    assert len(g_top) == 25 and g_top.stats["kept"] == 25 and g_top.stats["keep"] == "top"
    assert np.array_equal(g_top.triples[top.top], g_all.triples[all_.top])
    assert np.array_equal(g_top.scores[top.top], g_all.scores[all_.top])
    assert len(np.unique(g_all.scores[all_.top])) < 25  # ties were exercised
    assert set(top.timings) == set(all_.timings)
    if metric == "epsilon":  # the proven upper bound spared most exact scores
        assert g_top.stats["scored"] < len(g_all) // 2
    logged = read_run(str(out))
    assert len(logged.grasps) == 25 and logged.grasps.stats["unique"] == len(g_all)
    assert np.array_equal(logged.grasps.triples, g_top.triples)
    assert np.array_equal(logged.grasps.scores, g_top.scores)
    assert np.array_equal(logged.top, top.top)


def test_keep_top_with_a_non_streaming_enumerator():
    rank = {"metric": "triangle-area", "top": 7}
    cfg = {**SMALL, "closure": {"enumerator": "dense-float"}}
    a = run_pipeline({**cfg, "rank": rank})
    b = run_pipeline({**cfg, "rank": {**rank, "keep": "top", "chunk": 1000}})
    assert b.grasps.stats["unique"] == len(a.grasps)
    assert np.array_equal(b.grasps.triples[b.top], a.grasps.triples[a.top])


@pytest.mark.parametrize("method", ["findfg", "findfg-no-case-b", "bruteforce"])
def test_iter_grasps_chains_to_the_whole_set(method):
    fans = _fans(40)
    whole = fcgrasp.enumerate_grasps(fans, method)
    parts = list(iter_grasps(fans, method, chunk=500))
    assert all(len(p) <= 500 for p in parts) and len(parts) > 2
    assert np.array_equal(np.concatenate([p.triples for p in parts]), whole.triples)
    assert all(p.stats["unique"] == len(whole) for p in parts)
    assert all(p.proven == whole.proven for p in parts)


def test_found_set_is_a_bit_per_triple():
    fans = _fans(60)
    g = E.findfg(fans)
    assert g.stats["dedup_bytes"] == (comb(60, 3) + 63) // 64 * 8
    assert [len(p) for p in E.iter_findfg(fans, chunk=1000)][:2] == [1000, 1000]
    assert [len(p) for p in E.iter_findfg(fans, chunk=7)][:3] == [7, 7, 7]


@pytest.mark.parametrize("dense", [True, False])
def test_rankset_modes_agree(dense):
    rng = np.random.default_rng(3)
    total = 10_000
    index = TripleIndex(41)  # C(41, 3) = 10,660 >= total
    ranks = [rng.integers(0, total, size) for size in (10, 200, 3000, 500)]
    s = E.RankSet(total, dense=dense)
    for r in ranks:
        s.add(r.astype(np.int32))
    want = np.unique(np.concatenate(ranks))
    probe = np.arange(total)
    assert s.seen is not None and len(s) == len(want)  # arrays moved to the bitmap
    assert np.array_equal(s.sorted(), want)
    assert np.array_equal(np.concatenate(list(s.chunks(64))), want)
    assert all(len(c) <= 63 for c in s.chunks(63))
    assert np.array_equal(s.contains(probe), np.isin(probe, want))
    assert np.array_equal(s.triples(index, np.int16), index.unrank(want, np.int16))
    parts = list(s.triple_chunks(index, np.int16, 100))
    assert max(map(len, parts)) == 100
    assert np.array_equal(np.concatenate(parts), index.unrank(want, np.int16))
    few = E.RankSet(total, dense=False)
    few.add(np.array([5, 3, 5], dtype=np.int32))
    assert few.seen is None and few.sorted().tolist() == [3, 5] and len(few) == 2
    assert few.contains(np.array([3, 4, 5])).tolist() == [True, False, True]
    assert few.triples(index, np.int16).tolist() == index.unrank(np.array([3, 5])).tolist()


@pytest.mark.parametrize(
    "rank, msg",
    [({"keep": "some"}, "rank.keep"), ({"keep": "top", "chunk": 0}, "rank.chunk")],
)
def test_bad_keep_options(rank, msg):
    with pytest.raises(ConfigError, match=msg):
        run_pipeline({**SMALL, "rank": rank})
