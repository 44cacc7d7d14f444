"""``llc``: the planar three-finger geometric test of Li, Liu and Cai, vectorised, in float.

Reference: J.-W. Li, H. Liu, H.-G. Cai, "On computing three-finger force-closure grasps of
2-D and 3-D objects", IEEE Trans. Robotics and Automation 19(1):155-161, 2003.

Their 2-D condition: three hard fingers with friction are in force closure iff there is a
point x (the force-focus point) in the intersection of the three double-sided friction
cones ``p_i +- C_i`` such that the three forces along the lines ``p_i x`` (pointing into
their cones) positively span the plane; torques about x then vanish, so positive
magnitudes balance. Force closure asks for the open version (x interior to the cones).

Their paper intersects the cone regions as polygons. Here the same condition is decided
for the whole batch at once: for each choice of the cone sides ``s_i = +-1`` and of the
orientation ``sigma = +-1`` every requirement is a strict linear inequality in the
homogeneous point ``(X, Y, W)`` (x = (X/W, Y/W), W = 0 is the parallel-forces limit):

* ``x - p_i`` strictly inside ``s_i C_i``: two rows per contact, from the cone edges;
* ``s_i s_j (x - p_i) x (x - p_j)`` of sign sigma for the three cyclic pairs: one row each.

A system ``A y > 0`` (9 rows) is feasible iff the sum of the extreme rays of the closed
cone ``A y >= 0`` satisfies it strictly; the extreme rays are among the +- cross products
of row pairs. Patterns ``(s, sigma)`` and ``(-s, -sigma)`` are the same system with W < 0,
so s_1 = +1 is fixed: 8 patterns, 72 candidate rays. Contact points are recovered from
the wrenches (tau = x f_y - y f_x for both edges), so the test needs only the fans.

Tolerance (float method): rows and rays normalised to unit length; a candidate ray is
feasible when every row value is >= -1e-10, the focus is strict when every row value of
the normalised sum exceeds 1e-10.

Band (``BAND`` = 1e-6, same units): a row is unsure, and is settled by the exact sign of
its raw wrenches (``_common.settled``), unless the float answer is certain. Closure is
certain when some pattern's focus exceeds BAND on all its rows (a strict certificate).
Otherwise the answer is certain when the rays are classified for sure: every ray's norm
exceeds BAND and every row value at every ray is beyond BAND from 0, except the values
that vanish by construction (on the ray's two defining rows, and on all four rows through
a contact point p_i when the ray is p_i), which must be within TOL. Then the feasible rays
are exact's, and a pattern is feasible iff each row is non-zero on some feasible ray; that
must agree with the float answer. Both need the rows' rounding small against BAND: it is
estimated as eps R / (sin s), R the contact points' largest distance from the frame
origin, s their least separation, sin the least sine between a contact's edge forces, and
divided by the least ray norm for the rays' values.

Certificates (``_common.settled``, docs/testers.md): a float answer outside the band is
kept only when a certificate chosen by ``_certify`` (a tetrahedron holding the origin, a
plane through the origin and two wrenches with the others on one side) holds exactly;
else the exact sign.

Each triple's wrenches are first ``conditioned`` (``_common``): torque about the centroid of
its three contacts, divided by a characteristic length; closure is unchanged by both.

Cost and disagreements with ``exact`` (degenerate lattice inputs): docs/testers.md,
from the runs of ``docs/scripts/measure_testers.py``. Coincident contact points leave its
force-focus geometry undefined, and there it can answer wrongly.
"""

from __future__ import annotations

from fractions import Fraction
from itertools import combinations, product

import numpy as np
from fcgrasp import Fans, InputError

from ._common import FloatDecision, blockwise, conditioned, contact_points, cross2

TOL = 1e-10
# Margins within BAND of their threshold are not decided by the float method (module doc).
BAND = 1e-6
_EPS = float(np.finfo(np.float64).eps)
_ROW_PAIRS = np.array(list(combinations(range(9), 2)))


