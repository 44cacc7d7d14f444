"""``lp``: the textbook linear program, as a user would write it with scipy, batched.

Force closure of the wrenches w_1..w_m iff they span R^3 and some strictly positive
combination of them vanishes. As an LP (scipy.optimize.linprog, HiGHS):

    t* = max t   subject to   sum(l_i w_i) = 0,  sum(l_i) = 1,  l_i >= t,

and the grasp is force closure iff numpy.linalg.matrix_rank(W) == 3 (SVD, numpy's default
tolerance) and t* > 1e-9. See e.g. R. M. Murray, Z. Li, S. S. Sastry, "A Mathematical
Introduction to Robotic Manipulation", CRC Press 1994, section 5.4.

The textbook adds l_i >= 0; it is left out, which changes no answer: it only cuts
solutions with t < 0, and whenever t* > 0 its optimum has l_i >= t* > 0. Without it the
LP stays feasible when the origin is outside the hull (then t* <= 0), as batching needs:
t* <= 1/m always, so every LP has an optimum unless the origin misses the affine hull of
the w_i (infeasible, "not force closure"). Those sets (w_i - their mean of numerical rank
< 3 while the w_i have rank 3) are screened out before the LP, and answered "not force
closure" as the LP would; a set HiGHS still finds infeasible is answered the same.

Band (``_common``): a set with ``|t*| <= BAND``, or with no t* (numerical rank < 3, or no
LP optimum), is not answered by the LP but settled by the exact sign: HiGHS's tolerances
(1e-7) and the SVD rank's cannot tell a set within them of the boundary from one on it.

The LPs of a batch are solved ``_lp.BATCH`` at a time as one block-diagonal HiGHS LP
(``_lp.solve_blocks``); each triple's t* is read off its own block, the same LP as alone.

The band is widened where the conditioning's own rounding could move a margin by more
(a frame origin far from the contacts: ``_common.band_for``).

Certificates (``_common.settled``, docs/testers.md): a float answer outside the band is
kept only when it holds exactly on the raw wrenches: for "not closure" -y, y the duals of
the rows ``sum(l_i w_i) = 0`` (``w_i . y <= t*``), mapped back; for "closure" a
tetrahedron chosen by ``_certify``; else the exact sign.

Each triple's wrenches are first ``conditioned`` (``_common``): torque about the centroid of
its three contacts, divided by a characteristic length; closure is unchanged by both.

Cost and how often the band settles a row: docs/testers.md,
from the runs of ``docs/scripts/measure_testers.py``. Its LPs are solved stacked, many per
linprog call (``_lp``).
"""

from __future__ import annotations

import numpy as np
from fcgrasp import Fans

from ._common import FloatDecision, blockwise, condition, in_band
from ._lp import OPTIMAL, BlockLPs, solve_blocks_x

TOL = 1e-9
BAND = 1e-5


def lp_margin(w: np.ndarray) -> np.ndarray:
    """(K, m, 3) wrenches -> (K,) t*, the LP's margin (NaN: rank < 3 or no LP optimum)."""
    return lp_margin_dual(w)[0]


def lp_margin_dual(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``lp_margin`` and the duals y (K, 3) of the rows ``sum(l_i w_i) = 0`` (NaN where
    none). Dual feasibility at the optimum gives ``w_i . y <= t*`` for every i (the
    marginals' convention, ``_lp.solve_blocks_x``), so with t* < 0, -y has every wrench
    strictly on its positive side: the "not closure" certificate."""
    k, m, _ = w.shape
    t = np.full(k, np.nan)
    y = np.full((k, 3), np.nan)
    # Textbook rank check; then a screen: w_i on a plane off the origin (rank of w_i minus
    # their mean < 3) make the LP infeasible, which would cost the stacked solve a halving.
    spans = np.linalg.matrix_rank(w) == 3
    full = np.nonzero(spans & (np.linalg.matrix_rank(w - w.mean(axis=1, keepdims=True)) == 3))[0]
    n = len(full)
    cost = np.zeros((n, m + 1))
    cost[:, -1] = -1.0  # maximise t
    a_eq = np.zeros((n, 4, m + 1))
    a_eq[:, :3, :m] = w[full].transpose(0, 2, 1)  # sum(l_i w_i) = 0
    a_eq[:, 3, :m] = 1.0  # sum(l_i) = 1
    a_ub = np.broadcast_to(np.hstack([-np.eye(m), np.ones((m, 1))]), (n, m, m + 1))  # t <= l_i
    free = np.full(m + 1, np.inf)
    lps = BlockLPs(
        c=cost,
        a_ub=a_ub,
        b_ub=np.zeros((n, m)),
        a_eq=a_eq,
        b_eq=np.broadcast_to([0.0, 0.0, 0.0, 1.0], (n, 4)),
        lower=-free,
        upper=free,
    )
    status, value, _, duals = solve_blocks_x(lps)
    t[full] = np.where(status == OPTIMAL, -value, np.nan)
    y[full] = duals[:, :3]
    return t, y


def lp_decision(w: np.ndarray) -> FloatDecision:
    """(K, 6, 3) raw wrenches -> the LP's answer, the rows within its band, and for "not
    closure" the LP's -y, mapped back to the raw wrenches."""
    cond = condition(w, BAND)
    t, y = lp_margin_dual(cond.w)
    closure = np.isfinite(t) & (t > TOL)
    direction = cond.raw_direction(np.where(closure[:, None], np.nan, -y))
    return FloatDecision(closure, in_band(t, cond.band), direction)


def lp(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by the textbook positive-combination LP, in float.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference, tolerance and band: the module docstring; cost: docs/testers.md.
    """
    return blockwise(lp_decision, fans, triples)
