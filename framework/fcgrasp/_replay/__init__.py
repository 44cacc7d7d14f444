"""``fcgrasp replay``: a run log in the rerun viewer, one module per view.

:mod:`.scene` (what every view reads, the ``rank`` timeline), :mod:`.object_view`,
:mod:`.wrench_view`, :mod:`.summary`, :mod:`.plots` (the views), :mod:`.session` (the
layout and the ``--save``/``--spawn``/``--serve-web`` modes). See ``docs/replay.md``.
"""

from __future__ import annotations

from .scene import DEFAULT_RANKED, ranked_rows, robust_of_ranked
from .session import VIEWS, blueprint, log_to_rerun, replay
from .wrench_view import hull_triangles

__all__ = [
    "DEFAULT_RANKED",
    "VIEWS",
    "blueprint",
    "hull_triangles",
    "log_to_rerun",
    "ranked_rows",
    "replay",
    "robust_of_ranked",
]
