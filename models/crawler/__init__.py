"""One-dimensional crawlers (thesis chapter 1, appendix A): continuous and discrete crawlers,
the matrices V, G of the small-deformation regime, optimal gaits, the periodic crawler and
the comparison with Fang et al.'s phase optimisation."""
from models.crawler.continuous import (ContinuousCrawler, GeneralStrain, StrainHistory,
                                       TravelingWave, smooth_wave, smooth_wave_mean_velocity,
                                       smooth_wave_s0, square_wave, square_wave_mean_velocity,
                                       square_wave_s0, square_wave_speeds)
from models.crawler.discrete import (dissipation_matrix, displacement, force_coefficient,
                                     tip_velocity, velocity_coefficients)
from models.crawler.fang import compare_with_eigen_optimum, optimise_phases, phase_functional
from models.crawler.gaits import (IPDFit, OptimalGait, euler_lagrange_residual, ipd_fit,
                                  optimal_gait, symmetry_errors)
from models.crawler.matrices import (E_G_closed, E_V_closed, G_closed, G_from_definition,
                                     J_matrix, Jp_matrix, V_closed, V_from_definition)
from models.crawler.periodic import (PeriodicGait, optimal_wavenumber, periodic_optimal_gait,
                                     wavenumber_law)

__all__ = ["ContinuousCrawler", "GeneralStrain", "StrainHistory", "TravelingWave", "smooth_wave",
           "smooth_wave_mean_velocity", "smooth_wave_s0", "square_wave", "square_wave_mean_velocity",
           "square_wave_s0", "square_wave_speeds", "dissipation_matrix", "displacement",
           "force_coefficient", "tip_velocity", "velocity_coefficients",
           "compare_with_eigen_optimum", "optimise_phases", "phase_functional", "IPDFit",
           "OptimalGait", "euler_lagrange_residual", "ipd_fit", "optimal_gait", "symmetry_errors",
           "E_G_closed", "E_V_closed", "G_closed", "G_from_definition", "J_matrix", "Jp_matrix",
           "V_closed", "V_from_definition", "PeriodicGait", "optimal_wavenumber",
           "periodic_optimal_gait", "wavenumber_law"]
