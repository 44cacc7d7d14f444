"""``nsc``: force/torque decomposition test (docs/algorithm.md section 2), vectorised, in float.

The seed's Table 5.1 has a column NSC; this tester is the force/torque decomposition of
docs/algorithm.md section 2, under that name. Six wrenches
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

Cost and disagreements with ``exact`` (degenerate lattice inputs): docs/testers.md,
from the runs of ``docs/scripts/measure_testers.py``.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from fcgrasp import Fans
from fcgrasp.errors import InputError

from ._common import blockwise, scale_of

TOL = 1e-10
_TRIPLES = np.array(list(combinations(range(6), 3)))
_PAIRS = np.array(list(combinations(range(6), 2)))


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def forces_positively_span(f: np.ndarray) -> np.ndarray:
    """(K, m, 2) forces -> (K,) bool: no angular gap of at least pi between their directions."""
    ang = np.sort(np.arctan2(f[..., 1], f[..., 0]), axis=1)
    gaps = np.diff(ang, axis=1, append=ang[:, :1] + 2 * np.pi)
    return gaps.max(axis=1) < np.pi - TOL


def torque_range(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, 6, 3) wrenches -> (min, max) torque over the extreme force equilibria, (K,) each.

    Rows with no equilibrium get (+inf, -inf).
    """
    f, tau = w[..., :2], w[..., 2]
    norm = np.hypot(f[..., 0], f[..., 1])  # (K, 6)
    # Positively dependent triples: weights (f_b x f_c, f_c x f_a, f_a x f_b) of one sign.
    a, b, c = (_TRIPLES[:, k] for k in range(3))
    lam = np.stack(
        [_cross2(f[:, b], f[:, c]), _cross2(f[:, c], f[:, a]), _cross2(f[:, a], f[:, b])], axis=-1
    )  # (K, 20, 3)
    nb = np.stack([norm[:, b] * norm[:, c], norm[:, c] * norm[:, a], norm[:, a] * norm[:, b]], -1)
    pos = (lam > TOL * nb).all(axis=-1)
    neg = (lam < -TOL * nb).all(axis=-1)
    total = np.abs(lam).sum(axis=-1)
    torque = (lam * tau[:, _TRIPLES]).sum(axis=-1) / np.where(total > 0, total, 1.0)
    torque = np.where(neg, -torque, torque)
    ok = pos | neg
    lo = np.where(ok, torque, np.inf).min(axis=1)
    hi = np.where(ok, torque, -np.inf).max(axis=1)
    # Antiparallel pairs: |f_b| f_a + |f_a| f_b = 0.
    p, q = _PAIRS[:, 0], _PAIRS[:, 1]
    npq = norm[:, p] * norm[:, q]
    anti = (np.abs(_cross2(f[:, p], f[:, q])) <= TOL * npq) & ((f[:, p] * f[:, q]).sum(axis=-1) < 0)
    denom = norm[:, p] + norm[:, q]
    tq = (norm[:, q] * tau[:, p] + norm[:, p] * tau[:, q]) / np.where(denom > 0, denom, 1.0)
    lo = np.minimum(lo, np.where(anti, tq, np.inf).min(axis=1))
    hi = np.maximum(hi, np.where(anti, tq, -np.inf).max(axis=1))
    return lo, hi


def nsc_spans(w: np.ndarray) -> np.ndarray:
    """(K, 6, 3) wrenches -> (K,) bool by the force/torque decomposition."""
    lo, hi = torque_range(w)
    eps = TOL * scale_of(w)
    return forces_positively_span(w[..., :2]) & (lo < -eps) & (hi > eps)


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
    return blockwise(nsc_spans, fans, t)
