"""Every model the command line knows, by name.

Listing the models must not import them: the pendulum's module pulls in sympy, the crawler's
scipy.integrate, the rods' mpmath (together about a second). The table below therefore
carries each model's listing (name, description, reference, parameter names) beside the
place of its class, and a class is imported only when it is looked up. The test suite checks
the table against the classes' own attributes, so the two cannot drift apart unnoticed.
"""
from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class ModelEntry:
    """A model's listing and where its class lives (``module:ClassName``)."""

    name: str
    location: str
    description: str
    reference: str
    #: the parameters' names then the aliases' names, as ``motility models`` lists them
    parameters: tuple[str, ...]

    def load(self) -> type:
        module, _, attribute = self.location.partition(":")
        return getattr(importlib.import_module(module), attribute)

    def listing(self) -> dict:
        """The row of ``motility models --json``."""
        return {"name": self.name, "description": self.description, "reference": self.reference,
                "parameters": list(self.parameters)}


_ROD_PARAMETERS = ("ell", "tau_g", "tau_r", "tau_m")
_ROD_MATERIAL = ("r", "E", "rho", "g")

ENTRIES: tuple[ModelEntry, ...] = (
    ModelEntry("pendulum", "models.pendulum.model:Pendulum",
               "gravitropic spring-pendulum with delay and exponential memory",
               "thesis (3.1)-(3.11), Corollary B.2.15", ("y", "tau1", "tau2", "beta")),
    ModelEntry("pendulum-discrete", "models.pendulum.model:PendulumDiscrete",
               "first-order discrete-delay spring-pendulum (τm → 0 limit)",
               "thesis (3.12)-(3.13)", ("y", "tau1", "tau2", "beta")),
    ModelEntry("rod-micro", "models.rods.micro:RodMicro",
               "planar/3D rod with proprioception only, in microgravity (q = 0, β = 0)",
               "thesis (3.43)-(3.51), (B.41)-(B.45)", ("eta", "tau_rp", "tau_mp", "tau_g", "r")),
    ModelEntry("rod-gravi", "models.rods.gravi:RodGravi",
               "graviceptive rod (α = η = 0): flutter of the straight shoot at a critical length; "
               "planar and 3D linearisations coincide",
               "thesis Section 3.3.1, (3.22)-(3.42), Fig. 3.3, Fig. 3.7a",
               _ROD_PARAMETERS + ("beta",) + _ROD_MATERIAL + ("ell_over_ell_c",)),
    ModelEntry("rod-pg", "models.rods.pg:RodPG",
               "proprio-graviceptive rod (α = 0, β, η > 0): flutter at a critical length that "
               "proprioceptive delay and memory shift",
               "thesis Section 3.3.3, (3.52)-(3.63), Fig. 3.6, Fig. 3.7c, Appendix B.2.7",
               _ROD_PARAMETERS + ("tau_rp", "tau_mp", "beta", "eta") + _ROD_MATERIAL
               + ("ell_over_ell_c",)),
    ModelEntry("rod-3d", "models.rods.simulation_models:Rod3D",
               "reduced nonlinear 3D rod (3.20)-(3.21) with endogenous oscillator α, τe "
               "(simulation only)",
               "thesis Sections 3.3.3-3.3.4, Figs. 3.5, 3.8",
               _ROD_PARAMETERS + ("tau_rp", "tau_mp", "beta", "eta") + _ROD_MATERIAL
               + ("alpha", "tau_e", "ell_over_ell_c")),
    ModelEntry("shoot", "models.rods.simulation_models:Shoot",
               "growing shoot (3.16): tip growth, lignification, statoliths (simulation only)",
               "thesis Section 3.4, appendix B.3, Fig. 3.9",
               ("ell_0", "ell_g", "alpha", "tau_e", "tau_g", "tau_a", "tau_ell", "stiffening")),
    ModelEntry("crawler", "models.crawler.model:CrawlerModel",
               "1D crawlers: friction law, waves, discrete crawler, optimal gaits (ch. 1, A)",
               "thesis chapter 1, appendix A", ("N", "p", "w", "T", "ell")),
    ModelEntry("growth", "models.growth.model:GrowthModel",
               "tip-growth kinematics, Examples 1-5, scheme (2.31)",
               "thesis section 2.4, (2.72), (B.55)-(B.57)", ("ell_0", "ell_g", "tau_g", "example")),
)


class ModelTable(Mapping):
    """Name → model class, importing a class's module on first lookup only.

    Iterating, ``len`` and ``in`` touch no model module; :meth:`listing` gives a model's
    ``motility models`` row from the table alone.
    """

    def __init__(self, entries: tuple[ModelEntry, ...]):
        self._entries = {entry.name: entry for entry in entries}
        self._classes: dict[str, type] = {}

    def __getitem__(self, name: str) -> type:
        if name not in self._classes:
            self._classes[name] = self._entries[name].load()  # KeyError for unknown names
        return self._classes[name]

    def __iter__(self):
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, name) -> bool:
        return name in self._entries

    def listing(self, name: str) -> dict:
        """The ``motility models --json`` row of ``name``, without importing its module."""
        return self._entries[name].listing()


_TABLE = ModelTable(ENTRIES)


def all_models() -> ModelTable:
    """Name → model class (the ``motility.models`` entry point), each imported when looked up."""
    return _TABLE


def get(name: str, **parameters):
    """``get("pendulum", y=0.99)``: a model instance with parameters set (unit strings allowed)."""
    if name not in _TABLE:
        raise ValueError(f"model: unknown model {name!r}; valid: {', '.join(sorted(_TABLE))}")
    return _TABLE[name](**parameters)
