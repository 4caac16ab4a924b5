"""Shared pieces of the command line: model lookup, ``--set`` parsing, JSON output."""
from __future__ import annotations

import json
import math
import sys
from collections import ChainMap
from collections.abc import Mapping
from importlib.metadata import entry_points

from continuation.cli.protocol import CommandLineModel


class UsageError(ValueError):
    """Bad input on the command line (exit status 2)."""


def load_models() -> Mapping:
    """Model classes registered under the ``motility.models`` entry point, by name.

    The registries are chained, not copied: a registry may import a model's module only when
    that model is looked up (``models.registry.ModelTable``), and copying would import them
    all. A name in a later entry point wins, as with ``dict.update``.
    """
    return ChainMap(*reversed([ep.load()() for ep in entry_points(group="motility.models")]))


def make_model(name: str, settings: list[str] | None):
    """The model named on the command line, with ``--set`` values applied.

    ``name`` is a registered model (``motility models``) or ``path/to/file.py:NAME``: the
    object ``NAME`` of that file, a model instance (what ``models.user.define_model``
    returns) or a model class.
    """
    overrides = parse_settings(settings)
    if _is_file_spec(name):
        found = load_model_file(name)
        return found.with_values(**overrides) if overrides else found
    models = load_models()
    if name not in models:
        raise UsageError(f"model: unknown model {name!r}; valid: {', '.join(sorted(models))} "
                         "or path/to/model.py:NAME")
    return models[name](**overrides)


def _is_file_spec(name: str) -> bool:
    path, sep, attribute = name.rpartition(":")
    return bool(sep) and path.endswith(".py")


def load_model_file(spec: str):
    """The model ``NAME`` defined in ``path.py`` (``spec = "path.py:NAME"``), as an instance.

    Raises UsageError when the file or the name is missing or the object is not a model.
    """
    import importlib.util
    import os

    from models.base import Model
    path, _, attribute = spec.rpartition(":")
    if not attribute.isidentifier():
        raise UsageError(f"model: expected path/to/model.py:NAME with NAME a Python name, got {spec!r}")
    if not os.path.isfile(path):
        raise UsageError(f"model: no such file {path!r} (in {spec!r})")
    module_name = "motility_user_model_" + "".join(c if c.isalnum() else "_" for c in os.path.abspath(path))
    module = sys.modules.get(module_name)
    if module is None:
        loader_spec = importlib.util.spec_from_file_location(module_name, path)
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[module_name] = module
        try:
            loader_spec.loader.exec_module(module)
        except Exception:
            del sys.modules[module_name]
            raise
    if not hasattr(module, attribute):
        names = sorted(k for k, v in vars(module).items()
                       if isinstance(v, Model) or (isinstance(v, type) and issubclass(v, Model) and v is not Model))
        raise UsageError(f"model: {path} defines no {attribute!r}; models there: {', '.join(names) or 'none'}")
    found = getattr(module, attribute)
    if isinstance(found, type) and issubclass(found, Model):
        found = found()
    if not isinstance(found, Model) or not isinstance(found, CommandLineModel):
        raise UsageError(f"model: {spec} is a {type(found).__name__}, not a model "
                         "(use models.user.define_model or a models.base.Model subclass)")
    return found


def parse_settings(settings: list[str] | None) -> dict[str, str]:
    out = {}
    for item in settings or []:
        if "=" not in item:
            raise UsageError(f"--set: expected K=V, got {item!r}")
        key, value = item.split("=", 1)
        key = key.strip()
        if not key:
            raise UsageError(f"--set: empty parameter name in {item!r}")
        if key in out:
            # the last one would win silently: refused, as a typo is likelier than intent
            raise UsageError(f"--set: {key} given twice ({key}={out[key]} and {key}={value.strip()}); "
                             f"give it once")
        out[key] = value.strip()
    return out


def parse_range(text: str, name: str = "--range") -> tuple[str, str]:
    parts = text.split(":")
    if len(parts) != 2 or not all(p.strip() for p in parts):
        raise UsageError(f"{name}: expected A:B, got {text!r}")
    return parts[0].strip(), parts[1].strip()


def parse_box(text: str | None, default) -> tuple[float, float, float, float]:
    if text is None:
        return tuple(default)
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"--box: expected RE0,RE1,IM0,IM1 (numbers), got {text!r}") from None
    if len(values) != 4 or not all(math.isfinite(v) for v in values):
        raise UsageError(f"--box: expected four finite numbers RE0,RE1,IM0,IM1, got {text!r}")
    re0, re1, im0, im1 = values
    if not (re0 < re1 and im0 < im1):
        raise UsageError(f"--box: need RE0 < RE1 and IM0 < IM1, got {text!r}")
    return re0, re1, im0, im1


def emit_json(payload: dict) -> None:
    from continuation.records import to_jsonable
    json.dump(to_jsonable(payload), sys.stdout, indent=2, allow_nan=False, default=str)
    sys.stdout.write("\n")


def equation_parameter(model, equation, name: str, raw_values: tuple[str, ...]):
    """Map a CLI parameter (maybe an alias, with units) to the equation's parameter and values.

    ``model.equation_parameter(name)`` (:class:`continuation.cli.protocol.CommandLineModel`)
    may map ``name`` to the equation's parameter (rods: ``ell`` in metres ↦
    ``ell_over_ell_c``); when it returns None, ``name`` must be one of the equation's parameters.
    """
    parameter = model.parameter_map.get(name)
    if parameter is None:
        parameter = next((a.parameter for a in model.aliases if a.name == name and a.parameter), None)
    mapping = model.equation_parameter(name)
    if mapping is not None:
        parse = parameter.parse if parameter is not None else float
        return mapping.equation_name, tuple(mapping.to_equation(parse(raw)) for raw in raw_values)
    if name not in equation.parameters or parameter is None:
        raise UsageError(f"--param: {name!r} is not a parameter of {model.name}'s characteristic "
                         f"equation; valid: {', '.join(equation.parameters)}")
    return name, tuple(parameter.parse(raw) for raw in raw_values)
