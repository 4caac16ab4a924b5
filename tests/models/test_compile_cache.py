"""The disk cache of compiled characteristic functions (models/compile.py)."""
import json

import mpmath
import pytest
import sympy

from models import compile as C


def _equation(**assumptions):
    w = C.OMEGA
    a, b = sympy.symbols("a b", **assumptions)
    expr = w + a - b * sympy.exp(-w)        # Hayes' equation, cleared: ω − a − b e^{−ω}
    return C.characteristic_from_sympy(sympy.expand(expr * sympy.exp(w)), w, [a, b],
                                       {"a": -1.0, "b": 0.5}, name="hayes")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MOTILITY_CACHE_DIR", str(tmp_path))
    return tmp_path


def _same(eq1, eq2):
    f1, f2 = eq1.bind(), eq2.bind()
    for w in (0.3 + 0.7j, -1.2 + 4j):
        assert f1.f(w) == f2.f(w) and f1.df(w) == f2.df(w)
        assert f1.dp("a", w) == f2.dp("a", w) and f1.dp("b", w) == f2.dp("b", w)
        with mpmath.workdps(30):
            assert f1.f_mp(w) == f2.f_mp(w) and f1.df_mp(w) == f2.df_mp(w)
    assert eq1.quasi_coefficients(-1.0, 0.5) == eq2.quasi_coefficients(-1.0, 0.5)
    assert eq1.expression == eq2.expression


def test_second_build_comes_from_the_cache(cache, monkeypatch):
    fresh = _equation(real=True)
    assert len(list(cache.glob("characteristic-*.json"))) == 1

    def no_compiling(*args, **kwargs):
        raise AssertionError("compiled again")
    monkeypatch.setattr(C, "lambdify_complex", no_compiling)
    monkeypatch.setattr(C, "lambdify_mp", no_compiling)
    monkeypatch.setattr(C, "quasi_coefficients", no_compiling)
    _same(fresh, _equation(real=True))


def test_key_is_the_symbolic_form_including_assumptions(cache):
    _equation(real=True)
    _equation(positive=True)
    assert len(list(cache.glob("characteristic-*.json"))) == 2


def _altered_source(payload):
    """The entry with Δ's source changed to return Δ + 1: a wrong function that loads."""
    source = payload["functions"]["f"]["source"]
    body = source.rstrip().rsplit("return ", 1)
    payload["functions"]["f"]["source"] = body[0] + "return 1 + " + body[1] + "\n"
    return payload


def test_altered_entry_is_never_used(cache):
    """An entry whose function source was changed (JSON still valid, checksum not updated)
    is compiled afresh and overwritten, not evaluated."""
    fresh = _equation(real=True)
    (path,) = cache.glob("characteristic-*.json")
    data = json.loads(path.read_text())
    data["payload"] = _altered_source(data["payload"])
    path.write_text(json.dumps(data))
    rebuilt = C.rebuild_function(data["payload"]["functions"]["f"])
    assert abs(rebuilt(0.3 + 0.7j, -1.0, 0.5) - fresh.bind().f(0.3 + 0.7j) - 1) < 1e-12   # damaged
    _same(fresh, _equation(real=True))
    assert C.read_entry(path, data["key"]) is not None     # overwritten with a sound entry


def test_corrupt_entry_is_compiled_afresh(cache):
    fresh = _equation(real=True)
    (path,) = cache.glob("characteristic-*.json")
    data = json.loads(path.read_text())
    # a stale entry (a module it names no longer exists) with a matching checksum
    data["payload"]["functions"]["f"]["globals"] = {"exp": "no-such-module"}
    data["checksum"] = C._checksum(data["payload"])
    path.write_text(json.dumps(data))
    _same(fresh, _equation(real=True))
    path.write_text("{not json")
    _same(fresh, _equation(real=True))
    path.write_text(path.read_text()[: len(path.read_text()) // 2])   # truncated
    _same(fresh, _equation(real=True))


def test_cache_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setenv("MOTILITY_CACHE_DIR", "off")
    assert C.cache_directory() is None
    _equation(real=True)
    assert not list(tmp_path.iterdir())
