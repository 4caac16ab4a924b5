"""Parameter sweeps: one analysis per parameter point, written incrementally, resumable.

``sweep(points, analysis)`` evaluates ``analysis(point) -> row`` at every point (a mapping of
parameter names to values) and writes one JSON line per point to ``out`` as soon as it is
done (flushed): the swept parameters under their own names, ``index`` (the point's position in
``points``) and the analysis' columns.  Run again with ``resume=True`` and the finished points
are read back (matched by their parameter values, to 12 significant digits, so that a file
written with other float formatting still matches) and only the missing ones are computed.
The file names what it holds (``spec``: model, fixed parameters, code version) and each row is
checked against it, so a run of another computation is refused instead of resumed, damaged
lines are set aside, and one sweep at a time writes it (:mod:`continuation.atlas.results_file`).

Executors give the same rows: ``"serial"``; ``"processes"`` (``concurrent.futures``, local
cores); ``"dask"`` (a ``dask.distributed.LocalCluster`` started for the call, on loopback) or
``"dask:tcp://host:port"`` (an existing scheduler).  dask is the optional extra
``motility[dask]``, imported only when asked for.

``analysis`` must be picklable for the parallel executors: a module-level function or a
``functools.partial`` of one.  The parallel executors deal the points into chunks that each
sample the whole grid (:func:`interleaved_chunks`), and run the analysis' ``prepare`` hook
once per process (:func:`prepare`).  Rows are normalised through JSON (numpy scalars become Python
numbers, NaN becomes null) so that what a sweep returns is what a resumed sweep reads back.
"""
from __future__ import annotations

import functools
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
from continuation.atlas.results_file import ResultsFile
from continuation.errors import NumericalFailure
from continuation.records import to_jsonable
from continuation.validation import check_choice, check_int, check_real

__all__ = ["grid", "sweep", "Sweep", "SweepOptions", "SweepResult", "point_key", "EXECUTORS",
           "MAX_GRID_POINTS", "interleaved_chunks", "prepare"]

EXECUTORS = ("serial", "processes", "dask", "dask:ADDRESS")

#: the most points :func:`grid` builds (each point is a dict held in memory with its row)
MAX_GRID_POINTS = 1_000_000

#: column names a point or an analysis row may not use
RESERVED = frozenset({"index", "error", "check"})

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
    _check_size(axes)
    values = {}
    for name, spec in axes.items():
        if isinstance(spec, tuple):
            if len(spec) != 3 or isinstance(spec[2], bool) or not isinstance(spec[2], (int, np.integer)):
                raise ValueError(f"{name}: expected (lo, hi, n) with an integer n; got {spec!r}")
            lo, hi, n = float(spec[0]), float(spec[1]), int(spec[2])
            if n < 1 or not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError(f"{name}: need finite lo, hi and n in [1, inf); got {spec!r}")
            if n > 1 and not lo < hi:
                # reversed or empty: refused rather than swept backwards or as n copies of lo
                raise ValueError(f"{name}: need lo < hi for n = {n} points (or n = 1); "
                                 f"got {spec!r}")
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


def _check_size(axes: Mapping[str, Any]) -> None:
    """Refuse a grid of more than MAX_GRID_POINTS points before building any of it."""
    total = 1
    for spec in axes.values():
        if isinstance(spec, tuple) and len(spec) == 3 and isinstance(spec[2], (int, np.integer)):
            total *= max(int(spec[2]), 1)
        elif isinstance(spec, (list, np.ndarray)):
            total *= max(len(spec) if isinstance(spec, list) else int(np.size(spec)), 1)
    if total > MAX_GRID_POINTS:
        raise ValueError(f"grid: at most {MAX_GRID_POINTS} points in all; got {total} "
                         f"({' x '.join(str(_axis_len(s)) for s in axes.values())}); "
                         f"split the sweep")


def _axis_len(spec) -> int:
    if isinstance(spec, tuple) and len(spec) == 3:
        return int(spec[2])
    if isinstance(spec, (list, np.ndarray)):
        return len(spec)
    return 1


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
    ``computed`` were evaluated by this call, ``reused`` read back from ``path``;
    ``quarantined`` lines of ``path`` did not validate and were moved to ``quarantine_path``.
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
    quarantined: int = 0
    quarantine_path: str | None = None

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
        return to_jsonable(obj.item())
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    raise TypeError(f"analysis row value of type {type(obj).__name__} is not JSON-serialisable")


