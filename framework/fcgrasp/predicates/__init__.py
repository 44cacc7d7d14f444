"""Exact sign predicates: the only place where fcgrasp decides a sign.

Every closure decision in fcgrasp is the sign of a small determinant of float64 wrenches.
Each predicate here evaluates in float64 first, with a proven forward error bound
(:mod:`._orient`), and re-evaluates exactly only the entries whose float value is within
that bound of zero (:mod:`._expansion`): in compiled code, a double-double evaluation with
its own proven bound, then Shewchuk's exact floating-point expansions; entries whose
components lie outside the expansions' range, [2**-200, 2**200], go to Python integers
(each vector scaled by a power of two: positive scaling never changes a determinant's
sign). FINDFG's key order is decided exactly in :mod:`._keys`.

Algorithms (FINDFG, testers, ...) call these functions and never compare a float with
zero, or two floats with each other, to make a decision themselves. The compiled kernels
are loaded on first use (:mod:`fcgrasp.jit`): importing this package imports no numba.
"""

from __future__ import annotations

from ._expansion import ORIENT3D_BOUND, to_exact_ints
from ._keys import enclosure_keys, quotient_interval, sort_by_exact_key
from ._orient import (
    dot_sign,
    exact_orient2d,
    exact_orient3d,
    orient2d,
    orient3d,
    orient3d_filtered,
    orient3d_indexed,
    orient3d_indexed_counted,
    orient3d_rows_bound,
    orient3d_subsets,
)

__all__ = [
    "orient3d",
    "orient3d_filtered",
    "orient3d_subsets",
    "orient2d",
    "exact_orient3d",
    "exact_orient2d",
    "to_exact_ints",
    "orient3d_rows_bound",
    "orient3d_indexed",
    "orient3d_indexed_counted",
    "sort_by_exact_key",
    "quotient_interval",
    "enclosure_keys",
    "ORIENT3D_BOUND",
    "dot_sign",
]
