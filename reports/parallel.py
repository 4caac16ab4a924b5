"""Run the report's items in worker processes, the most expensive first.

A report build is a few dozen independent items (figures, values, the derivation checks) whose
costs differ by two orders of magnitude: three rod simulations take most of the time.  Handed
to ``jobs`` worker processes longest first, the long items start at once and the short ones
fill the gaps, so the cores stay busy until the end (the classic LPT rule: the build lasts at
most 4/3 of the best possible schedule).

Workers are forked, so they share the parent's imported modules and registries (no second
import of sympy and matplotlib, and a registry patched in a test is the one the worker sees);
each keeps one BLAS thread (two workers with a BLAS pool each would oversubscribe two cores)
and ends with its parent.
"""
from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Sequence


#: environment variable that sets the number of worker processes (1: build in one process)
JOBS_VARIABLE = "MOTILITY_REPORT_JOBS"


def default_jobs() -> int:
    """Worker processes when the caller gives none: ``MOTILITY_REPORT_JOBS`` when set, else
    one per core, at most 4 (the items are few, and each worker holds a copy of the parent's
    memory)."""
    text = os.environ.get(JOBS_VARIABLE, "").strip()
    if text:
        try:
            jobs = int(text)
        except ValueError:
            jobs = 0
        if jobs < 1:
            raise ValueError(f"{JOBS_VARIABLE} must be an integer >= 1; got {text!r}")
        return jobs
    return max(1, min(4, os.cpu_count() or 1))


def _one_blas_thread() -> None:
    """Limit every OpenBLAS loaded in this process to one thread (numpy and scipy each bundle
    their own copy; the setter's name depends on the build).  Without OpenBLAS, nothing."""
    names = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
             "openblas_set_num_threads64_", "openblas_set_num_threads")
    try:
        with open("/proc/self/maps") as maps:
            paths = {line.split()[-1] for line in maps if "openblas" in line.lower() and "/" in line}
    except OSError:
        return
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for name in names:
            setter = getattr(lib, name, None)
            if setter is not None:
                setter(1)
                break


def _worker_start(inherited: tuple[int, ...]) -> None:
    try:   # end with the parent: a killed build leaves no worker computing into a removed folder
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)   # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    for fd in inherited:   # e.g. the build lock: the parent's copy alone must hold it
        try:
            os.close(fd)
        except OSError:
            pass
    _one_blas_thread()


def _stop(pool: ProcessPoolExecutor) -> None:
    """End the workers now (the build has failed or was interrupted: their tasks' results
    are not wanted, and they must not write after the parent has reported)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())   # shutdown forgets them
    for process in processes:
        try:
            process.terminate()
        except (OSError, ValueError, AttributeError):
            pass
    for process in processes:
        try:
            process.join(timeout=5)
        except (OSError, ValueError, AttributeError, AssertionError):
            pass
    pool.shutdown(wait=False, cancel_futures=True)


def run_longest_first(tasks: Sequence[tuple[float, Callable, tuple]], jobs: int,
                      failed: Callable[[tuple, BaseException], object],
                      inherited: Sequence[int] = ()) -> list:
    """Results of ``function(*args)`` for ``tasks`` = [(expected seconds, function, args)], in
    the order given.

    ``inherited``: open descriptors of this process the workers close on starting (a lock).
    With ``jobs`` ≤ 1 or a single task they run here, in order.  Otherwise in ``jobs`` forked
    workers, submitted in decreasing expected cost.  A worker that dies takes its task with it:
    ``failed(args, exc)`` gives that task's result instead (the build reports it); an OSError
    raised by a task (the disk) is raised here, after the other workers are stopped.
    """
    if jobs <= 1 or len(tasks) <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        return [function(*args) for _, function, args in tasks]
    order = sorted(range(len(tasks)), key=lambda i: -tasks[i][0])
    context = multiprocessing.get_context("fork")
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=context,
                               initializer=_worker_start, initargs=(tuple(inherited),))
    results: list = [None] * len(tasks)
    try:
        futures = {pool.submit(tasks[i][1], *tasks[i][2]): i for i in order}
        for future in as_completed(futures):   # as they finish: a disk error stops the rest at once
            i = futures[future]
            try:
                results[i] = future.result()
            except BrokenProcessPool as exc:
                results[i] = failed(tasks[i][2], exc)
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)
    return results
