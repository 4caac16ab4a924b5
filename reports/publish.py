"""Where a report build lives and how it replaces the previous one, in one atomic step.

``motility report --out DIR`` never writes into a folder it did not create.  The report is a
symbolic link ``DIR -> .DIR.builds/<build id>``; each build is written into its own folder
under ``.DIR.builds/``, finished with the marker file ``.motility-report`` (what was built,
whether it is complete), and published by atomically replacing the link.  A build killed at
any moment therefore leaves ``DIR`` pointing at the previous report, whole; its half-written
folder is removed by the next build (one build at a time holds ``.DIR.builds/.lock``).

``DIR`` is accepted when absent, an empty folder, a link made here, or a folder with the
marker (or the ``report.json`` of a report built before the marker existed); anything else is
refused (ValueError, exit 2) before any work starts.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import time
from pathlib import Path

from continuation.locking import Busy, acquire

__all__ = ["ReportTarget", "MARKER"]

MARKER = ".motility-report"


class ReportTarget:
    """The report folder ``out`` and its builds; a context manager holding the build lock."""

    def __init__(self, out: str):
        if not out or not str(out).strip():
            raise ValueError("--out: empty folder name; give a folder such as report")
        self.out = Path(os.path.abspath(out))
        self.builds = self.out.parent / f".{self.out.name}.builds"
        self._lock_fd: int | None = None
        self._check()

    # -- what DIR may be ----------------------------------------------------------------------
    def _check(self) -> None:
        out = self.out
        cwd = Path.cwd().resolve()
        resolved = out.resolve()
        if resolved == cwd or resolved in cwd.parents or resolved == Path.home().resolve():
            raise ValueError(f"--out: {out} is the current folder, one of its parents or the "
                             f"home folder; give a folder of its own, such as report")
        if out.is_symlink():
            if not self._ours(out):
                raise ValueError(f"--out: {out} is a symbolic link motility did not make; give "
                                 f"another folder")
            return
        if not out.exists():
            return
        if not out.is_dir():
            raise ValueError(f"--out: {out} is a file; give a folder")
        if any(out.iterdir()) and not _is_report(out):
            raise ValueError(f"--out: {out} is a folder motility did not create (not empty, no "
                             f"{MARKER} marker); give an empty or new folder")

    def _ours(self, link: Path) -> bool:
        target = os.readlink(link)
        return Path(target).parent.name == self.builds.name and not Path(target).is_absolute()

    # -- the lock and the leftovers -----------------------------------------------------------
    def __enter__(self) -> "ReportTarget":
        self.out.parent.mkdir(parents=True, exist_ok=True)
        self.builds.mkdir(exist_ok=True)
        try:
            self._lock_fd = acquire(self.builds / ".lock")
        except Busy as busy:
            raise ValueError(f"--out: another report build (process {busy.holder}) is writing "
                             f"{self.out}; wait for it or give another folder") from None
        self.clean()
        return self

    def __exit__(self, *exc) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    @property
    def lock_descriptor(self) -> int | None:
        """The open descriptor holding the build lock (a forked worker must close its copy:
        an ``flock`` lasts while any copy is open, so a worker outliving a killed build would
        keep the next build out)."""
        return self._lock_fd

    def current(self) -> Path | None:
        """The folder ``out`` shows now (a build, or a report of the older layout)."""
        if self.out.is_symlink():
            target = self.out.parent / os.readlink(self.out)
            return target if target.is_dir() else None
        return self.out if self.out.is_dir() and _is_report(self.out) else None

    def manifest(self) -> dict | None:
        """The current report's marker contents (None when there is no report)."""
        current = self.current()
        if current is None:
            return None
        try:
            return json.loads((current / MARKER).read_text())
        except (OSError, ValueError):  # a report of the older layout: its summary says
            try:
                summary = json.loads((current / "report.json").read_text())
            except (OSError, ValueError):
                return {"complete": False, "legacy": True}
            return {"complete": True, "quick": bool(summary.get("quick")), "legacy": True}

    def clean(self) -> None:
        """Remove what dead builds left: build folders not shown by ``out``, stray links, and
        the temporary folders of the older layout (``.DIR-xxxxxxxx``, ``.DIR-old-PID``)."""
        current = self.current()
        if current is None and not (self.out.exists() or self.out.is_symlink()):
            current = self._recover()
        for entry in self.builds.iterdir():
            if entry.name == ".lock" or (current is not None and entry == current):
                continue
            _remove(entry)
        pattern = re.compile(rf"^\.{re.escape(self.out.name)}-([a-z0-9_]{{8}}|old-\d+|link-.+)$")
        for entry in self.out.parent.iterdir():
            if pattern.match(entry.name):
                _remove(entry)

    def _recover(self) -> Path | None:
        """``out`` is absent but a finished report is among the builds (a build killed between
        moving an older-layout report aside and linking the new one): show the newest again."""
        # a build is finished once its marker is written (last); a moved older-layout report
        # has none, but was whole when it was moved
        finished = [entry for entry in self.builds.iterdir() if entry.is_dir() and (
            (entry / MARKER).is_file() or (entry.name.startswith("previous-") and _is_report(entry)))]
        if not finished:
            return None
        newest = max(finished, key=lambda entry: entry.stat().st_mtime)
        self._link(newest)
        return newest

    def _link(self, build: Path) -> None:
        """Point ``out`` at ``build`` in one rename (a new link moved over the old one)."""
        link = self.out.parent / f".{self.out.name}-link-{os.getpid()}"
        if link.is_symlink() or link.exists():
            link.unlink()
        os.symlink(os.path.join(self.builds.name, build.name), link)
        os.replace(link, self.out)
        _sync_folder(self.out.parent)

    # -- a build --------------------------------------------------------------------------------
    def new_build(self) -> Path:
        """A fresh folder for a build (mode from the umask, as any folder the user makes)."""
        folder = self.builds / f"{time.strftime('%Y%m%dT%H%M%S')}-{os.getpid()}-{time.time_ns() % 10**6}"
        os.mkdir(folder)
        return folder

    def publish(self, build: Path, manifest: dict) -> None:
        """Write the marker, then show ``build`` as ``out`` in one rename; drop the old build."""
        _write_synced(build / MARKER, json.dumps(manifest, indent=1))
        _sync_folder(build)
        previous = self.current()
        if self.out.exists() and not self.out.is_symlink():
            # an empty folder, or a report of the older layout: moved among the builds first
            if _is_report(self.out):
                os.rename(self.out, self.builds / f"previous-{os.getpid()}")
                previous = self.builds / f"previous-{os.getpid()}"
            else:
                self.out.rmdir()
        self._link(build)
        if previous is not None and previous.resolve() != build.resolve():
            _remove(previous)

    def discard(self, build: Path) -> None:
        _remove(build)


def _is_report(folder: Path) -> bool:
    if (folder / MARKER).is_file():
        return True
    try:  # a report built before the marker existed
        summary = json.loads((folder / "report.json").read_text())
    except (OSError, ValueError):
        return False
    return isinstance(summary, dict) and {"figures", "environment"} <= set(summary)


def _remove(path: Path) -> None:
    if path.is_symlink() or path.is_file():
        path.unlink(missing_ok=True)
    elif path.is_dir():
        shutil.rmtree(path, ignore_errors=True)


def _write_synced(path: Path, text: str) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())


def _sync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
