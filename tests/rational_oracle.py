"""An exact force-closure decision independent of ``fcgrasp.closure``, for tests.

Six (or any number of) vectors positively span R^3 iff they span R^3 linearly and some
strictly positive combination of them is zero. With l_i = 1 + m_i that is the LP
feasibility question "is -sum(w_i) in the cone of the w_i" (m_i >= 0), decided exactly by
Caratheodory's theorem: a point of a cone is a non-negative combination of linearly
independent generators, so it suffices to solve every independent subset of one, two or
three vectors exactly (Fractions) and look for non-negative coefficients. The oracle
instead reads the signs of the determinants of three wrenches; the two share no code.
"""

from __future__ import annotations

from fractions import Fraction
from itertools import combinations

import numpy as np

Vec = tuple[Fraction, Fraction, Fraction]


def _det3(a: Vec, b: Vec, c: Vec) -> Fraction:
    return (
        a[0] * (b[1] * c[2] - b[2] * c[1])
        - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
    )


def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _coefficients(cols: list[Vec], b: Vec) -> list[Fraction] | None:
    """The coefficients x with sum(x_j cols_j) = b, for linearly independent ``cols`` (one,
    two or three), or None when b is not in their span."""
    if len(cols) == 3:
        d = _det3(*cols)
        return [_det3(*(b if k == j else cols[k] for k in range(3))) / d for j in range(3)]
    if len(cols) == 2:
        n = _cross(*cols)
        if sum(n[i] * b[i] for i in range(3)) != 0:
            return None
        nn = sum(x * x for x in n)  # b = x u + y v: cross both sides with v, then with u
        u, v = cols
        x = sum(p * q for p, q in zip(_cross(b, v), n, strict=True)) / nn
        y = sum(p * q for p, q in zip(_cross(u, b), n, strict=True)) / nn
        return [x, y]
    (u,) = cols
    if any(_cross(u, b)):
        return None
    k = next(i for i in range(3) if u[i] != 0)
    return [b[k] / u[k]]


def _independent(cols: list[Vec]) -> bool:
    if len(cols) == 3:
        return _det3(*cols) != 0
    if len(cols) == 2:
        return any(_cross(*cols))
    return any(cols[0])


def positively_spans_by_lp(w: np.ndarray) -> bool:
    """Exact: the wrenches ``w`` (m, 3) span R^3 and -sum(w) is in their cone."""
    return positively_spans_rational([tuple(Fraction(float(x)) for x in row) for row in w])


def positively_spans_rational(v: list[Vec]) -> bool:
    """:func:`positively_spans_by_lp` for vectors given as exact rationals (Fractions)."""
    if not any(_det3(a, b, c) != 0 for a, b, c in combinations(v, 3)):
        return False  # rank below 3
    target = tuple(-sum(r[i] for r in v) for i in range(3))
    if not any(target):
        return True  # sum(w) = 0: all l_i = 1 already
    for size in (1, 2, 3):
        for cols in combinations(v, size):
            cols = list(cols)
            if _independent(cols):
                x = _coefficients(cols, target)
                if x is not None and all(c >= 0 for c in x):
                    return True
    return False
