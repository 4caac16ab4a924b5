"""A plain-text progress bar for long loops (parameter sweeps): done/total, rate, ETA.

Written to stderr; shown when stderr is a terminal, or when asked for (``enabled=True``).  On a
terminal the line is redrawn in place; elsewhere (a log file) a line is printed at most every
``log_interval`` seconds and at the end.
"""
from __future__ import annotations

import math
import sys
import time
from typing import TextIO

__all__ = ["Progress", "format_duration"]


def format_duration(seconds: float) -> str:
    """``h:mm:ss`` (or ``m:ss``); ``--:--`` when unknown."""
    if not math.isfinite(seconds) or seconds < 0:
        return "--:--"
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class Progress:
    """Progress of ``total`` items, ``initial`` of them already done before the start.

    Parameters
    ----------
    total : int
        Number of items.
    initial : int
        Items done before this run (resumed work); they do not count towards the rate.
    enabled : bool or None
        None: only when ``stream`` is a terminal.
    stream : text stream
        Defaults to ``sys.stderr``.
    label : str
        Prefix of the line.
    """

    def __init__(self, total: int, *, initial: int = 0, enabled: bool | None = None,
                 stream: TextIO | None = None, label: str = "points", width: int = 28,
                 min_interval: float = 0.1, log_interval: float = 5.0):
        if total < 0 or not 0 <= initial <= max(total, 0):
            raise ValueError(f"progress: need 0 <= initial <= total; got initial={initial}, "
                             f"total={total}")
        self.total = int(total)
        self.initial = int(initial)
        self.done = int(initial)
        self.stream = stream if stream is not None else sys.stderr
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = tty if enabled is None else bool(enabled)
        self.tty = tty
        self.label = label
        self.width = width
        self.min_interval = min_interval if tty else log_interval
        self.start = time.perf_counter()
        self._last = -math.inf
        self._closed = False

    @property
    def rate(self) -> float:
        """Items per second in this run."""
        elapsed = time.perf_counter() - self.start
        return (self.done - self.initial) / elapsed if elapsed > 0 else 0.0

    @property
    def eta(self) -> float:
        rate = self.rate
        return (self.total - self.done) / rate if rate > 0 else math.inf

    def line(self) -> str:
        frac = self.done / self.total if self.total else 1.0
        filled = int(round(frac * self.width))
        bar = "#" * filled + "-" * (self.width - filled)
        return (f"{self.label} {self.done}/{self.total} [{bar}] {100 * frac:5.1f}% "
                f"{self.rate:8.2f}/s ETA {format_duration(self.eta)}")

    def update(self, n: int = 1) -> None:
        self.done = min(self.done + n, self.total)
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last >= self.min_interval or self.done == self.total:
            self._last = now
            self._draw()

    def _draw(self, final: bool = False) -> None:
        if self.tty:
            self.stream.write("\r" + self.line() + ("\n" if final else ""))
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self.enabled:
            self._draw(final=True)

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
