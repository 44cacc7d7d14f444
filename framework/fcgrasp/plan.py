"""The stages of a run, in the order the pipeline executes them.

A contract: the run-event hooks name these stages (``fcgrasp_stage_finished``), the run log
records one message per stage and the replay shows them in this order.
"""

from __future__ import annotations

__all__ = ["STAGES"]

STAGES = ("object", "contacts", "fans", "closure", "rank")
