"""Python API inputs: numpy scalars accepted, wrong types a TypeError, one index message."""

from __future__ import annotations

from fractions import Fraction

import fcgrasp
import numpy as np
import pytest
from fcgrasp import InputError
from fcgrasp.types import Grasps

P = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


@pytest.mark.parametrize("mu", [np.float32(0.2), np.float64(0.2), np.int64(1), Fraction(1, 5)])
def test_numpy_scalar_and_fraction_frictions(mu) -> None:
    fans = fcgrasp.build_fans(P, -P, mu)
    assert fans.friction.mu == float(mu)  # the scalar's own value, not re-rounded
    if isinstance(mu, Fraction):  # the exact-ratio fans, as the string "p/q" gives
        assert fans.friction.ratio == mu
    ref = fcgrasp.build_fans(
        P, -P, f"{mu.numerator}/{mu.denominator}" if isinstance(mu, Fraction) else float(mu)
    )
    assert np.array_equal(fans.wrenches, ref.wrenches)


@pytest.mark.parametrize("mu", [np.bool_(True), np.longdouble(0.2), np.float32("nan")])
def test_bad_numpy_frictions_are_input_errors(mu) -> None:
    with pytest.raises(InputError, match="friction"):
        fcgrasp.build_fans(P, -P, mu)


def test_wrong_argument_types_are_type_errors() -> None:
    fans = fcgrasp.build_fans(P, -P, 0.5)
    with pytest.raises(TypeError, match="enumerate_grasps: fans must be fcgrasp.Fans"):
        fcgrasp.enumerate_grasps(np.zeros((4, 2, 3)))
    with pytest.raises(TypeError, match="test_grasps: fans must be fcgrasp.Fans"):
        fcgrasp.test_grasps(fans.wrenches, [[0, 1, 2]])
    with pytest.raises(TypeError, match="rank_grasps: grasps must be fcgrasp.Grasps"):
        fcgrasp.rank_grasps(fans, np.array([[0, 1, 2]]))
    with pytest.raises(TypeError, match="iter_grasps: fans"):
        next(fcgrasp.iter_grasps([1, 2]))
    with pytest.raises(TypeError, match="run_pipeline: config must be a mapping"):
        fcgrasp.run_pipeline([1, 2])


def test_index_range_message_agrees_between_grasps_and_test_grasps() -> None:
    fans = fcgrasp.build_fans(P, -P, 0.5)
    msgs = []
    for call in (
        lambda: Grasps(np.array([[0, 1, 4]]), n=4),
        lambda: fcgrasp.test_grasps(fans, [[0, 1, 4]]),
    ):
        with pytest.raises(InputError) as info:
            call()
        msgs.append(str(info.value))
    assert msgs[0] == msgs[1] == "triples[0] = [0, 1, 4] has an index outside 0..3"