def _patterns() -> np.ndarray:
    """(8, 9) row signs: two cone rows per contact times s_i, three cyclic rows s_i s_j sigma."""
    rows = []
    for s2, s3, sigma in product((1, -1), repeat=3):
        s = (1, s2, s3)
        cone = [s[i] for i in range(3) for _ in range(2)]
        orient = [s[i] * s[(i + 1) % 3] * sigma for i in range(3)]
        rows.append(cone + orient)
    return np.array(rows, dtype=np.float64)


_PATTERNS = _patterns()


def _structural_zeros() -> np.ndarray:
    """(36, 9) bool: the rows on which each candidate ray vanishes by construction.

    A ray is the cross product of two rows, so it vanishes on both. When both are lines
    through one contact point p_i (its two cone rows and the two orientation rows of its
    cyclic pairs), the ray is p_i itself and vanishes on all four of them.
    """
    pencils = [{2 * i, 2 * i + 1, 6 + i, 6 + (i - 1) % 3} for i in range(3)]
    out = np.zeros((len(_ROW_PAIRS), 9), dtype=bool)
    for c, (a, b) in enumerate(_ROW_PAIRS.tolist()):
        zero = next((pen for pen in pencils if {a, b} <= pen), {a, b})
        out[c, list(zero)] = True
    return out


_STRUCTURAL = _structural_zeros()
_NONZERO = (~_STRUCTURAL).astype(np.float64)


def _norm(a: np.ndarray) -> np.ndarray:
    return np.hypot(a[..., 0], a[..., 1])


def base_rows(w: np.ndarray) -> np.ndarray:
    """(K, 6, 3) wrenches -> (K, 9, 3) unit rows of the focus-point system (all s = sigma = +1)."""
    lft, rgt = w[:, 0::2], w[:, 1::2]
    # Orient each cone so that r x l > 0 whatever the edge order of the fan builder.
    o = np.sign(rgt[..., 0] * lft[..., 1] - rgt[..., 1] * lft[..., 0])[..., None]
    row_r = o * np.stack([-rgt[..., 1], rgt[..., 0], rgt[..., 2]], axis=-1)  # r x (x - p) > 0
    row_l = o * np.stack([lft[..., 1], -lft[..., 0], -lft[..., 2]], axis=-1)  # (x - p) x l > 0
    p = contact_points(w)
    q = np.roll(p, -1, axis=1)  # the cyclic partner p_j of p_i
    dvec = p - q
    cpq = p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]
    row_o = np.stack([dvec[..., 1], -dvec[..., 0], cpq], axis=-1)  # (x-p_i) x (x-p_j), times W
    rows = np.concatenate([np.stack([row_r, row_l], axis=2).reshape(-1, 6, 3), row_o], axis=1)
    norm = np.linalg.norm(rows, axis=-1, keepdims=True)
    # A zero row (two coincident contacts) can never hold strictly: no focus point.
    return rows / np.where(norm > 0, norm, np.inf)


