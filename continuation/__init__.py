"""motility's model-agnostic engine: characteristic functions, roots, tracking, Hopf points,
certificates, normal forms, DDE time stepping, boundaries, sweeps and the command line.

Typical use (see docs/tutorial.md)::

    import models, continuation
    model = models.get("pendulum", tau2=0.01)
    eq = model.characteristic()
    points = continuation.hopf_points(eq, "y", (0.5, 0.999))
    continuation.certify(eq.bind(y=0.995))          # Certificate(unstable_roots=2, ...)
"""
from continuation.certificates.certify import certify, certify_hopf_points, classify_hopf_points
from continuation.boundaries.tracer import BoundaryCurve, BoundaryOptions, BoundaryProblem, trace_boundary
from continuation.certificates import count_unstable, pontryagin, verify_hopf
from continuation.equation.characteristic import BoundCharacteristic, CharacteristicEquation, from_callables
from continuation.dde import solve_dde
from continuation.equation.delay_system import DelaySystem
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.equation.expr import parse_expression
from continuation.branches.hopf import hopf_points, merger_points
from continuation.dde.limit_cycle import analyse_time_series
from continuation.normal_form import first_lyapunov
from continuation.roots.precision import DOUBLE, Precision
from continuation.equation.quasipolynomial import QuasiPolynomial
from continuation.records import Certificate, DerivationCheck, HopfPoint, MergerPoint, Root
from continuation.roots.box import RootOptions, RootSet, roots_in_box, rightmost_roots
from continuation.dde.simulation import Simulation
from continuation.boundaries.scan import point_analysis, stability_boundary
from continuation.atlas.sweep import SweepResult, grid, sweep
from continuation.branches.tracking import Branch, Tracker, TrackerOptions, TrackingProblem, track
from continuation.branches.periodic import (BranchOptions, CollocationOptions, CycleBifurcation, Orbit,
                                            OrbitBranch, OrbitContinuation, orbits_from_hopf,
                                            orbits_from_period_doubling, solve_orbit)

__all__ = [
    "certify", "certify_hopf_points", "classify_hopf_points",
    "BoundaryCurve", "BoundaryOptions", "BoundaryProblem", "trace_boundary",
    "count_unstable", "pontryagin", "verify_hopf",
    "BoundCharacteristic", "CharacteristicEquation", "from_callables",
    "solve_dde", "DelaySystem", "CertificateDisagreement", "NumericalFailure", "parse_expression",
    "hopf_points", "merger_points", "analyse_time_series", "first_lyapunov", "DOUBLE", "Precision",
    "QuasiPolynomial", "Certificate", "DerivationCheck", "HopfPoint", "MergerPoint", "Root",
    "RootOptions", "RootSet", "roots_in_box", "rightmost_roots", "Simulation",
    "point_analysis", "stability_boundary", "SweepResult", "grid", "sweep",
    "Branch", "Tracker", "TrackerOptions", "TrackingProblem", "track",
    "BranchOptions", "CollocationOptions", "CycleBifurcation", "Orbit", "OrbitBranch",
    "OrbitContinuation", "orbits_from_hopf", "orbits_from_period_doubling", "solve_orbit",
]
