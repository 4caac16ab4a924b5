"""The command line as a user meets it: whole processes, from the shell to the last line.

Targets: ``motility --help`` ≤ 0.2 s, ``motility models`` ≤ 0.3 s, ``motility hopf pendulum
--param y --range 0.5:0.999`` (the README's worked example) ≤ 0.5 s, with the derivations on
disk (the untimed first run of each case fills a cache directory of this benchmark's own).
Baseline: the ``--help`` process in the same run, the floor of any command (Python, numpy-free
start, argument parsing).  Alongside: the same Hopf command with the disk cache turned off
(``MOTILITY_CACHE_DIR=off``: sympy imported, the pendulum derived and compiled in the
process), which is what every fresh process paid before the cache held the derivation.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

try:
    from harness import Case
except ImportError:  # pragma: no cover - imported as benchmarks.bench_cli
    from benchmarks.harness import Case

#: this benchmark's cache of derivations (never the user's), filled by the untimed runs
CACHE = tempfile.mkdtemp(prefix="motility-bench-cli-")
HOPF = ("hopf", "pendulum", "--param", "y", "--range", "0.5:0.999")


def _command() -> list[str]:
    """The installed ``motility`` script next to this interpreter, else ``python -m``."""
    script = Path(sys.executable).with_name("motility")
    return [str(script)] if script.exists() else [sys.executable, "-m", "continuation.cli"]


def _run(*argv: str, cache: str = CACHE) -> str:
    """One ``motility`` process; its standard output (a failure raises).

    Python's own bytecode cache is on, as it is for a user (a shell that sets
    PYTHONDONTWRITEBYTECODE would have every process compile the package's ~60 modules
    from source, 0.1-0.2 s that no user pays): the untimed first run writes it."""
    env = {key: value for key, value in os.environ.items() if key != "PYTHONDONTWRITEBYTECODE"}
    env["MOTILITY_CACHE_DIR"] = cache
    done = subprocess.run([*_command(), *argv], capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise RuntimeError(f"motility {' '.join(argv)} exited {done.returncode}: {done.stderr.strip()}")
    return done.stdout


def _hopf_summary(out: str) -> str:
    points = json.loads(out)["hopf_points"]
    return "; ".join(f"y = {p['value']:.12g}, ω̂ = {p['omega_hat']:.9g}, {p['criticality']}, "
                     f"certified {p['certified']}" for p in points) or "no Hopf point"


def _check_summary(out: str) -> str:
    found = json.loads(out)
    return f"{found['unstable_roots']} unstable root(s), {found['method']}, certified {found['certified']}"


def _roots_summary(out: str) -> str:
    found = json.loads(out)
    return f"{found['count']} root(s) in {found['box']}, complete {found['complete']}"


def _lines(out: str) -> str:
    return f"{len(out.splitlines())} lines of output"


GROUP = "whole process"
#: more repeats than the harness's default: processes are short and the load shifts between cases
REPEATS = 11

CASES = [
    Case(GROUP, "motility --help", lambda: _run("--help"), baseline=True, summary=_lines,
         repeats=REPEATS, target=0.2),
    Case(GROUP, "motility models", lambda: _run("models"), summary=_lines, repeats=REPEATS,
         target=0.3),
    Case(GROUP, "motility hopf pendulum --param y --range 0.5:0.999",
         lambda: _run(*HOPF, "--json"), summary=_hopf_summary, repeats=REPEATS, target=0.5),
    Case(GROUP, "motility check pendulum", lambda: _run("check", "pendulum", "--json"),
         summary=_check_summary, repeats=REPEATS),
    Case(GROUP, "motility roots pendulum", lambda: _run("roots", "pendulum", "--json"),
         summary=_roots_summary, repeats=REPEATS),
    Case(GROUP, "hopf pendulum, disk cache off (derived with sympy)",
         lambda: _run(*HOPF, "--json", cache="off"), summary=_hopf_summary, repeats=3),
]
