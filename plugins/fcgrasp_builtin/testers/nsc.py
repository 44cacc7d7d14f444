"""``nsc``: force/torque decomposition test (docs/algorithm.md section 2), vectorised, in float.

Table 5.1 of the benchmarks (docs/benchmarks.md) has a column NSC; this tester is the
force/torque decomposition of docs/algorithm.md section 2, under that name. Six wrenches
``(f, tau)`` positively span R^3 iff

(i)  the six forces f positively span R^2 (their directions leave no angular gap >= pi), and
(ii) over the force equilibria ``{lambda >= 0, sum(lambda) = 1, sum(lambda f) = 0}`` the torque
     ``sum(lambda tau)`` takes a strictly negative and a strictly positive value.

The equilibria polytope has its vertices among the equilibria of at most three forces:
antiparallel pairs ``(|f_b| f_a + |f_a| f_b = 0)`` and positively dependent triples, whose
weights are the 2-D cross products ``(f_b x f_c, f_c x f_a, f_a x f_b)`` and whose torque
``sum(lambda tau)`` is the 3x3 determinant ``[w_a w_b w_c]``. So the torque range is a min
and max over the C(6, 3) = 20 triples and C(6, 2) = 15 pairs, all evaluated at once over
the batch with numpy.

Tolerance (float method): angular gap < pi - 1e-10; a cross product counts as zero (pair
antiparallel, triple weight) when below 1e-10 of the product of the norms; torques must
exceed 1e-10 times the set's largest wrench norm.

Band (``BAND`` = 1e-6, same units): a row is unsure, and is settled by the exact sign of
its raw wrenches (``_common.settled``), unless the float answer is certain. Closure is
certain when the gap is short of pi by more than BAND and two genuine equilibria (triples
whose relative weights are beyond BAND in one sign, or exactly 0; exactly antiparallel
pairs) have torques below -BAND and above BAND. No closure is certain when the gap exceeds
pi by more than BAND, or when every candidate vertex has torque beyond BAND on one side of
0: the exactly antiparallel pairs and the triples whose weights are neither surely of mixed
signs nor all 0. Float can tell neither the sign of a weight or cross product within BAND
of 0 nor, when all three weights are, the triple's torque: such a cross product counts as
0 only if it is exactly 0 (``fcgrasp.predicates.orient2d``), and such a triple's torque is only
bounded by the torques of its three wrenches.

Certificates (``_common.settled``, docs/testers.md): a float answer outside the band is
kept only when it holds exactly: for "not closure" by condition (i) the direction (g, 0),
g opposite the middle of the force gap; otherwise one chosen by ``_certify`` (a
tetrahedron, a pair plane); else the exact sign.

Cost and disagreements with ``exact`` (degenerate lattice inputs): docs/testers.md,
from the runs of ``docs/scripts/measure_testers.py``.
"""

from __future__ import annotations

from itertools import combinations
from typing import NamedTuple

import numpy as np
from fcgrasp import Fans, InputError
from fcgrasp.predicates import orient2d

from ._common import FloatDecision, blockwise, cross2, scale_of

TOL = 1e-10
# Margins within BAND of their threshold are not decided by the float method (module doc).
BAND = 1e-6
_TRIPLES = np.array(list(combinations(range(6), 3)))
_PAIRS = np.array(list(combinations(range(6), 2)))
# The pair of each triple's weight (f_b x f_c, f_c x f_a, f_a x f_b), as an index in _PAIRS.
_TRIPLE_PAIRS = np.array(
    [[_PAIRS.tolist().index(sorted(pq)) for pq in ((b, c), (a, c), (a, b))] for a, b, c in _TRIPLES]
)


def forces_positively_span(f: np.ndarray) -> np.ndarray:
    """(K, m, 2) forces -> (K,) bool: no angular gap of at least pi between their directions."""
    return _max_gap(f) < np.pi - TOL


def _max_gap(f: np.ndarray) -> np.ndarray:
    """(K, m, 2) forces -> (K,) the largest angular gap between their directions."""
    ang = np.sort(np.arctan2(f[..., 1], f[..., 0]), axis=1)
    return np.diff(ang, axis=1, append=ang[:, :1] + 2 * np.pi).max(axis=1)


def _across_gap(f: np.ndarray) -> np.ndarray:
    """(K, m, 2) forces -> (K, 3) the wrench direction ``(g, 0)``, g the unit direction
    opposite the middle of the largest angular gap: with the gap above pi every force has
    ``g . f > 0``, the "not closure" certificate of condition (i)."""
    ang = np.sort(np.arctan2(f[..., 1], f[..., 0]), axis=1)
    steps = np.diff(ang, axis=1, append=ang[:, :1] + 2 * np.pi)
    i = np.argmax(steps, axis=1)
    rows = np.arange(len(f))
    mid = ang[rows, i] + steps[rows, i] / 2 + np.pi
    return np.stack([np.cos(mid), np.sin(mid), np.zeros(len(f))], axis=1)