def _line(index: int, point: Mapping[str, Any], result: Mapping[str, Any]) -> str:
    row = {"index": index}
    row.update(point)
    for key, value in result.items():
        if key in row or (key in RESERVED and key != "error"):
            raise ValueError(f"analysis column {key!r} clashes with a parameter name or one of "
                             f"{', '.join(sorted(RESERVED - {'error'}))}")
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
# the driver


@dataclass(frozen=True)
class SweepOptions:
    """How a sweep runs (what it computes is the points, the analysis and the spec).

    Parameters
    ----------
    executor : str
        ``"serial"``, ``"processes"``, ``"dask"`` or ``"dask:ADDRESS"``.
    resume : bool
        Reuse the finished rows of ``out`` (True) or start it afresh (False).
    progress : bool or None
        Progress bar on stderr; None shows it only when stderr is a terminal.
    max_workers : int, optional
        Processes (``processes``) or workers (``dask``); default: the number of cores.
    chunksize : int, optional
        Points per task for the parallel executors (default: about 8 tasks per worker, at most
        64 points each).
    max_points : int, optional
        Compute at most this many missing points, then return (``complete`` is False).
    on_failure : str
        ``"raise"``: the first failing analysis stops the sweep (finished rows are kept in
        ``out``) and its exception propagates; ``"record"``: the row gets an ``error`` column
        and the sweep goes on (such rows are computed again on resume).
    cluster_kwargs : mapping, optional
        Extra keyword arguments of ``dask.distributed.LocalCluster`` (e.g. ``processes=False``).
    connect_timeout : float
        Seconds to wait for the scheduler of ``dask:ADDRESS`` before giving up.
    """

    executor: str = "serial"
    resume: bool = True
    progress: bool | None = None
    max_workers: int | None = None
    chunksize: int | None = None
    max_points: int | None = None
    on_failure: str = "raise"
    cluster_kwargs: Mapping[str, Any] | None = None
    connect_timeout: float = 5.0

    def __post_init__(self):
        _check_executor(self.executor)
        check_choice("on_failure", self.on_failure, ("raise", "record"))
        for label in ("max_workers", "chunksize"):
            if getattr(self, label) is not None:
                check_int(label, getattr(self, label), 1)
        if self.max_points is not None:
            check_int("max_points", self.max_points, 0)
        check_real("connect_timeout", self.connect_timeout, 0.0, low_open=True)

    @property
    def mode(self) -> str:
        return _check_executor(self.executor)

    @property
    def record_errors(self) -> bool:
        return self.on_failure == "record"


