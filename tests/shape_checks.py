"""Checks shared by the object and sampler tests: is a contact on the outline, is its
normal inward (a small step along it enters the material, a step against it leaves)?"""

from __future__ import annotations

import numpy as np
from fcgrasp import Contacts
from fcgrasp.polygon import _point_in_loop


def in_material(p: np.ndarray, loops: tuple[np.ndarray, ...]) -> bool:
    """Is p in the material: inside an odd number of the (disjoint, nested) loops? For one
    body: inside the outer loop and outside every hole; islands in holes count too."""
    return sum(_point_in_loop(p, v) for v in loops) % 2 == 1


def assert_inward(contacts: Contacts, rel_step: float = 1e-3) -> None:
    loops = contacts.outline
    assert loops
    size = float(np.max(np.ptp(np.vstack(loops), axis=0)))
    n = contacts.normals / np.hypot(*contacts.normals.T)[:, None]
    for i, (p, u) in enumerate(zip(contacts.points, n, strict=True)):
        assert in_material(p + rel_step * size * u, loops), f"contact {i}: normal not inward"
        assert not in_material(p - rel_step * size * u, loops), f"contact {i}: outside is inside"