class _Equilibria(NamedTuple):
    """The candidate extreme force equilibria of a batch of six wrenches.

    Triples (K, 20, ...): lam the weights (cross products), nb the products of norms they
    are relative to, torque ``sum(lam tau) / sum|lam|`` (a vertex's torque, up to the sign
    of its weights). Pairs (K, 15): cross the |cross product|, npq the product of norms,
    opposed (dot < 0), tq the torque of their equilibrium.
    """

    lam: np.ndarray
    nb: np.ndarray
    torque: np.ndarray
    cross: np.ndarray
    npq: np.ndarray
    opposed: np.ndarray
    tq: np.ndarray


def _equilibria(w: np.ndarray) -> _Equilibria:
    f, tau = w[..., :2], w[..., 2]
    norm = np.hypot(f[..., 0], f[..., 1])  # (K, 6)
    # Positively dependent triples: weights (f_b x f_c, f_c x f_a, f_a x f_b) of one sign.
    a, b, c = (_TRIPLES[:, k] for k in range(3))
    lam = np.stack(
        [cross2(f[:, b], f[:, c]), cross2(f[:, c], f[:, a]), cross2(f[:, a], f[:, b])], axis=-1
    )  # (K, 20, 3)
    nb = np.stack([norm[:, b] * norm[:, c], norm[:, c] * norm[:, a], norm[:, a] * norm[:, b]], -1)
    total = np.abs(lam).sum(axis=-1)
    torque = (lam * tau[:, _TRIPLES]).sum(axis=-1) / np.where(total > 0, total, 1.0)
    # Antiparallel pairs: |f_b| f_a + |f_a| f_b = 0.
    p, q = _PAIRS[:, 0], _PAIRS[:, 1]
    npq = norm[:, p] * norm[:, q]
    cross = np.abs(cross2(f[:, p], f[:, q]))
    opposed = (f[:, p] * f[:, q]).sum(axis=-1) < 0
    denom = norm[:, p] + norm[:, q]
    tq = (norm[:, q] * tau[:, p] + norm[:, p] * tau[:, q]) / np.where(denom > 0, denom, 1.0)
    return _Equilibria(lam, nb, torque, cross, npq, opposed, tq)


def torque_range(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, 6, 3) wrenches -> (min, max) torque over the extreme force equilibria, (K,) each.

    Rows with no equilibrium get (+inf, -inf).
    """
    return _torque_range(_equilibria(w))


def _torque_range(e: _Equilibria) -> tuple[np.ndarray, np.ndarray]:
    pos = (e.lam > TOL * e.nb).all(axis=-1)
    neg = (e.lam < -TOL * e.nb).all(axis=-1)
    torque = np.where(neg, -e.torque, e.torque)
    ok = pos | neg
    lo = np.where(ok, torque, np.inf).min(axis=1)
    hi = np.where(ok, torque, -np.inf).max(axis=1)
    anti = (e.cross <= TOL * e.npq) & e.opposed
    lo = np.minimum(lo, np.where(anti, e.tq, np.inf).min(axis=1))
    hi = np.maximum(hi, np.where(anti, e.tq, -np.inf).max(axis=1))
    return lo, hi


def nsc_decision(w: np.ndarray) -> FloatDecision:
    """(K, 6, 3) wrenches -> the force/torque decomposition's answer and its band rows."""
    e = _equilibria(w)
    lo, hi = _torque_range(e)
    scale = scale_of(w)
    gap = _max_gap(w[..., :2])
    closure = (gap < np.pi - TOL) & (lo < -TOL * scale) & (hi > TOL * scale)
    sure_closure, sure_not = _sure_generic(e, gap, scale)
    unsure = ~((sure_closure & closure) | (sure_not & ~closure))
    redo = np.nonzero(unsure)[0]
    if len(redo):  # weights or cross products within BAND of 0: look closer
        again = _Equilibria(*(x[redo] for x in e))
        sure_closure, sure_not = _sure_degenerate(again, w[redo], gap[redo], scale[redo])
        c = closure[redo]
        unsure[redo] = ~((sure_closure & c) | (sure_not & ~c))
    # "Not closure" by condition (i): the forces in a half-plane. By condition (ii) there
    # is no direction at hand; ``_common.settled`` chooses one.
    direction = np.full((len(w), 3), np.nan)
    half = ~closure & (gap > np.pi)
    if half.any():
        direction[half] = _across_gap(w[half][..., :2])
    return FloatDecision(closure, unsure, direction)


