"""Critical friction: the least friction angle at which a contact triple is in force closure.

For contacts p_i with inward normals n_i and Coulomb half-angle alpha, the cone edges are
``n_i +- mu t_i`` (mu = tan alpha, t_i = n_i turned +90 degrees), so every edge wrench is
``a_i +- mu b_i`` with ``a_i``, ``b_i`` the wrenches of n_i and t_i applied at p_i. Force
closure is decided by the signs of the C(6, 3) = 20 determinants of the six edge wrenches
(:mod:`fcgrasp.closure`). The cones grow with alpha, so closure is monotone in alpha, and
it is an open condition: in force closure for alpha > alpha*, not for alpha <= alpha*.
Closure changes only where one of the 20 determinants changes sign:

* two edges of contact i and one of contact j: ``[l_i r_i e_j] = -2 mu [a_i b_i e_j]``,
  zero where an edge of j's cone passes through p_i: ``tan alpha = |d x n_j| / |d . n_j|``,
  d = p_i - p_j (the two-finger, antipodal-pair events; 6 per triple);
* one edge of each contact: ``[a_1 + s_1 mu b_1, a_2 + s_2 mu b_2, a_3 + s_3 mu b_3]``, a
  cubic in mu whose roots are the angles at which three edge lines meet in a point (the
  force-focus events of the Li-Liu-Cai condition; 4 cubics, their roots of either sign).

The candidates, 0 and pi/2 are sorted per triple, and a binary search with the exact oracle
at the midpoint of each candidate interval (where every determinant has a constant, non-zero
sign) finds the first interval in force closure; its left end is the guess g. The root
values are float constructions (closed-form cubic roots, polished by Newton steps), and
the oracle there sees float-rounded edges, which is not the contacts' geometry (rounding
breaks the exact coplanarity of coincident contacts, for one), so g is only a guess.

Exactly (:mod:`fcgrasp._friction_exact`): the 20 determinants are integer polynomials of
degree <= 3 in mu, built from the float points and normals as the exact rationals they
are. Every step of the search decides closure at its float mu on these exact edges: a float
filter with a proven bound on the edges' rounding, the polynomials' integer signs where it
cannot tell. The search's result g is returned when exact signs prove no closure at
mu = tan(g) (1 - 2**-40) and closure at tan(g) (1 + 2**-40): the exact alpha* lies within
a relative 2**-40 of g. Otherwise alpha* = 0 exactly where the polynomials' lowest
non-zero coefficients' signs already close (every alpha > 0 closes), pi/2 exactly where
their highest ones' do not (no alpha below pi/2 closes), and else it is bisected in mu
with exact signs down to that width. Every comparison is decided exactly.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _friction_exact as _exact
from .closure import positively_spans
from .errors import InputError
from .types import Contacts, Friction, query_triples

__all__ = ["critical_friction", "friction_angle", "candidate_angles"]

HALF_PI = np.pi / 2
# Candidates closer than this (relative, and absolute below _FLOOR) are one cluster: the
# search tests the interval after the cluster, so alpha* is found to within the cluster's
# width. The floor merges roots that rounding moved off an exact 0 (e.g. parallel normals
# on a lattice polygon) with the candidate 0: below it, float edge wrenches n +- mu t are
# as much rounding as friction.
_CLUSTER = 1e-13
_FLOOR = 1e-2
_TINY_ANGLE = 1e-6  # below: alpha* refined by bisection with the oracle
_CHUNK = 1 << 15  # triples per block: bounds the (K, 24) work arrays
# The binary cubic is rotated by one of these angles so that its leading coefficient (its
# value in the direction pi/2 + theta) is far from zero: a non-zero binary cubic vanishes in
# at most three directions, so one of four is always a good choice.
_ROTATIONS = np.array([0.0, np.pi / 4, np.pi / 2, 3 * np.pi / 4])


def _rotation_matrices() -> np.ndarray:
    """(4, 4, 4): d = M[r] @ c maps the coefficients of f(C, S) = sum c_k C^(3-k) S^k to
    those of g(beta) = f(beta + theta_r) in (cos beta, sin beta)."""
    out = np.zeros((len(_ROTATIONS), 4, 4))
    for r, th in enumerate(_ROTATIONS):
        c, s = np.cos(th), np.sin(th)
        # C' = c C - s S, S' = s C + c S as coefficient vectors of (C, S) monomials
        for k in range(4):
            poly = np.array([1.0])  # coefficients in S/C powers: poly[m] of C^(deg-m) S^m
            for _ in range(3 - k):
                poly = np.convolve(poly, [c, -s])
            for _ in range(k):
                poly = np.convolve(poly, [s, c])
            out[r, :, k] = poly
    return out


_ROT = _rotation_matrices()


def friction_angle(friction: Friction | float | str) -> float:
    """The Coulomb half-angle alpha (radians) of a friction spec: atan(mu), or atan2(p, q)
    for an exact "p/q".

    >>> import math
    >>> round(math.degrees(friction_angle(0.2)), 4), round(math.degrees(friction_angle("1/5")), 4)
    (11.3099, 11.3099)
    >>> round(math.degrees(friction_angle("10deg")), 4)
    10.0
    """
    f = Friction.parse(friction)
    if f.ratio is not None:
        return float(np.arctan2(f.ratio.numerator, f.ratio.denominator))
    return float(np.arctan(f.mu))


def _frame(points: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Wrenches a (K, 3, 3) of the unit normals and b of the unit tangents, with torque about
    the triple's centroid over its size: a linear map of positive determinant, which changes
    no determinant's sign and so no root."""
    c = points.mean(axis=1, keepdims=True)
    q = points - c
    size = np.sqrt((q * q).sum(axis=2)).max(axis=1)[:, None, None]
    q = q / np.where(size > 0, size, 1.0)
    nh = normals / np.hypot(normals[..., 0], normals[..., 1])[..., None]
    th = np.stack([-nh[..., 1], nh[..., 0]], axis=-1)

    def wrench(f: np.ndarray) -> np.ndarray:
        return np.concatenate([f, (q[..., 0] * f[..., 1] - q[..., 1] * f[..., 0])[..., None]], -1)

    return wrench(nh), wrench(th)


