"""The benchmark inputs: gallery objects (with a marked fallback), lattice squares, stars.

An input is named by a spec string, so a child process can rebuild it:

    default            the embedded default config's object and sampler
    gallery:d          configs/gallery/d.yaml; the default object, marked, if it is missing
    lattice-square:51  fcgrasp.testing.lattice_square(51): integer contacts, 50 per side
    star               fcgrasp.testing.star_contacts(n, a=0.1, k=5, seed=0): a generic curve
    shape:rect         a straight-edged object of SHAPES (uniform contacts): rect, L, T
                       (turned by 0.41 rad, so no coordinate is an integer), hexagon, octagon

The contact count ``n`` and the friction are the benchmark's, whatever the config says.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from fcgrasp import Contacts, Fans, InputError
from fcgrasp.api import (
    build_fans_for,
    default_config,
    load_config,
    load_plugin_modules,
    packaged_config_path,
)
from fcgrasp.pipeline import build_shape, sample_contacts
from fcgrasp.testing import lattice_square, star_contacts

from .defaults import GALLERY, LATTICE_SIDE
from .harness import Settings, Timing, time_call

__all__ = ["BenchInput", "GALLERY", "SHAPES", "make_input", "gallery_inputs"]


@dataclass(frozen=True)
class BenchInput:
    """One benchmark input.

    label:      short row label, e.g. "(d)".
    source:     where the contacts come from, for the report.
    fans:       the contact wrench fans every method is timed from.
    fan_timing: time of building ``fans`` from the contacts (None if not measured).
    note:       non-empty when this is a fallback or otherwise not what was asked.
    """

    label: str
    source: str
    fans: Fans
    fan_timing: Timing | None = None
    note: str = ""

    @property
    def n(self) -> int:
        return len(self.fans)


def _turned(vertices: list[list[float]], angle: float = 0.41) -> list[list[float]]:
    """The vertices turned by ``angle`` about the origin (float coordinates, not integers)."""
    c, s = np.cos(angle), np.sin(angle)
    return (np.asarray(vertices, dtype=np.float64) @ np.array([[c, s], [-s, c]])).tolist()


# Straight-edged objects: parallel edges (contacts on one edge share their edge forces,
# opposite edges have negated or nearly negated ones), the inputs of exact and near ties.
SHAPES: dict[str, dict[str, Any]] = {
    "rect": {
        "type": "polygon",
        "label": "rectangle 3 x 1, turned 0.41 rad",
        "vertices": _turned([[0, 0], [3, 0], [3, 1], [0, 1]]),
    },
    "L": {
        "type": "polygon",
        "label": "L-shape 2 x 2 (arms 0.7), turned 0.41 rad",
        "vertices": _turned([[0, 0], [2, 0], [2, 0.7], [0.7, 0.7], [0.7, 2], [0, 2]]),
    },
    "T": {
        "type": "polygon",
        "label": "T-shape 3 x 2.5, turned 0.41 rad",
        "vertices": _turned(
            [[0, 0], [3, 0], [3, 0.8], [1.9, 0.8], [1.9, 2.5], [1.1, 2.5], [1.1, 0.8], [0, 0.8]]
        ),
    },
    "hexagon": {"type": "regular-polygon", "sides": 6},
    "octagon": {"type": "regular-polygon", "sides": 8},
}


def _gallery_path(letter: str) -> Any:
    path = packaged_config_path(f"gallery/{letter}.yaml")
    return path if path.is_file() else None


def _contacts_from_config(cfg: dict[str, Any], n: int) -> Contacts:
    """The config's object sampled with ``n`` contacts, the way run_pipeline samples it."""
    load_plugin_modules(cfg["plugins"])  # only object, sampler and fans matter
    return sample_contacts(cfg, build_shape(cfg), count=n)


def _fans(
    contacts: Contacts, friction: str, cfg: dict[str, Any] | None, settings: Settings | None
) -> tuple[Fans, Timing | None]:
    # the config's fan builder and its options (the default config's for raw contacts);
    # the friction is the benchmark's
    fcfg = dict((cfg if cfg is not None else default_config())["fans"])
    builder = fcfg.pop("builder")
    fcfg.pop("friction")

    def build() -> Fans:
        return build_fans_for(contacts, friction, builder, **fcfg)

    if settings is None:
        return build(), None
    timing, fans = time_call(build, settings)
    return fans, timing


