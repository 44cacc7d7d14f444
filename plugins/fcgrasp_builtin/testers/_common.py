"""Helpers shared by the baseline testers: gathering a batch's wrenches, chunking, scale,
and the settling of each float method's answers.

None of these decides force closure by a float method; each tester applies its own method
and tolerance. What they share is how a float answer becomes a proven one, the way a
filtered predicate accepts its float value (docs/testers.md, "Certificates"): a row whose
float margin lies within ``BAND`` of the method's threshold gets the exact sign
(``fcgrasp.closure.positively_spans``) of its raw wrenches; every other row keeps the float
answer only when an exact check of a certificate confirms it (four wrenches holding the
origin for "closure", a direction with every wrench on one side for "not closure"), and
otherwise gets the exact sign too. No row is ever answered by the float guess alone.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from fcgrasp import Fans
from fcgrasp.api import (
    holds_origin,
    normalised_rows,
    pair_separates,
    positively_spans,
    separates,
)

from ._certify import best_pairs, best_tetrahedra

# Triples per vectorised block: bounds each tester's temporaries to a few tens of MB.
BLOCK = 4096


def triple_wrenches(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """The six edge wrenches of each triple: (K, 6, 3), rows i_l, i_r, j_l, j_r, k_l, k_r."""
    t = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    return fans.wrenches[t].reshape(-1, 6, 3)


class FloatDecision(NamedTuple):
    """A float method's answer for a batch of wrench sets, where it cannot give one, and
    the certificates its method found for the others.

    closure: (k,) bool, the float method's answer (margin above its tolerance).
    unsure: (k,) bool, rows whose margin lies within the method's band of its threshold;
        their ``closure`` is not used (``settled`` decides them exactly).
    direction: optional (k, 3) float, for rows answered "not closure": a direction c in
        the space of the raw wrenches given to the method with ``c . w >= 0`` for all six
        (NaN where the method has none).
    tetra: optional (k, 4) int, for rows answered "closure": four of the six wrenches
        whose tetrahedron holds the origin (-1 where the method has none).
    ``settled`` checks both exactly; rows without one get a certificate chosen in float
    (``_certify``), and rows whose certificate fails get the exact sign.
    """

    closure: np.ndarray
    unsure: np.ndarray
    direction: np.ndarray | None = None
    tetra: np.ndarray | None = None


#: Rows seen by ``settled`` since the last ``TALLY.clear()``, for the measurements of
#: docs/testers.md: "rows"; "band" (unsure, exact sign); "native" and "chosen" (float
#: answer certified by the method's own certificate or by one of ``_certify``); "exact"
#: (certificate failed: exact sign); "overruled" (of those, the float answer was wrong).
TALLY: Counter[str] = Counter()


def settled(w: np.ndarray, decision: FloatDecision) -> np.ndarray:
    """(k, 6, 3) raw wrenches and their float decision -> (k,) bool force closure.

    Rows the float method is unsure of get the exact sign of their raw wrenches (never of
    the conditioned ones, whose rounding may move the origin across the boundary). Every
    other row keeps its float answer only if a certificate for it holds exactly on the raw
    wrenches (``fcgrasp.closure.holds_origin``, ``separates``, ``pair_separates``); the
    method's own certificate when it gave one, else one chosen in float by ``_certify``.
    A row whose certificate fails gets the exact sign: answers are ``exact``'s by
    construction, whatever the float method's error.
    """
    w = np.asarray(w, dtype=np.float64)
    out = np.array(decision.closure, dtype=bool)
    band = np.array(decision.unsure, dtype=bool)
    exact = band.copy()
    TALLY["rows"] += len(out)
    TALLY["band"] += int(band.sum())
    rows = np.flatnonzero(~exact & out)
    if len(rows):
        tet = np.full((len(rows), 4), -1, dtype=np.int64)
        if decision.tetra is not None:
            tet = np.asarray(decision.tetra, dtype=np.int64)[rows].copy()
        own = (tet >= 0).all(axis=1)
        if not own.all():
            tet[~own] = best_tetrahedra(w[rows[~own]])
        ok = holds_origin(w[rows], tet)
        _count(ok, own)
        exact[rows[~ok]] = True
    rows = np.flatnonzero(~exact & ~out)
    if len(rows):
        ok = np.zeros(len(rows), dtype=bool)
        own = np.zeros(len(rows), dtype=bool)
        if decision.direction is not None:
            d = np.asarray(decision.direction, dtype=np.float64)[rows]
            own = np.isfinite(d).all(axis=1)
            ok[own] = separates(w[rows[own]], d[own])
        if not own.all():
            pair, side = best_pairs(w[rows[~own]])
            ok[~own] = pair_separates(w[rows[~own]], pair, side)
        _count(ok, own)
        exact[rows[~ok]] = True
    if exact.any():
        float_answer = out.copy()
        out[exact] = positively_spans(w[exact])
        TALLY["overruled"] += int((exact & ~band & (float_answer != out)).sum())
    return out


def _count(ok: np.ndarray, own: np.ndarray) -> None:
    TALLY["native"] += int((ok & own).sum())
    TALLY["chosen"] += int((ok & ~own).sum())
    TALLY["exact"] += int((~ok).sum())


def blockwise(
    fn: Callable[[np.ndarray], FloatDecision],
    fans: Fans,
    triples: np.ndarray,
    block: int = BLOCK,
) -> np.ndarray:
    """Apply ``fn((k, 6, 3) raw wrenches) -> FloatDecision`` to the batch in blocks of
    ``block`` triples; each block is ``settled``: unsure rows and rows whose certificate
    fails get the exact sign, the others their certified float answer.

    Each triple's six wrenches are first scaled by one power of two to a largest component
    in [1/2, 1) (:func:`fcgrasp.scaling.normalised_rows`: exact, no sign changes), so that
    no float method overflows or meets its absolute tolerances at the wrong scale; a set
    whose range forbids an exact scaling (over ~2**1021) is not given to the float method
    at all but decided by the exact sign."""
    t = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    out = np.zeros(len(t), dtype=bool)
    for s in range(0, len(t), block):
        w, fine = normalised_rows(triple_wrenches(fans, t[s : s + block]))
        if fine.all():
            out[s : s + block] = settled(w, fn(w))
            continue
        part = np.zeros(len(w), dtype=bool)
        if fine.any():
            part[fine] = settled(w[fine], fn(w[fine]))
        part[~fine] = positively_spans(w[~fine])
        out[s : s + block] = part
    return out


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The 2-D cross product ``a_x b_y - a_y b_x`` of (..., 2+) vectors, in float (an exact
    sign is ``fcgrasp.predicates.orient2d``'s)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def in_band(margin: np.ndarray, band: float | np.ndarray) -> np.ndarray:
    """Rows whose float margin is within ``band`` of the threshold 0 (NaN counts as in)."""
    m = np.asarray(margin, dtype=np.float64)
    return ~(np.abs(m) > band)


def scale_of(w: np.ndarray) -> np.ndarray:
    """Per-set magnitude of (K, m, 3) wrenches: the largest Euclidean norm, (K,), never 0."""
    s = np.sqrt((w * w).sum(axis=-1)).max(axis=-1)
    return np.where(s > 0, s, 1.0)


def contact_points(w: np.ndarray) -> np.ndarray:
    """(K, 2c, 3) wrenches (edge pairs l, r per contact) -> (K, c, 2) contact points.

    Solves ``tau = x f_y - y f_x`` for both edges of each contact (independent edges).
    """
    lft, rgt = w[:, 0::2], w[:, 1::2]
    d = cross2(lft, rgt)
    d = np.where(d != 0, d, np.nan)
    x = (lft[..., 0] * rgt[..., 2] - rgt[..., 0] * lft[..., 2]) / d
    y = (lft[..., 1] * rgt[..., 2] - rgt[..., 1] * lft[..., 2]) / d
    return np.stack([x, y], axis=-1)


def _centroid_shear(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, 6, 3) raw wrenches -> (the centroid c (K, 2) of the triple's contact points, the
    sheared torques ``tau - c x f`` (K, 6))."""
    pts = contact_points(w)  # (K, 3, 2), NaN where a contact's edges are dependent
    known = np.isfinite(pts).all(axis=-1)
    count = np.maximum(known.sum(axis=1), 1)[:, None]
    c = np.where(known[..., None], pts, 0.0).sum(axis=1) / count  # (K, 2); 0 if none known
    return c, w[..., 2] - (c[:, None, 0] * w[..., 1] - c[:, None, 1] * w[..., 0])


