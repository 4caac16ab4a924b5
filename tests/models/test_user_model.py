"""A user's own model in a few lines: (B.25) as a system, Lemma B.2.12 recovered."""
import math

import pytest
import sympy
from scipy.optimize import brentq

from models.compile import OMEGA
from models.delay import Memory, is_constant_multiple, t
from models.user import define_model

x, v = sympy.Function("x"), sympy.Function("v")
a, b = sympy.symbols("a b", positive=True)


def b25(**values):
    return define_model("b25", states=[x, v], rhs=[v(t), -a * v(t) - b * x(t - 1)],
                        values={"a": 0.5, "b": 0.8, **values})


def test_generated_equation_is_b28():
    expr = b25().equations.characteristic_expression()
    assert is_constant_multiple(expr, (OMEGA ** 2 + a * OMEGA) * sympy.exp(OMEGA) + b)


def test_hopf_in_a_is_lemma_b212():
    from continuation.branches.hopf import hopf_points
    bv = 0.8
    xi = brentq(lambda s: s * s - bv * math.cos(s), 1e-12, math.pi / 2)
    a_b = bv * math.sin(xi) / xi
    points = hopf_points(b25().characteristic(), "a", (0.05, 2.0))
    assert len(points) == 1
    assert points[0].value == pytest.approx(a_b, rel=1e-12)
    assert points[0].omega == pytest.approx(xi, rel=1e-12)
    assert points[0].crossing == "to_stable"


def test_memory_kernel_model_and_missing_defaults():
    u = sympy.Function("u")
    k, tm = sympy.symbols("k tm", positive=True)
    m = define_model("kernel", states=[u], rhs=[-k * Memory(u(t), tm, 1)], values={"k": 1.0, "tm": 0.5})
    expr = m.equations.characteristic_expression()
    assert is_constant_multiple(expr, OMEGA * (1 + OMEGA * tm) * sympy.exp(OMEGA) + k)
    with pytest.raises(ValueError, match="values: no default for parameter"):
        define_model("bad", states=[u], rhs=[-k * u(t - 1)], values={})


# --- users' models on the command line --------------------------------------------------------

HAYES_FILE = '''
import sympy
from models.delay import t
from models.user import define_model

x = sympy.Function("x")
a, b = sympy.symbols("a b")
hayes = define_model("hayes", states=[x], rhs=[a * x(t) + b * x(t - 1) - x(t - 1) ** 3],
                     values={"a": -1.0, "b": -0.5})
not_a_model = 3
'''


def _run(capsys, *argv):
    from continuation.cli import main
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def hayes_file(tmp_path):
    path = tmp_path / "hayes_model.py"
    path.write_text(HAYES_FILE)
    return str(path)


def test_cli_hopf_on_a_model_file(capsys, hayes_file):
    """``motility hopf path.py:NAME``: Hayes' equation at a = −1, the Hopf point of the closed
    form ξ cot ξ = −1, b = −ξ/sin ξ and the real crossing at b = 1 (a pitchfork: the cubic
    term, no quadratic one)."""
    import json
    code, out, err = _run(capsys, "hopf", f"{hayes_file}:hayes", "--param", "b", "--range", "-3:2", "--json")
    assert code == 0, err
    rows = json.loads(out)["hopf_points"]
    xi = brentq(lambda s: s * math.cos(s) + math.sin(s), 1.0, 3.0, xtol=1e-15)
    assert [r["kind"] for r in rows] == ["hopf", "real"]
    assert rows[0]["value"] == pytest.approx(-xi / math.sin(xi), rel=1e-12)
    assert rows[0]["omega_hat"] == pytest.approx(xi, rel=1e-12) and rows[0]["certified"]
    assert rows[1]["value"] == pytest.approx(1.0, abs=1e-13)
    assert rows[1]["criticality"] == "pitchfork" and rows[1]["certified"] and rows[1]["period"] is None


@pytest.mark.parametrize("argv, expected", [
    (["roots", "{f}:hayes", "--set", "b=-2"], "hayes (generated)"),
    (["check", "{f}:hayes", "--set", "b=-2"], "hayes: stable"),            # inside b_H < b < −a
    (["check", "{f}:hayes", "--set", "b=-2.5"], "hayes: 2 unstable root(s)"),   # below b_H ≈ −2.26
    (["boundary", "{f}:hayes", "--x", "a", "--x-range", "-2:0.5", "--y", "b", "--y-range", "-3:1"],
     "hayes: 2 boundary curve(s) in a × b"),
    (["sweep", "{f}:hayes", "--grid", "a=-2:0.5:2", "--grid", "b=-3:1:2"], "hayes: 4 points"),
    (["simulate", "{f}:hayes", "--t-end", "20"], "verdict: decays"),
    (["derive", "{f}:hayes"], "PASS  equilibrium"),
])
def test_cli_commands_take_a_model_file(capsys, hayes_file, argv, expected):
    code, out, err = _run(capsys, *[a.format(f=hayes_file) for a in argv])
    assert code == 0, err
    assert expected in out


@pytest.mark.parametrize("spec, message", [
    ("{d}/missing.py:hayes", "model: no such file"),
    ("{f}:nope", "defines no 'nope'; models there: hayes"),
    ("{f}:not_a_model", "is a int, not a model"),
])
def test_cli_model_file_errors_exit_2(capsys, hayes_file, tmp_path, spec, message):
    code, out, err = _run(capsys, "roots", spec.format(f=hayes_file, d=tmp_path))
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_every_registered_model_satisfies_the_command_line_protocol():
    from continuation.cli._common import load_models
    from continuation.cli.protocol import CommandLineModel
    for name, cls in load_models().items():
        assert isinstance(cls(), CommandLineModel), name
    assert isinstance(b25(), CommandLineModel)


def test_a_defined_model_class_registers_by_name(monkeypatch, capsys):
    """The class define_model builds makes the model from parameter overrides alone, as the
    ``motility.models`` entry point needs (docs/tutorial.md)."""
    import continuation.cli._common as common
    cls = type(b25())
    monkeypatch.setattr(common, "load_models", lambda: {"b25": cls})
    assert cls(a="0.7").values == {"a": 0.7, "b": 0.8}
    code, out, err = _run(capsys, "hopf", "b25", "--param", "a", "--range", "0.05:2")
    assert code == 0, err
    bv = 0.8
    xi = brentq(lambda s: s * s - bv * math.cos(s), 1e-12, math.pi / 2, xtol=1e-15)
    assert f"a = {bv * math.sin(xi) / xi:.12g}" in out
