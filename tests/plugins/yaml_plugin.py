"""A plugin module named under ``plugins:`` in a YAML config (tests only)."""

import fcgrasp
import numpy as np


def first_index(fans: fcgrasp.Fans, triples: np.ndarray) -> np.ndarray:
    """Score = minus the first contact index (prefers low indices)."""
    return -np.asarray(triples)[:, 0].astype(float)


@fcgrasp.hookimpl
def register_metrics(register):
    register("first-index", first_index)
