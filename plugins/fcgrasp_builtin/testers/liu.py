"""``liu``: Liu's ray-shooting linear program (scipy.optimize.linprog, HiGHS), batched.

Reference: Y.-H. Liu, "Qualitative test and force optimization of 3-D frictional
form-closure grasps using linear programming", IEEE Trans. Robotics and Automation
15(1):163-173, 1999.

Liu tests whether the origin is interior to the convex hull of the primitive wrenches
w_i by shooting a ray from a point c known to be interior (the centroid of the w_i) through
the origin, and asking where it leaves the hull. By duality the exit is a linear program in
the wrench space's dimension: with d = -c (the ray c + t d reaches the origin at t = 1),

    z* = max d . x   subject to   (w_i - c) . x <= 1  (i = 1..6),

the ray leaves the hull at t* = 1 / z*; the origin is strictly inside iff t* > 1, i.e.
z* < 1. Liu's method presumes the w_i span R^3 (c interior): that is checked first, by the
numerical rank (numpy.linalg.matrix_rank, SVD with its default tolerance) of the w_i - c.
With rank 3 the feasible set (the polar of the hull about c) is bounded and contains
x = 0, so every LP has an optimum; an LP HiGHS still reports unbounded or failed is
answered "not force closure".

The LPs of a batch are solved ``_lp.BATCH`` at a time as one block-diagonal HiGHS LP
(``_lp.solve_blocks``); each triple's z* is read off its own block, the same LP as alone.

Tolerance (float method): z* < 1 - 1e-9; HiGHS's own feasibility tolerances apply.

Band (``_common``): a set with ``|1 - z*| <= BAND``, or with no z* (numerical rank < 3, or
no LP optimum), is not answered by the LP but settled by the exact sign: HiGHS's
tolerances (1e-7) and the SVD rank's cannot tell a set within them of the boundary from one
on it.

The band is widened where the conditioning's own rounding could move a margin by more
(a frame origin far from the contacts: ``_common.band_for``).

Certificates (``_common.settled``, docs/testers.md): a float answer outside the band is
kept only when it holds exactly on the raw wrenches: for "not closure" the LP's -x*
(``w_i . x* <= 1 - z*``), mapped back; for "closure" a tetrahedron chosen by ``_certify``;
else the exact sign.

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


def liu_exit(w: np.ndarray) -> np.ndarray:
    """(K, m, 3) wrenches -> (K,) z*, Liu's ray exit (NaN: rank < 3 or no LP optimum)."""
    return liu_exit_x(w)[0]


def liu_exit_x(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``liu_exit`` and the optimal x (K, 3) (NaN where none). With z* > 1, x has
    ``w_i . x <= 1 + c . x = 1 - z* < 0`` for every i: -x is the "not closure"
    certificate."""
    k, m, _ = w.shape
    c = w.mean(axis=1)
    a = w - c[:, None]
    z = np.full(k, np.nan)
    xs = np.full((k, 3), np.nan)
    full = np.nonzero(np.linalg.matrix_rank(a) == 3)[0]
    free = np.full(3, np.inf)
    lps = BlockLPs(  # minimise c . x = -(d . x)
        c=c[full],
        a_ub=a[full],
        b_ub=np.ones((len(full), m)),
        a_eq=np.zeros((len(full), 0, 3)),
        b_eq=np.zeros((len(full), 0)),
        lower=-free,
        upper=free,
    )
    status, value, x, _ = solve_blocks_x(lps)
    z[full] = np.where(status == OPTIMAL, -value, np.nan)
    xs[full] = x
    return z, xs


def liu_decision(w: np.ndarray) -> FloatDecision:
    """(K, 6, 3) raw wrenches -> the LP's answer, the rows within its band, and for "not
    closure" the LP's -x, mapped back to the raw wrenches."""
    cond = condition(w, BAND)
    z, x = liu_exit_x(cond.w)
    closure = np.isfinite(z) & (z < 1 - TOL)
    direction = cond.raw_direction(np.where(closure[:, None], np.nan, -x))
    return FloatDecision(closure, in_band(1 - z, cond.band), direction)


def liu(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by Liu's ray-shooting LP from the wrench centroid, in float.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference, tolerance and band: the module docstring; cost: docs/testers.md.
    """
    return blockwise(liu_decision, fans, triples)
