"""Derivations kept on disk (models/derived.py): same numbers as the sympy route, a new
derivation when the model's source changes, damaged entries derived again, never used.

The model is a textbook delay equation written for these tests,

    x'(t) = −a sin x(t − 1) + c·b x(t)³      (c = 0 or 1 in two versions of its source),

whose linearisation at 0 has the characteristic function (ω − c·0)e^{ω} + a, cleared of
e^{−ω}: ω e^{ω} + a, with third derivatives a (in x(t − 1)) and 6 c b (in x(t)).
"""
from __future__ import annotations

import cmath
import importlib.util
import json
import sys

import mpmath
import numpy as np
import pytest

from models import derived as D
from models.compile import rebuild_function
from models.pendulum.model import MEMORY, Pendulum

SOURCE = '''
import sympy

from models.delay import DelayEquations, t
from models.derived import Derivation

a, b = sympy.symbols("a b", positive=True)
x = sympy.Function("x")


def build():
    return DelayEquations(states=[x], rhs=[-a * sympy.sin(x(t - 1)) + CUBIC * b * x(t) ** 3],
                          parameters=[a, b])


DERIVATION = Derivation("textbook", build, __name__, ("a", "b"), (("positive", True),))
'''
VALUES = {"a": 0.8, "b": 0.5}


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MOTILITY_CACHE_DIR", str(tmp_path / "cache"))
    D._compiled.cache_clear()
    yield tmp_path / "cache"
    D._compiled.cache_clear()


def _load_module(path, cubic: int):
    """The test model's module written to ``path`` (with the cubic term times ``cubic``) and
    imported afresh, as a user's edited file would be in a new process."""
    path.write_text(SOURCE.replace("CUBIC", str(cubic)))
    name = "motility_test_derived_model"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _unit(index: int, size: int = 2) -> np.ndarray:
    e = np.zeros(size)   # (x(t), x(t − 1))
    e[index] = 1.0
    return e


def _check_textbook(compiled, cubic: int):
    """Closed forms of the docstring, to rounding."""
    a, b = VALUES["a"], VALUES["b"]
    fn = compiled.characteristic(VALUES, name="textbook").bind()
    for w in (0.3 + 0.7j, -1.2 + 4j):
        expected = w * cmath.exp(w) + a
        assert abs(fn.f(w) - expected) <= 1e-14 * abs(expected)
        assert abs(fn.df(w) - (1 + w) * cmath.exp(w)) <= 1e-14 * abs((1 + w) * cmath.exp(w))
    system = compiled.delay_system(VALUES, name="textbook")
    now, lagged = system.jacobians
    np.testing.assert_allclose(now, [[0.0]], atol=1e-15)
    np.testing.assert_allclose(lagged, [[-a]], rtol=1e-15)
    np.testing.assert_allclose(system.third(_unit(1), _unit(1), _unit(1)), [a], rtol=1e-14)
    np.testing.assert_allclose(system.third(_unit(0), _unit(0), _unit(0)), [6 * cubic * b],
                               rtol=1e-14, atol=1e-15)


def test_an_entry_is_written_and_used_without_deriving(cache, tmp_path):
    module = _load_module(tmp_path / "textbook_model.py", cubic=1)
    first = module.DERIVATION.compiled()
    assert isinstance(first, D.CompiledEquations)
    assert len(list(cache.glob("derivation-*.json"))) == 1
    _check_textbook(first, cubic=1)

    D._compiled.cache_clear()             # a new process: the entry, no sympy derivation
    def no_deriving():
        raise AssertionError("derived again")
    derivation = D.Derivation("textbook", no_deriving, module.__name__, ("a", "b"),
                              (("positive", True),))   # the same model in a new process
    assert derivation.key() == module.DERIVATION.key()
    second = derivation.compiled()
    assert isinstance(second, D.CompiledEquations)
    _check_textbook(second, cubic=1)


def test_a_changed_model_source_is_derived_again(cache, tmp_path):
    path = tmp_path / "textbook_model.py"
    before = _load_module(path, cubic=0)
    _check_textbook(before.DERIVATION.compiled(), cubic=0)
    after = _load_module(path, cubic=1)      # the user edits the file
    assert after.DERIVATION.key() != before.DERIVATION.key()
    _check_textbook(after.DERIVATION.compiled(), cubic=1)   # the old entry would give 0
    assert len(list(cache.glob("derivation-*.json"))) == 2


def _like(derivation):
    return D.Derivation(derivation.name, derivation.build, derivation.module,
                        derivation.parameters, derivation.assumptions)


def test_a_changed_deriving_code_changes_the_key(tmp_path, monkeypatch):
    module = _load_module(tmp_path / "textbook_model.py", cubic=1)
    key = module.DERIVATION.key()
    assert _like(module.DERIVATION).key() == key
    original = D._source_text
    monkeypatch.setattr(D, "_source_text",
                        lambda name: original(name) + (b"#" if name == "models.delay" else b""))
    assert _like(module.DERIVATION).key() != key


def test_a_module_without_source_is_derived_and_not_cached(cache):
    derivation = D.Derivation("textbook", lambda: None, "no_such_module_anywhere", ("a", "b"))
    assert derivation.key() is None and derivation.path() is None


