"""Fault injection: killed processes, concurrent writers, damaged files, full and read-only
disks, and an output folder that is not the report's.

Sweeps and report builds run in real subprocesses killed with SIGKILL at seeded random
moments; afterwards nothing finished is lost, nothing wrong is reused, and the previous report
is whole.  The report builds use three small stand-in figures (the registry swapped for the
run) so that a build takes about a second and the kill lands anywhere in it, swap included.
"""
from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ATLAS_TESTS = ROOT / "tests" / "continuation" / "atlas"
SEEDS = (1, 2, 3)

#: a report build with stand-in figures: ``python -c SCRIPT OUT DELAY [ONLY...]``
REPORT_SCRIPT = textwrap.dedent("""
    import sys, time
    import reports.build as build
    from reports.registry import FigureSpec, ValueSpec, Computed

    out, delay, only = sys.argv[1], float(sys.argv[2]), sys.argv[3:]

    def compute(k):
        def run(quick):
            time.sleep(delay)
            return {"k": k, "x": list(range(10 * k))}
        return run

    def plot(data):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(2, 2))
        ax.plot(data["x"])
        return fig

    build.EXPECTED_FIGURES = ("f1", "f2", "f3")
    build.FIGURES = {f"f{k}": FigureSpec(f"f{k}", f"figure {k}", "", compute(k), plot)
                     for k in (1, 2, 3)}
    build.VALUES = {"v1": ValueSpec("v1", "one", "1.0", "1", "here",
                                    lambda quick: Computed(1.0, "counted"))}
    build.load_all = lambda: None
    build.build_checks = lambda: []
    from continuation.cli import main
    argv = ["report", "--quick", "--out", out] + [a for i in only for a in ("--only", i)]
    sys.exit(main(argv))
""")


def run_report(out, delay=0.0, only=(), **kwargs):
    # a fresh cache for each run, beside the report (on the same disk)
    env = dict(os.environ, MOTILITY_CACHE=str(Path(out).parent / f"cache-{time.time_ns()}"))
    return subprocess.run([sys.executable, "-c", REPORT_SCRIPT, str(out), str(delay), *only],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=120, **kwargs)


def report_state(out: Path) -> dict:
    """What ``out`` shows: its files with sizes, and its marker."""
    marker = json.loads((out / ".motility-report").read_text())
    files = {p.name: p.stat().st_size for p in out.iterdir()}
    assert (out / "index.html").read_text().strip()
    json.loads((out / "report.json").read_text())
    return {"marker": marker, "files": files}


def kill_at(proc: subprocess.Popen, seconds: float) -> None:
    try:
        proc.wait(timeout=seconds)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)


# ---------------------------------------------------------------------------------------------
# sweeps


SWEEP_SCRIPT = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, {atlas!r})
    from continuation.atlas.sweep import sweep
    import test_sweep

    def slow(point):
        time.sleep(0.01)
        return test_sweep.pendulum_root(point)

    sweep(test_sweep.POINTS, slow, out=sys.argv[1], spec={{"model": "stand-in"}})
