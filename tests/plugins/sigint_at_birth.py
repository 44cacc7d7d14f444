"""A batch job that reports the SIGINT handler its worker had while the job was unpickled,
before the executor's own code ran in that worker (tests/test_batch.py)."""

import signal


class HandlerAtBirth:
    def __getstate__(self) -> dict:
        return {}

    def __setstate__(self, state: dict) -> None:
        self.ignored = signal.getsignal(signal.SIGINT) == signal.SIG_IGN

    def __call__(self, task: int) -> bool:
        return self.ignored
