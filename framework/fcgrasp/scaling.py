"""Exact power-of-two normalisation of wrench sets (docs/algorithm.md section 5).

Multiplying every wrench of a set by the same power of two changes no determinant's sign,
and in float64 it is exact unless a component overflows or drops below the normal range.
Scaled so that the largest |component| lies in [1/2, 1), a set can no longer overflow in
any product of three components, and the absolute error that underflow adds to a float
determinant stays below 2**-1070, inside the float filters' absolute term (2**-1000, see
:mod:`fcgrasp.predicates`). What is left to handle exactly is the dynamic range within
the set, which the exact stages do with Python integers.

A set whose non-zero components span more than about 2**1021 cannot be scaled that way
without losing the low bits of its smallest components (they would become subnormal):
:func:`normalised` refuses it with one line, :func:`normalised_rows` reports its rows so
that the caller decides them exactly instead.
"""

from __future__ import annotations

import numpy as np

from .errors import InputError

__all__ = ["normalised", "normalised_rows", "RANGE_TEXT"]

#: what the callers that refuse say they support
RANGE_TEXT = (
    "fcgrasp decides sets whose non-zero wrench components lie within a factor of about "
    "2^1021 of the largest"
)


def _exponents(top: np.ndarray) -> np.ndarray:
    """k with ``top * 2**k`` in [1/2, 1) (0 where top is 0)."""
    _, e = np.frexp(top)
    return np.where(top > 0, -e, 0).astype(np.int64)


def normalised(w: np.ndarray, what: str = "wrenches") -> np.ndarray:
    """``w`` (any shape, float64, finite) times one power of two, its largest |component|
    in [1/2, 1); exact. Raises :class:`InputError` (one line naming ``what``) when the
    scaling would lose bits, i.e. the set's non-zero components span more than ~2**1021.

    >>> import numpy as np
    >>> normalised(np.array([3.0, -12.0, 0.5])).tolist()
    [0.1875, -0.75, 0.03125]
    """
    w = np.asarray(w, dtype=np.float64)
    if w.size == 0:
        return w
    top = np.abs(w).max()
    k = int(_exponents(np.array([top]))[0])
    out = np.ldexp(w, k)
    if k < 0 and not np.array_equal(np.ldexp(out, -k), w):
        nz = np.abs(w[w != 0])
        raise InputError(
            f"{what}: components from {nz.min():.3g} to {top:.3g} in magnitude: {RANGE_TEXT} "
            "(scaled to a largest component of 1, the smallest would lose bits)"
        )
    return out


def normalised_rows(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each set ``w[i]`` (K, ...) times its own power of two, its largest |component| in
    [1/2, 1). Returns (scaled, exact): ``exact[i]`` is False where the scaling lost bits
    (the set's range exceeds ~2**1021); those rows must be decided another way.

    >>> import numpy as np
    >>> scaled, exact = normalised_rows(np.array([[3.0, -12.0], [1e-300, 1e300]]))
    >>> scaled[0].tolist(), exact.tolist()
    ([0.1875, -0.75], [True, False])
    """
    w = np.asarray(w, dtype=np.float64)
    if w.shape[0] == 0:
        return w.copy(), np.ones(0, dtype=bool)
    flat = w.reshape(len(w), -1)
    k = _exponents(np.abs(flat).max(axis=1))
    out = np.ldexp(flat, k[:, None])
    exact = (k >= 0) | np.all(np.ldexp(out, -k[:, None]) == flat, axis=1)
    return out.reshape(w.shape), exact
