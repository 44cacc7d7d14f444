"""Shared fixtures: contact sets on generic curved objects and on lattice polygons.

Test plugin modules live in tests/plugins/ (importable by name, like a module a config's
``plugins:`` names); the installed example distribution is tests/plugins/example_plugin/.
"""

from __future__ import annotations

import sys
from pathlib import Path

import fcgrasp
import pytest
from fcgrasp.testing import star_contacts

PLUGINS = Path(__file__).resolve().parent / "plugins"
sys.path.insert(0, str(PLUGINS))


@pytest.fixture
def star_fans() -> fcgrasp.Fans:
    p, n = star_contacts(40, 0.3, 5, seed=1)
    return fcgrasp.build_fans(p, n, 0.3)
