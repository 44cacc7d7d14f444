"""Helpers shared by the baseline testers: gathering a batch's wrenches, chunking, scale,
and the settling of each float method's undecided rows.

None of these decides force closure by a float method; each tester applies its own method
and tolerance. What they share is the rule for a float method's tolerance band: a row whose
float margin lies within ``BAND`` of the method's threshold is not answered by the float
method (a float tolerance answers "not closure" there, measured wrong for origins inside by
up to 1e-9) but by the exact sign (``fcgrasp.closure.positively_spans``) of its raw
wrenches, the way a filtered predicate settles what its filter cannot (docs/testers.md,
"Tolerance bands").
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from fcgrasp import Fans
from fcgrasp.api import normalised_rows, positively_spans

# Triples per vectorised block: bounds each tester's temporaries to a few tens of MB.
BLOCK = 4096


def triple_wrenches(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """The six edge wrenches of each triple: (K, 6, 3), rows i_l, i_r, j_l, j_r, k_l, k_r."""
    t = np.asarray(triples, dtype=np.int64).reshape(-1, 3)
    return fans.wrenches[t].reshape(-1, 6, 3)


class FloatDecision(NamedTuple):
    """A float method's answer for a batch of wrench sets, and where it cannot give one.

    closure: (k,) bool, the float method's answer (margin above its tolerance).
    unsure: (k,) bool, rows whose margin lies within the method's band of its threshold;
        their ``closure`` is not used (``settled`` decides them exactly).
    """

    closure: np.ndarray
    unsure: np.ndarray


def settled(w: np.ndarray, decision: FloatDecision) -> np.ndarray:
    """(k, 6, 3) raw wrenches and their float decision -> (k,) bool force closure.

    Rows the float method is unsure of get the exact sign of their raw wrenches (never of
    the conditioned ones, whose rounding may move the origin across the boundary).
    """
    out = np.array(decision.closure, dtype=bool)
    unsure = np.asarray(decision.unsure, dtype=bool)
    if unsure.any():
        out[unsure] = positively_spans(w[unsure])
    return out


def blockwise(
    fn: Callable[[np.ndarray], FloatDecision],
    fans: Fans,
    triples: np.ndarray,
    block: int = BLOCK,
) -> np.ndarray:
    """Apply ``fn((k, 6, 3) raw wrenches) -> FloatDecision`` to the batch in blocks of
    ``block`` triples; each block's unsure rows are ``settled`` exactly.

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
    c, tau_c = _centroid_shear(w)
    return _with_torque(w, tau_c), _band(w, c, tau_c, band)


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
    f = np.sqrt((w[..., :2] ** 2).sum(axis=-1)).max(axis=-1)
    t = np.abs(w[..., 2]).max(axis=-1)
    length = np.where((f > 0) & (t > 0), t / np.where(f > 0, f, 1.0), 1.0)
    out = w.copy()
    out[..., 2] /= length[:, None]
    return out
