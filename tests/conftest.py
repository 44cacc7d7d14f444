"""Shared fixtures: contact sets on generic curved objects and on lattice polygons.

Test plugin modules live in tests/plugins/ (importable by name, like a module a config's
``plugins:`` names); the installed example distribution is tests/plugins/example_plugin/.
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

import fcgrasp
import pytest
from fcgrasp.testing import star_contacts

# Ray (on Linux) turns a 127.0.0.1 it is given, as a node address (``node_ip_address``,
# ``_node_ip_address``) or as the cluster to join (``ray.init(address=...)``), into this
# machine's network address, and its servers then listen on every interface; with its
# Windows-or-macOS mode (no clusters between machines) it keeps 127.0.0.1. Set before anything
# imports ray (its constants are read then), and inherited by every command a test starts, so
# every Ray process of the suite listens on 127.0.0.1 only (the Ray fixtures check it).
os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"

# A shell starts a background job with SIGINT ignored, and an ignored signal stays ignored
# in every process started from it: the interrupt tests' commands would then never see
# their Ctrl-C. A handled SIGINT is reset to the default in each child, as in a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

PLUGINS = Path(__file__).resolve().parent / "plugins"
sys.path.insert(0, str(PLUGINS))


@pytest.fixture
def star_fans() -> fcgrasp.Fans:
    p, n = star_contacts(40, 0.3, 5, seed=1)
    return fcgrasp.build_fans(p, n, 0.3)
