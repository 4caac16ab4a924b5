"""Parameter sweeps (continuation/atlas/sweep.py): executors agree, interrupted sweeps resume."""
from __future__ import annotations

import cmath
import functools
import io
import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from continuation.atlas.progress import Progress, format_duration
from continuation.atlas.sweep import grid, point_key, sweep

ROOT = Path(__file__).resolve().parents[3]


def pendulum_root(point, counter: str | None = None, fail_after: int | None = None):
    """Rightmost-pair root of the pendulum (3.11) by Newton from a fixed start (cheap, pure)."""
    if counter is not None:
        if fail_after is not None and _count(counter) >= fail_after:
            raise RuntimeError("simulated interruption")
        with open(counter, "a") as fh:
            fh.write("x\n")
    y, tau2 = point["y"], point["tau2"]
    w = 0.86j
    for _ in range(30):
        e = cmath.exp(w)
        f = (1 - y) * (w * w + w) * e + 0.8 * tau2
        d = (1 - y) * (2 * w + 1 + w * w + w) * e
        w -= f / d
    return {"re": w.real, "im": abs(w.imag), "unstable_roots": 2 if w.real > 0 else 0,
            "certified": False, "np_value": np.float64(w.real)}


def file_rows(path) -> list[dict]:
    """The rows of a results file (its header line skipped, each row's check dropped)."""
    lines = [json.loads(s) for s in Path(path).read_text().splitlines() if s.strip()]
    assert "motility_sweep" in lines[0]
    return [{k: v for k, v in row.items() if k != "check"} for row in lines[1:]]


def _count(path) -> int:
    try:
        with open(path) as fh:
            return sum(1 for _ in fh)
    except FileNotFoundError:
        return 0


def failing_at_odd(point):
    if round(point["y"] * 100) % 2:
        raise ValueError("odd point")
    return {"ok": True}


POINTS = grid(y=(0.97, 0.997, 6), tau2=(0.005, 0.015, 5))


def test_grid_order_and_specs():
    pts = grid(a=(0, 1, 3), b=[10, 20], c=5)
    assert len(pts) == 6
    assert pts[0] == {"a": 0.0, "b": 10.0, "c": 5.0} and pts[1] == {"a": 0.0, "b": 20.0, "c": 5.0}
    assert [p["a"] for p in pts] == [0.0, 0.0, 0.5, 0.5, 1.0, 1.0]  # first axis slowest
    with pytest.raises(ValueError, match=r"a: expected \(lo, hi, n\) with an integer n; got \(0, 1, 2.5\)"):
        grid(a=(0, 1, 2.5))
    with pytest.raises(ValueError, match="grid: give at least one axis"):
        grid()


def test_point_key_ignores_float_formatting():
    assert point_key({"y": 0.1 + 0.2, "t": 1}) == point_key({"t": 1.0, "y": 0.3})
    assert point_key({"y": -0.0}) == point_key({"y": 0.0})
    assert point_key({"y": 0.3}) != point_key({"y": 0.3000001})


def test_serial_and_processes_give_identical_rows(tmp_path):
    serial = sweep(POINTS, pendulum_root, out=tmp_path / "s.jsonl")
    parallel = sweep(POINTS, pendulum_root, executor="processes", max_workers=2, chunksize=4,
                     out=tmp_path / "p.jsonl")
    assert serial.complete and parallel.complete and serial.computed == len(POINTS)
    assert serial.rows == parallel.rows
    assert [r["index"] for r in parallel.rows] == list(range(len(POINTS)))
    row = serial.rows[0]
    assert set(row) == {"index", "y", "tau2", "re", "im", "unstable_roots", "certified", "np_value"}
    # the file holds the same rows, one per line (order of completion)
    lines = file_rows(tmp_path / "p.jsonl")
    assert sorted(lines, key=lambda r: r["index"]) == serial.rows
    # physics sanity: the root crosses near y* = 1 − 0.8 τ2 sin ξ*/ξ* (≈ 0.993 at τ2 = 0.01)
    assert any(r["unstable_roots"] == 2 for r in serial.rows)
    assert any(r["unstable_roots"] == 0 for r in serial.rows)


