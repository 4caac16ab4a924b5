"""Parameter sweeps: one analysis per parameter point, written incrementally, resumable.

``sweep(points, analysis)`` evaluates ``analysis(point) -> row`` at every point (a mapping of
parameter names to values) and writes one JSON line per point to ``out`` as soon as it is
done (flushed): the swept parameters under their own names, ``index`` (the point's position in
``points``) and the analysis' columns.  Run again with ``resume=True`` and the finished points
are read back (matched by their parameter values, to 12 significant digits, so that a file
written with other float formatting still matches) and only the missing ones are computed.

Executors give the same rows: ``"serial"``; ``"processes"`` (``concurrent.futures``, local
cores); ``"dask"`` (a ``dask.distributed.LocalCluster`` started for the call, on loopback) or
``"dask:tcp://host:port"`` (an existing scheduler).  dask is the optional extra
``motility[dask]``, imported only when asked for.

``analysis`` must be picklable for the parallel executors: a module-level function or a
``functools.partial`` of one.  Rows are normalised through JSON (numpy scalars become Python
numbers, NaN becomes null) so that what a sweep returns is what a resumed sweep reads back.
"""
from __future__ import annotations

import itertools
import json
import math
import os
import pickle
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from continuation.atlas.progress import Progress
from continuation.records import to_jsonable

__all__ = ["grid", "sweep", "SweepResult", "point_key", "EXECUTORS"]

EXECUTORS = ("serial", "processes", "dask", "dask:ADDRESS")

Analysis = Callable[[dict], Mapping[str, Any]]


# ---------------------------------------------------------------------------------------------
# points


def grid(**axes) -> list[dict]:
    """All combinations of the axes, the first axis varying slowest.

    Each axis is ``name=(lo, hi, n)`` (a tuple: ``n`` evenly spaced values, ends included),
    ``name=[v0, v1, ...]`` (a list or array of values) or ``name=value`` (held fixed).

    >>> grid(a=(0, 1, 3), b=[10])
    [{'a': 0.0, 'b': 10.0}, {'a': 0.5, 'b': 10.0}, {'a': 1.0, 'b': 10.0}]
    """
    if not axes:
        raise ValueError("grid: give at least one axis, name=(lo, hi, n)")
    values = {}
    for name, spec in axes.items():
        if isinstance(spec, tuple):
            if len(spec) != 3 or isinstance(spec[2], bool) or not isinstance(spec[2], (int, np.integer)):
                raise ValueError(f"{name}: expected (lo, hi, n) with an integer n; got {spec!r}")
            lo, hi, n = float(spec[0]), float(spec[1]), int(spec[2])
            if n < 1 or not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError(f"{name}: need finite lo, hi and n in [1, inf); got {spec!r}")
            vals = [lo] if n == 1 else [float(v) for v in np.linspace(lo, hi, n)]
        elif isinstance(spec, (list, np.ndarray)):
            vals = [float(v) for v in np.asarray(spec, dtype=float).ravel()]
            if not vals:
                raise ValueError(f"{name}: empty list of values")
        else:
            vals = [float(spec)]
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"{name}: values must be finite; got {spec!r}")
        values[name] = vals
    names = list(values)
    return [dict(zip(names, combo)) for combo in itertools.product(*values.values())]


def _norm(value) -> str:
    if isinstance(value, str):
        return "s:" + value
    v = float(value)
    if v == 0:
        return "0"
    return format(v, ".12g")


def point_key(point: Mapping[str, Any], names: Sequence[str] | None = None) -> tuple:
    """A hashable key of a point, insensitive to float formatting (12 significant digits)."""
    names = sorted(point) if names is None else names
    return tuple((n, _norm(point[n])) for n in names)


# ---------------------------------------------------------------------------------------------
# results


