"""motility's model-agnostic engine: characteristic functions, roots, tracking, Hopf points,
certificates, normal forms, DDE time stepping, boundaries, sweeps and the command line.

Typical use (see docs/tutorial.md)::

    import models, continuation
    model = models.get("pendulum", tau2=0.01)
    eq = model.characteristic()
    points = continuation.hopf_points(eq, "y", (0.5, 0.999))
    continuation.certify(eq.bind(y=0.995))          # Certificate(unstable_roots=2, ...)

Names are loaded on first use (PEP 562 module ``__getattr__``), so that ``import continuation``
and the ``motility`` command start without numpy, scipy or mpmath until a command needs them.
"""
from __future__ import annotations

import importlib

#: public name -> the module that defines it
_WHERE = {
    "certify": "continuation.certificates.certify",
    "certify_hopf_points": "continuation.certificates.certify",
    "classify_hopf_points": "continuation.certificates.certify",
    "BoundaryCurve": "continuation.boundaries.tracer",
    "BoundaryOptions": "continuation.boundaries.tracer",
    "BoundaryProblem": "continuation.boundaries.tracer",
    "trace_boundary": "continuation.boundaries.tracer",
    "count_unstable": "continuation.certificates",
    "pontryagin": "continuation.certificates",
    "verify_hopf": "continuation.certificates",
    "BoundCharacteristic": "continuation.equation.characteristic",
    "CharacteristicEquation": "continuation.equation.characteristic",
    "from_callables": "continuation.equation.characteristic",
    "solve_dde": "continuation.dde",
    "DelaySystem": "continuation.equation.delay_system",
    "CertificateDisagreement": "continuation.errors",
    "NumericalFailure": "continuation.errors",
    "parse_expression": "continuation.equation.expr",
    "hopf_points": "continuation.branches.hopf",
    "merger_points": "continuation.branches.hopf",
    "analyse_time_series": "continuation.dde.limit_cycle",
    "first_lyapunov": "continuation.normal_form",
    "DOUBLE": "continuation.roots.precision",
    "Precision": "continuation.roots.precision",
    "QuasiPolynomial": "continuation.equation.quasipolynomial",
    "Certificate": "continuation.records",
    "DerivationCheck": "continuation.records",
    "HopfPoint": "continuation.records",
    "MergerPoint": "continuation.records",
    "Root": "continuation.records",
    "RootOptions": "continuation.roots.box",
    "RootSet": "continuation.roots.box",
    "roots_in_box": "continuation.roots.box",
    "rightmost_roots": "continuation.roots.box",
    "Simulation": "continuation.dde.simulation",
    "point_analysis": "continuation.boundaries.scan",
    "stability_boundary": "continuation.boundaries.scan",
    "SweepResult": "continuation.atlas.sweep",
    "grid": "continuation.atlas.sweep",
    "sweep": "continuation.atlas.sweep",
    "Branch": "continuation.branches.tracking",
    "Tracker": "continuation.branches.tracking",
    "TrackerOptions": "continuation.branches.tracking",
    "TrackingProblem": "continuation.branches.tracking",
    "track": "continuation.branches.tracking",
    "HopfOptions": "continuation.branches.hopf",
    "MergerOptions": "continuation.branches.hopf",
    "ExponentialPolynomial": "continuation.equation.quasipolynomial",
    "Sweep": "continuation.atlas.sweep",
    "SweepOptions": "continuation.atlas.sweep",
    "solve_ensemble": "continuation.dde.ensemble",
    "BranchOptions": "continuation.branches.periodic",
    "CollocationOptions": "continuation.branches.periodic",
    "CycleBifurcation": "continuation.branches.periodic",
    "Orbit": "continuation.branches.periodic",
    "OrbitBranch": "continuation.branches.periodic",
    "OrbitContinuation": "continuation.branches.periodic",
    "orbits_from_hopf": "continuation.branches.periodic",
    "orbits_from_period_doubling": "continuation.branches.periodic",
    "solve_orbit": "continuation.branches.periodic",
}

__all__ = list(_WHERE)


def __getattr__(name: str):
    try:
        module = _WHERE[name]
    except KeyError:
        raise AttributeError(f"module 'continuation' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value     # later look-ups bypass __getattr__
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
