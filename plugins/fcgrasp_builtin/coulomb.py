"""The ``coulomb`` fan builder (docs/algorithm.md section 1)."""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
from fcgrasp import Contacts, Fans, Friction, hookimpl
from fcgrasp.api import RoundedInputWarning


def coulomb_edges(normals: np.ndarray, friction: Friction) -> tuple[np.ndarray, np.ndarray]:
    """Left and right Coulomb cone edges (n, 2) of inward ``normals`` (n, 2).

    Float mu: unit edges ``cos(a) n^ +- sin(a) t^`` of the normalised normal. "p/q": the
    unnormalised ``q n +- p t`` with ``t = (-n_y, n_x)``, exact for integer normals.
    """
    n = np.asarray(normals, dtype=np.float64)
    if friction.ratio is not None:
        p, q = float(friction.ratio.numerator), float(friction.ratio.denominator)
        t = np.stack([-n[:, 1], n[:, 0]], axis=1)
        return q * n + p * t, q * n - p * t
    nh = n / np.hypot(n[:, 0], n[:, 1])[:, None]
    th = np.stack([-nh[:, 1], nh[:, 0]], axis=1)
    c, s = 1.0 / np.hypot(1.0, friction.mu), friction.mu / np.hypot(1.0, friction.mu)
    return c * nh + s * th, c * nh - s * th


def wrenches_of(points: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """Wrenches (n, 3) ``(f_x, f_y, x f_y - y f_x)`` of forces (n, 2) applied at points (n, 2)."""
    x, y = points[:, 0], points[:, 1]
    return np.stack([forces[:, 0], forces[:, 1], x * forces[:, 1] - y * forces[:, 0]], axis=1)


def coulomb(contacts: Contacts, friction: Friction) -> Fans:
    """Coulomb friction cones: fan i spanned by its left and right edge wrenches.

    With "p/q" and integer points and normals the wrenches are integers, exact in float64
    while they stay below 2**53; past that they are rounded, and a
    :class:`fcgrasp.errors.RoundedInputWarning` says so (docs/algorithm.md section 1).
    """
    fl, fr = coulomb_edges(contacts.normals, friction)
    w = np.stack([wrenches_of(contacts.points, fl), wrenches_of(contacts.points, fr)], axis=1)
    if friction.ratio is not None:
        _warn_if_rounded(contacts, friction.ratio, w)
    return Fans(w, friction=friction, contacts=contacts)


# Integer intermediates below this are exact in float64 whatever the rounding of the bound.
_EXACT_BOUND = 2.0**52


def _warn_if_rounded(contacts: Contacts, ratio: Fraction, w: np.ndarray) -> None:
    """Warn when integer contacts give "p/q" wrenches that float64 did not hold exactly.

    A float bound decides the common case (every intermediate of ``q n +- p t`` and of
    the torque below 2**52: exact); past it the wrenches are recomputed with Python
    integers and compared."""
    pts, nrm = contacts.points, contacts.normals
    if not (np.all(pts == np.round(pts)) and np.all(nrm == np.round(nrm))) or not len(pts):
        return
    p, q = ratio.numerator, ratio.denominator
    force = (p + q) * np.abs(nrm).max()
    if np.abs(pts).max() * force * 2 < _EXACT_BOUND and force < _EXACT_BOUND:
        return
    ip, inrm = pts.astype(object), nrm.astype(object)
    ip = np.vectorize(int, otypes=[object])(ip)
    inrm = np.vectorize(int, otypes=[object])(inrm)
    top = 0
    for k, s in enumerate((1, -1)):
        fx = q * inrm[:, 0] - s * p * inrm[:, 1]
        fy = q * inrm[:, 1] + s * p * inrm[:, 0]
        tau = ip[:, 0] * fy - ip[:, 1] * fx
        exact = np.stack([fx, fy, tau], axis=1)
        wrong = exact != w[:, k].astype(object)
        if wrong.any():
            i = int(np.argmax(wrong.any(axis=1)))
            top = max(abs(v) for v in exact[i])
            break
    if top:
        warnings.warn(
            f"fans: friction '{p}/{q}' with integer contacts gives wrenches up to about "
            f"2^{int(top).bit_length()} (contact {i}), past the 2^53 float64 holds exactly: "
            "the fans are rounded, and the exact enumerators decide the rounded fans",
            RoundedInputWarning,
            stacklevel=2,
        )


@hookimpl
def register_fan_builders(register):
    register("coulomb", coulomb)
