"""Shared pieces of the command line: model lookup, ``--set`` parsing, JSON output."""
from __future__ import annotations

import json
import math
import sys
from importlib.metadata import entry_points

from continuation.records import to_jsonable


class UsageError(ValueError):
    """Bad input on the command line (exit status 2)."""


def load_models() -> dict:
    """Model classes registered under the ``motility.models`` entry point."""
    found = {}
    for ep in entry_points(group="motility.models"):
        found.update(ep.load()())
    return found


def make_model(name: str, settings: list[str] | None):
    models = load_models()
    if name not in models:
        raise UsageError(f"model: unknown model {name!r}; valid: {', '.join(sorted(models))}")
    return models[name](**parse_settings(settings))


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
    json.dump(to_jsonable(payload), sys.stdout, indent=2, allow_nan=False, default=str)
    sys.stdout.write("\n")


def equation_parameter(model, equation, name: str, raw_values: tuple[str, ...]):
    """Map a CLI parameter (maybe an alias, with units) to the equation's parameter and values.

    A model may define ``equation_parameter(name)`` returning an object with ``equation_name``
    and ``to_equation(value_SI)`` (rods: ``ell`` in metres ↦ ``ell_over_ell_c``); otherwise
    ``name`` must be one of the equation's parameters.
    """
    parameter = model.parameter_map.get(name)
    if parameter is None:
        parameter = next((a.parameter for a in model.aliases if a.name == name and a.parameter), None)
    hook = getattr(model, "equation_parameter", None)
    if hook is not None:
        mapping = hook(name)
        parse = parameter.parse if parameter is not None else float
        return mapping.equation_name, tuple(mapping.to_equation(parse(raw)) for raw in raw_values)
    if name not in equation.parameters or parameter is None:
        raise UsageError(f"--param: {name!r} is not a parameter of {model.name}'s characteristic "
                         f"equation; valid: {', '.join(equation.parameters)}")
    return name, tuple(parameter.parse(raw) for raw in raw_values)
