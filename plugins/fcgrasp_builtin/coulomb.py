"""The ``coulomb`` fan builder (docs/algorithm.md section 1)."""

from __future__ import annotations

import numpy as np
from fcgrasp import Contacts, Fans, Friction, hookimpl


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
    """Coulomb friction cones: fan i spanned by its left and right edge wrenches."""
    fl, fr = coulomb_edges(contacts.normals, friction)
    w = np.stack([wrenches_of(contacts.points, fl), wrenches_of(contacts.points, fr)], axis=1)
    return Fans(w, friction=friction, contacts=contacts)


@hookimpl
def register_fan_builders(register):
    register("coulomb", coulomb)
