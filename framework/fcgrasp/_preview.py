"""The run log's picture (``/foxglove/picture``): the drawing of :mod:`fcgrasp.plot` (the
outline over thin contact marks, the top grasps, rank 1 in red with its cones, a legend
beside the object), drawn with Pillow instead of matplotlib.

Every logged run draws it at its end, batch objects included, so it must be cheap: Pillow
imports and draws a 700 x 400 PNG in a few tens of milliseconds, where matplotlib's import
alone costs about a second of CPU in a fresh process. Drawn at twice the size and scaled
down for smooth lines, then reduced to 128 colours (a third of the bytes). Display only.
"""

from __future__ import annotations

import io

import numpy as np

from .plot import Picture, score_text

__all__ = ["render_preview"]

_BEST = (214, 39, 40)
_OTHERS = ((31, 119, 180), (44, 160, 44), (148, 103, 189), (255, 127, 14), (23, 190, 207))
_CONE = (240, 160, 160)


def render_preview(pic: Picture, width: int = 700, height: int = 400) -> bytes:
    """``pic`` as PNG bytes, ``width`` x ``height`` pixels."""
    from PIL import Image, ImageDraw, ImageFont

    k = 2  # supersampling
    w, h = width * k, height * k
    img = Image.new("RGB", (w, h), "white")
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default(size=11 * k)
    title = ImageFont.load_default(size=13 * k)
    n = 0 if pic.points is None else len(pic.points)
    shown = f"top {len(pic.triples)} of K = {pic.total:,}" if pic.total else "no grasps"
    draw.text((12 * k, 8 * k), f"{pic.name}: n = {n} contacts, {shown}", fill="black", font=title)
    # the object fills the left 62 % under the title; y upward, as in the --plot picture
    box = np.array([12.0 * k, 34.0 * k, 0.62 * w, h - 12.0 * k])
    pts = [*pic.loops, *(() if pic.points is None else (pic.points,))]
    if pts:
        allp = np.concatenate(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
    else:
        lo, hi = np.zeros(2), np.ones(2)
    span = np.maximum(hi - lo, 1e-12)
    scale = float(min((box[2] - box[0]) / span[0], (box[3] - box[1]) / span[1]))
    centre = (box[:2] + box[2:]) / 2

    def px(xy: np.ndarray) -> list[tuple[float, float]]:
        q = (np.asarray(xy, dtype=np.float64).reshape(-1, 2) - (lo + hi) / 2) * scale
        return [(float(centre[0] + x), float(centre[1] - y)) for x, y in q]

    for i, loop in enumerate(pic.loops):
        draw.polygon(px(loop), fill=(240, 240, 240) if i == 0 else "white")
    if pic.points is not None:
        for x, y in px(pic.points):
            draw.ellipse((x - 2 * k, y - 2 * k, x + 2 * k, y + 2 * k), fill=(150, 150, 150))
    for loop in pic.loops:
        ring = px(loop)
        draw.line(ring + ring[:1], fill="black", width=k)
    size = float(np.linalg.norm(span))
    for r in range(len(pic.triples) - 1, -1, -1):  # rank 1 last, on top
        t = pic.triples[r]
        ring = px(pic.points[t])
        colour = _BEST if r == 0 else _OTHERS[(r - 1) % len(_OTHERS)]
        if r == 0 and pic.cones is not None:
            for i, q in zip(t.tolist(), pic.points[t], strict=True):
                tips = q + 0.09 * size * pic.cones[i]
                draw.polygon(px(np.array([tips[0], q, tips[1]])), fill=_CONE)
        draw.line(ring + ring[:1], fill=colour, width=(5 if r == 0 else 2) * k // 2 * 2)
        if r == 0:
            for x, y in ring:
                draw.ellipse((x - 6 * k, y - 6 * k, x + 6 * k, y + 6 * k), fill=_BEST)
        # the legend, beside the object: no label is drawn over it
        y0 = (40 + 18 * r) * k
        x0 = 0.64 * w
        draw.line([(x0, y0 + 7 * k), (x0 + 22 * k, y0 + 7 * k)], fill=colour, width=3 * k)
        score = "" if pic.scores is None else f", {pic.metric} {score_text(pic.scores[r])}"
        label = f"rank {r + 1}: ({', '.join(map(str, t.tolist()))}){score}"
        draw.text((x0 + 28 * k, y0), label, fill="black", font=font)
    out = io.BytesIO()
    small = img.resize((width, height), Image.LANCZOS)
    small.quantize(colors=128, method=Image.Quantize.FASTOCTREE).save(
        out, format="png", optimize=True
    )  # a third of the bytes
    return out.getvalue()