def test_interrupted_sweep_resumes_with_only_the_missing_points(tmp_path):
    out, counter = tmp_path / "run.jsonl", tmp_path / "count"
    k = 11
    with pytest.raises(RuntimeError, match="simulated interruption"):
        sweep(POINTS, functools.partial(pendulum_root, counter=str(counter), fail_after=k), out=out)
    assert _count(counter) == k and len(file_rows(out)) == k
    again = sweep(POINTS, functools.partial(pendulum_root, counter=str(counter)), out=out)
    assert _count(counter) == len(POINTS)  # only the missing points were evaluated
    assert again.reused == k and again.computed == len(POINTS) - k and again.complete
    fresh = sweep(POINTS, pendulum_root)
    assert again.rows == fresh.rows
    # a third run computes nothing
    third = sweep(POINTS, functools.partial(pendulum_root, counter=str(counter)), out=out)
    assert third.computed == 0 and _count(counter) == len(POINTS) and third.rows == fresh.rows


def test_interrupted_parallel_sweep_keeps_finished_rows(tmp_path):
    out, counter = tmp_path / "run.jsonl", tmp_path / "count"
    with pytest.raises(RuntimeError, match="simulated interruption"):
        sweep(POINTS, functools.partial(pendulum_root, counter=str(counter), fail_after=9),
              out=out, executor="processes", max_workers=2, chunksize=3)
    written = len(file_rows(out))
    assert 0 < written <= _count(counter)
    again = sweep(POINTS, functools.partial(pendulum_root, counter=str(counter)), out=out,
                  executor="processes", max_workers=2)
    assert again.reused == written and again.complete
    assert again.rows == sweep(POINTS, pendulum_root).rows


def test_max_points_then_resume(tmp_path):
    out, counter = tmp_path / "run.jsonl", tmp_path / "count"
    part = sweep(POINTS, functools.partial(pendulum_root, counter=str(counter)), out=out,
                 max_points=7)
    assert not part.complete and len(part) == 7 and _count(counter) == 7
    rest = sweep(POINTS, functools.partial(pendulum_root, counter=str(counter)), out=out)
    assert rest.complete and rest.computed == len(POINTS) - 7 and _count(counter) == len(POINTS)


