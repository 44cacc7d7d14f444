"""Preloaded first by the ``local`` executor's forkserver: the server ignores SIGINT and
SIGTERM from here on, and so does every worker it forks, from its first instruction.

multiprocessing's forkserver gives each child the handlers the server had before it
protected itself, Python's defaults unless a preloaded module changed them. A Ctrl-C
reaching a worker that was still starting (before ``local._serve`` runs; the pool starts a
new worker for every one it kills on a timeout) then printed that worker's
KeyboardInterrupt or EOFError traceback under the batch's one line, and a SIGTERM sent to
the whole process group (``kill -- -PGID``, a job scheduler, a container stopping) killed
the workers mid-object, each failing its row, before the batch could stop them itself. The
batch's own process handles both and stops its workers.
"""

import signal

signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.signal(signal.SIGTERM, signal.SIG_IGN)