@dataclass
class SweepResult:
    """Rows of a sweep, in the order of the points.

    ``rows`` holds the finished points only (``complete`` says whether all are there);
    ``computed`` were evaluated by this call, ``reused`` read back from ``path``.
    """

    parameters: tuple[str, ...]
    rows: list[dict]
    total: int
    computed: int = 0
    reused: int = 0
    errors: int = 0
    elapsed: float = 0.0
    executor: str = "serial"
    path: str | None = None

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    @property
    def complete(self) -> bool:
        return len(self.rows) == self.total and self.errors == 0

    def _repr_html_(self) -> str:
        from continuation.records import html_table
        columns = ", ".join(self.rows[0]) if self.rows else None
        return html_table("Sweep", [("parameters", ", ".join(self.parameters)),
                                    ("points", f"{len(self.rows)} of {self.total}"),
                                    ("complete", "yes" if self.complete else "no"), ("errors", self.errors),
                                    ("computed / reused", f"{self.computed} / {self.reused}"),
                                    ("elapsed", f"{self.elapsed:.3g} s"), ("executor", self.executor),
                                    ("columns", columns), ("file", self.path)])

    @property
    def rate(self) -> float:
        """Points computed per second in this call."""
        return self.computed / self.elapsed if self.elapsed > 0 else math.nan

    def column(self, name: str) -> np.ndarray:
        if self.rows and name not in self.rows[0]:
            raise ValueError(f"unknown column {name!r}; columns: {', '.join(self.rows[0])}")
        return np.array([row.get(name) for row in self.rows])

    def pivot(self, x: str, y: str, column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(xs, ys, Z)`` with ``Z[j, i]`` the column at (xs[i], ys[j]); NaN where missing."""
        xs = np.unique(self.column(x).astype(float))
        ys = np.unique(self.column(y).astype(float))
        Z = np.full((len(ys), len(xs)), np.nan)
        for row in self.rows:
            value = row.get(column)
            if value is None:
                continue
            Z[np.searchsorted(ys, row[y]), np.searchsorted(xs, row[x])] = float(value)
        return xs, ys, Z


# ---------------------------------------------------------------------------------------------
# evaluation (runs in workers)


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    raise TypeError(f"analysis row value of type {type(obj).__name__} is not JSON-serialisable")


def _line(index: int, point: Mapping[str, Any], result: Mapping[str, Any]) -> str:
    row = {"index": index}
    row.update(point)
    for key, value in result.items():
        if key in row:
            raise ValueError(f"analysis column {key!r} clashes with a parameter name or 'index'")
        row[key] = value
    return json.dumps(to_jsonable(row), default=_json_default)


def _evaluate_chunk(analysis: Analysis, chunk: Sequence[tuple[int, dict]],
                    record_errors: bool) -> list[tuple[int, str | None, BaseException | None]]:
    """Evaluate points in order; stop the chunk at the first failure unless recording."""
    out = []
    for index, point in chunk:
        try:
            result = analysis(dict(point))
            if not isinstance(result, Mapping):
                raise TypeError(f"analysis must return a mapping (a row); got "
                                f"{type(result).__name__}")
            out.append((index, _line(index, point, result), None))
        except Exception as exc:  # reported to the caller with the point
            if record_errors:
                row = {"error": f"{type(exc).__name__}: {exc}"}
                out.append((index, _line(index, point, row), exc))
            else:
                out.append((index, None, exc))
                break
    return out


# ---------------------------------------------------------------------------------------------
# the file


def _read_done(path: Path, names: Sequence[str]) -> dict[tuple, dict]:
    """Finished rows in ``path`` keyed by their point; unreadable (truncated) lines skipped."""
    done: dict[tuple, dict] = {}
    if not path.exists():
        return done
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            line = line.strip()
            if not line:
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue
            if not isinstance(row, dict) or "error" in row or any(n not in row for n in names):
                continue
            try:
                done[point_key(row, names)] = row
            except (TypeError, ValueError):
                continue
    return done


def _open_for_append(path: Path):
    path.parent.mkdir(parents=True, exist_ok=True)
    needs_newline = False
    if path.exists() and path.stat().st_size > 0:
        with open(path, "rb") as fh:
            fh.seek(-1, os.SEEK_END)
            needs_newline = fh.read(1) != b"\n"
    fh = open(path, "a", encoding="utf-8")
    if needs_newline:
        fh.write("\n")  # an interrupted write left half a line: start afresh after it
    return fh


# ---------------------------------------------------------------------------------------------
# the driver


def sweep(points: Iterable[Mapping[str, Any]], analysis: Analysis, *, executor: str = "serial",
          out: str | os.PathLike | None = None, resume: bool = True,
          progress: bool | None = None, max_workers: int | None = None,
          chunksize: int | None = None, max_points: int | None = None,
          on_error: str = "raise", cluster_kwargs: Mapping[str, Any] | None = None) -> SweepResult:
    """Evaluate ``analysis`` at every point; rows written to ``out`` (JSON lines) as they finish.

    Parameters
    ----------
    points : iterable of mappings
        Parameter points, all with the same names (see :func:`grid`).
    analysis : callable
        ``analysis(point_dict) -> row mapping`` (JSON-serialisable values; numpy scalars are
        fine).  Picklable for ``processes``/``dask``.
    executor : str
        ``"serial"``, ``"processes"``, ``"dask"`` or ``"dask:ADDRESS"``.
    out : path, optional
        JSON-lines file; with ``resume=True`` its finished points are reused, with
        ``resume=False`` it is overwritten.
    progress : bool or None
        Progress bar on stderr; None shows it only when stderr is a terminal.
    max_workers : int, optional
        Processes (``processes``) or workers (``dask``); default: the number of cores.
    chunksize : int, optional
        Points per task for the parallel executors (default: about 8 tasks per worker, at most
        64 points each).
    max_points : int, optional
        Compute at most this many missing points, then return (``complete`` is False).
    on_error : str
        ``"raise"``: the first failing analysis stops the sweep (finished rows are kept in
        ``out``) and its exception propagates; ``"record"``: the row gets an ``error`` column
        and the sweep goes on (such rows are computed again on resume).
    cluster_kwargs : mapping, optional
        Extra keyword arguments of ``dask.distributed.LocalCluster`` (e.g. ``processes=False``).

    Returns
    -------
    SweepResult
        Rows sorted by point index.
    """
    points = [dict(p) for p in points]
    mode = _check_executor(executor)
    if on_error not in ("raise", "record"):
        raise ValueError(f"on_error must be 'raise' or 'record'; got {on_error!r}")
    for label, value in (("max_workers", max_workers), ("chunksize", chunksize)):
        if value is not None and not (isinstance(value, int) and value >= 1):
            raise ValueError(f"{label} must be an integer in [1, inf); got {value!r}")
    if max_points is not None and not (isinstance(max_points, int) and max_points >= 0):
        raise ValueError(f"max_points must be an integer in [0, inf); got {max_points!r}")
    if not callable(analysis):
        raise ValueError(f"analysis must be callable; got {type(analysis).__name__}")
    names = tuple(points[0]) if points else ()
    for i, p in enumerate(points):
        if set(p) != set(names):
            raise ValueError(f"points[{i}]: parameters {sorted(p)} differ from points[0]'s "
                             f"{sorted(names)}")
        if "index" in p or "error" in p:
            raise ValueError(f"points[{i}]: 'index' and 'error' are reserved column names")
    if mode == "processes":
        try:
            pickle.dumps(analysis)
        except Exception as exc:
            raise ValueError("analysis must be picklable for executor='processes' (a "
                             "module-level function or functools.partial of one); got "
                             f"{analysis!r}: {exc}") from None

    start = time.perf_counter()
    path = Path(out) if out is not None else None
    rows: dict[int, dict] = {}
    if path is not None and resume:
        done = _read_done(path, names)
        for i, p in enumerate(points):
            row = done.get(point_key(p, names))
            if row is not None:
                row = dict(row)
                row["index"] = i
                row.update(p)
                rows[i] = row
    elif path is not None and path.exists():
        path.unlink()
    reused = len(rows)
    pending = [(i, p) for i, p in enumerate(points) if i not in rows]
    if max_points is not None:
        pending = pending[:max_points]

    result = SweepResult(parameters=names, rows=[], total=len(points), reused=reused,
                         executor=executor, path=str(path) if path is not None else None)
    bar = Progress(len(points), initial=reused, enabled=progress, label="sweep")
    fh = _open_for_append(path) if path is not None else None
    failure: BaseException | None = None

    def take(batch):
        nonlocal failure
        for index, line, exc in batch:
            if line is not None:
                row = json.loads(line)
                if exc is None:
                    rows[index] = row
                    result.computed += 1
                else:
                    rows[index] = row
                    result.errors += 1
                if fh is not None:
                    fh.write(line + "\n")
                    fh.flush()
                bar.update(1)
            if exc is not None and on_error == "raise" and failure is None:
                failure = exc
                try:
                    exc.add_note(f"in sweep at point {index}: {points[index]}")
                except AttributeError:  # Python < 3.11
                    pass

    try:
        if pending:
            if mode == "serial":
                for item in pending:
                    take(_evaluate_chunk(analysis, [item], on_error == "record"))
                    if failure is not None:
                        break
            else:
                workers = max_workers or os.cpu_count() or 1
                size = chunksize or max(1, min(64, math.ceil(len(pending) / (8 * workers))))
                chunks = [pending[k:k + size] for k in range(0, len(pending), size)]
                if mode == "processes":
                    _run_processes(analysis, chunks, workers, on_error == "record", take,
                                   lambda: failure is not None)
                else:
                    _run_dask(executor, analysis, chunks, workers, on_error == "record", take,
                              lambda: failure is not None, cluster_kwargs or {})
    finally:
        if fh is not None:
            fh.close()
        bar.close()
    result.rows = [rows[i] for i in sorted(rows)]
    result.elapsed = time.perf_counter() - start
    if failure is not None:
        raise failure
    return result


def _check_executor(executor) -> str:
    if executor in ("serial", "processes", "dask"):
        return executor
    if isinstance(executor, str) and executor.startswith("dask:") and len(executor) > 5:
        return "dask-address"
    raise ValueError("executor must be 'serial', 'processes', 'dask' or 'dask:ADDRESS' "
                     f"(e.g. dask:tcp://127.0.0.1:8786); got {executor!r}")


def _run_processes(analysis, chunks, workers, record, take, failed) -> None:
    pool = ProcessPoolExecutor(max_workers=min(workers, len(chunks)))
    try:
        futures = {pool.submit(_evaluate_chunk, analysis, chunk, record) for chunk in chunks}
        while futures:
            finished, futures = wait(futures, return_when=FIRST_COMPLETED)
            for fut in finished:
                if not fut.cancelled():
                    take(fut.result())
            if failed():
                for fut in futures:
                    fut.cancel()
                for fut in futures:  # chunks already running still finish: keep their rows
                    if not fut.cancelled():
                        take(fut.result())
                break
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _run_dask(executor, analysis, chunks, workers, record, take, failed, cluster_kwargs) -> None:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ValueError("executor 'dask' needs dask.distributed: pip install "
                         "'motility[dask]' (or 'dask[distributed]')") from None
    cluster = None
    if executor == "dask":
        kwargs = {"n_workers": workers, "threads_per_worker": 1, "host": "127.0.0.1",
                  "dashboard_address": None}
        kwargs.update(cluster_kwargs)
        if not kwargs.get("processes", True):
            kwargs.pop("host", None)  # in-process workers talk over inproc://
        cluster = LocalCluster(**kwargs)
        client = Client(cluster)
    else:
        client = Client(executor[len("dask:"):])
    try:
        futures = [client.submit(_evaluate_chunk, analysis, chunk, record, pure=False)
                   for chunk in chunks]
        stream = as_completed(futures)
        for fut in stream:
            take(fut.result())
            if failed():
                pending = [f for f in futures if not f.done()]
                client.cancel(pending)
                return
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
