"""Seeded bad-input fuzzing of the command line.

Every case is input that must be refused: a parameter value outside its documented range, not
a number, with the wrong unit, below the smallest double, given twice or with its alias; a
malformed or reversed range, grid, box or size.  Each is run in-process in a sandbox folder
holding a canary file, under a time limit, and must end with exit 2, nothing on stdout, one
line on stderr naming the parameter, no traceback, and the sandbox unchanged.

A few hundred cases run by default; ``-m slow`` runs every generated case.
"""
from __future__ import annotations

import contextlib
import math
import os
import random
import signal

import pytest

from continuation.cli import main
from models.registry import all_models

#: seconds a refusal may take (it comes before any computation)
LIMIT = 20
FAST_CASES = 260
SEED = 20261216


def _bad_values(parameter) -> list[str]:
    """Texts that must be refused for ``parameter``, whatever its range."""
    unit = {"s": "s", "m": "m", "Pa": "Pa"}.get(parameter.unit, "")
    wrong_unit = {"s": "5cm", "m": "5h", "Pa": "5s"}.get(parameter.unit, "5kg")
    values = ["nan", "inf", "-inf", "1e999", "abc", "", "1e-400" + unit, "3,5", wrong_unit, "0x10"]
    if math.isfinite(parameter.low):
        values.append(f"{parameter.low - 1 - abs(parameter.low):g}{unit}")
        if parameter.low_open:
            values.append(f"{parameter.low:g}{unit}")
    if math.isfinite(parameter.high):
        values.append(f"{parameter.high + 1 + abs(parameter.high):g}{unit}")
        if parameter.high_open:
            values.append(f"{parameter.high:g}{unit}")
    return values


def _command_for(cls) -> str:
    try:
        cls().characteristic()
        return "check"
    except NotImplementedError:
        return "simulate" if callable(getattr(cls, "simulate", None)) else "check"


def parameter_cases() -> list[tuple[list[str], str]]:
    """``(argv, needle)``: a bad --set for every parameter of every model, and the word its
    one-line refusal must contain."""
    cases = []
    for name, cls in sorted(all_models().items()):
        command = _command_for(cls)
        for parameter in cls.parameters:
            for text in _bad_values(parameter):
                cases.append(([command, name, "--set", f"{parameter.name}={text}"], parameter.name))
            good = f"{parameter.default:g}" if parameter.unit == "1" else f"{parameter.default!r}"
            cases.append(([command, name, "--set", f"{parameter.name}={good}", "--set",
                           f"{parameter.name}={good}"], parameter.name))
        cases.append(([command, name, "--set", "no_such_parameter=1"], "no_such_parameter"))
        cases.append(([command, name, "--set", "novalue"], "--set"))
        for alias in cls.aliases:
            cases.append(([command, name, "--set", f"{alias.target}=5cm", "--set",
                           f"{alias.name}=0.9"], alias.name))
    return cases


