"""Checks the command line makes before any computation starts.

An output path that cannot be written, or a model that cannot answer the command, is found
out in the first milliseconds (exit 2, one line), not after minutes of work.
"""
from __future__ import annotations

import os
from pathlib import Path

from continuation.cli._common import UsageError

def characteristic_of(model, command: str):
    """``model.characteristic()``, or a UsageError (exit 2) when the model has none: the
    model's own message says which commands it supports."""
    try:
        return model.characteristic()
    except NotImplementedError as exc:
        raise UsageError(str(exc) or f"model: {model.name} has no characteristic equation, "
                                     f"which `{command}` needs") from None


def check_output_file(path: str, option: str) -> Path:
    """Refuse an output file that cannot be written: empty name, a directory, a missing or
    read-only parent folder.  Nothing is created."""
    if not path or not path.strip():
        raise UsageError(f"{option}: empty file name")
    target = Path(path)
    if target.is_dir() or path.endswith(os.sep):
        raise UsageError(f"{option}: {path} is a directory; give a file name")
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise UsageError(f"{option}: folder {parent} of {path} does not exist")
    if target.exists() and not os.access(target, os.W_OK):
        raise UsageError(f"{option}: {path} is not writable")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{option}: folder {parent} of {path} is not writable")
    return target
