"""The immutable data types passed between pipeline stages.

Every array is float64 or int64 (grasp triples: the compact index dtype of
:func:`index_dtype`), C-contiguous and read-only once a value is built; constructors
validate shapes and values and raise :class:`~fcgrasp.errors.InputError` naming the
offending index.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from types import MappingProxyType
from typing import Any

import numpy as np

from .errors import InputError
from .triples import unique_rows

__all__ = ["Friction", "Contacts", "Fans", "Grasps", "RunResult", "index_dtype", "to_frame"]


def _frozen(a: Any, dtype: Any, name: str, shape_tail: tuple[int, ...]) -> np.ndarray:
    arr = np.array(a, dtype=dtype, copy=True, order="C")
    if arr.ndim != 1 + len(shape_tail) or tuple(arr.shape[1:]) != shape_tail:
        want = "(n, " + ", ".join(map(str, shape_tail)) + ")" if shape_tail else "(n,)"
        raise InputError(f"{name}: expected an array of shape {want}, got {arr.shape}")
    arr.setflags(write=False)
    return arr


def _check_finite(arr: np.ndarray, name: str) -> None:
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = int(np.argwhere(bad.reshape(arr.shape[0], -1).any(axis=1))[0, 0])
        raise InputError(f"{name}[{idx}] is not finite: {arr[idx].tolist()}")


LARGE_MU = 1.5  # above this, a bare mu is more likely an angle in degrees (a warning says so)


@dataclass(frozen=True)
class Friction:
    """Coulomb friction: ``mu = tan(alpha)``, exact as ``ratio = p/q`` when given as "p/q".

    ``text`` is the spec as the user wrote it (a float or a "p/q" string).
    """

    mu: float
    ratio: Fraction | None = None
    text: str = ""

    @classmethod
    def parse(cls, spec: float | int | str | Mapping[str, Any] | Friction) -> Friction:
        """Parse ``0.2``, ``"0.2"``, ``"1120/6351"`` or a cone half-angle in degrees,
        ``"10deg"`` or ``{"degrees": 10}``; friction must be positive and finite.

        An angle gives the float ``mu = tan(radians(angle))`` (no exact ratio: give "p/q"
        for that); its ``text`` is ``"10deg"``.

        >>> Friction.parse("1120/6351").ratio
        Fraction(1120, 6351)
        >>> round(Friction.parse("10deg").half_angle_degrees, 12)
        10.0
        """
        if isinstance(spec, Friction):
            return spec
        if isinstance(spec, Mapping):
            if set(spec) != {"degrees"}:
                raise InputError(
                    f"friction: a mapping must be {{degrees: ANGLE}}, got keys {sorted(spec)}"
                )
            return cls._degrees(spec["degrees"], spec)
        if isinstance(spec, str) and spec.strip().lower().endswith(("deg", "°")):
            number = spec.strip().lower().removesuffix("deg").removesuffix("°").strip()
            try:
                angle = float(number)
            except ValueError:
                raise InputError(f"friction: {spec!r} is not an angle like '10deg'") from None
            return cls._degrees(angle, spec)
        if isinstance(spec, bool | np.bool_):
            raise InputError(f"friction: expected a number or 'p/q', got {spec!r}")
        if isinstance(spec, str):
            s = spec.strip()
            if "/" in s:
                p, _, q = s.partition("/")
                try:
                    pi, qi = int(p), int(q)
                except ValueError:
                    raise InputError(
                        f"friction: {spec!r} is not 'p/q' with integers p and q"
                    ) from None
                if pi <= 0 or qi <= 0:
                    raise InputError(f"friction: {spec!r} needs p > 0 and q > 0")
                return cls(mu=pi / qi, ratio=Fraction(pi, qi), text=s)
            try:
                mu = float(s)
            except ValueError:
                raise InputError(f"friction: {spec!r} is neither a number nor 'p/q'") from None
        elif isinstance(spec, Fraction):
            if spec <= 0:
                raise InputError(f"friction: mu must be positive, got {spec}")
            return cls(mu=float(spec), ratio=spec, text=f"{spec.numerator}/{spec.denominator}")
        elif isinstance(spec, numbers.Real):  # int, float and numpy's integer/float scalars
            if isinstance(spec, np.floating) and np.finfo(spec.dtype).bits > 64:
                raise InputError(
                    f"friction: {spec.dtype} does not fit float64 exactly; give 'p/q' or a float"
                )
            mu = float(spec)  # exact for float16/32/64
            if type(spec) not in (int, float):
                spec = mu
        else:
            raise InputError(f"friction: expected a number or 'p/q', got {type(spec).__name__}")
        if not np.isfinite(mu) or mu <= 0:
            raise InputError(f"friction: mu must be positive and finite, got {spec!r}")
        return cls(mu=mu, ratio=None, text=str(spec))

    @classmethod
    def _degrees(cls, angle: Any, spec: Any) -> Friction:
        """The friction of a cone half-angle ``angle`` in degrees, 0 < angle < 90."""
        if isinstance(angle, bool) or not isinstance(angle, numbers.Real):
            raise InputError(f"friction: degrees must be a number, got {angle!r}")
        a = float(angle)
        if not (0 < a < 90):
            raise InputError(
                f"friction: the cone half-angle must be > 0 and < 90 degrees, got {spec!r}"
            )
        return cls(mu=float(np.tan(np.radians(a))), ratio=None, text=f"{a:g}deg")

    def large_mu_warning(self) -> str | None:
        """The warning for a bare mu above 1.5 (a cone half-angle above 56 degrees): users of
        this field often mean the angle in degrees. None for an angle, a ratio, or mu <= 1.5."""
        if self.mu <= LARGE_MU or self.text.endswith("deg") or "/" in self.text:
            return None
        return (
            f"mu = {self.text} is a friction cone half-angle of "
            f"{self.half_angle_degrees:.1f} degrees; for a half-angle of {self.text} degrees "
            f"write {self.text}deg (or {{degrees: {self.text}}})"
        )

    @property
    def half_angle_degrees(self) -> float:
        return float(np.degrees(np.arctan(self.mu)))


@dataclass(frozen=True)
class Contacts:
    """n contact points on an object's boundary.

    points:  (n, 2) float64, positions.
    normals: (n, 2) float64, inward normals (the direction a finger pushes), kept exactly
             as given (never normalised, so integer normals stay exact); non-zero.
    outline: optional tuple of (m, 2) float64 closed polylines for display and for
             object-relative metrics; the first loop is the outer boundary, the rest holes.
    meta:    free-form description of the source (object name, sampler, ...).
    loop:    optional (n,) int64: the boundary loop each contact lies on (0 the outer
             boundary, then the holes, as in ``outline``).
    order:   optional (n,) int64: each contact's position along its loop, 0..m-1 over the m
             contacts of that loop, in the loop's direction (material on the left); the last
             and the first are neighbours. Given together with ``loop`` or not at all.
    """

    points: np.ndarray
    normals: np.ndarray
    outline: tuple[np.ndarray, ...] | None = None
    meta: Mapping[str, Any] = field(default_factory=dict)
    loop: np.ndarray | None = None
    order: np.ndarray | None = None

    def __post_init__(self) -> None:
        pts = _frozen(self.points, np.float64, "points", (2,))
        nrm = _frozen(self.normals, np.float64, "normals", (2,))
        if pts.shape != nrm.shape:
            raise InputError(f"points {pts.shape} and normals {nrm.shape} differ in length")
        _check_finite(pts, "points")
        _check_finite(nrm, "normals")
        zero = ~np.any(nrm != 0, axis=1)
        if zero.any():
            raise InputError(f"normals[{int(np.argmax(zero))}] is zero")
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "normals", nrm)
        if self.outline is not None:
            loops = tuple(_frozen(loop, np.float64, "outline loop", (2,)) for loop in self.outline)
            for k, loop in enumerate(loops):
                _check_finite(loop, f"outline[{k}]")
            object.__setattr__(self, "outline", loops)
        object.__setattr__(self, "meta", MappingProxyType(dict(self.meta)))
        if (self.loop is None) != (self.order is None):
            raise InputError("loop and order: give both (each contact's loop and position) or none")
        if self.loop is not None:
            lp, od = _loop_order(self.loop, self.order, len(pts))
            object.__setattr__(self, "loop", lp)
            object.__setattr__(self, "order", od)

    def __len__(self) -> int:
        return int(self.points.shape[0])


def _loop_order(loop: Any, order: Any, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Validated read-only loop and order arrays: within each loop, order is 0..m-1."""
    out = []
    for name, a in (("loop", loop), ("order", order)):
        arr = np.asarray(a)
        if arr.shape != (n,) or (n and not np.issubdtype(arr.dtype, np.integer)):
            raise InputError(f"{name}: expected ({n},) integers, got {arr.dtype} {arr.shape}")
        arr = np.array(arr, dtype=np.int64, copy=True)
        if n and arr.min() < 0:
            raise InputError(f"{name}[{int(np.argmin(arr))}] is negative")
        arr.setflags(write=False)
        out.append(arr)
    lp, od = out
    if n:
        key = np.lexsort((od, lp))
        sl, so = lp[key], od[key]
        first = np.r_[True, sl[1:] != sl[:-1]]
        start = np.maximum.accumulate(np.where(first, np.arange(n), 0))
        bad = so != np.arange(n) - start
        if bad.any():
            i = int(key[np.argmax(bad)])
            raise InputError(
                f"order[{i}] = {int(od[i])}: the orders of loop {int(lp[i])}'s contacts must be "
                "0, 1, ..., m-1, each once"
            )
    return lp, od


