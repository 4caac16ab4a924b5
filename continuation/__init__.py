"""motility's model-agnostic engine: characteristic functions, roots, tracking, Hopf points,
certificates, normal forms, DDE time stepping, periodic orbits, boundaries, sweeps and the
command line.

One way to do each thing (the names below are this package's; docs/tutorial.md walks through
them, docs/architecture.md says where each lives):

=====================================  ==================================================
task                                   call → result
=====================================  ==================================================
a characteristic equation              a model's ``characteristic()``; ``from_callables``;
                                       ``QuasiPolynomial`` / ``ExponentialPolynomial``;
                                       ``parse_expression`` → ``CharacteristicEquation``
fix its parameters                     ``equation.bind(values)`` → ``BoundCharacteristic``
all roots in a box                     ``roots_in_box(fn, box, RootOptions())`` → ``RootSet``
                                       (``.rightmost(n)``, ``.spectral_abscissa``)
how many roots have Re ω > 0           ``certify(fn, method=..., exact=...)`` → ``Certificate``
follow roots along a parameter         ``Tracker(TrackingProblem, TrackerOptions)`` (an
                                       iterator); ``track(...)`` → ``Branch``
Hopf points and real crossings         ``hopf_points(equation, p, range, options=HopfOptions())``
                                       → ``HopfScanResult`` (a list of ``HopfPoint``; ``.complete``
                                       says whether a crossing can pass above the box)
real-root mergers                      ``merger_points(...)`` → [``MergerPoint``]
check Hopf points against counts       ``certify_hopf_points(equation, points)``
criticality of a Hopf point            ``first_lyapunov(system, omega)``;
                                       ``classify_hopf_points(points, system_at)``
a two-parameter stability boundary     ``stability_boundary(equation, x, y)`` (scan + trace);
                                       ``trace_boundary(BoundaryProblem, start, BoundaryOptions())``
                                       → ``BoundaryCurve``
one parameter point, summarised        ``point_analysis(equation, point)`` → dict (a sweep row)
a sweep over a grid                    ``sweep(grid(...), analysis)``, or ``Sweep(points,
                                       analysis, SweepOptions(), out=...)`` → ``SweepResult``
a time-stepper run                     ``solve_dde(DelaySystem, history, t_span)``;
                                       ``solve_ensemble`` for many runs at once
its limit-cycle verdict                ``analyse_time_series(t, x, solution=...)``
one periodic orbit                     ``solve_orbit(system_at, value, profile_at, period)`` → ``Orbit``
a branch of periodic orbits            ``orbits_from_hopf(system_at, p, value, omega)`` →
                                       ``OrbitBranch`` (Floquet multipliers, ``CycleBifurcation``)
precision of an mpmath stage           ``Precision(digits)``; ``DOUBLE`` for double only
=====================================  ==================================================

Options classes share one vocabulary (``max_newton``, ``newton_tol``, ``precision``,
``on_failure``); bad input raises ``ValueError`` naming the input and its range, a numerical
failure raises ``NumericalFailure``.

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
    "BoundaryOptions": "continuation.boundaries.problem",
    "BoundaryProblem": "continuation.boundaries.problem",
    "trace_boundary": "continuation.boundaries.tracer",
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
    "HopfScanResult": "continuation.branches.hopf",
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