class Sweep:
    """One run of a sweep: checks its input, reads back ``out``, evaluates the missing points.

    ``Sweep(points, analysis, options, out=path, spec={...}).run()`` is what :func:`sweep`
    does; the object keeps the state of the run (rows so far, the file, the first failure),
    which the executors feed through :meth:`take`.
    """

    def __init__(self, points: Iterable[Mapping[str, Any]], analysis: Analysis,
                 options: SweepOptions | None = None, *,
                 out: str | os.PathLike | None = None, spec: Mapping[str, Any] | None = None):
        self.points = [dict(p) for p in points]
        self.analysis = analysis
        self.options = options if options is not None else SweepOptions()
        self.path = Path(out) if out is not None else None
        self.spec = dict(spec or {})
        self.names = tuple(self.points[0]) if self.points else ()
        self._check()
        self.rows: dict[int, dict] = {}
        self.failure: BaseException | None = None
        self.file: ResultsFile | None = None
        self.result: SweepResult | None = None
        self.bar: Progress | None = None

    def _check(self) -> None:
        if not callable(self.analysis):
            raise ValueError(f"analysis must be callable; got {type(self.analysis).__name__}")
        for i, p in enumerate(self.points):
            if set(p) != set(self.names):
                raise ValueError(f"points[{i}]: parameters {sorted(p)} differ from points[0]'s "
                                 f"{sorted(self.names)}")
            if RESERVED & set(p):
                raise ValueError(f"points[{i}]: {', '.join(sorted(RESERVED))} are reserved "
                                 f"column names")
        if self.options.mode == "processes":
            try:
                pickle.dumps(self.analysis)
            except Exception as exc:
                raise ValueError("analysis must be picklable for executor='processes' (a "
                                 "module-level function or functools.partial of one); got "
                                 f"{self.analysis!r}: {exc}") from None

    # -- the run ----------------------------------------------------------------------------
    def run(self) -> SweepResult:
        start = time.perf_counter()
        options = self.options
        self.result = SweepResult(parameters=self.names, rows=[], total=len(self.points),
                                  executor=options.executor,
                                  path=str(self.path) if self.path is not None else None)
        if self.path is None:
            self._evaluate_missing()
        else:
            with ResultsFile(self.path, self.names, self.spec) as self.file:
                if options.resume:
                    self._reuse(self.file.read())
                self.file.start(fresh=not options.resume)
                self._evaluate_missing()
            self.file = None
        self.result.rows = [self.rows[i] for i in sorted(self.rows)]
        self.result.elapsed = time.perf_counter() - start
        if self.failure is not None:
            raise self.failure
        return self.result

    def _reuse(self, read_back) -> None:
        """Finished rows of the file matched to the points by their parameter values."""
        done: dict[tuple, dict] = {}
        for row in read_back.rows:
            if "error" not in row:
                done.setdefault(point_key(row, self.names), row)
        for i, p in enumerate(self.points):
            row = done.get(point_key(p, self.names))
            if row is not None:
                row = {k: v for k, v in row.items() if k != "check"}
                row["index"] = i
                row.update(p)
                self.rows[i] = row
        self.result.reused = len(self.rows)
        self.result.quarantined = read_back.quarantined
        self.result.quarantine_path = read_back.quarantine_path

    def _evaluate_missing(self) -> None:
        options = self.options
        pending = [(i, p) for i, p in enumerate(self.points) if i not in self.rows]
        if options.max_points is not None:
            pending = pending[:options.max_points]
        self.bar = Progress(len(self.points), initial=len(self.rows), enabled=options.progress,
                            label="sweep")
        try:
            if not pending:
                return
            if options.mode == "serial":
                for item in pending:
                    self.take(_evaluate_chunk(self.analysis, [item], options.record_errors))
                    if self.failed():
                        break
                return
            workers = options.max_workers or os.cpu_count() or 1
            size = options.chunksize or max(1, min(64, math.ceil(len(pending) / (8 * workers))))
            chunks = interleaved_chunks(pending, size)
            if options.mode == "processes":
                _run_processes(self.analysis, chunks, workers, options.record_errors, self.take,
                               self.failed)
            else:
                _run_dask(options, self.analysis, chunks, workers, self.take, self.failed)
        finally:
            self.bar.close()

    def failed(self) -> bool:
        return self.failure is not None

    def take(self, batch) -> None:
        """Store a finished chunk: rows kept and written, the first failure remembered."""
        for index, line, exc in batch:
            if line is not None:
                row = json.loads(line)
                if self.file is not None:
                    self.file.append(row)
                self.rows[index] = row
                if exc is None:
                    self.result.computed += 1
                else:
                    self.result.errors += 1
                self.bar.update(1)
            if exc is not None and self.options.on_failure == "raise" and self.failure is None:
                self.failure = exc
                try:
                    exc.add_note(f"in sweep at point {index}: {self.points[index]}")
                except AttributeError:  # Python < 3.11
                    pass


