"""Analytic object outlines: parametric closed curves sampled by arc length.

ellipse, circle, star, superellipse, fourier (a smooth blob) and rounded-rectangle, each a
:class:`ParametricShape`: points lie on the curve itself and normals are exact up to float
rounding (the curve's own tangent turned +90 degrees).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated

import numpy as np
from fcgrasp import InputError, Shape, hookimpl
from fcgrasp.options import Finite, Positive, PositiveInt, Vec2, checked
from pydantic import Field

Curve = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


class ParametricShape(Shape):
    """A counter-clockwise closed curve ``t -> (point, derivative)``, t in [0, 2 pi).

    Arc length is tabulated once on a fine grid (composite Simpson); ``at_arclength``
    inverts the table and evaluates the curve itself, so points lie exactly on the curve
    and normals are the curve's own (the tangent turned +90 degrees, unit length).
    """

    def __init__(self, name: str, curve: Curve, grid: int = 1 << 14) -> None:
        self.name = name
        self._curve = curve
        t = np.linspace(0.0, 2 * np.pi, 2 * grid + 1)
        _, d = curve(t)
        speed = np.hypot(d[:, 0], d[:, 1])
        h = t[1] - t[0]
        pairs = (speed[0:-2:2] + 4 * speed[1:-1:2] + speed[2::2]) * h / 3
        self._t = t[::2]
        self._s = np.concatenate([[0.0], np.cumsum(pairs)])

    def loops(self) -> tuple[np.ndarray, ...]:
        p, _ = self._curve(np.linspace(0, 2 * np.pi, 721)[:-1])
        return (p,)

    @property
    def perimeter(self) -> float:
        return float(self._s[-1])

    def at_arclength(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.mod(np.asarray(s, dtype=np.float64), self.perimeter)
        t = np.interp(s, self._s, self._t)
        p, d = self._curve(t)
        nrm = np.stack([-d[:, 1], d[:, 0]], axis=1)
        return p, nrm / np.hypot(nrm[:, 0], nrm[:, 1])[:, None]


@checked("object")
def ellipse(a: Positive = 1.0, b: Positive = 0.6, center: Vec2 = (0.0, 0.0)) -> Shape:
    """Ellipse with semi-axes a (x) and b (y)."""
    cx, cy = center

    def curve(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c, s = np.cos(t), np.sin(t)
        return np.stack([cx + a * c, cy + b * s], 1), np.stack([-a * s, b * c], 1)

    return ParametricShape("ellipse", curve)


@checked("object")
def circle(r: Positive = 1.0, center: Vec2 = (0.0, 0.0)) -> Shape:
    """Circle of radius r."""
    shape = ellipse(r, r, center)
    shape.name = "circle"
    return shape


Radius = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def polar_shape(name: str, radius: Radius, center: tuple[float, float]) -> ParametricShape:
    """The star-shaped curve ``theta -> center + r(theta) (cos theta, sin theta)``.

    radius returns r (m,) and dr/dtheta (m,); r must stay positive (checked on a fine
    grid), which makes the curve simple and counter-clockwise.
    """
    cx, cy = center
    th = np.linspace(0.0, 2 * np.pi, 1 << 14, endpoint=False)
    r, _ = radius(th)
    if not np.all(np.isfinite(r)) or r.min() <= 0:
        raise InputError(
            f"object {name}: the radius r(theta) must stay positive and finite "
            f"(min {float(np.nanmin(r)):.6g}): the outline would not be a simple closed curve"
        )

    def curve(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r, dr = radius(t)
        c, s = np.cos(t), np.sin(t)
        p = np.stack([cx + r * c, cy + r * s], 1)
        return p, np.stack([dr * c - r * s, dr * s + r * c], 1)

    return ParametricShape(name, curve)


@checked("object")
def star(
    a: Annotated[Finite, Field(ge=0, lt=1)] = 0.3,
    k: PositiveInt = 5,
    r: Positive = 1.0,
    phase: Finite = 0.0,
    center: Vec2 = (0.0, 0.0),
) -> Shape:
    """Star ``r (1 + a cos(k (theta - phase)))``: convex for a < 1 / (1 + k^2), 0 <= a < 1."""

    def radius(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = k * (t - phase)
        return r * (1 + a * np.cos(u)), -r * a * k * np.sin(u)

    return polar_shape("star", radius, center)


@checked("object")
def superellipse(
    a: Positive = 1.0,
    b: Positive = 0.6,
    p: Annotated[Finite, Field(gt=1)] = 4.0,
    center: Vec2 = (0.0, 0.0),
) -> Shape:
    """Lame curve ``|x/a|^p + |y/b|^p = 1``, p > 1 (p = 2: ellipse, large p: a box)."""

    def radius(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c, s = np.cos(t), np.sin(t)
        ac, as_ = np.abs(c) / a, np.abs(s) / b
        g = ac**p + as_**p  # r = g^(-1/p)
        # dg/dt = p (|c|/a)^(p-1) (-sgn(c) s / a) + p (|s|/b)^(p-1) (sgn(s) c / b)
        dg = p * (-(ac ** (p - 1)) * np.sign(c) * s / a + as_ ** (p - 1) * np.sign(s) * c / b)
        r = g ** (-1.0 / p)
        return r, -r / (p * g) * dg

    return polar_shape("superellipse", radius, center)


@checked("object")
def fourier(
    r: Positive = 1.0,
    cos: tuple[Finite, ...] = (),
    sin: tuple[Finite, ...] = (),
    center: Vec2 = (0.0, 0.0),
) -> Shape:
    """A smooth blob ``r(theta) = r + sum_k cos[k-1] cos(k theta) + sin[k-1] sin(k theta)``.

    cos, sin: harmonic amplitudes from k = 1; r(theta) must stay positive.
    """
    ca = np.asarray(cos, dtype=np.float64).reshape(-1)
    sa = np.asarray(sin, dtype=np.float64).reshape(-1)
    m = max(len(ca), len(sa))
    ca, sa = np.pad(ca, (0, m - len(ca))), np.pad(sa, (0, m - len(sa)))
    k = np.arange(1, m + 1, dtype=np.float64)

    def radius(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        kt = np.outer(t, k)
        cs, sn = np.cos(kt), np.sin(kt)
        return r + cs @ ca + sn @ sa, (-sn * k) @ ca + (cs * k) @ sa

    return polar_shape("fourier", radius, center)


@checked("object")
def rounded_rectangle(
    width: Positive = 2.0,
    height: Positive = 1.0,
    radius: Positive = 0.25,
    center: Vec2 = (0.0, 0.0),
) -> Shape:
    """A width x height rectangle with corners rounded to ``radius`` (a stadium when
    2 radius equals the height). The outline is C1: the normal is defined everywhere."""
    if 2 * radius > min(width, height):
        raise InputError(
            f"object rounded-rectangle: radius {radius} exceeds half of min(width, height)"
        )
    cx, cy = center
    hx, hy = width / 2 - radius, height / 2 - radius
    # pieces in counter-clockwise order from the right side's lower end: kind 0 = segment
    # (start, direction), kind 1 = quarter arc (arc centre, start angle)
    arc = np.pi / 2 * radius
    pieces = [
        (2 * hy, 0, (hx + radius, -hy), (0.0, 1.0)),
        (arc, 1, (hx, hy), 0.0),
        (2 * hx, 0, (hx, hy + radius), (-1.0, 0.0)),
        (arc, 1, (-hx, hy), np.pi / 2),
        (2 * hy, 0, (-hx - radius, hy), (0.0, -1.0)),
        (arc, 1, (-hx, -hy), np.pi),
        (2 * hx, 0, (-hx, -hy - radius), (1.0, 0.0)),
        (arc, 1, (hx, -hy), 3 * np.pi / 2),
    ]
    lengths = np.array([pc[0] for pc in pieces])
    ends = np.cumsum(lengths)
    total = float(ends[-1])

    def curve(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # t in [0, 2 pi) maps linearly to arc length, so the speed is total / (2 pi)
        s = np.mod(t, 2 * np.pi) * (total / (2 * np.pi))
        idx = np.minimum(np.searchsorted(ends, s, side="right"), len(pieces) - 1)
        u = s - (ends[idx] - lengths[idx])
        p = np.zeros((len(s), 2))
        d = np.zeros((len(s), 2))
        for i, (_, kind, org, arg) in enumerate(pieces):
            on = idx == i
            if kind == 0:
                p[on] = np.asarray(org) + u[on, None] * np.asarray(arg)
                d[on] = arg
            else:
                ang = arg + u[on] / radius
                p[on] = np.asarray(org) + radius * np.stack([np.cos(ang), np.sin(ang)], 1)
                d[on] = np.stack([-np.sin(ang), np.cos(ang)], 1)
        return p + (cx, cy), d * (total / (2 * np.pi))

    return ParametricShape("rounded-rectangle", curve)


@hookimpl
def register_shapes(register):
    register("ellipse", ellipse, "ellipse with semi-axes a, b")
    register("circle", circle, "circle of radius r")
    register("star", star, "star r (1 + a cos(k theta)), convex for a < 1/(1+k^2)")
    register("superellipse", superellipse, "|x/a|^p + |y/b|^p = 1, p > 1")
    register("fourier", fourier, "smooth blob r(theta) = r + Fourier harmonics (cos, sin)")
    register("rounded-rectangle", rounded_rectangle, "rectangle with rounded corners")