def test_resume_survives_a_truncated_line_and_reformatted_floats(tmp_path):
    out, counter = tmp_path / "run.jsonl", tmp_path / "count"
    full = sweep(POINTS, pendulum_root, out=out)
    header, *lines = out.read_text().splitlines()
    # rewrite parameter values with another float formatting (%.15g), truncate the last line
    rewritten = [header]
    for line in lines[:-1]:
        row = json.loads(line)
        row["y"], row["tau2"] = float(f"{row['y']:.15g}"), float(f"{row['tau2']:.15g}")
        rewritten.append(json.dumps(row).replace('"y": ', '"y":  '))
    out.write_text("\n".join(rewritten) + "\n" + lines[-1][: len(lines[-1]) // 2])
    again = sweep(POINTS, functools.partial(pendulum_root, counter=str(counter)), out=out)
    assert _count(counter) == 1 and again.reused == len(POINTS) - 1
    assert again.rows == [dict(r, y=p["y"], tau2=p["tau2"]) for r, p in zip(full.rows, POINTS)]
    # the truncated line was moved aside, the file is valid JSON lines again
    assert again.quarantined == 1
    assert Path(again.quarantine_path).read_text() == lines[-1][: len(lines[-1]) // 2] + "\n"
    assert len(file_rows(out)) == len(POINTS)


def test_resume_false_overwrites(tmp_path):
    out, counter = tmp_path / "run.jsonl", tmp_path / "count"
    sweep(POINTS[:4], pendulum_root, out=out)
    again = sweep(POINTS[:4], functools.partial(pendulum_root, counter=str(counter)), out=out,
                  resume=False)
    assert _count(counter) == 4 and again.reused == 0
    assert len(file_rows(out)) == 4


def test_killed_subprocess_then_resume(tmp_path):
    """A sweep process terminated mid-run loses no finished point; the rerun fills the gaps."""
    out, counter = tmp_path / "run.jsonl", tmp_path / "count"
    script = textwrap.dedent(f"""
        import sys, time
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from continuation.atlas.sweep import grid, sweep
        import functools, test_sweep

        def slow(point):
            time.sleep(0.02)
            return test_sweep.pendulum_root(point, counter={str(counter)!r})

        sweep(test_sweep.POINTS, slow, out={str(out)!r})
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT)
    try:
        deadline = time.time() + 60
        while _count(counter) < 8 and time.time() < deadline and proc.poll() is None:
            time.sleep(0.01)
        proc.terminate()
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    done = len(file_rows(out))
    assert 8 <= done < len(POINTS)
    before = _count(counter)
    again = sweep(POINTS, functools.partial(pendulum_root, counter=str(counter)), out=out)
    assert again.complete and again.reused >= done - 1
    assert _count(counter) - before == len(POINTS) - again.reused
    assert again.rows == sweep(POINTS, pendulum_root).rows


def test_dask_local_cluster_gives_the_same_rows(tmp_path):
    pytest.importorskip("dask.distributed")
    rows = sweep(POINTS, pendulum_root, executor="dask", max_workers=1,
                 cluster_kwargs={"processes": False}, out=tmp_path / "d.jsonl").rows
    assert rows == sweep(POINTS, pendulum_root).rows


def test_errors_recorded_or_raised(tmp_path):
    pts = grid(y=(0.90, 0.95, 6), tau2=0.01)
    result = sweep(pts, failing_at_odd, on_failure="record", out=tmp_path / "e.jsonl")
    assert result.errors == 3 and not result.complete
    assert [("error" in r) for r in result.rows] == [False, True, False, True, False, True]
    assert result.rows[1]["error"] == "ValueError: odd point"
    with pytest.raises(ValueError, match="odd point"):
        sweep(pts, failing_at_odd)
    # recorded errors are retried on resume
    counter = tmp_path / "count"
    again = sweep(pts, functools.partial(pendulum_root, counter=str(counter)),
                  out=tmp_path / "e.jsonl")
    assert _count(counter) == 3 and again.complete


def test_bad_input():
    with pytest.raises(ValueError, match=r"executor must be 'serial', 'processes', 'dask' or "
                                         r"'dask:ADDRESS' \(e.g. dask:tcp://127.0.0.1:8786\); got 'mpi'"):
        sweep(POINTS, pendulum_root, executor="mpi")
    with pytest.raises(ValueError, match="analysis must be picklable for executor='processes'"):
        sweep(POINTS, lambda p: {}, executor="processes")
    with pytest.raises(ValueError, match=r"points\[1\]: parameters \['a'\] differ"):
        sweep([{"y": 1.0}, {"a": 1.0}], pendulum_root)
    with pytest.raises(ValueError, match="analysis column 'y' clashes"):
        sweep([{"y": 1.0}], lambda p: {"y": 2})


def test_sweep_result_column_and_pivot():
    result = sweep(POINTS, pendulum_root)
    xs, ys, Z = result.pivot("tau2", "y", "re")
    assert Z.shape == (6, 5) and not np.isnan(Z).any()
    assert Z[0, 0] == result.rows[0]["re"]
    assert result.column("re").shape == (len(POINTS),)


def test_progress_line_and_eta():
    stream = io.StringIO()
    bar = Progress(10, initial=2, enabled=True, stream=stream, label="pts")
    for _ in range(8):
        bar.update()
    bar.close()
    last = stream.getvalue().strip().splitlines()[-1]
    assert last.startswith("pts 10/10 [") and "100.0%" in last and "ETA 0:00" in last
    assert Progress(5, stream=io.StringIO()).enabled is False  # not a terminal
    assert format_duration(3725) == "1:02:05" and format_duration(65) == "1:05"
    assert format_duration(float("inf")) == "--:--"


# ---------------------------------------------------------------------------------------------
# the results file: resume key, one writer, damaged lines


SPEC = {"model": "pendulum", "fixed": {"beta": 0.8}, "code": "abc"}


def test_resume_refuses_a_file_of_another_specification(tmp_path):
    """A file written with beta = 0.8 was resumed by a run with beta = 3 (rows of the wrong
    computation reused); it is refused, naming the parameter that differs, and left intact."""
    out = tmp_path / "run.jsonl"
    sweep(POINTS[:4], pendulum_root, out=out, spec=SPEC)
    before = out.read_bytes()
    other = {**SPEC, "fixed": {"beta": 3.0}}
    with pytest.raises(ValueError, match=r"holds another sweep \(fixed.beta: 0.8 in the file, "
                                         r"3.0 now\)"):
        sweep(POINTS[:4], pendulum_root, out=out, spec=other)
    with pytest.raises(ValueError, match=r"model: 'pendulum' in the file, 'pendulum-discrete' now"):
        sweep(POINTS[:4], pendulum_root, out=out, spec={**SPEC, "model": "pendulum-discrete"})
    with pytest.raises(ValueError, match=r"parameters: \['y', 'tau2'\] in the file, \['y'\] now"):
        sweep([{"y": 0.9}], pendulum_root, out=out, spec=SPEC)
    assert out.read_bytes() == before
    # the same specification resumes
    again = sweep(POINTS[:4], pendulum_root, out=out, spec=dict(SPEC))
    assert again.reused == 4 and again.computed == 0


def test_a_row_copied_from_another_specification_is_not_reused(tmp_path):
    """Rows carry a digest binding them to their specification: splicing one file's rows into
    another's (same header) does not make them reusable."""
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    sweep(POINTS[:4], pendulum_root, out=a, spec=SPEC)
    sweep(POINTS[4:8], pendulum_root, out=b, spec={**SPEC, "code": "other"})
    header, *rows_a = a.read_text().splitlines()
    rows_b = b.read_text().splitlines()[1:]
    a.write_text("\n".join([header, *rows_a, *rows_b]) + "\n")
    counter = tmp_path / "count"
    again = sweep(POINTS[:8], functools.partial(pendulum_root, counter=str(counter)), out=a,
                  spec=SPEC)
    assert again.reused == 4 and _count(counter) == 4 and again.quarantined == 4
    assert again.rows == sweep(POINTS[:8], pendulum_root).rows


@pytest.mark.parametrize("damage", ["garbage", "nul", "merged", "tampered", "truncated"])
def test_damaged_lines_are_quarantined_and_recomputed(tmp_path, damage):
    """Damaged lines were resumed and left in the file forever, and a tampered row (a count
    edited by hand) was reused; now each is moved to F.quarantine, the file is valid JSON
    lines again, and the point is computed afresh."""
    out, counter = tmp_path / "run.jsonl", tmp_path / "count"
    full = sweep(POINTS[:6], pendulum_root, out=out, spec=SPEC)
    header, *lines = out.read_text().splitlines()
    row = json.loads(lines[2])
    if damage == "garbage":
        lines[2] = "}{ not json"
    elif damage == "nul":
        lines[2] = "\0" * 40
    elif damage == "merged":
        lines[2] = lines[2] + lines[3]
        del lines[3]
    elif damage == "tampered":
        row["unstable_roots"] = 7 - row["unstable_roots"]
        lines[2] = json.dumps(row)
    elif damage == "truncated":
        lines[2] = lines[2][:25]
    out.write_text("\n".join([header, *lines]) + "\n")
    again = sweep(POINTS[:6], functools.partial(pendulum_root, counter=str(counter)), out=out,
                  spec=SPEC)
    recomputed = 2 if damage == "merged" else 1
    assert again.quarantined == 1 and _count(counter) == recomputed
    assert again.rows == full.rows
    assert Path(again.quarantine_path).read_text().count("\n") == 1
    stored = file_rows(out)  # every line parses, the header first, one row per point
    assert sorted(r["index"] for r in stored) == list(range(6))


def test_a_file_without_header_is_refused_untouched(tmp_path):
    out = tmp_path / "notes.jsonl"
    out.write_text('{"y": 0.97, "tau2": 0.005, "re": 1}\nplain text\n')
    before = out.read_bytes()
    with pytest.raises(ValueError, match="is not a sweep results file written by motility"):
        sweep(POINTS[:2], pendulum_root, out=out)
    assert out.read_bytes() == before and not (tmp_path / "notes.jsonl.quarantine").exists()


def test_a_second_writer_is_refused(tmp_path):
    """Two sweeps on one file both wrote every point (twice the lines); the second is refused
    while the first holds the file."""
    from continuation.atlas.results_file import ResultsFile
    out = tmp_path / "run.jsonl"
    with ResultsFile(out, ("y", "tau2"), {}):
        with pytest.raises(ValueError, match=r"is being written by another sweep \(process "
                                             rf"{os.getpid()}\)"):
            sweep(POINTS[:2], pendulum_root, out=out)
    assert sweep(POINTS[:2], pendulum_root, out=out).computed == 2  # released on exit


def test_grid_refuses_reversed_empty_and_oversized_ranges():
    with pytest.raises(ValueError, match=r"y: need lo < hi for n = 3 points \(or n = 1\); "
                                         r"got \(0.5, 0.5, 3\)"):
        grid(y=(0.5, 0.5, 3))
    with pytest.raises(ValueError, match="y: need lo < hi for n = 3 points"):
        grid(y=(0.9, 0.5, 3))
    with pytest.raises(ValueError, match=r"grid: at most 1000000 points in all; got 100000000 "
                                         r"\(10000 x 10000\)"):
        grid(a=(0, 1, 10_000), b=(0, 1, 10_000))
    assert grid(y=(0.5, 0.5, 1)) == [{"y": 0.5}]


def test_dask_address_without_scheduler_fails_fast_with_the_address():
    """`--executor dask:tcp://127.0.0.1:1` waited 30 s and ended in an OSError traceback."""
    pytest.importorskip("dask.distributed")
    from continuation.errors import NumericalFailure
    with pytest.raises(NumericalFailure, match=r"no dask scheduler answered at "
                                               r"tcp://127.0.0.1:1 within 1 s"):
        sweep(POINTS[:2], pendulum_root, executor="dask:tcp://127.0.0.1:1", connect_timeout=1.0)


def test_sweep_object_and_options():
    """The driver is an object with frozen, self-checking options; sweep() is a thin call."""
    from continuation.atlas.sweep import Sweep, SweepOptions
    with pytest.raises(ValueError, match=r"max_workers must be an integer in \[1, inf\); got 0"):
        SweepOptions(max_workers=0)
    with pytest.raises(ValueError, match=r"connect_timeout must be in \(0, inf\); got"):
        SweepOptions(connect_timeout=0)
    with pytest.raises(ValueError, match="on_failure must be one of 'raise', 'record'"):
        SweepOptions(on_failure="ignore")
    run = Sweep(POINTS, pendulum_root, SweepOptions(max_points=3))
    result = run.run()
    assert result.computed == 3 and not result.complete and sorted(run.rows) == [0, 1, 2]
    assert result.rows == sweep(POINTS, pendulum_root, max_points=3).rows
    with pytest.raises(TypeError):
        sweep(POINTS, pendulum_root, no_such_option=1)


# -- chunks and the per-process preparation of the parallel executors -------------------------
def test_interleaved_chunks_deal_every_point_once_across_the_grid():
    from continuation.atlas.sweep import interleaved_chunks
    items = list(range(103))
    for size in (1, 4, 10, 64, 200):
        chunks = interleaved_chunks(items, size)
        assert sorted(x for c in chunks for x in c) == items
        assert all(0 < len(c) <= size for c in chunks)
        assert len(chunks) == -(-len(items) // size)
        if len(chunks) > 1:   # each chunk spans the grid: its first and last items are far apart
            assert all(c[-1] - c[0] >= len(items) - 2 * len(chunks) for c in chunks if len(c) > 1)
    assert interleaved_chunks([], 5) == []


def _record_pid(point, log: str):
    return {"pid": os.getpid(), "v": point["y"]}


def _prepare_record(log: str) -> None:
    with open(log, "a") as fh:
        fh.write(f"{os.getpid()}\n")


_record_pid.prepare = _prepare_record


def test_prepare_runs_once_per_process_not_once_per_task(tmp_path):
    """The hook of a partial's function runs with the partial's arguments in the parent and
    once in each worker, however many tasks the workers take."""
    log = tmp_path / "prepared"
    points = [{"y": float(i)} for i in range(40)]
    result = sweep(points, functools.partial(_record_pid, log=str(log)), executor="processes",
                   max_workers=2, chunksize=2)
    pids = log.read_text().split()
    assert len(pids) == len(set(pids)) <= 3 and str(os.getpid()) in pids
    workers = {row["pid"] for row in result.rows}
    assert workers <= {int(p) for p in pids}
    assert [row["v"] for row in result.rows] == [p["y"] for p in points]   # in point order
