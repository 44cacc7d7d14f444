"""Import a package as it was committed at another revision, for before/after timings.

The scripts that compare the current code with an earlier commit in one process read the
earlier package with ``git show`` (so they need the git history), write it under a
temporary folder and import it under another name beside the current one.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", *args], check=True, capture_output=True, text=True, cwd=HERE
    ).stdout


def package_at(rev: str, folder: str, tmp: Path, name: str) -> str:
    """Write the ``*.py`` files of ``folder`` (a package, relative to the repository's
    root) at ``rev`` as the package ``name`` under ``tmp`` (once), put ``tmp`` on sys.path
    and return ``name``. Its ``__init__`` is left empty: importing a module of it registers
    no plugin."""
    pkg = tmp / name
    if not pkg.exists():  # a second call for the same package reuses it
        pkg.mkdir()
        for path in _git("ls-tree", "--full-tree", "--name-only", f"{rev}:{folder}").split():
            if path.endswith(".py"):
                src = "" if path == "__init__.py" else _git("show", f"{rev}:{folder}/{path}")
                (pkg / path).write_text(src)
    if str(tmp) not in sys.path:
        sys.path.insert(0, str(tmp))
    return name
