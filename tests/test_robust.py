"""Critical friction, friction-margin and icr: against bisection with the exact oracle and
against brute force over the contact windows, on curved, real and degenerate lattice inputs."""

from __future__ import annotations

import itertools
from fractions import Fraction

import fcgrasp
import numpy as np
import pytest
from fcgrasp import ConfigError, Contacts, InputError, rank_grasps
from fcgrasp.closure import exact_force_closure
from fcgrasp.config import packaged_config_path
from fcgrasp.errors import RunFailed
from fcgrasp.friction import critical_friction
from fcgrasp.pipeline import build_shape, sample_contacts
from fcgrasp.regions import contact_regions, loop_neighbours, region_windows
from fcgrasp.testing import (
    lattice_polygon_contacts,
    lattice_square,
    random_lattice_polygon,
    star_contacts,
)
from fcgrasp_builtin.metrics import robust
from rational_oracle import positively_spans_rational

HALF_PI = np.pi / 2


def _closure(contacts: Contacts, triples: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """The exact oracle on fans built by the pipeline's own builder at float mu = tan(alpha),
    one friction per triple (alpha (K,))."""
    out = np.empty(len(triples), dtype=bool)
    for a in np.unique(alpha):
        sel = alpha == a
        fans = fcgrasp.build_fans(contacts, None, float(np.tan(a)))
        out[sel] = exact_force_closure(fans.wrenches, triples[sel])
    return out


def _oracle_rows(contacts: Contacts, triples: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """The exact oracle per triple at its own angle, vectorised (edges n +- tan(a) t)."""
    p, n = contacts.points[triples], contacts.normals[triples]
    t = np.stack([-n[..., 1], n[..., 0]], axis=-1)
    mu = np.tan(alpha)[:, None, None]
    f = np.stack([n + mu * t, n - mu * t], axis=2)
    tau = p[:, :, None, 0] * f[..., 1] - p[:, :, None, 1] * f[..., 0]
    w = np.concatenate([f, tau[..., None]], axis=-1).reshape(len(triples), 6, 3)
    from fcgrasp.closure import positively_spans

    return positively_spans(w)


def _bisect(contacts: Contacts, triples: np.ndarray, iterations: int = 60) -> np.ndarray:
    """alpha* by plain bisection on [0, pi/2] with the exact oracle (closure is monotone)."""
    lo = np.zeros(len(triples))
    hi = np.full(len(triples), HALF_PI)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        fc = _oracle_rows(contacts, triples, mid)
        hi = np.where(fc, mid, hi)
        lo = np.where(fc, lo, mid)
    return hi


def _random_triples(n: int, k: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.sort(np.array([rng.choice(n, 3, replace=False) for _ in range(k)]), axis=1)
    return np.unique(t, axis=0)


def _lattice_inputs() -> list[tuple[str, Contacts]]:
    rng = np.random.default_rng(17)
    out = [("square6", Contacts(*lattice_square(6)))]
    while len(out) < 5:
        v = random_lattice_polygon(rng, size=8, max_vertices=6)
        p, n = lattice_polygon_contacts(v)
        if len(p) >= 6:
            out.append((f"lattice{len(out)}", Contacts(p, n)))
    return out


def _gallery(name: str, count: int) -> Contacts:
    cfg = fcgrasp.load_config(packaged_config_path(f"gallery/{name}.yaml"))
    return sample_contacts(cfg, build_shape(cfg), count)


INPUTS = [
    ("star", lambda: Contacts(*star_contacts(60, 0.3, 5, seed=2))),
    ("ellipse", lambda: _gallery("a", 60)),
    ("key-svg", lambda: _gallery("h", 60)),
    ("frame-lattice", lambda: _gallery("g", 60)),
] + [(name, (lambda c=c: c)) for name, c in _lattice_inputs()]


def _exact_rows(contacts: Contacts, triples: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """The independent rational oracle per triple on its exact edges n +- mu t, with mu the
    float tan(alpha) as the exact rational it is (no float rounding of the geometry)."""
    out = []
    for t, a in zip(triples, alpha, strict=True):
        mu = Fraction(float(np.tan(a)))
        rows = []
        for i in t:
            (x, y), (nx, ny) = (
                map(Fraction, map(float, v)) for v in (contacts.points[i], contacts.normals[i])
            )
            for s in (1, -1):
                fx, fy = nx - s * mu * ny, ny + s * mu * nx
                rows.append((fx, fy, x * fy - y * fx))
        out.append(positively_spans_rational(rows))
    return np.array(out, dtype=bool)


@pytest.mark.parametrize("name,make", INPUTS, ids=[i[0] for i in INPUTS])
def test_critical_friction_brackets_the_oracle(name, make):
    """Just above alpha* the independent rational oracle finds closure on the exact edges,
    just below it does not (1e-9 relative; alpha* = 0 is checked at 1e-9 rad), "never" is
    exactly pi/2 (no closure at tan(alpha) = 2^60), and bisection with the float-edge oracle
    agrees wherever the float edges are not rounding-dominated."""
    contacts = make()
    t = _random_triples(len(contacts), 1500, seed=len(name))
    a = critical_friction(contacts, t)
    assert a.shape == (len(t),) and np.all((a >= 0) & (a <= HALF_PI))
    s = np.random.default_rng(len(name)).choice(len(t), min(len(t), 120), replace=False)
    ts, as_ = t[s], a[s]
    inner = as_ < HALF_PI
    above = np.where(as_ > 0, as_ * (1 + 1e-9), 1e-9)
    assert _exact_rows(contacts, ts[inner], above[inner]).all()
    below = as_ > 0
    assert not _exact_rows(contacts, ts[below], as_[below] * (1 - 1e-9)).any()
    assert not _exact_rows(contacts, ts[~inner], np.full((~inner).sum(), np.arctan(2.0**60))).any()
    b = _bisect(contacts, t)
    clear = (a > 1e-6) & (a < HALF_PI - 1e-6)  # float edges n +- mu t hold mu t there
    np.testing.assert_allclose(a[clear], b[clear], rtol=1e-9, atol=1e-12)


def test_critical_friction_known_values():
    """An antipodal pair needs no friction; a pair at angle theta to the normals needs theta."""
    c = Contacts([[0, 0], [4, 0], [0, 4], [4, 4]], [[0, 1], [0, 1], [0, -1], [0, -1]])
    a = critical_friction(c, np.array([[0, 1, 2], [0, 2, 3]]))
    assert a[0] == 0.0 and a[1] == 0.0
    th = 0.3
    pts = [[0, 0], [np.sin(th) * 5, np.cos(th) * 5], [3, -7]]
    nrm = [[0, 1], [0, -1], [0.3, 1]]
    got = critical_friction(Contacts(pts, nrm), np.array([[0, 1, 2]]))[0]
    assert got <= th * (1 + 1e-12)
    with pytest.raises(InputError, match="repeats a contact"):
        critical_friction(c, np.array([[0, 0, 1]]))
    with pytest.raises(InputError, match="outside"):
        critical_friction(c, np.array([[0, 1, 9]]))
    assert critical_friction(c, np.zeros((0, 3), dtype=np.int64)).shape == (0,)


@pytest.mark.parametrize("friction", ["1120/6351", "1/3", 0.2])
def test_friction_margin_positive_exactly_on_closure(friction):
    rng = np.random.default_rng(5)
    v = random_lattice_polygon(rng, size=9, max_vertices=6)
    p, n = lattice_polygon_contacts(v)
    fans = fcgrasp.build_fans(p, n, friction)
    t = _random_triples(len(p), 2000, seed=1)
    m = robust.friction_margin(fans, t)
    fc = exact_force_closure(fans.wrenches, t)
    assert np.array_equal(m > 0, fc)
    alpha = robust.fans_angle(fans)
    free = np.abs(m) > 1e-12  # away from the float boundary the value is alpha - alpha*
    np.testing.assert_allclose(
        m[free], (alpha - critical_friction(Contacts(p, n), t))[free], rtol=0, atol=1e-15
    )
    # raw wrenches (no contacts, no friction): the same values
    raw = fcgrasp.Fans(fans.wrenches)
    np.testing.assert_allclose(robust.friction_margin(raw, t), m, rtol=1e-9, atol=1e-12)


def _brute_icr(contacts: Contacts, closure: np.ndarray, triples: np.ndarray, cap: int):
    """icr straight from the definition: grow r while the windows stay disjoint and every
    window triple is in the closure set."""
    fc = set(map(tuple, closure.tolist()))
    out = []
    for t in triples.tolist():
        if tuple(sorted(t)) not in fc:
            out.append(-1)
            continue
        r = 0
        while r < cap:
            w = region_windows(contacts, t, r + 1)
            flat = np.concatenate(w).tolist()
            if len(set(flat)) < len(flat):
                break
            if not all(tuple(sorted(x)) in fc for x in itertools.product(*w)):
                break
            r += 1
        out.append(r)
    return np.array(out)


ICR_INPUTS = [
    ("ellipse-uniform", {"object": {"type": "ellipse"}, "contacts": {"count": 36}}),
    ("star-random", {"object": {"type": "star"}, "contacts": {"sampler": "random", "count": 40}}),
    (
        "frame-lattice-holes",
        {
            "object": {
                "type": "polygon",
                "vertices": [[0, 0], [40, 0], [40, 40], [0, 40]],
                "holes": [[[20, 8], [32, 20], [20, 32], [8, 20]]],
            },
            "contacts": {"sampler": "lattice", "count": 44},
        },
    ),
    (
        "lattice-square",
        {
            "object": {"type": "polygon", "vertices": [[0, 0], [12, 0], [12, 12], [0, 12]]},
            "contacts": {"sampler": "lattice", "count": 44},
        },
    ),
]


@pytest.mark.parametrize("name,cfg", ICR_INPUTS, ids=[i[0] for i in ICR_INPUTS])
@pytest.mark.parametrize("cap", [16, 2])
def test_icr_equals_brute_force(name, cfg, cap):
    cfg = {**cfg, "rank": {"metric": "triangle-area"}, "log": {"output": None}}
    r = fcgrasp.run_pipeline(cfg)
    c, g = r.contacts, r.grasps
    assert c.loop is not None and len(g) > 0
    others = _random_triples(len(c), 300, seed=3)  # not all in closure: -1 there
    pick = np.random.default_rng(0).permutation(len(g))[:400]
    q = np.concatenate([g.triples[pick], others])
    got = contact_regions(c, g.triples, q, cap)
    assert np.array_equal(got, _brute_icr(c, g.triples, q, cap))
    assert got.max() >= 1 and got.min() == -1  # the input exercises the erosion
    # the metric: the same through the ranking
    ranked = rank_grasps(r.fans, g, "icr", {"icr": {"max_steps": cap}})
    assert np.array_equal(ranked.scores[pick], got[: len(pick)].astype(float))


def test_icr_loops_of_a_holed_polygon():
    cfg = dict(ICR_INPUTS[2][1])
    shape = build_shape(fcgrasp.config.resolve_config(cfg))
    c = sample_contacts(fcgrasp.config.resolve_config(cfg), shape)
    assert set(c.loop.tolist()) == {0, 1}
    nxt, prv = loop_neighbours(c)
    assert np.array_equal(prv[nxt], np.arange(len(c)))
    assert np.array_equal(c.loop[nxt], c.loop)  # neighbours stay on their loop
    last0 = int(np.flatnonzero(c.loop == 0)[-1])
    assert nxt[last0] == 0  # the outer loop closes on itself


def test_icr_length_unit_and_errors():
    r = fcgrasp.run_pipeline(
        {"contacts": {"count": 30}, "rank": {"metric": "triangle-area"}, "log": {"output": None}}
    )
    steps = robust.icr(r.fans, r.grasps.triples, grasps=r.grasps)
    length = robust.icr(r.fans, r.grasps.triples, unit="length", grasps=r.grasps)
    spacing = r.contacts.meta["spacing"]
    assert spacing == pytest.approx(build_shape(r.config).perimeter / 30)
    np.testing.assert_allclose(length, steps * spacing)
    # without grasps it enumerates them itself
    assert np.array_equal(robust.icr(r.fans, r.grasps.triples), steps)
    with pytest.raises(ConfigError, match="unit"):
        robust.icr(r.fans, r.grasps.triples, unit="inches", grasps=r.grasps)
    partial = fcgrasp.Grasps(
        r.grasps.triples[:5], n=30, stats={**r.grasps.stats, "unique": len(r.grasps)}
    )
    with pytest.raises(ConfigError, match="complete force-closure set"):
        rank_grasps(r.fans, partial, "icr")
    with pytest.raises(ConfigError, match="rank.options.icr.grasps"):
        rank_grasps(r.fans, r.grasps, "icr", {"icr": {"grasps": None}})
    rnd = fcgrasp.run_pipeline(
        {
            "contacts": {"sampler": "random", "count": 30},
            "rank": {"metric": "triangle-area"},
            "log": {"output": None},
        }
    )
    with pytest.raises(ConfigError, match="evenly spaced"):
        robust.icr(rnd.fans, rnd.grasps.triples, unit="length", grasps=rnd.grasps)
    bare = fcgrasp.build_fans(r.contacts.points, r.contacts.normals, "1120/6351")
    with pytest.raises(InputError, match="loop and order"):
        robust.icr(bare, r.grasps.triples[:3], grasps=r.grasps)


def test_weighted_ranking_with_robust_metrics(tmp_path):
    cfg = {
        "contacts": {"count": 40},
        "rank": {"metrics": {"epsilon": 1.0, "icr": 0.5, "friction-margin": 2.0}, "top": 5},
    }
    r = fcgrasp.run_pipeline(cfg, out=str(tmp_path / "run.mcap"))
    f, g = r.fans, r.grasps
    want = (
        rank_grasps(f, g, "epsilon").scores
        + 0.5 * rank_grasps(f, g, "icr").scores
        + 2.0 * rank_grasps(f, g, "friction-margin").scores
    )
    np.testing.assert_allclose(g.scores, want, rtol=1e-12)
    back = fcgrasp.read_run(r.log_path)
    assert np.array_equal(back.contacts.loop, r.contacts.loop)
    assert np.array_equal(back.contacts.order, r.contacts.order)
    assert np.array_equal(back.grasps.scores, g.scores)


def test_contacts_loop_order_validation():
    p = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    n = -p + 0.5
    c = Contacts(p, n, loop=[0, 0, 1, 1], order=[1, 0, 0, 1])
    assert c.loop.tolist() == [0, 0, 1, 1] and not c.order.flags.writeable
    with pytest.raises(InputError, match="give both"):
        Contacts(p, n, loop=[0, 0, 0, 0])
    with pytest.raises(InputError, match="order"):
        Contacts(p, n, loop=[0, 0, 0, 0], order=[0, 1, 1, 2])
    with pytest.raises(InputError, match="loop"):
        Contacts(p, n, loop=[0, 0, 0], order=[0, 1, 2])


def test_keep_top_icr_is_an_error_friction_margin_works():
    base = {"contacts": {"count": 30}, "log": {"output": None}}
    with pytest.raises(RunFailed, match="rank.keep: all") as failed:
        fcgrasp.run_pipeline({**base, "rank": {"metric": "icr", "keep": "top", "chunk": 200}})
    assert isinstance(failed.value.cause, ConfigError)
    spec = {"metrics": {"friction-margin": 1.0, "triangle-area": 0.1}, "top": 7}
    top = fcgrasp.run_pipeline({**base, "rank": {**spec, "keep": "top", "chunk": 200}})
    full = fcgrasp.run_pipeline({**base, "rank": spec})
    assert np.array_equal(top.grasps.scores[top.top], full.grasps.scores[full.top])


@pytest.mark.parametrize("name,make", INPUTS[:1] + INPUTS[4:6], ids=["star", "square6", "lattice1"])
def test_compiled_candidates_equal_numpy(name, make):
    from fcgrasp.friction import candidate_angles, candidate_angles_numpy

    c = make()
    t = _random_triples(len(c), 2000, seed=9)
    p, n = c.points[t], c.normals[t]
    np.testing.assert_allclose(candidate_angles(p, n), candidate_angles_numpy(p, n), atol=1e-12)
