"""Cache of computed report data, keyed by builder, options and code version.

The code version is a hash of every ``.py`` file of ``continuation/``, ``models/`` and
``reports/``, so editing any of them invalidates the cache; a second unchanged build reuses
everything: each figure's data and its drawn PNG and SVG (the drawing is a function of the
data and of the plotting code, both in the key), each value, each model's derivation checks.
Beside the entries, ``timings.json`` keeps how long each item took when it was last computed,
so the next build can start the longest first (:mod:`reports.parallel`).
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@lru_cache(maxsize=1)
def code_version() -> str:
    digest = hashlib.sha256()
    for package in ("continuation", "models", "reports"):
        for path in sorted((ROOT / package).rglob("*.py")):
            digest.update(str(path.relative_to(ROOT)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    return Path(os.environ.get("MOTILITY_CACHE", ROOT / ".cache" / "report"))


def key(kind: str, id: str, quick: bool) -> str:
    text = json.dumps({"kind": kind, "id": id, "quick": quick, "code": code_version()}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def entry(kind: str, id: str, quick: bool, suffix: str = ".json") -> Path:
    """Where the entry of (kind, id, quick) with this file ``suffix`` lives."""
    return cache_dir() / f"{kind}-{id}-{key(kind, id, quick)}{suffix}"


def load(kind: str, id: str, quick: bool):
    """The cached data, or None when absent or unreadable (a damaged entry is dropped)."""
    raw = load_bytes(kind, id, quick)
    if raw is None:
        return None
    try:
        return json.loads(raw)
    except ValueError:
        _drop(entry(kind, id, quick))
        return None


def load_bytes(kind: str, id: str, quick: bool, suffix: str = ".json") -> bytes | None:
    """The cached file's bytes, or None when absent or unreadable (then it is dropped)."""
    path = entry(kind, id, quick, suffix)
    try:
        return path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError:
        _drop(path)
        return None


def _drop(path: Path) -> None:
    try:
        path.unlink()
    except OSError:
        pass


def store(kind: str, id: str, quick: bool, data) -> bool:
    """Store ``data``; a cache that cannot be written (full or read-only disk) is skipped,
    never an error of the build: returns whether the entry was stored."""
    return store_bytes(kind, id, quick, json.dumps(data).encode())


def store_bytes(kind: str, id: str, quick: bool, raw: bytes, suffix: str = ".json") -> bool:
    """Store a file's bytes atomically (a reader sees the whole entry or none); skipped with a
    warning when the cache cannot be written."""
    return store_file(entry(kind, id, quick, suffix).name, raw)


TIMINGS = "timings.json"


def timings() -> dict[str, float]:
    """Seconds each item took when last computed, by ``"kind:id:quick|full"`` ({} if none)."""
    try:
        data = json.loads((cache_dir() / TIMINGS).read_text())
    except (OSError, ValueError):
        return {}
    return {str(k): float(v) for k, v in data.items()} if isinstance(data, dict) else {}


def timing_key(kind: str, id: str, quick: bool) -> str:
    return f"{kind}:{id}:{'quick' if quick else 'full'}"


def store_timings(measured: dict[str, float]) -> None:
    """Merge newly measured seconds into ``timings.json`` (scheduling hints only: losing
    them costs a less balanced build, never a wrong one)."""
    if not measured:
        return
    merged = {**timings(), **measured}
    store_file(TIMINGS, json.dumps(merged, indent=0, sort_keys=True).encode())


def store_file(name: str, raw: bytes) -> bool:
    """Write ``name`` in the cache folder atomically; False (and a warning, once) when the
    disk refuses."""
    directory = cache_dir()
    handle = None
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("wb", dir=directory, delete=False, suffix=".tmp") as handle:
            handle.write(raw)
        os.replace(handle.name, directory / name)
        return True
    except OSError as exc:
        if handle is not None:
            _drop(Path(handle.name))
        _warn_once(f"cache not written ({exc.strerror or exc}); the build goes on without it")
        return False


_warned: set[str] = set()


def _warn_once(message: str) -> None:
    import sys
    if message not in _warned:
        _warned.add(message)
        sys.stderr.write(f"[report] {message}\n")
