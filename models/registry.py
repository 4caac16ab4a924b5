"""Every model the command line knows, by name."""
from __future__ import annotations

from models.base import Model


def all_models() -> dict[str, type[Model]]:
    """Name → model class (the ``motility.models`` entry point)."""
    from models.crawler.model import CrawlerModel
    from models.growth.model import GrowthModel
    from models.pendulum.model import Pendulum, PendulumDiscrete
    from models.rods.micro import RodMicro
    from models.rods.gravi import RodGravi
    from models.rods.simulation_models import Rod3D, Shoot
    from models.rods.pg import RodPG
    classes = [Pendulum, PendulumDiscrete, RodMicro, RodGravi, RodPG, Rod3D, Shoot, CrawlerModel, GrowthModel]
    return {cls.name: cls for cls in classes}


def get(name: str, **parameters) -> Model:
    """``get("pendulum", y=0.99)``: a model instance with parameters set (unit strings allowed)."""
    models = all_models()
    if name not in models:
        raise ValueError(f"model: unknown model {name!r}; valid: {', '.join(sorted(models))}")
    return models[name](**parameters)
