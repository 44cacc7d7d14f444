"""``python -m fcgrasp``: the ``fcgrasp`` command."""

import sys

from ._cli import main

sys.exit(main())
