"""Progress of a batch: objects done, ok and failed, the rate and an ETA.

On a terminal it is a bar (tqdm) redrawn in place. Anywhere else (a Ray job's driver log,
CI, output redirected to a file) a bar would be one unreadable line of carriage returns, or
nothing at all, so a line is printed instead after every ``every`` objects or ``seconds``
seconds, whichever comes first, for example::

    batch (local): 1200/100000 objects, 1196 ok, 4 failed, 41.3 objects/s, ETA 39 min 52 s
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

__all__ = ["BatchProgress", "format_eta"]


def format_eta(seconds: float) -> str:
    """``1 h 02 min``, ``39 min 52 s``, ``8 s``: a duration to read at a glance."""
    s = max(0, int(round(seconds)))
    if s >= 3600:
        return f"{s // 3600} h {s % 3600 // 60:02d} min"
    if s >= 60:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s} s"


class BatchProgress:
    """Progress over ``total`` objects on ``stream`` (default stderr); see the module doc.

    ``every``: objects between two lines (default: a tenth of the batch); ``seconds``: the
    longest time between two lines while objects finish; ``terminal``: force the bar (True)
    or the lines (False) instead of asking ``stream.isatty()``.
    """

    def __init__(
        self,
        total: int,
        executor: str = "local",
        *,
        every: int | None = None,
        seconds: float = 30.0,
        stream: TextIO | None = None,
        terminal: bool | None = None,
    ) -> None:
        self.total, self.done, self.failed = total, 0, 0
        self.desc = f"batch ({executor})"
        self.stream = stream if stream is not None else sys.stderr
        self.every = max(1, every if every is not None else -(-total // 10))
        self.seconds = seconds
        self.t0 = self._last_time = time.monotonic()
        self._last_done = 0
        tty = terminal if terminal is not None else self.stream.isatty()
        self._bar: Any = None
        if tty and total:
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=self.desc, unit="obj", leave=False, file=self.stream)

    def update(self, ok: bool) -> None:
        """One more object finished (``ok`` or failed)."""
        self.done += 1
        self.failed += not ok
        if self._bar is not None:
            self._bar.set_postfix(ok=self.done - self.failed, failed=self.failed, refresh=False)
            self._bar.update(1)
            return
        now = time.monotonic()
        due = self.done - self._last_done >= self.every or now - self._last_time >= self.seconds
        if due or self.done == self.total:
            self._last_done, self._last_time = self.done, now
            print(self.line(now), file=self.stream, flush=True)

    def line(self, now: float | None = None) -> str:
        """The progress line as it stands."""
        elapsed = (time.monotonic() if now is None else now) - self.t0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        text = (
            f"{self.desc}: {self.done}/{self.total} objects, {self.done - self.failed} ok, "
            f"{self.failed} failed, {rate:.3g} objects/s"
        )
        if self.done < self.total and rate > 0:
            text += f", ETA {format_eta((self.total - self.done) / rate)}"
        return text

    def close(self) -> None:
        """Remove the bar (the lines stay: they are the log's record)."""
        if self._bar is not None:
            self._bar.close()