def _det(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    return (
        x[:, 0] * (y[:, 1] * z[:, 2] - y[:, 2] * z[:, 1])
        + x[:, 1] * (y[:, 2] * z[:, 0] - y[:, 0] * z[:, 2])
        + x[:, 2] * (y[:, 0] * z[:, 1] - y[:, 1] * z[:, 0])
    )


def _cubic_roots(d: np.ndarray) -> np.ndarray:
    """Real roots x of d0 + d1 x + d2 x^2 + d3 x^3 (rows of d (m, 4), d3 != 0), (m, 4):
    three roots (NaN where not real) and the double-root point of a near-double pair (so a
    close pair of roots that rounding turned complex still yields a candidate)."""
    with np.errstate(all="ignore"):
        inv = 1.0 / d[:, 3]
        a2, a1, a0 = d[:, 2] * inv, d[:, 1] * inv, d[:, 0] * inv
        q = (a2 * a2 - 3 * a1) / 9
        r = (2 * a2 * a2 * a2 - 9 * a2 * a1 + 27 * a0) / 54
        q3 = q * q * q
        disc = r * r - q3
        three = disc < 0
        sq = np.sqrt(np.maximum(q, 0.0))
        theta = np.arccos(np.clip(r / np.sqrt(np.where(three, q3, 1.0)), -1.0, 1.0)) / 3
        shift = a2 / 3
        x = np.empty((len(d), 4))
        x[:, 0] = -2 * sq * np.cos(theta) - shift
        x[:, 1] = -2 * sq * np.cos(theta + 2 * np.pi / 3) - shift
        x[:, 2] = -2 * sq * np.cos(theta - 2 * np.pi / 3) - shift
        big = -np.sign(r) * np.cbrt(np.abs(r) + np.sqrt(np.maximum(disc, 0.0)))
        one = big + q / np.where(big != 0, big, np.inf) - shift
        x[:, 0] = np.where(three, x[:, 0], one)
        x[:, 1:3][~three] = np.nan
        x[:, 3] = np.where(q > 0, np.sign(r) * sq - shift, np.nan)
        a2, a1, a0 = a2[:, None], a1[:, None], a0[:, None]
        for _ in range(2):  # Newton polish on the monic cubic
            f = ((x + a2) * x + a1) * x + a0
            fp = (3 * x + 2 * a2) * x + a1
            x = x - np.where(fp != 0, f, 0.0) / np.where(fp != 0, fp, 1.0)
    return x


def _focus_angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(K, 16) angles in [0, pi/2] (NaN: none) where three edge lines, one per contact, meet."""
    a1, a2, a3 = a[:, 0], a[:, 1], a[:, 2]
    b1, b2, b3 = b[:, 0], b[:, 1], b[:, 2]
    daaa, dbaa, daba, daab = _det(a1, a2, a3), _det(b1, a2, a3), _det(a1, b2, a3), _det(a1, a2, b3)
    dbba, dbab, dabb, dbbb = _det(b1, b2, a3), _det(b1, a2, b3), _det(a1, b2, b3), _det(b1, b2, b3)
    k = len(a)
    # per sign pattern (s2, s3), stacked: f(C, S) = sum_j c_j C^(3-j) S^j, c_j (4K,)
    signs = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
    c0 = np.tile(daaa, 4)
    c1 = np.concatenate([dbaa + s2 * daba + s3 * daab for s2, s3 in signs])
    c2 = np.concatenate([s2 * dbba + s3 * dbab + s2 * s3 * dabb for s2, s3 in signs])
    c3 = np.concatenate([s2 * s3 * dbbb for s2, s3 in signs])
    # rotate so that the leading coefficient, the value at pi/2 + theta, is the largest
    h = 2.0**-1.5
    at = np.stack(
        [np.abs(c3), h * np.abs(c3 - c2 + c1 - c0), np.abs(c0), h * np.abs(c0 + c1 + c2 + c3)]
    )
    pick = np.argmax(at, axis=0)
    m = _ROT[pick]  # (4K, 4, 4)
    d = np.stack(
        [m[:, i, 0] * c0 + m[:, i, 1] * c1 + m[:, i, 2] * c2 + m[:, i, 3] * c3 for i in range(4)], 1
    )
    zero = ~(np.abs(d[:, 3]) > 0)  # identically zero cubic: no root
    d[zero] = 1.0
    ang = np.arctan(_cubic_roots(d))
    ang += _ROTATIONS[pick][:, None]
    ang = np.mod(ang, np.pi)
    ang = np.minimum(ang, np.pi - ang)  # above pi/2: mu < 0, i.e. the opposite sign pattern
    ang[zero] = np.nan
    return ang.reshape(4, k, 4).transpose(1, 0, 2).reshape(k, 16)


def _pair_angles(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(K, 6) angles between each ordered pair's connecting line and a contact's normal line."""
    out = []
    for i, j in ((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)):
        d = points[:, i] - points[:, j]
        nj = normals[:, j]
        cross = np.abs(d[:, 0] * nj[:, 1] - d[:, 1] * nj[:, 0])
        dot = np.abs(d[:, 0] * nj[:, 0] + d[:, 1] * nj[:, 1])
        out.append(np.where((cross > 0) | (dot > 0), np.arctan2(cross, dot), np.nan))
    return np.stack(out, axis=1)


def candidate_angles(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Sorted candidate angles (K, 24) of triples' contacts points (K, 3, 2), normals (K, 3, 2):
    0, the pair and focus events, and pi/2 (NaN events become pi/2). Compiled
    (:mod:`fcgrasp._friction_kernel`); :func:`candidate_angles_numpy` is the same in numpy.

    The 24 candidate angles of one triple (contacts on a circle, normals to its centre):

    >>> import numpy as np
    >>> p = np.array([[[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]])
    >>> a = candidate_angles(p, -p)
    >>> a.shape, float(a[0, 0]), float(a[0, -1]) == np.pi / 2
    ((1, 24), 0.0, True)
    """
    from ._friction_kernel import candidates

    out = np.empty((len(points), 24))
    return candidates(
        np.ascontiguousarray(points, dtype=np.float64),
        np.ascontiguousarray(normals, dtype=np.float64),
        _ROT,
        out,
    )


def candidate_angles_numpy(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """:func:`candidate_angles` in numpy (the reference the compiled kernel is tested on)."""
    a, b = _frame(points, normals)
    cand = np.concatenate(
        [
            np.zeros((len(points), 1)),
            _pair_angles(points, normals),
            _focus_angles(a, b),
            np.full((len(points), 1), HALF_PI),
        ],
        axis=1,
    )
    cand = np.where(np.isfinite(cand), np.clip(cand, 0.0, HALF_PI), HALF_PI)
    return np.sort(cand, axis=1)


def _edge_wrenches(points: np.ndarray, normals: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """(K, 6, 3) edge wrenches ``n +- mu t`` at the contacts' own points (the coulomb
    builder's "p/q" construction, with a per-triple float mu)."""
    t = np.stack([-normals[..., 1], normals[..., 0]], axis=-1)
    m = mu[:, None, None]
    f = np.stack([normals + m * t, normals - m * t], axis=2)  # (K, 3, 2 edges, 2)
    p = points[:, :, None, :]
    tau = p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0]
    return np.concatenate([f, tau[..., None]], axis=-1).reshape(len(points), 6, 3)


def closure_at(points: np.ndarray, normals: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """(K,) bool: exact force closure of each triple at its own friction angle alpha (K,)
    in [0, pi/2) (the exact oracle on the float edge wrenches ``n +- tan(alpha) t``)."""
    return positively_spans(_edge_wrenches(points, normals, np.tan(alpha)))


def _float_search(points: np.ndarray, normals: np.ndarray, closure=None) -> np.ndarray:
    """alpha* searched among the float candidates; ``closure(points, normals, mu)`` decides
    each step (default: the exact oracle on float-rounded edges, :func:`closure_at`).
    The guess that :func:`_search` proves (or replaces) with exact signs."""
    closure = closure or (lambda p, n, mu: closure_at(p, n, np.arctan(mu)))
    cand = candidate_angles(points, normals)
    k, m = cand.shape
    # next cluster start after each candidate: the sample interval's right end
    gap = np.diff(cand, axis=1) > _CLUSTER * np.maximum(cand[:, 1:], _FLOOR)
    starts = np.where(gap, np.arange(1, m)[None, :], m)  # (k, m-1): index j>=1 starting a cluster
    nxt = np.minimum.accumulate(starts[:, ::-1], axis=1)[:, ::-1]  # first start >= j+1
    nxt = np.concatenate([nxt, np.full((k, 1), m)], axis=1)  # index m: no next cluster
    right = np.take_along_axis(cand, np.minimum(nxt, m - 1), axis=1)
    lo = np.zeros(k, dtype=np.int64)
    hi = np.full(k, m - 1, dtype=np.int64)  # P(m-1) is true: pi/2 ends the search
    rows = np.arange(k)
    while True:
        act = np.nonzero(lo < hi)[0]
        if len(act) == 0:
            break
        mid = (lo[act] + hi[act]) // 2
        last = nxt[act, mid] >= m  # the final cluster (at pi/2): true by definition
        sample = 0.5 * (cand[act, mid] + right[act, mid])
        ok = np.ones(len(act), dtype=bool)
        test = ~last
        if test.any():
            ta = act[test]
            ok[test] = closure(points[ta], normals[ta], np.tan(sample[test]))
        hi[act[ok]] = mid[ok]
        lo[act[~ok]] = mid[~ok] + 1
    out = cand[rows, lo]
    # Tiny alpha* (near-antipodal float contacts): the float candidates are only good to
    # about 1e-16 rad there, so bisect between the samples either side with the oracle.
    tiny = np.flatnonzero((out > 0) & (out < _TINY_ANGLE))
    if len(tiny):
        k = lo[tiny]
        up = 0.5 * (cand[tiny, k] + right[tiny, k])
        prev = np.maximum(k - 1, 0)
        down = np.where(k > 0, 0.5 * (cand[tiny, prev] + right[tiny, prev]), 0.0)
        p, nrm = points[tiny], normals[tiny]
        for _ in range(80):
            if not np.any(up - down > 1e-12 * up):
                break
            mid = 0.5 * (up + down)
            ok = closure(p, nrm, np.tan(mid))
            up, down = np.where(ok, mid, up), np.where(ok, down, mid)
        out[tiny] = up
    return out


# Relative half-width of the bracket around alpha* proven by exact signs.
_BRACKET = 2.0**-40
_BELOW_HALF_PI = float(np.nextafter(HALF_PI, 0.0))


def _search(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """alpha* (K,) with every comparison exact (module docstring, "Exactly").

    The candidate search decides each step with :func:`fcgrasp._friction_exact.closure_filtered`
    (exact closure on the exact edges); its result g is kept where exact signs prove no
    closure at tan(g) (1 - 2**-40) and closure at tan(g) (1 + 2**-40). The other triples
    get their integer polynomials: alpha* = 0 where the lowest coefficients' signs close,
    pi/2 where the highest ones' do not, else an exact bisection in mu."""
    guess = _float_search(points, normals, _exact.closure_filtered)
    out = np.minimum(guess, _BELOW_HALF_PI)
    mu = np.tan(out)
    ok = (out > 0) & (guess < HALF_PI)
    idx = np.flatnonzero(ok)
    if len(idx):
        p, n, m = points[idx], normals[idx], mu[idx]
        up = _exact.closure_filtered(p, n, m * (1 + _BRACKET))
        down = _exact.closure_filtered(p, n, m * (1 - _BRACKET))
        ok[idx] = up & ~down
    rest = np.flatnonzero(~ok)
    if not len(rest):
        return out
    coef = _exact.polynomials(points[rest], normals[rest])
    zero = _exact.closure_near_zero(coef)
    never = ~zero & ~_exact.closure_for_large(coef)
    out[rest[zero]], out[rest[never]] = 0.0, HALF_PI
    bad = ~zero & ~never
    if bad.any():
        out[rest[bad]] = _bisect_exact(coef[bad])
    return out


def _bisect_exact(coef: np.ndarray) -> np.ndarray:
    """alpha* by bisection in mu with exact closure, for triples closing for some alpha in
    (0, pi/2) but not as alpha -> 0+: brackets lo (no closure) < hi (closure), geometric
    steps (halving from 0), until hi / lo - 1 < 2**-40 or hi reaches the largest float
    tan below pi/2's neighbour."""
    k = len(coef)
    lo = np.zeros(k)
    hi = np.ones(k)
    top = float(np.tan(_BELOW_HALF_PI))
    # a closing hi: doubling (closure holds for large enough mu)
    need = np.arange(k)
    while len(need):
        fc = _exact.closure_at_rational(coef[need], hi[need])
        lo[need[~fc]] = hi[need[~fc]]
        grow = need[~fc]
        hi[grow] = np.minimum(hi[grow] * 2.0**16, top)
        need = grow[hi[grow] < top]  # at top: beyond float angles, alpha* rounds to pi/2
        done = grow[hi[grow] >= top]
        if len(done):
            top_ok = _exact.closure_at_rational(coef[done], hi[done])
            lo[done[~top_ok]] = top  # closes only past every float angle below pi/2
    for _ in range(400):
        act = np.flatnonzero((hi - lo > _BRACKET * hi) & (lo < top))
        if not len(act):
            break
        mid = np.where(lo[act] > 0, np.sqrt(lo[act] * hi[act]), hi[act] * 2.0**-32)
        mid = np.where((mid > lo[act]) & (mid < hi[act]), mid, 0.5 * (lo[act] + hi[act]))
        fc = _exact.closure_at_rational(coef[act], mid)
        hi[act[fc]] = mid[fc]
        lo[act[~fc]] = mid[~fc]
    return np.minimum(np.arctan(hi), _BELOW_HALF_PI)


def critical_friction(contacts: Contacts | Any, triples: Any) -> np.ndarray:
    """alpha* (K,) float64 radians of each contact triple (K, 3): the least Coulomb
    half-angle at which it is in force closure, pi/2 where no angle below 90 degrees gives
    closure. For alpha > alpha* the triple is in force closure, for alpha <= alpha* not.

    contacts: :class:`fcgrasp.Contacts` (points and inward normals; friction plays no part).
    triples: (K, 3) contact indices, or :class:`fcgrasp.Grasps` (its triples).
    Method: this module's docstring and docs/ranking.md.

    Three contacts on a circle, normals through its centre: any friction closes them.

    >>> from fcgrasp import Contacts
    >>> c = Contacts([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]], [[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0]])
    >>> critical_friction(c, [[0, 1, 2]]).tolist()
    [0.0]
    """
    if not isinstance(contacts, Contacts):
        raise InputError(f"critical_friction: expected Contacts, got {type(contacts).__name__}")
    t = query_triples(getattr(triples, "triples", triples), len(contacts))
    if not len(t):
        return np.zeros(0)
    out = np.empty(len(t))
    for s in range(0, len(t), _CHUNK):
        tt = t[s : s + _CHUNK]
        out[s : s + len(tt)] = _search(contacts.points[tt], contacts.normals[tt])
    return out
