"""Built-in batch executors: ``local`` (a process pool) and ``ray`` (the ``ray`` extra)."""
