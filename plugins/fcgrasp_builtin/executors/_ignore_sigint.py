"""Preloaded first by the ``local`` executor's forkserver: the server ignores SIGINT from
here on, and so does every worker it forks, from its first instruction.

multiprocessing's forkserver gives each child the SIGINT handler the server had before it
protected itself, Python's default unless a preloaded module changed it. A Ctrl-C reaching
a worker that was still starting (before ``local._serve`` ignores SIGINT; the pool starts a
new worker for every one it kills on a timeout) then printed that worker's
KeyboardInterrupt or EOFError traceback under the batch's one line. The batch's own
process handles Ctrl-C and stops its workers.
"""

import signal

signal.signal(signal.SIGINT, signal.SIG_IGN)
