"""The model registry lists models from its table and imports a model's module only on use."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from models.registry import ENTRIES, all_models, get


def _listing_from_class(name: str, cls) -> dict:
    """The row ``motility models --json`` printed when it read every class (the reference)."""
    return {"name": name, "description": cls.description, "reference": cls.reference,
            "parameters": [p.name for p in cls.parameters] + [a.name for a in cls.aliases]}


@pytest.mark.parametrize("entry", ENTRIES, ids=lambda e: e.name)
def test_table_matches_the_class(entry):
    cls = entry.load()
    assert cls.name == entry.name
    assert entry.listing() == _listing_from_class(entry.name, cls)


def test_models_json_is_the_classes_listing(capsys):
    from continuation.cli import main
    assert main(["models", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    models = all_models()
    expected = [_listing_from_class(name, models[name]) for name in sorted(models)]
    assert printed == {"models": expected}


def test_lookup_gives_the_class_and_get_an_instance():
    from models.pendulum.model import Pendulum
    assert all_models()["pendulum"] is Pendulum
    assert get("pendulum", y=0.5).values["y"] == 0.5
    with pytest.raises(ValueError, match="unknown model 'nope'"):
        get("nope")
    with pytest.raises(KeyError):
        all_models()["nope"]


def _modules_after(argv: list[str]) -> set[str]:
    code = ("import sys, io, contextlib\n"
            "from continuation.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    assert main({argv!r}) == 0\n"
            "print('\\n'.join(sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         timeout=120).stdout
    return set(out.split())


def test_listing_imports_no_model_module():
    loaded = _modules_after(["models", "--json"])
    heavy = {"sympy", "scipy.integrate", "matplotlib", "models.pendulum.model", "models.rods",
             "models.crawler", "models.growth"}
    assert not heavy & loaded, sorted(heavy & loaded)


def test_using_one_model_imports_only_its_module():
    code = ("import sys\nfrom continuation.cli._common import make_model\n"
            "assert make_model('growth', None).name == 'growth'\nprint('\\n'.join(sys.modules))\n")
    loaded = set(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                check=True, timeout=120).stdout.split())
    assert "models.growth.model" in loaded
    assert not {"models.rods", "models.crawler", "models.pendulum"} & loaded
