"""Cache of computed report data, keyed by builder, options and code version.

The code version is a hash of every ``.py`` file of ``continuation/``, ``models/`` and
``reports/``, so editing any of them invalidates the cache; a second unchanged build reuses
everything.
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


def load(kind: str, id: str, quick: bool):
    """The cached data, or None when absent or unreadable (a damaged entry is dropped)."""
    path = cache_dir() / f"{kind}-{id}-{key(kind, id, quick)}.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        try:
            path.unlink()
        except OSError:
            pass
        return None


def store(kind: str, id: str, quick: bool, data) -> bool:
    """Store ``data``; a cache that cannot be written (full or read-only disk) is skipped,
    never an error of the build: returns whether the entry was stored."""
    directory = cache_dir()
    handle = None
    try:
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / f"{kind}-{id}-{key(kind, id, quick)}.json"
        with tempfile.NamedTemporaryFile("w", dir=directory, delete=False, suffix=".tmp") as handle:
            json.dump(data, handle)
        os.replace(handle.name, path)
        return True
    except OSError as exc:
        if handle is not None:
            try:
                os.unlink(handle.name)
            except OSError:
                pass
        _warn_once(f"cache not written ({exc.strerror or exc}); the build goes on without it")
        return False


_warned: set[str] = set()


def _warn_once(message: str) -> None:
    import sys
    if message not in _warned:
        _warned.add(message)
        sys.stderr.write(f"[report] {message}\n")
