"""``motility models`` and ``motility derive``."""
from __future__ import annotations

from continuation.cli._common import emit_json, load_models, make_model


def register(sub) -> None:
    p = sub.add_parser("models", help="list the models")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run_models)

    p = sub.add_parser("derive", help="run a model's symbolic derivation checks")
    p.add_argument("model")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run_derive)


def run_models(args) -> int:
    models = load_models()
    rows = [_listing(models, name) for name in sorted(models)]
    if args.json:
        emit_json({"models": rows})
    else:
        for row in rows:
            print(f"{row['name']:<20} {row['description']}  [{row['reference']}]")
            print(f"{'':<20} parameters: {', '.join(row['parameters'])}")
    return 0


def _listing(models, name: str) -> dict:
    """A model's row, from its registry's listing where it has one (no import of the model's
    module, which may pull in sympy or scipy), else from the class itself."""
    for table in getattr(models, "maps", [models]):
        if name in table:
            listing = getattr(table, "listing", None)
            if listing is not None:
                return listing(name)
            cls = table[name]
            return {"name": name, "description": cls.description, "reference": cls.reference,
                    "parameters": [p.name for p in cls.parameters] + [a.name for a in cls.aliases]}
    raise KeyError(name)


def run_derive(args) -> int:
    model = make_model(args.model, None)
    checks = model.derivation_checks()
    failed = [c for c in checks if not c.passed]
    if args.json:
        emit_json({"model": model.name, "checks": [
            {"name": c.name, "identity": c.identity, "passed": c.passed, "detail": c.detail,
             "reference": c.reference} for c in checks], "all_passed": not failed})
    else:
        for check in checks:
            print(check.line())
        print(f"{len(checks) - len(failed)} passed, {len(failed)} failed")
    return 1 if failed else 0
