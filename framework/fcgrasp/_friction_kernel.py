"""Compiled (numba) candidate angles of :mod:`fcgrasp.friction`: the same constructions as
its numpy path (pair angles, rotated closed-form cubic roots with two Newton steps), triple
by triple with every intermediate in registers. Candidates only: no closure decision is
made here (the exact oracle makes them). Cached next to this module (``cache=True``).
"""

from __future__ import annotations

import numpy as np

from .jit import kernel

HALF_PI = np.pi / 2
_ROT_ANGLES = np.array([0.0, np.pi / 4, np.pi / 2, 3 * np.pi / 4])
_PAIRS = np.array([[0, 1], [0, 2], [1, 0], [1, 2], [2, 0], [2, 1]], dtype=np.int64)


@kernel(nogil=True, error_model="numpy")
def _det(x, y, z):  # pragma: no cover - compiled
    return (
        x[0] * (y[1] * z[2] - y[2] * z[1])
        + x[1] * (y[2] * z[0] - y[0] * z[2])
        + x[2] * (y[0] * z[1] - y[1] * z[0])
    )


@kernel(nogil=True, error_model="numpy")
def _clip(v):  # pragma: no cover - compiled
    if not np.isfinite(v):
        return HALF_PI
    return min(max(v, 0.0), HALF_PI)


@kernel(nogil=True, error_model="numpy")
def candidates(points, normals, rot, out):  # pragma: no cover - compiled
    """points, normals (K, 3, 2); rot (4, 4, 4) rotation matrices; out (K, 24): sorted."""
    a = np.empty((3, 3))
    b = np.empty((3, 3))
    c = np.empty(4)
    d = np.empty(4)
    x = np.empty(4)
    h = 2.0**-1.5
    for g in range(points.shape[0]):
        row = out[g]
        row[0] = 0.0
        # pair events
        for q in range(6):
            i, j = _PAIRS[q, 0], _PAIRS[q, 1]
            dx = points[g, i, 0] - points[g, j, 0]
            dy = points[g, i, 1] - points[g, j, 1]
            nx, ny = normals[g, j, 0], normals[g, j, 1]
            cr = abs(dx * ny - dy * nx)
            dt = abs(dx * nx + dy * ny)
            row[1 + q] = np.arctan2(cr, dt) if (cr > 0 or dt > 0) else HALF_PI
        # the conditioned frame: torque about the centroid over the size
        cx = (points[g, 0, 0] + points[g, 1, 0] + points[g, 2, 0]) / 3
        cy = (points[g, 0, 1] + points[g, 1, 1] + points[g, 2, 1]) / 3
        size = 0.0
        for i in range(3):
            qx, qy = points[g, i, 0] - cx, points[g, i, 1] - cy
            size = max(size, np.sqrt(qx * qx + qy * qy))
        if not size > 0:
            size = 1.0
        for i in range(3):
            qx, qy = (points[g, i, 0] - cx) / size, (points[g, i, 1] - cy) / size
            nn = np.hypot(normals[g, i, 0], normals[g, i, 1])
            nx, ny = normals[g, i, 0] / nn, normals[g, i, 1] / nn
            a[i, 0], a[i, 1], a[i, 2] = nx, ny, qx * ny - qy * nx
            tx, ty = -ny, nx
            b[i, 0], b[i, 1], b[i, 2] = tx, ty, qx * ty - qy * tx
        daaa, dbaa, daba, daab = (
            _det(a[0], a[1], a[2]),
            _det(b[0], a[1], a[2]),
            _det(a[0], b[1], a[2]),
            _det(a[0], a[1], b[2]),
        )
        dbba, dbab, dabb, dbbb = (
            _det(b[0], b[1], a[2]),
            _det(b[0], a[1], b[2]),
            _det(a[0], b[1], b[2]),
            _det(b[0], b[1], b[2]),
        )
        k = 7
        for p in range(4):
            s2 = 1.0 if p < 2 else -1.0
            s3 = 1.0 if p % 2 == 0 else -1.0
            c[0] = daaa
            c[1] = dbaa + s2 * daba + s3 * daab
            c[2] = s2 * dbba + s3 * dbab + s2 * s3 * dabb
            c[3] = s2 * s3 * dbbb
            v0 = abs(c[3])
            v1 = h * abs(c[3] - c[2] + c[1] - c[0])
            v2 = abs(c[0])
            v3 = h * abs(c[0] + c[1] + c[2] + c[3])
            pick = 0
            best = v0
            if v1 > best:
                pick, best = 1, v1
            if v2 > best:
                pick, best = 2, v2
            if v3 > best:
                pick, best = 3, v3
            for i in range(4):
                d[i] = (
                    rot[pick, i, 0] * c[0]
                    + rot[pick, i, 1] * c[1]
                    + rot[pick, i, 2] * c[2]
                    + rot[pick, i, 3] * c[3]
                )
            if not abs(d[3]) > 0:
                for r in range(4):
                    row[k + r] = HALF_PI
                k += 4
                continue
            inv = 1.0 / d[3]
            a2, a1, a0 = d[2] * inv, d[1] * inv, d[0] * inv
            qq = (a2 * a2 - 3 * a1) / 9
            rr = (2 * a2 * a2 * a2 - 9 * a2 * a1 + 27 * a0) / 54
            q3 = qq * qq * qq
            disc = rr * rr - q3
            sq = np.sqrt(max(qq, 0.0))
            shift = a2 / 3
            if disc < 0:
                th = np.arccos(min(max(rr / np.sqrt(q3), -1.0), 1.0)) / 3
                x[0] = -2 * sq * np.cos(th) - shift
                x[1] = -2 * sq * np.cos(th + 2 * np.pi / 3) - shift
                x[2] = -2 * sq * np.cos(th - 2 * np.pi / 3) - shift
            else:
                big = -np.sign(rr) * np.cbrt(abs(rr) + np.sqrt(max(disc, 0.0)))
                x[0] = big + (qq / big if big != 0 else 0.0) - shift
                x[1] = np.nan
                x[2] = np.nan
            x[3] = np.sign(rr) * sq - shift if qq > 0 else np.nan
            for r in range(4):
                xr = x[r]
                for _ in range(2):
                    f = ((xr + a2) * xr + a1) * xr + a0
                    fp = (3 * xr + 2 * a2) * xr + a1
                    if fp != 0:
                        xr = xr - f / fp
                ang = np.arctan(xr) + _ROT_ANGLES[pick]
                ang = ang % np.pi
                ang = min(ang, np.pi - ang)
                row[k + r] = ang
            k += 4
        row[23] = HALF_PI
        for r in range(24):  # clip, then insertion sort (24 values, mostly few distinct)
            v = _clip(row[r])
            j = r
            while j > 0 and row[j - 1] > v:
                row[j] = row[j - 1]
                j -= 1
            row[j] = v
    return out


