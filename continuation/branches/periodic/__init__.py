"""Periodic orbits of delay systems: collocation, Floquet multipliers, branches and their
bifurcations (fold, period doubling, torus)."""
from continuation.branches.periodic.collocation import (CollocationOptions, Orbit, SystemFamily,
                                                        solve_orbit)
from continuation.branches.periodic.floquet import FloquetResult, floquet_multipliers
from continuation.branches.periodic.mesh import Mesh, adapted_mesh
from continuation.branches.periodic.special_points import CycleBifurcation
from continuation.branches.periodic.branch import (BranchOptions, OrbitBranch, OrbitContinuation,
                                                   orbits_from_hopf, orbits_from_orbit,
                                                   orbits_from_period_doubling)

__all__ = ["CollocationOptions", "Orbit", "SystemFamily", "solve_orbit", "FloquetResult",
           "floquet_multipliers", "Mesh", "adapted_mesh", "CycleBifurcation", "BranchOptions",
           "OrbitBranch", "OrbitContinuation", "orbits_from_hopf", "orbits_from_orbit",
           "orbits_from_period_doubling"]
