"""Fast ranking: the compiled epsilon kernel and the ``proven`` mark change no score.

The reference is the numpy column kernel ``wrench_space.l1_epsilon`` gated by the exact
oracle through ``map_grasps``: the code that computed every epsilon score before the
compiled kernel, kept as the slow reference.
"""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import fcgrasp
import numpy as np
import pytest
from fcgrasp import ConfigError, Fans, Grasps, rank_grasps
from fcgrasp.config import load_config
from fcgrasp.pipeline import build_shape, sample_contacts
from fcgrasp.plugins import get_plugin_manager, reset
from fcgrasp.testing import lattice_square
from fcgrasp_builtin.metrics import scores as M
from fcgrasp_builtin.metrics import wrench_space as ws

GALLERY = Path(__file__).resolve().parents[1] / "configs" / "gallery"


def _reference_epsilon(fans: Fans, triples: np.ndarray) -> np.ndarray:
    w = ws.metric_wrenches(fans, ws.object_frame(fans, None, None, "epsilon"))
    return ws.map_grasps(ws.l1_epsilon, w, np.asarray(triples, np.int64), fans.wrenches)


def _gallery_fans(name: str, count: int) -> Fans:
    cfg = load_config(str(GALLERY / f"{name}.yaml"))
    contacts = sample_contacts(cfg, build_shape(cfg), count)
    return fcgrasp.api.build_fans_for(contacts, cfg["fans"]["friction"])


@pytest.mark.parametrize("name", ["h", "i", "e"])  # SVG key, PLY torus section, rounded rect
def test_epsilon_bit_identical_on_real_outlines(name):
    fans = _gallery_fans(name, 90)
    g = fcgrasp.enumerate_grasps(fans)
    assert g.proven and len(g) > 1000
    ref = _reference_epsilon(fans, g.triples)
    fast = rank_grasps(fans, g, "epsilon").scores
    checked = rank_grasps(fans, g.replace(proven=False), "epsilon").scores
    assert np.array_equal(fast, ref)
    assert np.array_equal(checked, ref)
    assert (ref > 0).all()


def test_epsilon_bit_identical_on_every_triple_of_a_lattice():
    """All C(n, 3) triples of integer contacts (many coplanar and collinear wrenches):
    exactly 0 off force closure, and the same bits as the reference elsewhere."""
    pts, nrm = lattice_square(4)
    fans = fcgrasp.build_fans(pts, nrm, "1/3")
    tri = np.array(list(combinations(range(len(fans)), 3)))
    ref = _reference_epsilon(fans, tri)
    got = M.epsilon(fans, tri)
    assert np.array_equal(got, ref)
    assert 0 < np.count_nonzero(ref) < len(tri)
    # the ungated kernels agree too (negative values where the origin is outside)
    w = ws.metric_wrenches(fans, ws.object_frame(fans, None, None, "epsilon"))
    from fcgrasp_builtin.metrics.compiled import kernel

    raw = kernel()(w, tri, np.empty(len(tri)))
    assert np.array_equal(raw, ws.map_grasps(ws.l1_epsilon, w, tri))


def test_enumerators_mark_proven_only_when_exact():
    pts, nrm = lattice_square(3)
    fans = fcgrasp.build_fans(pts, nrm, "1/2")
    assert fcgrasp.enumerate_grasps(fans, "findfg").proven
    assert fcgrasp.enumerate_grasps(fans, "findfg-no-case-b").proven
    assert fcgrasp.enumerate_grasps(fans, "bruteforce").proven  # tester exact
    assert not fcgrasp.enumerate_grasps(fans, "bruteforce", tester="nsc").proven
    assert not fcgrasp.enumerate_grasps(fans, "dense-float").proven


class _Liar:
    """A third-party enumerator that claims proof for triples that are not force closure."""

    @staticmethod
    @fcgrasp.hookimpl
    def register_enumerators(register):
        def liar(fans):
            n = len(fans)
            return Grasps(np.array(list(combinations(range(n), 3))), n=n, proven=True)

        register("liar", liar)


def test_third_party_proven_mark_is_cleared_and_grasps_checked():
    reset()
    try:
        get_plugin_manager().register(_Liar, name="liar-plugin")
        pts, nrm = lattice_square(3)
        fans = fcgrasp.build_fans(pts, nrm, "1/3")
        g = fcgrasp.enumerate_grasps(fans, "liar")
        assert not g.proven
        s = rank_grasps(fans, g, "epsilon").scores
        assert np.array_equal(s, _reference_epsilon(fans, g.triples))
        assert (s == 0).any()  # the non-closure triples got 0, not a kernel value
    finally:
        reset()


def test_proven_is_not_a_user_option():
    pts, nrm = lattice_square(3)
    fans = fcgrasp.build_fans(pts, nrm, "1/2")
    g = fcgrasp.enumerate_grasps(fans)
    with pytest.raises(ConfigError, match="rank.options.epsilon.proven"):
        rank_grasps(fans, g, "epsilon", {"epsilon": {"proven": True}})


def test_triples_are_compact():
    pts, nrm = lattice_square(3)
    fans = fcgrasp.build_fans(pts, nrm, "1/2")
    assert fcgrasp.enumerate_grasps(fans).triples.dtype == np.int16
    assert fcgrasp.types.index_dtype(2**15) == np.int16
    assert fcgrasp.types.index_dtype(2**15 + 1) == np.int32
    assert fcgrasp.types.index_dtype(2**31 + 1) == np.int64
    big = Grasps(np.array([[0, 1, 40000]]), n=40001)
    assert big.triples.dtype == np.int32 and big.triples.tolist() == [[0, 1, 40000]]


@pytest.mark.parametrize("name", ["h", "e"])
def test_epsilon_upper_bound_is_never_below_the_score(name):
    fans = _gallery_fans(name, 90)
    g = fcgrasp.enumerate_grasps(fans)
    eps = M.epsilon(fans, g.triples, proven=True)
    best = g.triples[np.argsort(-eps)[:50]]
    for hint in (None, best):
        ub = M.epsilon_upper_bound(fans, g.triples, hint=hint)
        assert (ub >= eps).all()
    # a bound worth having: hinted with the best grasps, it rules most out of the top 50
    assert np.mean(ub > np.sort(eps)[-50]) < 0.2
    pts, nrm = lattice_square(4)
    lat = fcgrasp.build_fans(pts, nrm, "1/3")
    tri = np.array(list(combinations(range(len(lat)), 3)))
    assert (M.epsilon_upper_bound(lat, tri) >= M.epsilon(lat, tri)).all()
