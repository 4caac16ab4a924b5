"""One writer at a time: an exclusive, non-blocking lock on a file, holding the writer's pid.

Used by sweep result files and report builds.  The lock goes with the process (``flock``), so a
killed writer never leaves a stale lock; the empty lock file stays, since removing it would
let a second writer lock a new file while the first still holds the old one.
"""
from __future__ import annotations

import os

try:  # POSIX; elsewhere nothing is locked
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None


class Busy(Exception):
    """Another process holds the lock; ``holder`` is its pid as it wrote it (or "unknown")."""

    def __init__(self, holder: str):
        super().__init__(f"locked by process {holder}")
        self.holder = holder


def acquire(path) -> int:
    """Lock ``path`` (created if absent) and write this process' pid in it; returns the file
    descriptor, whose ``os.close`` releases the lock.  Raises :class:`Busy`."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    if fcntl is not None:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 64).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise Busy(holder) from None
    os.ftruncate(fd, 0)
    os.write(fd, str(os.getpid()).encode())
    return fd