""")


@pytest.mark.parametrize("seed", SEEDS)
def test_sweep_killed_at_a_random_moment_resumes_to_the_fresh_rows(tmp_path, seed):
    sys.path.insert(0, str(ATLAS_TESTS))
    import test_sweep
    from continuation.atlas.sweep import sweep
    out = tmp_path / "run.jsonl"
    rng = random.Random(seed)
    for _ in range(2):  # killed twice, at different moments
        proc = subprocess.Popen([sys.executable, "-c", SWEEP_SCRIPT.format(atlas=str(ATLAS_TESTS)),
                                 str(out)], cwd=ROOT)
        kill_at(proc, rng.uniform(0.3, 2.0))
    lines = out.read_text().splitlines() if out.exists() else []
    again = sweep(test_sweep.POINTS, test_sweep.pendulum_root, out=out, spec={"model": "stand-in"})
    assert again.complete and again.quarantined <= 2
    assert again.rows == sweep(test_sweep.POINTS, test_sweep.pendulum_root).rows
    stored = [json.loads(s) for s in out.read_text().splitlines()]
    assert "motility_sweep" in stored[0]
    assert sorted(r["index"] for r in stored[1:]) == list(range(len(test_sweep.POINTS)))
    assert again.reused >= max(0, len(lines) - 1 - 2)


def test_two_sweeps_on_one_file_one_is_refused(tmp_path):
    """Two sweeps on one file both wrote every point; the second writer is now refused."""
    out = tmp_path / "s.jsonl"
    argv = [sys.executable, "-m", "continuation.cli", "sweep", "pendulum", "--grid",
            "y=0.95:0.999:400", "--out", str(out)]
    first = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lock = Path(str(out) + ".lock")
    deadline = time.time() + 60
    while time.time() < deadline and not (lock.exists() and lock.read_text() == str(first.pid)):
        time.sleep(0.02)
    second = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=120)
    running = first.poll() is None
    first.kill()
    first.communicate(timeout=60)
    assert running, "the first sweep ended before the second started: make it longer"
    assert second.returncode == 2
    assert second.stderr.strip().splitlines() == [
        f"motility: out: {out} is being written by another sweep (process {first.pid}); wait "
        f"for it to finish or give another --out"]
    rows = [json.loads(s) for s in out.read_text().splitlines()[1:] if s.endswith("}")]
    assert len({r["y"] for r in rows}) == len(rows)  # each point written once
    # the lock died with its holder: a third run resumes
    third = subprocess.run(argv[:6] + ["y=0.95:0.999:3"] + argv[7:], cwd=ROOT,
                           capture_output=True, text=True, timeout=300)
    assert third.returncode == 0, third.stderr


def test_damaged_sweep_file_resumed_from_the_command_line(tmp_path):
    from continuation.cli import main
    out = tmp_path / "s.jsonl"
    argv = ["sweep", "pendulum", "--grid", "y=0.95:0.999:5", "--out", str(out)]
    assert main(argv) == 0
    with open(out, "ab") as fh:
        fh.write(b'{"index": 9, "y": 0.97, "unsta' + b"\0" * 64 + b"\n{]\n")
    proc = subprocess.run([sys.executable, "-m", "continuation.cli", *argv, "--json"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"motility: sweep: 2 damaged line(s) of {out} moved to {out}.quarantine"]
    summary = json.loads(proc.stdout)
    assert summary["reused"] == 5 and summary["computed"] == 0 and summary["quarantined"] == 2
    assert all(json.loads(s) for s in out.read_text().splitlines())


# ---------------------------------------------------------------------------------------------
# report builds


@pytest.mark.parametrize("seed", SEEDS)
def test_report_build_killed_at_a_random_moment_leaves_the_previous_report(tmp_path, seed):
    out = tmp_path / "report"
    first = run_report(out)
    assert first.returncode == 0, first.stderr
    before = report_state(out)
    assert before["marker"]["complete"] and {"f1.png", "f2.png", "f3.json"} <= set(before["files"])
    rng = random.Random(seed)
    for _ in range(2):
        env = dict(os.environ, MOTILITY_CACHE=str(tmp_path / f"cache-{rng.random()}"))
        proc = subprocess.Popen([sys.executable, "-c", REPORT_SCRIPT, str(out), "0.15"],
                                cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        kill_at(proc, rng.uniform(0.5, 3.0))
        state = report_state(out)  # whole: the previous one, or a new complete one
        assert state["marker"]["complete"] and set(state["files"]) == set(before["files"])
    again = run_report(out)
    assert again.returncode == 0, again.stderr
    builds = tmp_path / ".report.builds"
    assert sorted(p.name for p in builds.iterdir()) == [".lock", os.readlink(out).split("/")[-1]]
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".report-")] == []


def test_only_does_not_replace_a_complete_report(tmp_path):
    """`--only fig3_1b` replaced a full report with 6 files; now it rebuilds that item in it."""
    out = tmp_path / "report"
    assert run_report(out).returncode == 0
    before = report_state(out)
    proc = run_report(out, only=("f2",))
    assert proc.returncode == 0, proc.stderr
    after = report_state(out)
    assert after["marker"]["complete"] and set(after["files"]) == set(before["files"])
    summary = json.loads((out / "report.json").read_text())
    assert [f["id"] for f in summary["figures"]] == ["f1", "f2", "f3"]


def test_out_dot_in_a_sandbox_with_a_canary(tmp_path, monkeypatch, capsys):
    """`motility report --out .` deleted the current folder; it is refused, nothing touched."""
    from continuation.cli import main
    (tmp_path / "canary.txt").write_text("still here")
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "a.txt").write_text("mine")
    monkeypatch.chdir(tmp_path)
    for argv in (["report", "--out", "."], ["report", "--out", ""], ["report", "--out", "notes"],
                 ["report", "--out", str(tmp_path.parent)]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "--out" in err
    assert (tmp_path / "canary.txt").read_text() == "still here"
    assert (tmp_path / "notes" / "a.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["canary.txt", "notes"]


def test_report_folder_has_the_umask_mode(tmp_path):
    out = tmp_path / "report"
    old = os.umask(0o027)
    try:
        assert run_report(out).returncode == 0
    finally:
        os.umask(old)
    assert (out.resolve().stat().st_mode & 0o777) == 0o750


# ---------------------------------------------------------------------------------------------
# full and read-only disks


@pytest.fixture
def small_disk(tmp_path):
    mount = tmp_path / "disk"
    mount.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.strip() or 'not permitted'})")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], capture_output=True)


def _fill(mount: Path) -> None:
    with open(mount / "filler", "wb") as fh:
        try:
            while True:
                fh.write(b"\0" * 65536)
                fh.flush()
        except OSError:
            pass


def test_full_disk_ends_the_build_with_exit_3_and_the_old_report_intact(small_disk):
    out = small_disk / "report"
    assert run_report(out).returncode == 0
    before = report_state(out)
    _fill(small_disk)
    proc = run_report(out)
    assert proc.returncode == 3
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("motility: cannot write: ") and "No space left on device" in last
    assert report_state(out) == before


def test_read_only_disk_ends_the_build_with_exit_3_and_the_old_report_intact(small_disk):
    out = small_disk / "report"
    assert run_report(out).returncode == 0
    before = report_state(out)
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    proc = run_report(out)
    assert proc.returncode == 3, proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("motility: cannot write: ")
    assert report_state(out) == before


def test_full_disk_during_a_sweep_exits_3_and_the_rows_stay_valid(small_disk):
    out = small_disk / "s.jsonl"
    argv = [sys.executable, "-m", "continuation.cli", "sweep", "pendulum", "--grid",
            "y=0.95:0.999:4", "--out", str(out)]
    assert subprocess.run(argv, cwd=ROOT, capture_output=True, timeout=300).returncode == 0
    _fill(small_disk)
    # more rows than the slack of the file's last page holds
    bigger = argv[:6] + ["y=0.95:0.999:67"] + argv[7:]
    proc = subprocess.run(bigger, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 3, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "No space left" in proc.stderr
    lines = out.read_text().splitlines()
    assert len(lines) >= 5 and all(json.loads(s) for s in lines[:-1])  # the last may be cut
    (small_disk / "filler").unlink()
    again = subprocess.run(bigger + ["--json"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    summary = json.loads(again.stdout)
    assert summary["complete"] and summary["reused"] >= 4 and summary["quarantined"] <= 1