def make_input(
    spec: str, n: int, friction: str, settings: Settings | None = None, seed: int = 0
) -> BenchInput:
    """Build the input named by ``spec`` (module docstring) with ``n`` contacts.

    With ``settings``, fan construction is timed (and reported separately).
    """
    kind, _, arg = spec.partition(":")
    if n < 3 and kind != "lattice-square":
        raise InputError(f"bench input {spec!r}: need at least 3 contacts, got n = {n}")
    if kind == "default":
        cfg = load_config(None)
        fans, ft = _fans(_contacts_from_config(cfg, n), friction, cfg, settings)
        return BenchInput("default", f"default.yaml ({cfg['object']['type']})", fans, ft)
    if kind == "gallery":
        path = _gallery_path(arg)
        if path is None:
            cfg = load_config(None)
            fans, ft = _fans(_contacts_from_config(cfg, n), friction, cfg, settings)
            note = (
                f"gallery/{arg}.yaml not found: FALLBACK to the default object "
                f"({cfg['object']['type']}), not the chapter's object ({arg})"
            )
            return BenchInput(f"({arg})*", "default.yaml (fallback)", fans, ft, note)
        cfg = load_config(path)
        fans, ft = _fans(_contacts_from_config(cfg, n), friction, cfg, settings)
        return BenchInput(f"({arg})", f"gallery/{arg}.yaml ({cfg['object']['type']})", fans, ft)
    if kind == "lattice-square":
        side = int(arg) if arg else LATTICE_SIDE
        pts, nrm = lattice_square(side)
        contacts = Contacts(pts, nrm, meta={"object": f"lattice square {side}"})
        fans, ft = _fans(contacts, friction, None, settings)
        return BenchInput(
            f"lattice square {side} ({side - 1}/side)",
            f"fcgrasp.testing.lattice_square({side})",
            fans,
            ft,
        )
    if kind == "star":
        pts, nrm = star_contacts(n, 0.1, 5, seed=seed)
        fans, ft = _fans(Contacts(pts, nrm, meta={"object": "star"}), friction, None, settings)
        return BenchInput(
            "star r = 1 + 0.1 cos 5t",
            f"fcgrasp.testing.star_contacts({n}, 0.1, 5, seed={seed})",
            fans,
            ft,
        )
    if kind == "shape":
        if arg not in SHAPES:
            raise InputError(
                f"bench input {spec!r}: unknown shape, expected one of {sorted(SHAPES)}"
            )
        obj = SHAPES[arg]
        contacts = {"sampler": "uniform", "count": n, "seed": 0}
        cfg = {**default_config(), "object": obj, "contacts": contacts}
        fans, ft = _fans(_contacts_from_config(cfg, n), friction, None, settings)
        label = obj.get("label") or f"regular {obj['sides']}-gon"
        return BenchInput(arg, f"object {label} (uniform contacts)", fans, ft)
    raise InputError(
        f"bench input {spec!r}: expected default, gallery:X, lattice-square:S, star, shape:NAME"
    )


def gallery_inputs(
    letters: tuple[str, ...], n: int, friction: str, settings: Settings | None = None
) -> tuple[list[BenchInput], list[str]]:
    """The gallery objects that exist; if none does, the default object once (marked).

    Returns the inputs and notes naming what was missing.
    """
    present = [x for x in letters if _gallery_path(x) is not None]
    missing = [x for x in letters if x not in present]
    notes = []
    if not present:
        inp = make_input(f"gallery:{letters[0]}", n, friction, settings)
        inp = BenchInput("default*", inp.source, inp.fans, inp.fan_timing, inp.note)
        notes.append(
            "No gallery config (configs/gallery/{a..i}.yaml) is installed: the table has one "
            "row, the DEFAULT object (marked *), instead of the chapter's nine objects."
        )
        return [inp], notes
    if missing:
        notes.append(f"gallery configs missing, rows skipped: {', '.join(missing)}")
    return [make_input(f"gallery:{x}", n, friction, settings) for x in present], notes
