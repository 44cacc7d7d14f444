"""The ``exact`` reference tester: docs/algorithm.md section 2, float filter + exact fallback."""

from __future__ import annotations

import numpy as np
from fcgrasp import Fans, hookimpl
from fcgrasp.api import exact_force_closure


def exact(fans: Fans, triples: np.ndarray) -> np.ndarray:
    """Exact force closure: signs of the 20 determinants of the six edge wrenches."""
    return exact_force_closure(fans.wrenches, triples)


@hookimpl
def register_testers(register):
    register("exact", exact)
