"""A plugin module for tests: registers a metric whose name clashes with a built-in."""

import fcgrasp


@fcgrasp.hookimpl
def register_metrics(register):
    register("triangle-area", lambda fans, triples: triples[:, 0] * 0.0)