@kernel(nogil=True, error_model="numpy")
def filtered_signs(points, normals, mu, subsets, bound, signs, sure):  # pragma: no cover
    """Float signs of the 20 edge determinants of each triple at its own mu, and whether
    all are proven (|det| > bound * Perm of the edges' magnitude bounds); the filter of
    :func:`fcgrasp._friction_exact.closure_filtered`, which states the bound's proof.
    points, normals (K, 3, 2); mu (K,); subsets (20, 3); signs (K, 20) int8; sure (K,)."""
    w = np.empty((6, 3))
    m = np.empty((6, 3))
    for g in range(points.shape[0]):
        u = mu[g]
        for c in range(3):
            nx, ny = normals[g, c, 0], normals[g, c, 1]
            x, y = points[g, c, 0], points[g, c, 1]
            mx = abs(nx) + abs(u * ny)
            my = abs(ny) + abs(u * nx)
            for e in range(2):
                s = 1.0 if e == 0 else -1.0
                fx = nx + s * (u * -ny)
                fy = ny + s * (u * nx)
                r = 2 * c + e
                w[r, 0], w[r, 1], w[r, 2] = fx, fy, x * fy - y * fx
                m[r, 0], m[r, 1], m[r, 2] = mx, my, abs(x) * my + abs(y) * mx
        ok = True
        for k in range(subsets.shape[0]):
            i, j, q = subsets[k, 0], subsets[k, 1], subsets[k, 2]
            det = (
                w[i, 0] * (w[j, 1] * w[q, 2] - w[j, 2] * w[q, 1])
                + w[i, 1] * (w[j, 2] * w[q, 0] - w[j, 0] * w[q, 2])
                + w[i, 2] * (w[j, 0] * w[q, 1] - w[j, 1] * w[q, 0])
            )
            perm = (
                m[i, 0] * (m[j, 1] * m[q, 2] + m[j, 2] * m[q, 1])
                + m[i, 1] * (m[j, 2] * m[q, 0] + m[j, 0] * m[q, 2])
                + m[i, 2] * (m[j, 0] * m[q, 1] + m[j, 1] * m[q, 0])
            )
            if not (abs(det) > bound * perm and np.isfinite(perm)):
                ok = False
            signs[g, k] = 1 if det > 0 else (-1 if det < 0 else 0)
        sure[g] = ok
