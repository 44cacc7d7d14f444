"""The exact decisions of :func:`fcgrasp.critical_friction` (docs/ranking.md).

With mu = tan(alpha), the six cone edges of a contact triple are ``a_i +- mu b_i`` (a_i, b_i
the wrenches of the normal n_i and of t_i = n_i turned +90 degrees, at p_i), so each of the
C(6, 3) = 20 determinants of the closure criterion (docs/algorithm.md section 2) is a
polynomial of degree at most 3 in mu. Points and normals are float64, that is exact
rationals: scaled by powers of two (the points of a triple by one, each normal by its
own: positive scalings of wrenches and of the torque axis, which change no sign) they are
Python integers, and so are the polynomials' coefficients. Closure at any rational mu is
then the sign pattern of 20 integer polynomials at mu, decided exactly; closure as
alpha -> 0+ (every alpha > 0 closes) reads the lowest non-zero coefficients' signs, closure
for large alpha (some alpha < pi/2 closes) the highest ones'.
"""

from __future__ import annotations

from fractions import Fraction
from itertools import combinations

import numpy as np

from .closure import spans_from_signs
from .predicates import to_exact_ints

_SUBSETS = list(combinations(range(6), 3))  # edge triples; edge 2c + s, s = 0 left (+)
_BASE = {t: k for k, t in enumerate(combinations(range(6), 3))}  # vector 2c + (0: a, 1: b)


