"""motility's model-agnostic engine: characteristic functions, roots, tracking, Hopf points,
certificates, normal forms, DDE time stepping, boundaries, sweeps and the command line.

Typical use (see docs/tutorial.md)::

    import models, continuation
    model = models.get("pendulum", tau2=0.01)
    eq = model.characteristic()
    points = continuation.hopf_points(eq, "y", (0.5, 0.999))
    continuation.certify(eq.bind(y=0.995))          # Certificate(unstable_roots=2, ...)
"""
from continuation.analysis import certify, certify_hopf_points, classify_hopf_points
from continuation.boundary import BoundaryCurve, BoundaryOptions, BoundaryProblem, trace_boundary
from continuation.certificates import count_unstable, pontryagin, verify_hopf
from continuation.characteristic import BoundCharacteristic, CharacteristicEquation, from_callables
from continuation.dde import solve_dde
from continuation.delay_system import DelaySystem
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.expr import parse_expression
from continuation.hopf import hopf_points, merger_points
from continuation.limit_cycle import analyse_time_series
from continuation.normal_form import first_lyapunov
from continuation.precision import DOUBLE, Precision
from continuation.quasipolynomial import QuasiPolynomial
from continuation.records import Certificate, DerivationCheck, HopfPoint, MergerPoint, Root
from continuation.roots import RootOptions, RootSet, roots_in_box, rightmost_roots
from continuation.simulation import Simulation
from continuation.stability import point_analysis, stability_boundary
from continuation.sweep import SweepResult, grid, sweep
from continuation.tracking import Branch, Tracker, TrackerOptions, TrackingProblem, track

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
]