def _sure_generic(e: _Equilibria, gap: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, ...]:
    """(sure of closure, sure of no closure), (K,) each, when no weight of a triple that
    may be an equilibrium and no cross product of an opposed pair is within BAND of 0."""
    band = BAND * scale
    rel = e.lam / np.where(e.nb > 0, e.nb, 1.0)
    r0, r1, r2 = rel[..., 0], rel[..., 1], rel[..., 2]  # (faster than reducing an axis of 3)
    mn, mx = np.minimum(np.minimum(r0, r1), r2), np.maximum(np.maximum(r0, r1), r2)
    member = (mn > BAND) | (mx < -BAND)  # genuine equilibria, accurate torques
    torque = np.where(mx < -BAND, -e.torque, e.torque)
    lo = np.where(member, torque, np.inf).min(axis=1)
    hi = np.where(member, torque, -np.inf).max(axis=1)
    uncertain = ~member & ~((mx > BAND) & (mn < -BAND))  # (K, 20): may or may not be
    clean = ~uncertain.any(axis=1) & ~((e.cross <= BAND * e.npq) & e.opposed).any(axis=1)
    sure_closure = (np.pi - gap > BAND) & (lo < -band) & (hi > band)
    sure_not = (gap - np.pi > BAND) | (clean & ((lo > band) | (hi < -band)))
    return sure_closure, sure_not


def _sure_degenerate(
    e: _Equilibria, w: np.ndarray, gap: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, ...]:
    """(sure of closure, sure of no closure), (K,) each, with exact zeros and bounds for
    the weights and cross products within BAND of 0; ``e`` holds ``w``'s equilibria."""
    f = w[..., :2]
    zero = orient2d(f[:, _PAIRS[:, 0]], f[:, _PAIRS[:, 1]]) == 0  # (K, 15), exact
    band = BAND * scale[:, None]
    # The sure signs of the weights: beyond BAND relative, or exactly 0 (then computed 0).
    zl = zero[:, _TRIPLE_PAIRS]  # (K, 20, 3)
    rel = e.lam / np.where(e.nb > 0, e.nb, 1.0)
    pos, neg = rel > BAND, rel < -BAND
    accurate = np.abs(e.lam).sum(axis=-1) > BAND * e.nb.max(axis=-1)
    torque = np.where(e.lam.sum(axis=-1) < 0, -e.torque, e.torque)
    # Genuine equilibria (weights surely of one sign or 0) with accurate torques, and
    # exactly antiparallel pairs.
    member = (pos | zl).all(axis=-1) & pos.any(axis=-1)
    member |= (neg | zl).all(axis=-1) & neg.any(axis=-1)
    member &= accurate
    anti = zero & e.opposed
    sure_closure = (
        (np.pi - gap > BAND)
        & ((member & (torque < -band)).any(axis=1) | (anti & (e.tq < -band)).any(axis=1))
        & ((member & (torque > band)).any(axis=1) | (anti & (e.tq > band)).any(axis=1))
    )
    # The exact vertices are among the exactly antiparallel pairs and the triples whose
    # weights are neither surely of mixed signs nor all 0. A triple's torque is accurate
    # when its weights are not all within BAND, else only the convex-combination bounds
    # [min tau, max tau] of its three wrenches hold.
    cand = ~(pos.any(axis=-1) & neg.any(axis=-1)) & ~zl.all(axis=-1)
    tau = w[..., 2][:, _TRIPLES]
    t_lo = np.where(accurate, torque, tau.min(axis=-1))
    t_hi = np.where(accurate, torque, tau.max(axis=-1))
    above = (~cand | (t_lo > band)).all(axis=1) & (~anti | (e.tq > band)).all(axis=1)
    below = (~cand | (t_hi < -band)).all(axis=1) & (~anti | (e.tq < -band)).all(axis=1)
    return sure_closure, (gap - np.pi > BAND) | above | below


def nsc(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by the force/torque decomposition (docs/algorithm.md section 2), in float.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference and tolerance: the module docstring; cost: docs/testers.md.

    Domain: every fan edge carries a force. A zero-force (pure torque) edge has no force
    direction and is an equilibrium by itself, which the decomposition does not consider:
    such triples are refused with an InputError (``exact`` decides them).
    """
    t = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    zero = ~(fans.wrenches[..., :2] != 0).any(axis=2)  # (n, 2): edges with f = 0
    if zero.any() and len(t):
        bad = zero[t].any(axis=(1, 2))
        if bad.any():
            r = int(np.argmax(bad))
            raise InputError(
                f"nsc: triples[{r}] = {t[r].tolist()} has a fan edge with zero force (a pure "
                "torque), outside nsc's domain (every edge must carry a force); use 'exact'"
            )
    return blockwise(nsc_decision, fans, t)