def _terms() -> list[tuple[int, int, int, int]]:
    """(subset, degree, base triple, sign): det(edges of subset) = sum over the terms of
    sign * det(base triple) * mu^degree (multilinearity; edge 2c + s = a_c + (-1)^s mu b_c)."""
    out = []
    for s, edges in enumerate(_SUBSETS):
        for mask in range(8):
            vecs, sign = [], 1
            for pos, e in enumerate(edges):
                use_b = (mask >> pos) & 1
                vecs.append(2 * (e // 2) + use_b)
                if use_b and e % 2:
                    sign = -sign
            if len(set(vecs)) < 3:
                continue
            order = sorted(range(3), key=vecs.__getitem__)
            inversions = sum(order[i] > order[j] for i in range(3) for j in range(i + 1, 3))
            sign = -sign if inversions % 2 else sign
            out.append((s, bin(mask).count("1"), _BASE[tuple(sorted(vecs))], sign))
    return out


_TERMS = _terms()


def _det3(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return (
        a[:, 0] * (b[:, 1] * c[:, 2] - b[:, 2] * c[:, 1])
        + a[:, 1] * (b[:, 2] * c[:, 0] - b[:, 0] * c[:, 2])
        + a[:, 2] * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    )


def polynomials(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(K, 20, 4) Python-int coefficients c_0..c_3 of the 20 determinants of triples'
    edges (subsets in ``combinations(range(6), 3)`` order), up to a positive factor per
    triple; points, normals (K, 3, 2) float64, finite."""
    k = len(points)
    pts = to_exact_ints(np.asarray(points, dtype=np.float64).reshape(k, 6)).reshape(k, 3, 2)
    nrm = to_exact_ints(np.asarray(normals, dtype=np.float64))
    x, y, nx, ny = pts[..., 0], pts[..., 1], nrm[..., 0], nrm[..., 1]
    a = np.stack([nx, ny, x * ny - y * nx], axis=-1)
    b = np.stack([-ny, nx, x * nx + y * ny], axis=-1)
    base = np.stack([a, b], axis=2).reshape(k, 6, 3)
    dets = [_det3(base[:, i], base[:, j], base[:, m]) for i, j, m in _BASE]
    coef = np.zeros((k, 20, 4), dtype=object)
    coef[...] = 0
    for s, deg, t, sign in _TERMS:
        coef[:, s, deg] = coef[:, s, deg] + dets[t] if sign > 0 else coef[:, s, deg] - dets[t]
    return coef


def _sign(v: np.ndarray) -> np.ndarray:
    return (v > 0).astype(np.int8) - (v < 0).astype(np.int8)


def closure_at_rational(coef: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """(K,) bool: exact force closure of each triple at its own mu (K,) (floats or
    Fractions, > 0, finite): the polynomials' signs at mu = P / Q, from the integers
    ``sum c_d P^d Q^(3 - d)``."""
    ratios = [Fraction(m).as_integer_ratio() for m in mu.tolist()]
    p = np.array([r[0] for r in ratios] + [0], dtype=object)[:-1]
    q = np.array([r[1] for r in ratios] + [0], dtype=object)[:-1]
    q2, p2 = q * q, p * p
    powers = (q2 * q, p * q2, p2 * q, p2 * p)
    val = sum(coef[:, :, d] * powers[d][:, None] for d in range(4))
    return spans_from_signs(_sign(val))


def closure_near_zero(coef: np.ndarray) -> np.ndarray:
    """(K,) bool: in force closure for every small enough alpha > 0 (lowest non-zero
    coefficients' signs; a zero polynomial is a zero sign)."""
    return spans_from_signs(_limit_signs(coef, range(4)))


def closure_for_large(coef: np.ndarray) -> np.ndarray:
    """(K,) bool: in force closure for every alpha close enough to pi/2, i.e. for some alpha
    below pi/2 (closure grows with alpha): the highest non-zero coefficients' signs."""
    return spans_from_signs(_limit_signs(coef, range(3, -1, -1)))


def _limit_signs(coef: np.ndarray, degrees: range) -> np.ndarray:
    out = np.zeros(coef.shape[:2], dtype=np.int8)
    for d in degrees:
        s = _sign(coef[:, :, d])
        out = np.where(out == 0, s, out)
    return out


_U = 2.0**-53
# |det(float edges) - det(exact edges)| + the float evaluation's own error, relative to the
# permanent of the edges' magnitude bounds (see closure_filtered): 15u + 8u, rounded up.
_FILTER = 32.0 * _U
# Inputs (points, normals, mu) outside this range skip the float filter: inside it no
# product of the determinants overflows (below 2**600) or underflows (above 2**-400).
_SAFE_LO, _SAFE_HI = 2.0**-100, 2.0**100
_SUB = np.array(_SUBSETS)


def closure_filtered(points: np.ndarray, normals: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """(K,) bool: exact force closure of each triple at its own float mu > 0 (K,), on the
    exact edges ``n +- mu t`` at the contacts' exact points.

    A float filter first: the float edge wrenches differ from the exact ones by at most
    5u of the magnitude bound m per component (``|n_x| + |mu n_y|`` for f_x, ``|n_y| +
    |mu n_x|`` for f_y, ``|x| m_y + |y| m_x`` for the torque: two roundings each, the
    torque's two products and their difference on top), so each of the 20 determinants
    moves by at most 15u (1 + 5u)^2 Perm(m) and its float evaluation adds 8u Perm; where
    every |det| exceeds 32u Perm(m) the float signs are the exact ones. The other triples
    (and those with an input magnitude outside [2**-100, 2**100]) get their integer polynomials'
    exact signs."""
    points = np.asarray(points, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    mu = np.asarray(mu, dtype=np.float64)
    k = len(points)
    out = np.zeros(k, dtype=bool)
    if k == 0:
        return out
    from ._friction_kernel import filtered_signs  # compiled, loaded on first use

    signs = np.empty((k, 20), dtype=np.int8)
    certain = np.empty(k, dtype=bool)
    filtered_signs(
        np.ascontiguousarray(points),
        np.ascontiguousarray(normals),
        np.ascontiguousarray(mu),
        _SUB,
        _FILTER,
        signs,
        certain,
    )
    vals = np.concatenate([points.reshape(k, -1), normals.reshape(k, -1), mu[:, None]], axis=1)
    av = np.abs(vals)
    safe = np.all((av == 0) | ((av >= _SAFE_LO) & (av <= _SAFE_HI)), axis=1)
    sure = safe & certain
    if sure.any():
        out[sure] = spans_from_signs(signs[sure])
    rest = np.flatnonzero(~sure)
    if len(rest):
        out[rest] = closure_at_rational(polynomials(points[rest], normals[rest]), mu[rest])
    return out
