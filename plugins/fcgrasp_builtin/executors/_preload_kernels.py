"""Preloaded by the ``local`` executor's forkserver after ``fcgrasp.batch``: the compiled
kernels' per-process start-up (the ahead-of-time module, or numba and its compiler) is paid
once in the server, and every worker it forks inherits it (:func:`fcgrasp.jit.preload`):
a worker's first object costs what its later ones do.
"""

from fcgrasp.api import preload

preload()
