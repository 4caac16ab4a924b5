"""The command line never prints an empty message: a library message opening with a blank
line is shown by its first non-empty line, an empty one by the exception's type."""
from __future__ import annotations

import argparse

import pytest

import continuation.cli as cli
from continuation.errors import NumericalFailure


def _parser_raising(exc):
    parser = argparse.ArgumentParser(prog="motility")
    parser.set_defaults(handler=lambda args: (_ for _ in ()).throw(exc))
    return parser


@pytest.mark.parametrize("exc, code, expected", [
    (ValueError("\nCan't calculate derivative wrt 0."), 2, "motility: Can't calculate derivative wrt 0."),
    (ValueError("  \n\n  second line only  \nthird"), 2, "motility: second line only"),
    (ValueError(""), 2, "motility: ValueError"),
    (NotImplementedError(), 2, "motility: NotImplementedError"),
    (ZeroDivisionError(""), 3, "motility: numerical failure: ZeroDivisionError: ZeroDivisionError"),
    (NumericalFailure("\n"), 3, "motility: numerical failure: NumericalFailure"),
])
def test_message_is_never_empty(monkeypatch, capsys, exc, code, expected):
    monkeypatch.setattr(cli, "build_parser", lambda: _parser_raising(exc))
    assert cli.main([]) == code
    out, err = capsys.readouterr()
    assert out == ""
    assert err.splitlines()[0].startswith(expected), err


def test_nested_memory_kernel_refused_in_words(tmp_path, capsys):
    model = tmp_path / "nested.py"
    model.write_text(
        "import sympy\n"
        "from models.user import define_model\n"
        "from models.delay import t, Memory\n"
        "x = sympy.Function('x')\n"
        "a, m = sympy.symbols('a m', positive=True)\n"
        "NESTED = define_model('nested', states=[x], rhs=[-x(t) - a * Memory(Memory(x(t), m, 1), m, 1)],\n"
        "                      values={'a': 1.0, 'm': 0.5})\n")
    assert cli.main(["check", f"{model}:NESTED"]) == 2
    out, err = capsys.readouterr()
    assert len(err.strip().splitlines()) == 1
    assert "nested memory kernels" in err and "Memory(Memory(x(t), m, 1), m, 1)" in err


# --- the ranges the stability certificates handle, both ends --------------------------------

def _check(capsys, *argv):
    code = cli.main(["check", *argv])
    out, err = capsys.readouterr()
    return code, out, err.strip()


@pytest.mark.parametrize("argv", [
    ("pendulum", "--set", "tau1=50"),                       # the upper end: certified
    ("pendulum", "--set", "tau1=1e-300"),                   # the open lower end
    ("rod-micro", "--set", "tau_mp=14.4"),                  # τ̄r/τ̄m = 50 at τ̄r = 720 s
    ("rod-micro", "--set", "tau_rp=1", "--set", "tau_mp=0.02"),
])
def test_values_at_the_ends_of_the_ranges_are_certified(capsys, argv):
    code, out, err = _check(capsys, *argv)
    assert code == 0 and err == "", err
    assert "(proof)" in out, out   # a proven verdict, stable or not


@pytest.mark.slow
def test_rod_micro_longest_memory_is_certified(capsys):
    """τ̄m = 1e6 τ̄r: the roots near ω̂ = 0 nearly merge; the certificate still holds (≈ 7 s)."""
    code, out, err = _check(capsys, "rod-micro", "--set", "tau_mp=7.2e8")
    assert code == 0 and err == "", err


@pytest.mark.parametrize("argv, message", [
    (("pendulum", "--set", "tau1=50.01"), "motility: tau1 must be in (0, 50]; got 50.01"),
    (("pendulum", "--set", "tau_r=720", "--set", "tau_m=14"), "motility: tau1 must be in (0, 50]; got 51.4286"),
    (("rod-micro", "--set", "tau_mp=14.3"), "motility: tau_mp must be in [14.4, 7.2e+08] s at tau_rp = 720 s"),
    (("rod-micro", "--set", "tau_mp=7.3e8"), "motility: tau_mp must be in [14.4, 7.2e+08] s at tau_rp = 720 s"),
    (("rod-micro", "--set", "tau_rp=1", "--set", "tau_mp=1.1e6"), "motility: tau_mp must be in [0.02, 1e+06] s"),
])
def test_values_beyond_the_ranges_are_refused_naming_the_range(capsys, argv, message):
    code, out, err = _check(capsys, *argv)
    assert code == 2 and out == "" and len(err.splitlines()) == 1
    assert err.startswith(message), err