def llc_decision(w: np.ndarray) -> FloatDecision:
    """(K, 6, 3) wrenches -> whether some sign pattern admits a strict force-focus point,
    and the rows where that float answer is not sure."""
    rows = base_rows(conditioned(w))  # (K, 9, 3)
    # The float rows are off the exact ones by about eps R / (sin s), R the contact points'
    # largest distance from the frame origin, s their least separation, sin the least sine
    # between a contact's edge forces (the points' rounding); a ray of norm rn by that / rn.
    lft, rgt = w[:, 0::2, :2], w[:, 1::2, :2]
    sine = np.abs(cross2(lft, rgt)) / np.maximum(_norm(lft) * _norm(rgt), 1e-300)
    p = contact_points(w)  # (K, 3, 2)
    sep = _norm(p - np.roll(p, 1, axis=1)).min(axis=1)
    err = _EPS * (8 + _norm(p).max(axis=1) / (sine.min(axis=1) * sep))
    ray = np.cross(rows[:, _ROW_PAIRS[:, 0]], rows[:, _ROW_PAIRS[:, 1]])  # (K, 36, 3)
    rn = np.linalg.norm(ray, axis=-1, keepdims=True)
    ray = np.where(rn > TOL, ray / np.where(rn > 0, rn, 1.0), 0.0)
    val = np.einsum("krd,kcd->krc", rows, ray)  # (K, 9, 36): row r at ray c
    sv = _PATTERNS[None, :, :, None] * val[:, None]  # (K, 8, 9, 36)
    plus = (sv >= -TOL).all(axis=2)  # (K, 8, 36): +ray feasible
    minus = (sv <= TOL).all(axis=2)  # -ray feasible
    focus = np.einsum("kpc,kcd->kpd", plus.astype(np.float64) - minus, ray)  # (K, 8, 3)
    fn = np.linalg.norm(focus, axis=-1, keepdims=True)
    focus = focus / np.where(fn > 0, fn, 1.0)
    at = np.einsum("pr,krd,kpd->kpr", _PATTERNS, rows, focus)  # (K, 8, 9)
    closure = (at > TOL).all(axis=2).any(axis=1)
    # Sure of closure: a focus strict by more than BAND on every row of its pattern.
    sure_closure = (at > BAND).all(axis=2).any(axis=1) & (10 * err <= BAND)
    # Sure of the ray classification: every ray of norm beyond BAND, every row value
    # beyond BAND from 0 except the structural zeros (which must be within TOL). Then
    # plus/minus are exact's, and a pattern is feasible iff it has a feasible ray and
    # each row is non-zero on one of them (the sum of the rays is then strictly inside).
    struct = np.abs(val) <= TOL
    rn_min = rn[..., 0].min(axis=1)
    sure_rays = (rn_min > TOL + BAND) & (10 * err <= BAND * rn_min)
    sure_rays &= np.where(_STRUCTURAL.T, struct, np.abs(val) > BAND).all(axis=(1, 2))
    feasible = (plus | minus).astype(np.float64)  # (K, 8, 36)
    strict = feasible @ _NONZERO > 0  # (K, 8, 9): row r non-zero on some feasible ray
    exact = strict.all(axis=2).any(axis=1)
    unsure = ~((sure_closure & closure) | (sure_rays & (exact == closure)))
    return FloatDecision(closure, unsure)


def llc(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by the Li-Liu-Cai force-focus condition, decided for the whole batch.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference and tolerance: the module docstring; cost: docs/testers.md.

    Domain: fans of distinct contact points. Each contact's two edge forces must be
    linearly independent (they fix its point) and the triple's three points distinct (the
    force-focus geometry needs the lines through them); other triples are refused with an
    InputError. Both are decided exactly on the wrenches' rationals.
    """
    t = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    if not len(t):
        return np.zeros(0, dtype=bool)
    points = _exact_points(fans.wrenches)
    for r, row in enumerate(t.tolist()):
        ps = [points[i] for i in row]
        if None in ps:
            i = row[ps.index(None)]
            raise InputError(
                f"llc: triples[{r}] = {row}: contact {i}'s two edge forces are zero or parallel,"
                " so it has no contact point; outside llc's domain; use 'exact'"
            )
        if len(set(ps)) < 3:
            raise InputError(
                f"llc: triples[{r}] = {row} has two coincident contact points, outside llc's "
                "domain (its force-focus lines need distinct points); use 'exact'"
            )
    return blockwise(llc_decision, fans, t, block=1024)


def _exact_points(w: np.ndarray) -> list[tuple[Fraction, Fraction] | None]:
    """Each contact's point (exact rationals) from its two edge wrenches ``tau = x f_y -
    y f_x``, or None when the edge forces are dependent; computed once per contact."""
    out: list[tuple[Fraction, Fraction] | None] = []
    for (a0, a1, a2), (b0, b1, b2) in w.tolist():
        a0, a1, a2, b0, b1, b2 = map(Fraction, (a0, a1, a2, b0, b1, b2))
        d = a0 * b1 - a1 * b0
        out.append(None if d == 0 else ((a0 * b2 - b0 * a2) / d, (a1 * b2 - b1 * a2) / d))
    return out
