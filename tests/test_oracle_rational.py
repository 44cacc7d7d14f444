"""The exact oracle against an independent exact method, on degenerate small-integer sets.

The oracle (``fcgrasp.closure``) decides "the six wrenches positively span R^3" from the
signs of the 20 determinants of three of them (a plane through two wrenches must have
wrenches strictly on both sides). The method here shares none of that: six vectors
positively span R^3 iff they span R^3 linearly and some strictly positive combination of
them is zero. With l_i = 1 + m_i that is the LP feasibility question "is -sum(w_i) in the
cone of the w_i" (m_i >= 0), decided exactly by Caratheodory's theorem: a point of a cone
is a non-negative combination of linearly independent generators, so it suffices to solve
every independent subset of one, two or three wrenches exactly (Fractions) and look for
non-negative coefficients.

The sets are drawn from small integers, so degenerate cases are common: zero wrenches,
zero-force (pure torque) edges, repeated, parallel, antiparallel and coplanar wrenches.
"""

from __future__ import annotations

import numpy as np
from fcgrasp.closure import exact_force_closure, positively_spans
from rational_oracle import positively_spans_by_lp


def _degenerate_sets(rng: np.random.Generator, k: int) -> np.ndarray:
    """(k, 6, 3) small-integer wrench sets with many exact degeneracies."""
    w = rng.integers(-2, 3, size=(k, 6, 3)).astype(np.float64)
    kind = rng.integers(0, 6, size=k)
    for i in range(k):
        if kind[i] == 1:  # zero-force (pure torque) edges
            w[i, rng.choice(6, size=rng.integers(1, 4), replace=False), :2] = 0
        elif kind[i] == 2:  # repeated and antiparallel wrenches
            w[i, 3] = w[i, 0]
            w[i, 4] = -w[i, 1]
        elif kind[i] == 3:  # all on one plane through the origin (rank <= 2)
            w[i, :, 2] = w[i, :, 0] + w[i, :, 1]
        elif kind[i] == 4:  # one wrench a positive combination of two others, plus a zero
            w[i, 5] = w[i, 0] + 2 * w[i, 1]
            w[i, 4] = 0
        elif kind[i] == 5:  # a generic set made to balance exactly
            w[i, 5] = -w[i, :5].sum(axis=0)
    return w


def test_oracle_agrees_with_an_exact_lp_on_degenerate_integer_sets() -> None:
    rng = np.random.default_rng(20261215)
    sets = _degenerate_sets(rng, 3000)
    want = np.array([positively_spans_by_lp(s) for s in sets])
    got = positively_spans(sets)
    bad = np.flatnonzero(got != want)
    assert not len(bad), f"{len(bad)} disagreements, first: {sets[bad[0]].tolist()}"
    # both answers occur often, and so do the degenerate kinds
    assert 300 < want.sum() < 2700
    # the same sets as contact triples of a Fans table: exact_force_closure
    fans = sets.reshape(-1, 2, 3)
    triples = np.arange(len(fans)).reshape(-1, 3)
    assert np.array_equal(exact_force_closure(fans, triples), want)


def test_lp_method_on_hand_cases() -> None:
    e = np.eye(3)
    assert positively_spans_by_lp(np.vstack([e, -e]))  # the octahedron
    assert not positively_spans_by_lp(np.vstack([e, -e[:2], e[0]]))  # all have z >= 0
    assert not positively_spans_by_lp(np.vstack([e[:2], -e[:2], e[0], e[1]]))  # rank 2
    tetra = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1], [0, 0, 0], [0, 0, 0]])
    assert positively_spans_by_lp(tetra)
    # the origin on a facet: not interior
    assert not positively_spans_by_lp(
        np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [1, 1, 0]])
    )
