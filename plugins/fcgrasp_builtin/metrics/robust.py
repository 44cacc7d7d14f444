"""Robustness metrics from the complete force-closure set: ``friction-margin`` and ``icr``.

``friction-margin`` is alpha - alpha* (radians): how much friction the grasp can lose and
stay in force closure (:func:`fcgrasp.friction.critical_friction`). ``icr`` is the radius,
in contact steps along each finger's loop (or in arc length), of the grasp's independent
contact regions (:mod:`fcgrasp.regions`). docs/ranking.md has both definitions.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from fcgrasp import ConfigError, Contacts, Fans, Grasps, InputError, hookimpl
from fcgrasp.api import (
    MAX_STEPS,
    contact_regions,
    critical_friction,
    enumerate_grasps,
    friction_angle,
    positively_spans,
)
from fcgrasp.options import checked

from .wrench_space import TINY, contact_points

_CHUNK = 1 << 15


def _triples(triples: np.ndarray) -> np.ndarray:
    return np.asarray(triples, dtype=np.int64).reshape(-1, 3)


def fans_contacts(fans: Fans) -> Contacts:
    """The fans' contacts, or contacts recovered from raw wrenches: each fan's edge lines
    meet at its point, and its normal bisects the two unit edge forces."""
    if fans.contacts is not None:
        return fans.contacts
    f = fans.wrenches[:, :, :2]
    unit = f / np.hypot(f[..., 0], f[..., 1])[..., None]
    return Contacts(contact_points(fans), unit[:, 0] + unit[:, 1])


def fans_angle(fans: Fans) -> float:
    """The fans' friction half-angle (radians): atan(mu) of their friction, else half the
    angle between each fan's two edges, which must then be the same for every fan."""
    if fans.friction is not None:
        return friction_angle(fans.friction)
    f = fans.wrenches[:, :, :2]
    cross = f[:, 0, 0] * f[:, 1, 1] - f[:, 0, 1] * f[:, 1, 0]
    dot = (f[:, 0] * f[:, 1]).sum(axis=1)
    half = 0.5 * np.abs(np.arctan2(cross, dot))
    if len(half) and np.ptp(half) > 1e-12 * max(float(half.max()), 1.0):
        raise InputError(
            "friction-margin: fans without a friction and of different half-angles "
            f"({float(half.min()):.6g} to {float(half.max()):.6g} rad)"
        )
    return float(half[0]) if len(half) else 0.0


def friction_margin(fans: Fans, triples: np.ndarray, proven: bool = False) -> np.ndarray:
    """alpha - alpha*: the fans' friction angle minus each triple's critical friction angle.

    Gated by the exact oracle on the fans' own wrenches, so that it is > 0 exactly on the
    force-closure triples (at least TINY there, at most 0 elsewhere), whatever the rounding
    of alpha* near alpha. proven: every triple is known force closure (set by the host for
    a proven grasp set), the oracle is skipped.
    """
    t = _triples(triples)
    alpha = fans_angle(fans)
    out = alpha - critical_friction(fans_contacts(fans), t)
    if proven:
        return np.maximum(out, TINY)
    for s in range(0, len(t), _CHUNK):
        part = t[s : s + _CHUNK]
        fc = positively_spans(fans.wrenches[part].reshape(len(part), 6, 3))
        seg = out[s : s + len(part)]
        seg[:] = np.where(fc, np.maximum(seg, TINY), np.minimum(seg, 0.0))
    return out


@checked("rank.options.icr", skip=2)
def icr(
    fans: Fans,
    triples: np.ndarray,
    max_steps: int = MAX_STEPS,
    unit: Literal["steps", "length"] = "steps",
    grasps: Grasps | None = None,
) -> np.ndarray:
    """Independent contact regions: the largest r <= max_steps such that moving each finger
    at most r contacts along its own loop (windows disjoint) keeps force closure; -1 for a
    triple not in force closure. unit "length": r times the sampler's even spacing.

    grasps: the complete force-closure set (the ranking passes the grasps it ranks); None
    enumerates it with the default enumerator. A set that holds only the top grasps
    (``stats["unique"]`` above its size) is an error: the regions need every grasp.
    """
    contacts = fans.contacts
    if contacts is None:
        raise InputError("icr: the fans carry no contacts (their loops and order are needed)")
    if grasps is None:
        grasps = enumerate_grasps(fans)
    unique = grasps.stats.get("unique") if grasps.stats else None
    if isinstance(unique, int | np.integer) and int(unique) > len(grasps):
        raise ConfigError(
            f"rank: metric icr needs the complete force-closure set, but the ranked set "
            f"holds {len(grasps)} of {int(unique)} grasps (use rank.keep: all)"
        )
    r = contact_regions(contacts, grasps.triples, _triples(triples), max_steps).astype(float)
    if unit == "length":
        spacing = contacts.meta.get("spacing")
        if not isinstance(spacing, int | float) or not spacing > 0:
            raise ConfigError(
                "rank.options.icr.unit: 'length' needs evenly spaced contacts (the uniform "
                f"sampler); these come from {contacts.meta.get('sampler', 'an unknown sampler')!r}"
            )
        r = r * float(spacing)
    return r


@hookimpl
def register_metrics(register):
    register("friction-margin", friction_margin, "friction angle minus critical friction (rad)")
    register("icr", icr, "independent contact regions: radius in contact steps along the loops")