def structural_cases() -> list[tuple[list[str], str]]:
    """Malformed ranges, grids, boxes, sizes, paths and models."""
    structural = [
        (["sweep", "pendulum", "--grid", "y=0.5:0.5:3"], "--grid"),
        (["sweep", "pendulum", "--grid", "y=0.9:0.5:3"], "--grid"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:0"], "--grid"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:-3"], "--grid"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:100000000"], "--grid"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:1000", "--grid", "tau2=0.001:0.01:1000"], "--grid"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9"], "--grid"),
        (["sweep", "pendulum", "--grid", "y=a:0.9:3"], "y"),
        (["sweep", "pendulum", "--grid", "nosuch=0:1:3"], "nosuch"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:3", "--set", "y=0.7"], "y"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:3", "--out", "."], "--out"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:3", "--out", "/proc/x/a.jsonl"], "--out"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:3", "--plot", "no/such/dir/p.png"], "--plot"),
        (["sweep", "pendulum", "--grid", "y=0.5:0.9:3", "--executor", "mpi"], "executor"),
        (["hopf", "pendulum", "--param", "y", "--range", "0.9:0.5"], "--range"),
        (["hopf", "pendulum", "--param", "y", "--range", "0.9:0.9"], "--range"),
        (["hopf", "pendulum", "--param", "y", "--range", "0.9"], "--range"),
        (["boundary", "pendulum", "--x", "tau2", "--x-range", "0.05:0.001", "--y", "y",
          "--y-range", "0.9:0.99"], "--x-range"),
        (["boundary", "pendulum", "--x", "tau2", "--x-range", "0.001:0.05", "--y", "y",
          "--y-range", "0.9:0.99", "--regions", "-3"], "--regions"),
        (["boundary", "pendulum", "--x", "tau2", "--x-range", "0.001:0.05", "--y", "y",
          "--y-range", "0.9:0.99", "--regions", "3000"], "--regions"),
        (["boundary", "pendulum", "--x", "tau2", "--x-range", "0.001:0.05", "--y", "y",
          "--y-range", "0.9:0.99", "--csv", "."], "--csv"),
        (["boundary", "pendulum", "--x", "tau2", "--x-range", "0.001:0.05", "--y", "y",
          "--y-range", "0.9:0.99", "--csv", "/proc/x/b.csv"], "--csv"),
        (["roots", "--expr", "s + 1", "--box", "1,0,0,1"], "--box"),
        (["roots", "--expr", "s + 1", "--box", "nan,1,0,1"], "--box"),
        (["simulate", "pendulum", "--t-end", "1e9"], "t_end"),
        (["simulate", "pendulum", "--t-end", "-1"], "t_end"),
        (["simulate", "growth", "--t-end", "1e9"], "t_end"),
        (["simulate", "pendulum", "--plot", "/proc/x/p.png"], "--plot"),
        (["crawler", "gait", "--N", "100000", "--p", "2", "--w", "1"], "N"),
        (["crawler", "gait", "--N", "2.5", "--p", "2", "--w", "1"], "N"),
        (["crawler", "gait", "--N", "5", "--p", "1", "--w", "1"], "p"),
        (["crawler", "gait", "--N", "5", "--p", "2", "--w", "-1"], "w"),
        (["report", "--only", "nosuch"], "nosuch"),
        (["report", "--out", "."], "--out"),
        (["report", "--out", ""], "--out"),
        (["check", "nosuch-model"], "nosuch-model"),
        (["roots", "--expr", "__import__('os').system('rm -rf .')"], "expr"),
        (["roots", "--expr", "s.__class__"], "expr"),
        (["roots", "--expr", "(" * 300 + "s" + ")" * 300], "expr"),
        (["roots", "--expr", "exp(" * 80 + "s" + ")" * 80], "expr"),
        (["roots", "--expr", "s" * 2001], "expr"),
        (["roots", "--expr", "1 + 2"], "expr"),
        (["roots", "--expr", "s +"], "expr"),
        (["roots", "--expr", "s", "--var", "exp"], "var"),
        (["roots", "--expr", "s + 1", "pendulum"], "roots"),
    ]
    for model in ("rod-3d", "shoot", "crawler", "growth"):
        structural += [(["check", model], model), (["roots", model], model),
                       (["hopf", model, "--param", "ell", "--range", "0:1"], model),
                       (["sweep", model, "--grid", "ell=0:1:2"], model)]
    return structural


class _Timeout(Exception):
    pass


@contextlib.contextmanager
def _limit(seconds: int):
    def alarm(signum, frame):
        raise _Timeout(f"no answer within {seconds} s")
    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _listing(folder) -> list[tuple[str, int]]:
    return sorted((str(p.relative_to(folder)), p.stat().st_size)
                  for p in folder.rglob("*") if not p.is_symlink())


def _run_case(argv, needle, sandbox, capsys):
    with _limit(LIMIT):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse's own refusals
            code = exc.code
    out, err = capsys.readouterr()
    shown = f"{argv}: exit {code}, stderr {err!r}"
    assert "Traceback" not in err, shown
    assert code == 2, shown
    assert out == "", shown
    assert len(err.strip().splitlines()) == 1, shown
    assert needle in err, shown


def _cases(fast: bool):
    structural, generated = structural_cases(), parameter_cases()
    if fast:
        generated = random.Random(SEED).sample(generated, min(len(generated),
                                                               FAST_CASES - len(structural)))
    return structural + generated


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    (tmp_path / "canary.txt").write_text("keep me")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "data.jsonl").write_text("{}\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MOTILITY_CACHE", str(tmp_path / "sub"))
    return tmp_path


def _fuzz(cases, sandbox, capsys):
    before = _listing(sandbox)
    for argv, needle in cases:
        _run_case(argv, needle, sandbox, capsys)
        assert (sandbox / "canary.txt").read_text() == "keep me", argv
    assert _listing(sandbox) == before


def test_fuzz_bad_input_is_refused_in_one_line(sandbox, capsys):
    cases = _cases(fast=True)
    assert len(cases) >= 250
    _fuzz(cases, sandbox, capsys)


@pytest.mark.slow
def test_fuzz_every_generated_case(sandbox, capsys):
    _fuzz(_cases(fast=False), sandbox, capsys)


def test_the_fuzzer_sees_a_wrong_answer():
    """The harness itself: an accepted value (exit 0) fails the case."""
    assert os.environ.get("PYTEST_CURRENT_TEST")
    with pytest.raises(AssertionError):
        class Capsys:
            def readouterr(self):
                return "", ""
        _run_case(["models"], "models", None, Capsys())
