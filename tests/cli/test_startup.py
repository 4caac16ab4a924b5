"""What a fresh ``motility`` process imports: the command line and the pendulum's analysis
commands, with the derivation on disk, run without sympy, scipy.optimize or matplotlib.

Each check runs in a new interpreter (``sys.modules`` of this test process holds everything
the other tests imported), with a cache directory of its own that a first run fills.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

HOPF = ["hopf", "pendulum", "--param", "y", "--range", "0.5:0.999", "--json"]

#: modules that cost 0.1-1 s to import and that none of these routes needs once warm
HEAVY = ("sympy", "scipy.optimize", "scipy.integrate", "scipy.linalg", "matplotlib")

PROBE = """
import contextlib, io, json, sys
import continuation.cli
heavy = {heavy!r}
after_import = [m for m in heavy if m in sys.modules]
out = io.StringIO()
with contextlib.redirect_stdout(out):
    code = continuation.cli.main({argv!r})
print(json.dumps({{"code": code, "after_import": after_import,
                  "after_run": [m for m in heavy if m in sys.modules], "stdout": out.getvalue()}}))
"""


def _python(code: str, cache) -> subprocess.CompletedProcess:
    env = {**os.environ, "MOTILITY_CACHE_DIR": str(cache)}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=300)


def _probe(argv, cache) -> dict:
    done = _python(PROBE.format(heavy=HEAVY, argv=list(argv)), cache)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.fixture(scope="module")
def warm_cache(tmp_path_factory):
    """A cache directory filled by one cold run of the Hopf command; that run's output."""
    cache = tmp_path_factory.mktemp("startup-cache")
    cold = _probe(HOPF, cache)
    assert cold["code"] == 0
    assert "sympy" in cold["after_run"]          # the cold run derived the pendulum
    return cache, cold["stdout"]


def test_importing_the_command_line_imports_nothing_heavy(tmp_path):
    done = _python(f"import sys, continuation.cli; print([m for m in {HEAVY!r} if m in sys.modules])",
                   tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_hopf_pendulum_with_a_warm_cache_needs_no_sympy(warm_cache):
    cache, cold_output = warm_cache
    warm = _probe(HOPF, cache)
    assert warm["code"] == 0
    assert warm["after_import"] == [] and warm["after_run"] == []
    # the same points, digits, certificate and criticality as the run that derived them
    assert json.loads(warm["stdout"]) == json.loads(cold_output)
    (point,) = json.loads(warm["stdout"])["hopf_points"]
    assert point["certified"] and point["criticality"] == "supercritical"


@pytest.mark.parametrize("argv", [["check", "pendulum", "--json"], ["roots", "pendulum", "--json"],
                                  ["models"], ["check", "pendulum-discrete", "--json"]])
def test_other_pendulum_routes_with_a_warm_cache_need_no_sympy(warm_cache, argv):
    cache, _ = warm_cache
    if "pendulum-discrete" in argv:     # its own derivation: fill the cache first
        assert _probe(argv, cache)["code"] == 0
    found = _probe(argv, cache)
    assert found["code"] == 0
    assert found["after_run"] == [], found["after_run"]


@pytest.mark.parametrize("argv", [["--help"], ["models"], ["models", "--json"]])
def test_help_and_models_import_no_numerics(tmp_path, argv):
    """Listing commands and models needs neither numpy nor mpmath (nor any model's module)."""
    code = ("import sys, contextlib, io, continuation.cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n"
            f"        continuation.cli.main({argv!r})\n"
            "    except SystemExit:\n"
            "        pass\n"
            "print([m for m in ('numpy', 'mpmath', 'sympy', 'scipy', 'models.pendulum.model') "
            "if m in sys.modules])")
    done = _python(code, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
