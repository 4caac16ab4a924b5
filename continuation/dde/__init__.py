"""A lightweight DDE time stepper: embedded Runge–Kutta pairs with dense output, the joined
interpolants as delay history, and exact hitting of derivative discontinuities."""
from continuation.dde.discontinuities import discontinuity_points
from continuation.dde.ensemble import EnsembleResult, ensemble_system, solve_ensemble
from continuation.dde.kernel import FloatKernel
from continuation.dde.solution import DenseOutput, Solution
from continuation.dde.stepper import DDEResult, RungeKuttaDDE, solve_dde
from continuation.dde.tableau import BS3, DOP853, DP5, TABLEAUX, ButcherTableau, rooted_trees

__all__ = ["discontinuity_points", "EnsembleResult", "ensemble_system", "solve_ensemble",
           "FloatKernel", "DenseOutput", "Solution", "DDEResult", "RungeKuttaDDE", "solve_dde", "BS3", "DP5", "DOP853", "TABLEAUX", "ButcherTableau", "rooted_trees"]
