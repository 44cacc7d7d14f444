"""An example third-party plugin package for fcgrasp.

It registers one metric, ``perimeter`` (the contact triangle's perimeter), and one
command, ``fcgrasp example-echo``, through the
``fcgrasp`` entry-point group declared in this package's own ``pyproject.toml``.
"""

from __future__ import annotations

import fcgrasp
import numpy as np


def perimeter(fans: fcgrasp.Fans, triples: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """Perimeter of the contact triangle, times ``scale``."""
    p = fans.contacts.points[np.asarray(triples)]
    sides = np.linalg.norm(p - np.roll(p, 1, axis=1), axis=2)
    return scale * sides.sum(axis=1)


@fcgrasp.hookimpl
def register_metrics(register):
    register("perimeter", perimeter)


def echo(args) -> int:
    """``fcgrasp example-echo WORDS... [--exit-code N]``: print the words, exit with N."""
    print(" ".join(args.words))
    return args.exit_code


@fcgrasp.hookimpl
def register_commands(cli: fcgrasp.Commands) -> None:
    p = cli.add_command("example-echo", echo, help="print the words (example plugin command)")
    p.add_argument("words", nargs="*")
    p.add_argument("--exit-code", type=int, default=0)
