"""Pictures of objects and their sampled contacts (the gallery in docs/objects.md).

``python docs/scripts/gallery.py [OUTDIR]`` renders every packaged
``configs/gallery/*.yaml`` to ``OUTDIR/objects-X.png`` (default ``docs/img``). The pictures
come from the very shape and contacts the pipeline builds for the config (its object and
contacts stages, through the same registered plugins). Needs matplotlib (the ``docs`` or
``dev`` extra).
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from fcgrasp import Contacts, Shape
from fcgrasp.api import load_config, load_plugin_modules, packaged_config_path
from fcgrasp.pipeline import build_shape, sample_contacts

__all__ = ["shape_and_contacts", "draw_contacts", "render_config", "render_gallery"]


def shape_and_contacts(config: Mapping[str, Any]) -> tuple[Shape, Contacts]:
    """The object and contacts stages of a resolved config (as ``run_pipeline`` runs them)."""
    load_plugin_modules(config.get("plugins") or [])
    shape = build_shape(config)
    contacts = sample_contacts(config, shape)
    return shape, contacts


def draw_contacts(ax: Any, contacts: Contacts, title: str = "") -> None:
    """Draw the outline loops, the contacts and their inward normals on a matplotlib axis.

    Normals are drawn with a common length (4 % of the object's size) whatever their norm,
    so integer (unnormalised) normals show the same as unit ones.
    """
    loops = contacts.outline or ()
    for k, loop in enumerate(loops):
        closed = np.vstack([loop, loop[:1]])
        ax.fill(closed[:, 0], closed[:, 1], color="0.88" if k == 0 else "white", zorder=1)
        ax.plot(closed[:, 0], closed[:, 1], color="0.2", lw=1.2, zorder=2)
    p, n = contacts.points, contacts.normals
    allpts = np.vstack([*loops, p]) if loops else p
    size = float(np.max(np.ptp(allpts, axis=0)))
    u = n / np.hypot(n[:, 0], n[:, 1])[:, None] * (0.04 * size)
    ax.quiver(
        p[:, 0], p[:, 1], u[:, 0], u[:, 1], angles="xy", scale_units="xy", scale=1,
        color="tab:blue", width=0.003, zorder=3,
    )  # fmt: skip
    ax.plot(p[:, 0], p[:, 1], "o", ms=2.5, color="tab:red", zorder=4)
    ax.set_aspect("equal")
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=10)


def render_config(config: Mapping[str, Any], png: str | Path, title: str | None = None) -> Path:
    """Render one config's object and contacts to ``png``; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _, contacts = shape_and_contacts(config)
    m = contacts.meta
    if title is None:
        title = f"{config.get('name', '')}: {m.get('object')}, {len(contacts)} {m.get('sampler')}"
    fig, ax = plt.subplots(figsize=(4.2, 4.2), dpi=100)
    draw_contacts(ax, contacts, title)
    fig.tight_layout()
    out = Path(png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)
    return out


def gallery_configs() -> list[Path]:
    """The packaged gallery configs, a.yaml ... i.yaml."""
    return sorted(packaged_config_path("gallery").glob("*.yaml"))


def render_gallery(outdir: str | Path = "docs/img") -> list[Path]:
    """Render every gallery config to ``outdir/objects-X.png``."""
    return [
        render_config(load_config(cfg), Path(outdir) / f"objects-{cfg.stem}.png")
        for cfg in gallery_configs()
    ]


if __name__ == "__main__":
    for path in render_gallery(sys.argv[1] if len(sys.argv) > 1 else "docs/img"):
        print(path)