@dataclass(frozen=True)
class Fans:
    """The contact wrench fans: ``F_i = SPAN+(wrenches[i, 0], wrenches[i, 1])``.

    wrenches: (n, 2, 3) float64, index 0 = left edge l, 1 = right edge r; a wrench is
              (f_x, f_y, x f_y - y f_x), torque about the frame origin.
    friction: the friction the fans were built with.
    contacts: the contacts they were built from (None when built from raw wrenches).
    """

    wrenches: np.ndarray
    friction: Friction | None = None
    contacts: Contacts | None = None

    def __post_init__(self) -> None:
        w = np.array(self.wrenches, dtype=np.float64, copy=True, order="C")
        if w.ndim != 3 or w.shape[1:] != (2, 3):
            raise InputError(f"wrenches: expected shape (n, 2, 3), got {w.shape}")
        bad = ~np.isfinite(w).reshape(w.shape[0], 6).all(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise InputError(f"wrenches[{i}] is not finite: {w[i].tolist()}")
        w.setflags(write=False)
        object.__setattr__(self, "wrenches", w)
        if self.contacts is not None and len(self.contacts) != w.shape[0]:
            raise InputError(f"{len(self.contacts)} contacts but {w.shape[0]} fans")

    def __len__(self) -> int:
        return int(self.wrenches.shape[0])


def index_dtype(n: int) -> np.dtype:
    """The smallest signed integer dtype holding every contact index of range(n).

    int16 up to n = 2**15, then int32, then int64. Signed (not uint8 / uint16) so that
    differences and comparisons of indices never wrap; it is still a quarter of int64 for
    every n a planar grasp set can have in memory. Index arithmetic that may exceed n
    (``2 * i + 1``, ``i * n + j``) should cast to int64 first.

    >>> index_dtype(100), index_dtype(2**15 + 1), index_dtype(2**31 + 1)
    (dtype('int16'), dtype('int32'), dtype('int64'))
    """
    for dt in (np.int16, np.int32):
        if n - 1 <= np.iinfo(dt).max:
            return np.dtype(dt)
    return np.dtype(np.int64)


def check_indices(t: np.ndarray, n: int | None) -> None:
    """Raise InputError naming the first row of the (K, 3) integers ``t`` with an index
    outside ``0..n-1`` (or a negative one when ``n`` is None); one message for every caller."""
    if not len(t):
        return
    bad = (t < 0).any(axis=1)
    if n is not None:
        bad |= (t >= n).any(axis=1)
    if bad.any():
        r = int(np.argmax(bad))
        where = f"outside 0..{n - 1}" if n is not None else "below 0"
        raise InputError(f"triples[{r}] = {t[r].tolist()} has an index {where}")


def query_triples(triples: Any, n: int) -> np.ndarray:
    """The (K, 3) contact triples of a single query (``test_grasps``, ``critical_friction``)
    as int64, in any order: each row three distinct indices of ``0..n-1``. Raise InputError
    naming the first bad row; one check for every caller."""
    t = np.asarray(triples)
    if t.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    if t.ndim != 2 or t.shape[1] != 3 or not np.issubdtype(t.dtype, np.integer):
        raise InputError(f"triples: expected (K, 3) integers, got {t.dtype} {t.shape}")
    t = t.astype(np.int64)
    check_indices(t, n)
    same = (t[:, 0] == t[:, 1]) | (t[:, 1] == t[:, 2]) | (t[:, 0] == t[:, 2])
    if same.any():
        raise InputError(f"triples[{int(np.argmax(same))}] repeats a contact")
    return t


# From this many rows on, one compiled pass checks them (the numpy checks below build
# several (K,) temporaries: seconds and about a gigabyte at K = 1.6e8).
_COMPILED_CHECK_ROWS = 1 << 16
_COMPILED_DTYPES = (np.dtype(np.int16), np.dtype(np.int32), np.dtype(np.int64))


def _as_triples(triples: Any, n: int | None) -> tuple[np.ndarray, bool]:
    """The rows as a contiguous array of the index dtype, and whether they are already
    known to be unique and sorted (checked by the compiled pass)."""
    t = np.asarray(triples)
    if t.size == 0:
        t = np.zeros((0, 3), dtype=np.int64)
    if t.ndim != 2 or t.shape[1] != 3:
        raise InputError(f"triples: expected shape (K, 3), got {t.shape}")
    if not np.issubdtype(t.dtype, np.integer):
        raise InputError(f"triples: expected integers, got {t.dtype}")
    if len(t) >= _COMPILED_CHECK_ROWS and t.dtype in _COMPILED_DTYPES:
        from ._rows_kernel import rows_are_sorted_triples  # compiled only for large sets

        c = np.ascontiguousarray(t)
        if rows_are_sorted_triples(c, n):  # else the checks below name what is wrong
            top = n if n is not None else int(c[:, 2].max()) + 1
            return np.ascontiguousarray(c, dtype=index_dtype(top)), True
    check_indices(t, n)
    top = n if n is not None else (int(t[:, 2].max()) + 1 if len(t) else 1)
    t = np.ascontiguousarray(t, dtype=index_dtype(top))
    if len(t):
        if not (np.all(t[:, 0] < t[:, 1]) and np.all(t[:, 1] < t[:, 2])):
            k = int(np.argmax(~((t[:, 0] < t[:, 1]) & (t[:, 1] < t[:, 2]))))
            raise InputError(f"triples[{k}] = {t[k].tolist()} is not i < j < k")
    return t, False


def _is_strictly_lexsorted(t: np.ndarray) -> bool:
    if len(t) < 2:
        return True
    a, b = t[:-1], t[1:]
    lt = (a[:, 0] < b[:, 0]) | (
        (a[:, 0] == b[:, 0]) & ((a[:, 1] < b[:, 1]) | ((a[:, 1] == b[:, 1]) & (a[:, 2] < b[:, 2])))
    )
    return bool(lt.all())


@dataclass(frozen=True)
class Grasps:
    """A set of three-finger grasps.

    triples: (K, 3) integers of :func:`index_dtype` (int16 up to 32768 contacts), each row
             i < j < k, rows unique and lexicographically sorted.
    n:       number of contacts the indices refer to (None if unknown).
    scores:  optional (K,) float64, a ranking score per row (higher is better).
    pairs:   optional (P, 2) int64 two-finger force-closure pairs i < j (sorted, unique);
             every triple holding such a pair is force closure.
    stats:   per-run statistics (counts, times per phase, ...), read-only.
    proven:  every triple is known to be force closure, decided exactly. Only the built-in
             exact enumerators set it (:func:`fcgrasp.enumerate_grasps` clears it on any
             other enumerator's result); metrics gated by the exact oracle then skip
             re-deciding closure. It does not survive a log (a read run is checked again).
    """

    triples: np.ndarray
    n: int | None = None
    scores: np.ndarray | None = None
    pairs: np.ndarray | None = None
    stats: Mapping[str, Any] = field(default_factory=dict)
    proven: bool = False

    def __post_init__(self) -> None:
        t, checked = _as_triples(self.triples, self.n)
        if not checked and not _is_strictly_lexsorted(t):
            raise InputError("triples: rows must be unique and lexicographically sorted")
        t.setflags(write=False)
        object.__setattr__(self, "triples", t)
        if self.scores is not None:
            s = np.array(self.scores, dtype=np.float64, copy=True)
            if s.shape != (len(t),):
                raise InputError(f"scores: expected shape ({len(t)},), got {s.shape}")
            s.setflags(write=False)
            object.__setattr__(self, "scores", s)
        if self.pairs is not None:
            p = np.array(self.pairs, dtype=np.int64, copy=True).reshape(-1, 2)
            if len(p) and not np.all(p[:, 0] < p[:, 1]):
                raise InputError("pairs: each row must be i < j")
            p.setflags(write=False)
            object.__setattr__(self, "pairs", p)
        object.__setattr__(self, "stats", MappingProxyType(dict(self.stats)))

    @classmethod
    def from_rows(cls, rows: Any, n: int | None = None, **kw: Any) -> Grasps:
        """Build from any (K, 3) integer rows: each row sorted, duplicates dropped."""
        r = np.asarray(rows, dtype=np.int64).reshape(-1, 3)
        return cls(unique_rows(np.sort(r, axis=1)), n=n, **kw)

    def __len__(self) -> int:
        return int(self.triples.shape[0])

    def replace(self, **changes: Any) -> Grasps:
        kw = dict(
            triples=self.triples,
            n=self.n,
            scores=self.scores,
            pairs=self.pairs,
            stats=self.stats,
            proven=self.proven,
        )
        kw.update(changes)
        return Grasps(**kw)


def to_frame(frame: np.ndarray, points: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, ...]:
    """Plane points (m, 2) and unit normals (m, 2) in the 3-D frame of ``frame`` (4x4, see
    ``Shape.frame``): points (m, 3) and unit normals (m, 3).

    >>> import numpy as np
    >>> frame = np.eye(4)[[0, 2, 1, 3]]
    >>> pts, nrm = to_frame(frame, np.array([[1.0, 2.0]]), np.array([[0.0, 1.0]]))
    >>> pts.tolist(), nrm.tolist()
    ([[1.0, 0.0, 2.0]], [[0.0, 0.0, 1.0]])
    """
    frame = np.asarray(frame, dtype=np.float64)
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    n = np.asarray(normals, dtype=np.float64).reshape(-1, 2)
    p3 = p @ frame[:3, :2].T + frame[:3, 3]
    n3 = n @ frame[:3, :2].T
    return p3, n3 / np.linalg.norm(n3, axis=1, keepdims=True)


@dataclass(frozen=True)
class RunResult:
    """Everything one pipeline run produced.

    top:     (k,) int64 row indices into ``grasps.triples`` of the best grasps, best first.
    timings: seconds per stage, in run order.
    """

    config: Mapping[str, Any]
    contacts: Contacts
    fans: Fans
    grasps: Grasps
    top: np.ndarray
    timings: Mapping[str, float]
    log_path: str | None = None
    #: how the object stage made the outline (``Shape.notes``: bodies, repairs)
    object_notes: tuple[str, ...] = ()
    #: every file the plugins wrote for this run (what their run-event hooks returned)
    files: tuple[str, ...] = ()
    #: run-event hooks that raised after the result existed, one line each naming the plugin
    failures: tuple[str, ...] = ()
    #: the object's 3-D frame (``Shape.frame``: plane point (x, y, 0, 1) -> mesh frame, 4x4)
    #: for a mesh section or silhouette; None for a planar object
    frame: np.ndarray | None = None
    #: a silhouette's approach direction in the mesh frame (``Shape.approach``), else None
    approach: np.ndarray | None = None
    #: for an object cut at several heights (``Shape.cuts``): each cut's height along the
    #: plane normal and its frame (``frame`` is the first's); empty for one outline. The
    #: contacts are the cuts' in cut order, ``contacts.meta["cut_counts"]`` of each
    cut_heights: tuple[float, ...] = ()
    cut_frames: tuple[np.ndarray, ...] = ()

    def contact_cuts(self) -> np.ndarray | None:
        """The cut (n,) int64 of every contact, for an object cut at several heights (the
        grasps of a run are each within one cut); None for one outline."""
        counts = self.contacts.meta.get("cut_counts")
        if not self.cut_heights or counts is None:
            return None
        return np.repeat(np.arange(len(counts), dtype=np.int64), np.asarray(counts, np.int64))

    def top_cuts(self) -> list[int] | None:
        """The cut of each top grasp (best first), or None for one outline."""
        cut = self.contact_cuts()
        if cut is None:
            return None
        rows = self.grasps.triples[np.asarray(self.top, dtype=np.int64)]
        return [int(cut[int(row[0])]) for row in rows]

    def contacts_3d(self) -> tuple[np.ndarray, np.ndarray]:
        """Every contact's point (n, 3) and unit inward normal (n, 3) in the mesh frame
        (``frame``, or each contact's cut's frame), so that a robot can use a grasp;
        ValueError for a planar object."""
        if self.frame is None:
            raise ValueError("the object is planar: its run has no 3-D frame")
        cut = self.contact_cuts()
        if cut is None:
            return to_frame(self.frame, self.contacts.points, self.contacts.normals)
        p3, n3 = np.zeros((len(cut), 3)), np.zeros((len(cut), 3))
        for k, frame in enumerate(self.cut_frames):
            at = cut == k
            p3[at], n3[at] = to_frame(frame, self.contacts.points[at], self.contacts.normals[at])
        return p3, n3

    def top_3d(self) -> list[list[dict[str, Any]]]:
        """The top grasps (best first), each as its three contacts in the mesh frame:
        ``{"contact": i, "point": [x, y, z], "normal": [nx, ny, nz]}``; with ``approach``
        for a silhouette and ``cut`` (the cut's index) for an object cut at several
        heights. Empty for a planar object (no ``frame``)."""
        if self.frame is None:
            return []
        p3, n3 = self.contacts_3d()
        cut = self.contact_cuts()
        rows = self.grasps.triples[np.asarray(self.top, dtype=np.int64)]
        extra = {} if self.approach is None else {"approach": list(map(float, self.approach))}
        return [
            [
                {
                    "contact": int(i),
                    "point": p3[i].tolist(),
                    "normal": n3[i].tolist(),
                    **extra,
                    **({} if cut is None else {"cut": int(cut[i])}),
                }
                for i in row.tolist()
            ]
            for row in rows
        ]