def test_a_source_edited_while_deriving_writes_no_entry(cache, tmp_path):
    """The module is imported, then its file changes before the derivation runs: what is
    derived (the imported code) would be filed under the new text's key, so nothing is kept."""
    path = tmp_path / "textbook_model.py"
    module = _load_module(path, cubic=1)
    path.write_text(path.read_text() + "\n# edited\n")
    _check_textbook(module.DERIVATION.compiled(), cubic=1)
    assert not list(cache.glob("derivation-*.json"))


def _rewrite(path, change):
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))
    return data


def _third_plus_one(data):
    """The third-derivative function's source made to return its values plus one: loads and
    runs, and is wrong."""
    entry = data["payload"]["derivatives"]["third"]
    head, tail = entry["source"].rstrip().rsplit("return ", 1)
    entry["source"] = head + "return [v + 1 for v in " + tail + "]\n"


@pytest.mark.parametrize("damage", ["altered", "stale", "truncated", "not json"])
def test_a_damaged_entry_is_derived_again(cache, tmp_path, damage):
    module = _load_module(tmp_path / "textbook_model.py", cubic=1)
    module.DERIVATION.compiled()
    (path,) = cache.glob("derivation-*.json")
    if damage == "altered":           # checksum no longer matches
        right = rebuild_function(json.loads(path.read_text())["payload"]["derivatives"]["third"])
        data = _rewrite(path, _third_plus_one)
        wrong = rebuild_function(data["payload"]["derivatives"]["third"])
        args = (0.0, 0.0, 0.8, 0.5)
        assert wrong(*args) == [v + 1 for v in right(*args)]   # the damage is real
    elif damage == "stale":           # checksum matches, a global's module is unknown
        def stale(data):
            data["payload"]["stepper"]["rhs"]["globals"] = {"sin": "no-such-module"}
            from models.compile import _checksum
            data["checksum"] = _checksum(data["payload"])
        _rewrite(path, stale)
    elif damage == "truncated":
        path.write_text(path.read_text()[:200])
    else:
        path.write_text("{not json")
    D._compiled.cache_clear()
    _check_textbook(module.DERIVATION.compiled(), cubic=1)
    from models.compile import read_entry
    assert read_entry(path, module.DERIVATION.key()) is not None   # overwritten, sound


def test_an_equilibrium_that_fixes_parameters_is_not_cached(cache, tmp_path):
    """x' = a − x(t − 1) with x* = 1 is an equilibrium at a = 1 only: the sympy object serves."""
    path = tmp_path / "fixed_model.py"
    path.write_text(SOURCE.replace("rhs=[-a * sympy.sin(x(t - 1)) + CUBIC * b * x(t) ** 3]",
                                   "rhs=[a - x(t - 1) + 0 * b], equilibrium={'x': 1}"))
    spec = importlib.util.spec_from_file_location("motility_test_fixed_model", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    from models.delay import DelayEquations
    assert isinstance(module.DERIVATION.compiled(), DelayEquations)
    assert not cache.exists() or not list(cache.glob("derivation-*.json"))


def test_pendulum_cached_and_derived_give_the_same_numbers(cache):
    """The pendulum from its entry, from a fresh derivation and from the sympy object itself:
    the same values, bit for bit."""
    derived = MEMORY.compiled()
    D._compiled.cache_clear()
    loaded = MEMORY.compiled()
    assert isinstance(loaded, D.CompiledEquations) and loaded is not derived
    values = Pendulum(y=0.97, tau1=1.7, tau2=0.03, beta=0.9).values
    symbolic = MEMORY.equations()
    routes = [(r.characteristic(values, name="p"), r.delay_system(values, name="p"))
              for r in (derived, loaded, symbolic)]
    w = 0.2 + 0.9j
    (eq0, sys0) = routes[0]
    for eq, system in routes[1:]:
        f0, f1 = eq0.bind(), eq.bind()
        assert (f1.f(w), f1.df(w), f1.dp("y", w)) == (f0.f(w), f0.df(w), f0.dp("y", w))
        with mpmath.workdps(30):
            assert f1.f_mp(mpmath.mpc(w)) == f0.f_mp(mpmath.mpc(w))
        assert f1.quasi_coefficients() == f0.quasi_coefficients()
        assert f1.unstable_radius() == f0.unstable_radius()
        assert eq.delays == eq0.delays and eq.expression == eq0.expression
        for j0, j1 in zip(sys0.jacobians, system.jacobians):
            assert np.array_equal(j0, j1)
        u, v = np.array([0.3, -0.2, 0.1, 0.4]), np.array([0.1, 0.5, -0.3, 0.2])
        assert np.array_equal(system.second(u, v), sys0.second(u, v))
        assert np.array_equal(system.third(u, v, u), sys0.third(u, v, u))
        x, lag = np.array([0.3, 0.1]), np.array([[0.2, 0.05]])
        assert np.array_equal(system.rhs(0.0, x, lag), sys0.rhs(0.0, x, lag))
        assert system.delays == sys0.delays and system.state_names == sys0.state_names
