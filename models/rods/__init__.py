"""Rod models of plant shoots (thesis Sections 3.2-3.3, Appendix B.2.7).

``RodGravi`` (graviceptive, ``rod-gravi``) and ``RodPG`` (proprio-graviceptive, ``rod-pg``):
characteristic equations from the Airy reduction of the spatial boundary problem, robust
double/mpmath evaluation, derivation checks, critical lengths and the separated route (B.54).
"""
from models.rods.critical import critical_point, hopf_newton, newton_root
from models.rods.gravi import RodGravi
from models.rods.greenhill import alpha0, alpha0_bessel, alpha0_shooting
from models.rods.parameters import critical_length, dimensionless_groups
from models.rods.pg import RodPG
from models.rods.separated import (critical_length_separated, separation_constant,
                                   tau_g_critical_separated)

__all__ = ["RodGravi", "RodPG", "alpha0", "alpha0_bessel", "alpha0_shooting",
           "critical_length", "dimensionless_groups", "critical_point", "hopf_newton",
           "newton_root", "critical_length_separated", "separation_constant",
           "tau_g_critical_separated"]
