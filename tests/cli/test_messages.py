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
