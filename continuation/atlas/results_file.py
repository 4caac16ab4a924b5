"""The JSON-lines file of a sweep: a header naming what was computed, checked rows, one writer.

Layout of ``F``::

    {"motility_sweep": 1, "parameters": ["y", "tau2"], "spec": {...}}   <- header, first line
    {"index": 0, "y": 0.97, "tau2": 0.005, ..., "check": "3f0c..."}     <- one row per point

The header's ``spec`` is everything the rows depend on besides the point (for the command
line: the model, its fixed parameter values, the code version of the computation).  A run
whose specification differs from the header is refused, naming the difference: resuming such a
file would mix rows of two computations.

Each row carries ``check``, a digest of the specification and of the row's own values (floats
to 12 significant digits, so that a file rewritten with another float formatting still
validates).  A row that does not parse (a line truncated by a killed process, NUL padding,
two rows merged by an outside writer) or whose digest does not match (edited by hand, or
written for another specification) is moved to ``F.quarantine`` and reported; ``F`` is then
rewritten, atomically, with the valid lines only, so it stays valid JSON lines.

One process writes ``F`` at a time: the sweep holds an exclusive lock on ``F.lock`` (released
by the kernel when the process ends, however it ends), and a second writer is refused.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from continuation.locking import Busy, acquire

__all__ = ["ResultsFile", "FORMAT", "row_check", "canonical"]

#: version of the file layout written in the header
FORMAT = 1
HEADER_KEY = "motility_sweep"


def canonical(value: Any) -> Any:
    """``value`` with floats as 12-significant-digit strings and keys sorted (for digests)."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        v = float(value)
        return "0" if v == 0 else format(v, ".12g")
    if isinstance(value, Mapping):
        return {str(k): canonical(value[k]) for k in sorted(value)}
    if isinstance(value, (list, tuple)):
        return [canonical(v) for v in value]
    return repr(value)


