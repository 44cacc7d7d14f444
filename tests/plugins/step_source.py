"""A third-party file source for the batch tests (named under ``plugins:``): it claims the
``.step`` extension, so ``fcgrasp batch`` finds and routes ``.step`` files with no host change.

Not a STEP reader: a ``.step`` file here is the line ``ISO-10303-21;`` and then one vertex
``x y`` per line, the outline of a polygon.
"""

from __future__ import annotations

from pathlib import Path

import fcgrasp
import numpy as np
from fcgrasp.api import PolygonShape


def step_outline(file: str) -> PolygonShape:
    """The polygon a test ``.step`` file lists."""
    lines = Path(file).read_text().split("\n")
    if not lines or lines[0].strip() != "ISO-10303-21;":
        raise fcgrasp.InputError(f"{file}: not a test STEP file (no ISO-10303-21; header)")
    vertices = np.array([[float(v) for v in line.split()] for line in lines[1:] if line.strip()])
    return PolygonShape([vertices], name="step", source=file)


step_outline.extensions = (".step", ".stp")
step_outline.batch_default = True


@fcgrasp.hookimpl
def register_shapes(register):
    register("step", step_outline, "a polygon listed in a test .step file")
