"""The float testers at the force-closure boundary: inside their tolerance band they must
still answer as ``exact`` (their band rows are settled by the exact sign).

``fcgrasp.testing.friction_boundary_cases`` bisects each triple's friction coefficient with
the exact test to adjacent floats and then moves it by relative offsets d from 0 to 1e-5 to
either side: the origin is inside (or outside) the wrench hull by a margin of order d. Before
the bands, every float tester answered "not closure" for d up to 1e-9 or 1e-8 on these
(docs/testers.md, "Tolerance bands").
"""

from __future__ import annotations

import fcgrasp
import numpy as np
import pytest
from fcgrasp.testing import (
    BOUNDARY_OFFSETS,
    boundary_test_cases,
    closure_triples,
    friction_boundary_cases,
    star_contacts,
)
from fcgrasp_builtin.testers import _common

BASELINES = ["nsc", "bm", "llc", "gjk", "liu", "zw", "lp"]


@pytest.fixture(scope="module")
def boundary_cases() -> tuple[fcgrasp.Fans, np.ndarray, np.ndarray, np.ndarray]:
    """Curved (star) and straight-edged (lattice square, float friction) triples at the
    boundary (``fcgrasp.testing.boundary_test_cases``); fans, triples, offsets and exact's
    answers."""
    fans, tri, offsets = boundary_test_cases()
    return fans, tri, offsets, fcgrasp.test_grasps(fans, tri, "exact")


def test_boundary_cases_sit_on_both_sides_at_every_offset(boundary_cases) -> None:
    _, tri, offsets, ex = boundary_cases
    assert len(tri) >= 2 * 30 * len(BOUNDARY_OFFSETS)
    for d in BOUNDARY_OFFSETS:
        at = offsets == d
        assert ex[at].sum() == (~ex[at]).sum() > 0  # one closure and one not, per triple


@pytest.mark.parametrize("tester", BASELINES)
def test_tester_answers_as_exact_at_the_boundary(tester: str, boundary_cases) -> None:
    fans, tri, offsets, ex = boundary_cases
    got = fcgrasp.test_grasps(fans, tri, tester)
    wrong = {float(d): int((got != ex)[offsets == d].sum()) for d in BOUNDARY_OFFSETS}
    assert not any(wrong.values()), wrong


def test_settled_decides_unsure_rows_on_the_raw_wrenches() -> None:
    e = np.eye(3)
    w = np.stack([np.vstack([e, -e]), np.vstack([e, -e[:2], e[0]])])  # closure, not closure
    wrong = _common.FloatDecision(closure=np.array([False, True]), unsure=np.array([True, True]))
    assert _common.settled(w, wrong).tolist() == [True, False]
    sure = _common.FloatDecision(closure=np.array([False, True]), unsure=np.array([False, False]))
    # sure rows keep the float answer only with a certificate; these have none: exact sign
    assert _common.settled(w, sure).tolist() == [True, False]
    right = _common.FloatDecision(closure=np.array([True, False]), unsure=np.array([False, False]))
    assert _common.settled(w, right).tolist() == [True, False]
    assert _common.in_band(np.array([0.0, 1e-7, -1e-7, 1e-5, np.nan]), 1e-6).tolist() == [
        True,
        True,
        True,
        False,
        True,
    ]


def test_bm_settles_a_set_qhull_cannot_hull() -> None:
    from fcgrasp_builtin.testers import bm

    flat = np.array([[[1, 0, 0], [0, 1, 0]], [[-1, -1, 0], [1, 1, 0]], [[2, -1, 0], [-1, 2, 0]]])
    decision = bm.bm_decision(flat.reshape(1, 6, 3).astype(float))
    assert decision.unsure.tolist() == [True]  # Qhull raised: no float answer
    fans = fcgrasp.Fans(flat)
    assert fcgrasp.test_grasps(fans, [[0, 1, 2]], "bm").tolist() == [False]


@pytest.mark.parametrize("shift", [1e8, 1e11])
def test_float_testers_answer_as_exact_at_the_boundary_far_from_the_frame_origin(
    shift: float,
) -> None:
    """With the contacts far from the frame origin the conditioning (torque about their
    centroid) cancels digits; the band widens with that rounding. With a fixed band of 1e-6,
    gjk and zw gave 37 and 40 wrong "sure" answers of 384 at a shift of 1e11."""
    p, n = star_contacts(40, 0.3, 5, seed=3)
    p = p + [shift, -shift / 3]
    fans, tri, offsets = friction_boundary_cases(p, n, closure_triples(p, n, 16, 2))
    ex = fcgrasp.test_grasps(fans, tri, "exact")
    assert 0 < ex.sum() < len(ex)
    for tester in ["bm", "llc", "gjk", "liu", "zw", "lp", "nsc"]:
        got = fcgrasp.test_grasps(fans, tri, tester)
        wrong = {float(d): int((got != ex)[offsets == d].sum()) for d in BOUNDARY_OFFSETS}
        assert not any(wrong.values()), (tester, wrong)


def test_band_widens_with_the_conditioning_s_rounding() -> None:
    p, n = star_contacts(40, 0.3, 5, seed=3)
    tri = np.array([[0, 10, 20], [3, 17, 31]])
    near = _common.triple_wrenches(fcgrasp.build_fans(p, n, 0.5), tri)
    far = _common.triple_wrenches(fcgrasp.build_fans(p + [1e11, 0], n, 0.5), tri)
    assert (_common.band_for(near, 1e-6) == 1e-6).all()
    assert (_common.band_for(far, 1e-6) > 1e-3).all()  # about 1e3 * 4 eps * 1e11