def _digest(value: Any) -> str:
    text = json.dumps(canonical(value), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def row_check(spec_digest: str, row: Mapping[str, Any]) -> str:
    """The ``check`` of a row: binds its values (all but ``index`` and ``check``) to the spec."""
    body = {k: v for k, v in row.items() if k not in ("index", "check")}
    return _digest([spec_digest, body])[:20]


def _differences(old: Mapping, new: Mapping, prefix: str = "") -> list[str]:
    """``key: old -> new`` for every leaf that differs between two specifications."""
    out = []
    for key in sorted(set(old) | set(new), key=str):
        a, b = old.get(key, "<absent>"), new.get(key, "<absent>")
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            out += _differences(a, b, f"{prefix}{key}.")
        elif canonical(a) != canonical(b):
            out.append(f"{prefix}{key}: {a!r} in the file, {b!r} now")
    return out


@dataclass
class ReadBack:
    """What an existing results file held: valid rows by point key, and what was set aside."""

    rows: list[dict] = field(default_factory=list)
    quarantined: int = 0
    quarantine_path: str | None = None


class ResultsFile:
    """A sweep's results file, opened for one run (a context manager holding the lock).

    Parameters
    ----------
    path : path
        The JSON-lines file.
    parameters : sequence of str
        Names of the swept parameters (every row carries them).
    spec : mapping
        JSON-serialisable description of the computation (see the module docstring).
    """

    def __init__(self, path: str | os.PathLike, parameters: Sequence[str],
                 spec: Mapping[str, Any]):
        self.path = Path(path)
        self.parameters = list(parameters)
        self.spec = json.loads(json.dumps(dict(spec), default=str))
        self.spec_digest = _digest({"parameters": self.parameters, "spec": self.spec})
        self.lock_path = self.path.with_name(self.path.name + ".lock")
        self.quarantine_path = self.path.with_name(self.path.name + ".quarantine")
        self._lock_fd: int | None = None
        self._fd: int | None = None

    # -- the lock ---------------------------------------------------------------------------
    def __enter__(self) -> "ResultsFile":
        if self.path.is_dir():
            raise ValueError(f"out: {self.path} is a directory; give a file name")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._lock_fd = acquire(self.lock_path)
        except Busy as busy:
            raise ValueError(f"out: {self.path} is being written by another sweep (process "
                             f"{busy.holder}); wait for it to finish or give another --out") from None
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            try:
                os.fsync(self._fd)
            except OSError:
                pass
            os.close(self._fd)
            self._fd = None
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # releases the lock; the empty lock file may stay
            self._lock_fd = None

    # -- reading ----------------------------------------------------------------------------
    def header(self) -> dict:
        return {HEADER_KEY: FORMAT, "parameters": self.parameters, "spec": self.spec}

    def read(self) -> ReadBack:
        """Valid rows of the existing file (none when absent); bad lines quarantined.

        Raises ValueError when the file holds another computation (its header's parameters
        or specification differ), naming the difference.
        """
        result = ReadBack()
        if not self.path.exists() or self.path.stat().st_size == 0:
            return result
        raw = self.path.read_bytes()
        lines = raw.split(b"\n")
        header, good, bad = None, [], []
        for number, line in enumerate(lines):
            if not line.strip():
                continue
            parsed = _parse(line)
            if number == 0 and isinstance(parsed, dict) and HEADER_KEY in parsed:
                header = parsed
                continue
            if isinstance(parsed, dict) and self._valid(parsed):
                good.append((line, parsed))
            else:
                bad.append(line)
        if header is not None:
            self._compare(header)
        elif not good and not bad:
            return result
        elif good:
            pass  # a damaged header: rows that validate against this spec are kept
        else:
            raise ValueError(f"out: {self.path} is not a sweep results file written by motility "
                             f"(no header line); give another --out")
        if bad or header is None:
            self._quarantine(bad, [line for line, _ in good])
            result.quarantined = len(bad)
            result.quarantine_path = str(self.quarantine_path) if bad else None
        result.rows = [row for _, row in good]
        return result

    def _valid(self, row: dict) -> bool:
        if any(name not in row for name in self.parameters):
            return False
        check = row.get("check")
        return isinstance(check, str) and check == row_check(self.spec_digest, row)

    def _compare(self, header: dict) -> None:
        if header.get(HEADER_KEY) != FORMAT:
            raise ValueError(f"out: {self.path} has sweep file format {header.get(HEADER_KEY)!r}; "
                             f"this version reads format {FORMAT}; give another --out")
        old = {"parameters": header.get("parameters"), **(header.get("spec") or {})}
        new = {"parameters": self.parameters, **self.spec}
        diff = _differences(old, new)
        if diff:
            raise ValueError(f"out: {self.path} holds another sweep ({'; '.join(diff[:4])}"
                             f"{'; ...' if len(diff) > 4 else ''}); give another --out or delete it")

    def _quarantine(self, bad: list[bytes], good: list[bytes]) -> None:
        """Append ``bad`` lines to the quarantine file, then rewrite ``F`` atomically."""
        if bad:
            with open(self.quarantine_path, "ab") as fh:
                for line in bad:
                    fh.write(line.replace(b"\x00", b"\\0") + b"\n")
                fh.flush()
                os.fsync(fh.fileno())
        self._rewrite(good)

    def _rewrite(self, lines: list[bytes]) -> None:
        data = json.dumps(self.header()).encode() + b"\n" + b"".join(line + b"\n" for line in lines)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}-", dir=self.path.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, self.path)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise

    # -- writing ----------------------------------------------------------------------------
    def start(self, fresh: bool) -> None:
        """Open for appending; ``fresh`` (or an absent file) starts a new file with the header."""
        if fresh or not self.path.exists() or self.path.stat().st_size == 0:
            self._rewrite([])
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def append(self, row: Mapping[str, Any]) -> dict:
        """Write one row (with its ``check``) in a single ``write``; returns the stored row."""
        stored = dict(row)
        stored["check"] = row_check(self.spec_digest, stored)
        data = (json.dumps(stored, allow_nan=False) + "\n").encode()
        while data:  # a short write is retried; a full disk then raises ENOSPC itself, and the
            data = data[os.write(self._fd, data):]  # partial line is quarantined on resume
        return stored


def _parse(line: bytes):
    try:
        return json.loads(line.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
