"""``zw``: Zhu and Wang's Q-distance test, computed with GJK iterations, vectorised, float.

Reference: X. Zhu, J. Wang, "Synthesis of force-closure grasps on 3-D objects based on
the Q distance", IEEE Trans. Robotics and Automation 19(4):669-679, 2003.

The Q distance between the origin and a convex set W, for a convex body Q with the origin
in its interior, is the scale at which Q (grown, or shrunk when the origin is inside)
just touches W's boundary: ``d_Q > 0`` outside, and ``d_Q = -max{r : r Q within W}`` inside.
A grasp is force closure iff ``d_Q(0, conv W) < 0``. Zhu and Wang compute it with a
GJK-style iteration on support points; here, with Q the octahedron conv(+-s e_k) of the
wrench axes (s = the set's largest wrench norm):

* outside: GJK (``_gjk``) gives a positive Euclidean distance; not force closure;
* inside: since Q is a polytope, r Q lies in W iff each vertex r q does, so
  ``max r = min_q t(q)`` where t(q) is where the ray t q leaves conv(W). Each ray is shot
  by the GJK ray-cast iteration: from an upper bound t, GJK gives the closest point c of
  conv(W) to t q and a separating plane through c, whose crossing with the ray is the
  next, smaller t; it stops when t q is within tolerance of conv(W).

Tolerance (float method): GJK distances below 1e-10 s count as touching; the grasp is
force closure iff ``-d_Q = min_q t(q)`` exceeds 1e-9.

Band: near ``d_Q = 0`` the float answer is not used. The tolerances answer "not closure"
for an origin inside by less than them, and rounding (of the conditioning, of the rays)
can move ``d_Q`` by more. So a row with ``|d_Q|`` at most ``BAND`` (1e-6, units of s, 10^4
above the tolerances) is ``unsure`` and gets the exact sign of its raw wrenches
(``_common.settled``): outside, a GJK distance at most 1e-6 s; inside, a shortest ray exit
at most 1e-6. Every other row keeps zw's float answer.

The band is widened where the conditioning's own rounding could move a margin by more
(a frame origin far from the contacts: ``_common.band_for``).

Certificates (``_common.settled``, docs/testers.md): a float answer outside the band is
kept only when it holds exactly on the raw wrenches: the tetrahedron GJK ended in from the
origin for "closure" (else one chosen by ``_certify``), GJK's closest point, mapped back,
for "not closure"; else the exact sign.

Each triple's wrenches are first ``conditioned`` (``_common``): torque about the centroid of
its three contacts, divided by a characteristic length; closure is unchanged by both.

Cost and disagreements with ``exact`` (degenerate lattice inputs): docs/testers.md,
from the runs of ``docs/scripts/measure_testers.py``.
"""

from __future__ import annotations

import numpy as np
from fcgrasp import Fans, InputError

from ._common import FloatDecision, blockwise, condition, in_band, scale_of
from ._gjk import GJKResult, gjk_distance

TOL = 1e-10
DEPTH_TOL = 1e-9
# Half-width (units of s) of the band around d_Q = 0 where the float answer is not used.
BAND = 1e-6
_AXES = np.concatenate([np.eye(3), -np.eye(3)])  # the vertices of Q / s
_MAX_STEPS = 40


def ray_exit(w: np.ndarray, q: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """(K, m, 3) hulls containing the origin, (K, 3) rays -> (K,) t where t q leaves the hull."""
    h = np.einsum("kmd,kd->km", w, q).max(axis=1)
    t = np.maximum(h / (q * q).sum(axis=1), 0.0)  # q . (t q) <= h_W(q): an upper bound
    live = np.arange(len(w))
    for _ in range(_MAX_STEPS):
        if len(live) == 0:
            break
        x = t[live, None] * q[live]
        res = gjk_distance(w[live], x, tol[live])
        done = res.dist <= tol[live]
        u = -res.v  # outward normal of the separating plane through c = x + v
        c = x + res.v
        uq = (u * q[live]).sum(axis=1)
        nt = np.where(uq > 0, (u * c).sum(axis=1) / np.where(uq > 0, uq, 1.0), 0.0)
        nt = np.clip(nt, 0.0, t[live])
        stalled = t[live] - nt <= 1e-15 * np.maximum(t[live], 1e-300)
        t[live] = np.where(done, t[live], nt)
        live = live[~(done | stalled)]
    if len(live):
        raise InputError(
            f"zw: the Q-distance ray iteration did not converge in {_MAX_STEPS} steps on "
            f"{len(live)} ray(s); an unconverged iterate is no decision; use 'exact'"
        )
    return t


def q_depth(w: np.ndarray) -> np.ndarray:
    """(K, 6, 3) ``conditioned`` wrenches -> (K,) ``-d_Q(0, conv W)`` in units of s; <= 0
    when outside."""
    return _q_depth(w)[0]


def _q_depth(w: np.ndarray) -> tuple[np.ndarray, GJKResult]:
    """``q_depth`` and the GJK result from the origin it started from (its closest point
    outside, its final simplex inside: the rows' certificates)."""
    s = scale_of(w)
    tol = TOL * s
    out = gjk_distance(w, np.zeros((len(w), 3)), tol)
    depth = -out.dist / s
    inside = out.dist <= tol
    if inside.any():
        wi, si, ti = w[inside], s[inside], tol[inside]
        k = len(wi)
        rays = np.repeat(wi, 6, axis=0)
        q = np.tile(_AXES, (k, 1)) * np.repeat(si, 6)[:, None]
        t = ray_exit(rays, q, np.repeat(ti, 6))
        depth[inside] = t.reshape(k, 6).min(axis=1)
    return depth, out


def zw_decision(w: np.ndarray) -> FloatDecision:
    """(K, 6, 3) wrenches -> negative Q distance from the origin to conv(W), and its band.

    ``closure`` is the float method's own answer (``-d_Q > DEPTH_TOL``); ``unsure`` marks the
    rows whose ``-d_Q`` (the GJK distance, negated, outside) is within ``BAND`` of 0. The
    certificates: GJK's closest point outside (mapped back to the raw wrenches), GJK's
    final tetrahedron inside (when it ended with four points).
    """
    cond = condition(w, BAND)
    depth, res = _q_depth(cond.w)
    closure = depth > DEPTH_TOL
    tetra = np.where((closure & (res.size == 4))[:, None], res.simplex, -1)
    direction = np.where(closure[:, None], np.nan, res.v)
    return FloatDecision(closure, in_band(depth, cond.band), cond.raw_direction(direction), tetra)


def zw(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Force closure by the sign of Zhu and Wang's Q distance, in float.

    fans: the contact fans; triples: (K, 3) int64 contact indices. Returns (K,) bool.
    Method, reference and tolerance: the module docstring; cost: docs/testers.md.
    """
    return blockwise(zw_decision, fans, triples, block=2048)