def conditioned(w: np.ndarray) -> np.ndarray:
    """(K, 6, 3) wrenches re-expressed as the float methods' authors set them up.

    Torques are taken about the centroid of the three contacts (grasp papers usually take
    them about the object's centre; fcgrasp's fans carry them about the frame origin),
    then divided by a characteristic length (``torque_normalised``). The first is the shear
    ``(f, tau) -> (f, tau - c x f)`` of determinant 1, the second a positive scaling of one
    axis: neither changes force closure, both keep a far frame origin from ruining floats.
    """
    return _with_torque(w, _centroid_shear(w)[1])


def _with_torque(w: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """w with torques tau, ``torque_normalised``, and the whole set scaled by a power of
    two to a largest component in [1/2, 1): the methods' absolute tolerances (HiGHS's,
    GJK's squared norms) then meet every set at one scale."""
    out = w.copy()
    out[..., 2] = tau
    return normalised_rows(torque_normalised(out))[0]


# Rounding of the conditioning, times this, widens a band (``band_for``): the float methods'
# margins were measured to move by about 1x the conditioning's relative error.
ROUNDING_HEADROOM = 1e3


def band_for(w: np.ndarray, band: float) -> np.ndarray:
    """(K, 6, 3) raw wrenches -> (K,) band: ``band``, or wider where the conditioning's own
    rounding could move a margin by more.

    The shear ``tau - c x f`` cancels: with the frame origin far from the contacts, |tau|
    and |c x f| are large and their difference small, and each conditioned torque carries
    an absolute error of a few ulps of ``|tau| + |c||f|``. Relative to the conditioned
    set's scale that is ``delta = 4 eps max(|tau| + |c||f|) / max|tau - c x f|`` (or over
    max |f| when no torque is left: then nothing is scaled). The band returned is
    ``max(band, ROUNDING_HEADROOM * delta)``: for a frame origin within about 1e6 of the
    object's size it is ``band`` itself.
    """
    return _band(w, *_centroid_shear(w), band)


def conditioned_with_band(w: np.ndarray, band: float) -> tuple[np.ndarray, np.ndarray]:
    """(K, 6, 3) raw wrenches -> (``conditioned(w)``, ``band_for(w, band)``), the shear
    computed once for both."""
    cond = condition(w, band)
    return cond.w, cond.band


class Conditioned(NamedTuple):
    """A batch ``conditioned`` for a float method, with what maps its answers back.

    w: (K, 6, 3) conditioned wrenches; band: (K,) ``band_for``; centroid: (K, 2) the
    torque origin c; length: (K,) the characteristic length L of ``torque_normalised``.
    """

    w: np.ndarray
    band: np.ndarray
    centroid: np.ndarray
    length: np.ndarray

    def raw_direction(self, u: np.ndarray) -> np.ndarray:
        """(K, 3) directions u in the conditioned space -> (K, 3) directions c in the raw
        space with ``c . w = u . w'`` up to a positive factor per row, w' the conditioned
        image of w: a separating direction found on the conditioned set, to be checked
        exactly on the raw wrenches (the conditioning is linear: w' = 2^k (f_x, f_y,
        (tau - c_x f_y + c_y f_x) / L))."""
        u = np.asarray(u, dtype=np.float64)
        cx, cy = self.centroid[:, 0], self.centroid[:, 1]
        big = self.length >= 1  # divide by L, else multiply by it: keeps c finite
        inv = np.where(big, 1.0 / self.length, 1.0)
        mul = np.where(big, 1.0, self.length)
        return np.stack(
            [
                u[:, 0] * mul + u[:, 2] * cy * inv,
                u[:, 1] * mul - u[:, 2] * cx * inv,
                u[:, 2] * inv,
            ],
            axis=1,
        )


def condition(w: np.ndarray, band: float) -> Conditioned:
    """(K, 6, 3) raw wrenches -> their ``Conditioned`` batch, with ``band_for(w, band)``."""
    c, tau_c = _centroid_shear(w)
    out = w.copy()
    out[..., 2] = tau_c
    length = characteristic_length(out)
    out[..., 2] /= length[:, None]
    return Conditioned(normalised_rows(out)[0], _band(w, c, tau_c, band), c, length)


def _band(w: np.ndarray, c: np.ndarray, tau_c: np.ndarray, band: float) -> np.ndarray:
    f = np.sqrt((w[..., :2] ** 2).sum(axis=-1))  # (K, 6)
    reach = (np.abs(w[..., 2]) + np.sqrt((c * c).sum(axis=-1))[:, None] * f).max(axis=-1)
    left = np.abs(tau_c).max(axis=-1)
    denom = np.where(left > 0, left, f.max(axis=-1))
    delta = 4 * np.finfo(np.float64).eps * reach / np.where(denom > 0, denom, 1.0)
    return np.maximum(band, ROUNDING_HEADROOM * delta)


def torque_normalised(w: np.ndarray) -> np.ndarray:
    """(K, m, 3) wrenches with torque divided by a characteristic length per set.

    L = max |tau| / max |f| makes forces and torques of one magnitude, as users of
    distance-based tests do; a positive scaling of one axis never changes force closure.
    """
    out = w.copy()
    out[..., 2] /= characteristic_length(w)[:, None]
    return out


def characteristic_length(w: np.ndarray) -> np.ndarray:
    """(K, m, 3) wrenches -> (K,) L = max |tau| / max |f| (1 where either is 0)."""
    f = np.sqrt((w[..., :2] ** 2).sum(axis=-1)).max(axis=-1)
    t = np.abs(w[..., 2]).max(axis=-1)
    return np.where((f > 0) & (t > 0), t / np.where(f > 0, f, 1.0), 1.0)