def sweep(points: Iterable[Mapping[str, Any]], analysis: Analysis, *,
          out: str | os.PathLike | None = None, spec: Mapping[str, Any] | None = None,
          **options) -> SweepResult:
    """Evaluate ``analysis`` at every point; rows written to ``out`` (JSON lines) as they finish.

    Parameters
    ----------
    points : iterable of mappings
        Parameter points, all with the same names (see :func:`grid`).
    analysis : callable
        ``analysis(point_dict) -> row mapping`` (JSON-serialisable values; numpy scalars are
        fine).  Picklable for ``processes``/``dask``.
    out : path, optional
        JSON-lines file (layout: :mod:`continuation.atlas.results_file`); with ``resume=True``
        its finished points are reused, with ``resume=False`` it is started afresh.  A file
        written for another ``spec`` is refused (ValueError naming the difference), a file
        another sweep is writing is refused, and lines that do not validate are moved to
        ``out.quarantine``.
    spec : mapping, optional
        What the rows depend on besides the point (model, fixed parameters, code version):
        the part of the resume key the points do not carry.  Default: nothing (the caller
        vouches that ``analysis`` is the one that wrote ``out``).
    **options
        The fields of :class:`SweepOptions` (``executor``, ``resume``, ``progress``,
        ``max_workers``, ``chunksize``, ``max_points``, ``on_failure``, ``cluster_kwargs``,
        ``connect_timeout``).

    Returns
    -------
    SweepResult
        Rows sorted by point index.
    """
    return Sweep(points, analysis, SweepOptions(**options), out=out, spec=spec).run()


def _check_executor(executor) -> str:
    if executor in ("serial", "processes", "dask"):
        return executor
    if isinstance(executor, str) and executor.startswith("dask:") and len(executor) > 5:
        return "dask-address"
    raise ValueError("executor must be 'serial', 'processes', 'dask' or 'dask:ADDRESS' "
                     f"(e.g. dask:tcp://127.0.0.1:8786); got {executor!r}")


def interleaved_chunks(items: Sequence, size: int) -> list[list]:
    """``items`` dealt into ⌈len/size⌉ chunks of at most ``size``, chunk j taking every
    n-th item from the j-th: each chunk samples the whole grid.

    Costs vary smoothly over a grid (an atlas' first rows, at small τg, cost a hundred times
    its last): consecutive chunks would put the dear rows into one task, which one worker
    then runs while the others idle.  Dealt out, every chunk costs about the mean.
    """
    n = max(1, math.ceil(len(items) / size))
    return [list(items[j::n]) for j in range(n) if items[j::n]]


def prepare(analysis: Analysis) -> None:
    """Run the analysis' preparation, if it has one: ``analysis.prepare()``, or for a
    ``functools.partial`` of a function ``fn``, ``fn.prepare(*args, **keywords)`` with the
    partial's arguments (imports, a model built once).

    Called in the parent before the workers start, so that forked workers inherit what it
    loaded, and as each worker's initializer (a no-op after the parent's, a once-per-process
    cost where workers are spawned) — never once per task."""
    if isinstance(analysis, functools.partial):
        hook = getattr(analysis.func, "prepare", None)
        if hook is not None:
            hook(*analysis.args, **analysis.keywords)
        return
    hook = getattr(analysis, "prepare", None)
    if callable(hook):
        hook()


def _run_processes(analysis, chunks, workers, record, take, failed) -> None:
    prepare(analysis)
    pool = ProcessPoolExecutor(max_workers=min(workers, len(chunks)), initializer=prepare,
                               initargs=(analysis,))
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


def _run_dask(options: SweepOptions, analysis, chunks, workers, take, failed) -> None:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ValueError("executor 'dask' needs dask.distributed: pip install "
                         "'motility[dask]' (or 'dask[distributed]')") from None
    cluster = None
    if options.executor == "dask":
        kwargs = {"n_workers": workers, "threads_per_worker": 1, "host": "127.0.0.1",
                  "dashboard_address": None}
        kwargs.update(options.cluster_kwargs or {})
        if not kwargs.get("processes", True):
            kwargs.pop("host", None)  # in-process workers talk over inproc://
        cluster = LocalCluster(**kwargs)
        client = Client(cluster)
    else:
        address = options.executor[len("dask:"):]
        try:
            client = Client(address, timeout=options.connect_timeout)
        except (OSError, TimeoutError) as exc:
            # no scheduler there: a failure of the run's environment, said in one line
            raise NumericalFailure(f"executor: no dask scheduler answered at {address} within "
                                   f"{options.connect_timeout:g} s ({type(exc).__name__}); start "
                                   f"one (dask scheduler) or use --executor processes") from None
    try:
        client.run(prepare, analysis)      # once per worker, not once per task
        futures = [client.submit(_evaluate_chunk, analysis, chunk, options.record_errors,
                                 pure=False) for chunk in chunks]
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
