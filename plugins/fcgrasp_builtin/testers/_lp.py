"""Many small independent linear programs solved as one block-diagonal HiGHS LP.

The overhead of one scipy.optimize.linprog call is far larger than the arithmetic of a
six-constraint LP (docs/testers.md has the figures), so solving the LPs of the ``liu`` and
``lp`` testers one triple at a time dominated their cost. Here ``B`` LPs of the same shape
are stacked into ONE sparse LP whose constraint matrix is block-diagonal and whose objective is the
sum of the blocks' objectives. The blocks share no variable and no constraint, so the
stacked LP is optimal iff every block is at its own optimum (its feasible set is the
product of the blocks' sets, its objective separable): each block's optimal value is
read off the stacked solution. If the stacked LP is not solved to optimality (some block
infeasible or unbounded, or numerical trouble), the batch is split in halves, down to
single LPs, whose own status is then reported. This module decides nothing about force
closure.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # scipy is imported where an LP is solved, not when the plugin registers
    from scipy import sparse

# LPs per stacked solve: measured with docs/scripts/measure_testers.py batch (docs/testers.md).
BATCH = 512
OPTIMAL = 0


@dataclass(frozen=True)
class BlockLPs:
    """K independent LPs ``min c.x s.t. a_ub x <= b_ub, a_eq x = b_eq, lower <= x <= upper``.

    c: (K, v) objectives; a_ub: (K, u, v), b_ub: (K, u); a_eq: (K, e, v), b_eq: (K, e)
    (u or e may be 0); lower, upper: (v,) variable bounds shared by all LPs (+-inf = none).
    """

    c: np.ndarray
    a_ub: np.ndarray
    b_ub: np.ndarray
    a_eq: np.ndarray
    b_eq: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def __len__(self) -> int:
        return len(self.c)


def _block_diag(a: np.ndarray) -> sparse.csr_matrix:
    """(B, r, v) dense blocks -> the (B r, B v) sparse block-diagonal matrix."""
    from scipy import sparse

    b, r, v = a.shape
    rows = np.broadcast_to(np.arange(b * r).reshape(b, r, 1), a.shape)
    cols = np.broadcast_to((np.arange(b)[:, None] * v + np.arange(v)).reshape(b, 1, v), a.shape)
    keep = a != 0
    return sparse.csr_matrix((a[keep], (rows[keep], cols[keep])), shape=(b * r, b * v))


def _stacked(lps: BlockLPs, s: slice) -> tuple[np.ndarray, ...]:
    """Solve LPs ``s`` stacked: (status (), (B,) per-block optimal values, (B, v)
    solutions and (B, e) equality duals if optimal, else NaN)."""
    c = lps.c[s]
    b, v = c.shape
    a_ub, a_eq = lps.a_ub[s], lps.a_eq[s]
    from scipy.optimize import linprog

    res = linprog(
        c.ravel(),
        A_ub=_block_diag(a_ub) if a_ub.shape[1] else None,
        b_ub=lps.b_ub[s].ravel() if a_ub.shape[1] else None,
        A_eq=_block_diag(a_eq) if a_eq.shape[1] else None,
        b_eq=lps.b_eq[s].ravel() if a_eq.shape[1] else None,
        bounds=np.stack([np.tile(lps.lower, b), np.tile(lps.upper, b)], axis=1),
        method="highs",
    )
    e = a_eq.shape[1]
    if res.status != OPTIMAL:
        nan = np.full
        return np.int64(res.status), nan(b, np.nan), nan((b, v), np.nan), nan((b, e), np.nan)
    x = res.x.reshape(b, v)
    duals = res.eqlin.marginals.reshape(b, e) if e else np.zeros((b, 0))
    return np.int64(OPTIMAL), (c * x).sum(axis=1), x, duals


def solve_blocks(lps: BlockLPs, batch: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Solve K independent LPs, ``batch`` (default: the module's ``BATCH``) per HiGHS call.

    Returns (status (K,) int64: linprog's codes, 0 = optimal, 2 = infeasible,
    3 = unbounded, ...; value (K,) float: each LP's optimal ``c.x``, NaN unless optimal).
    A stacked call that is not optimal is retried on its halves, down to single LPs.
    """
    return solve_blocks_x(lps, batch)[:2]


def solve_blocks_x(lps: BlockLPs, batch: int | None = None) -> tuple[np.ndarray, ...]:
    """``solve_blocks``, each LP's optimal solution x (K, v) and the duals y (K, e) of its
    equality rows (HiGHS's marginals: ``c = A_eq^T y + A_ub^T z`` with z <= 0 at an
    optimum; NaN unless optimal)."""
    k, batch = len(lps), batch or BATCH
    status = np.zeros(k, dtype=np.int64)
    value = np.full(k, np.nan)
    sol = np.full((k, lps.c.shape[1]), np.nan)
    duals = np.full((k, lps.a_eq.shape[1]), np.nan)
    todo = [slice(s, min(s + batch, k)) for s in range(0, k, batch)]
    while todo:
        s = todo.pop()
        st, val, x, y = _stacked(lps, s)
        if st == OPTIMAL or s.stop - s.start == 1:
            status[s], value[s], sol[s], duals[s] = st, val, x, y
        else:  # some block is infeasible/unbounded (or HiGHS failed): find it by halving
            mid = (s.start + s.stop) // 2
            todo += [slice(s.start, mid), slice(mid, s.stop)]
    return status, value, sol, duals
