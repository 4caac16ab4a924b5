"""Tip growth of slender plant organs (thesis section 2.4, (2.72), (B.55)-(B.57))."""
from models.growth.examples import (example1_ell_v, example1_P, example1_s_v, example1_t_star,
                                    example2_ell_v, example2_P, example2_s_v, example2_t1_star,
                                    example2_t_star, example_parameters, example_profile)
from models.growth.kinematics import (GrowthProfile, TipGrowthSolution, length_ode,
                                      linear_length, material_grid, monotonicity_report,
                                      simulate_tip_growth)
from models.growth.lignification import young_modulus, young_modulus_material
from models.growth.motion import exit_time, material_point, shoot_length, shoot_motion

__all__ = ["example1_ell_v", "example1_P", "example1_s_v", "example1_t_star", "example2_ell_v",
           "example2_P", "example2_s_v", "example2_t1_star", "example2_t_star",
           "example_parameters", "example_profile", "GrowthProfile", "TipGrowthSolution",
           "length_ode", "linear_length", "material_grid", "monotonicity_report",
           "simulate_tip_growth", "young_modulus", "young_modulus_material", "exit_time",
           "material_point", "shoot_length", "shoot_motion"]
