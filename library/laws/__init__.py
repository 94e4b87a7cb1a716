"""One home for each physical law used by the library, one module per domain.

Every component that needs an orifice, a laminar gap, a friction law or a frame rotation
calls the function here; nothing re-derives them. All functions take and return CasADi SX
(or numpy-compatible floats) and broadcast element-wise like numpy, so the pistons stay one
vectorised component. Seed equation numbers refer to Fornaciari et al., *Hydro-Mechanical
analysis and modeling of a bent-axis unit* (2026).

* ``smoothing``  -- smooth |x|, max, sign, steps, clamps, norms; guarded division
* ``frames``     -- rotations O -> O' (Eq. 6-7), piston axis angles (Eq. 8-9), row vectors
* ``hydraulic``  -- orifice (Eq. 3), laminar gaps and their geometric factors, valve areas,
                    volumetric flows, gap effects
* ``mechanical`` -- Coulomb / viscous friction, end stops
* ``bentaxis``   -- kinematics (Eq. 10, 12), valve-plate timing, piston, block and plate
                    laws (Eq. 17, 20, 26-35)
* ``bearings``   -- tapered roller bearings: SKF friction, axial loads, life (Eq. B5-B7)

Every public name is re-exported here: ``from hydrospice.library.laws import X``.
"""
from .bearings import (bearing_equivalent_load, bearing_L10, bent_axis_bearing_loads,
                       skf_tapered_friction_moments, tapered_pair_axial_loads)
from .bentaxis import (annular_sector_area, annular_sector_centroid, bent_axis_ball_centres_O,
                       bent_axis_stroke, block_churning_moment, gap_viscous_moment,
                       geometric_displacement, periodic_table, piston_angles,
                       piston_bore_viscous_force, piston_churning_moment,
                       pressure_load_friction_moment, servo_position, slot_overlap_area,
                       spherical_zone_lateral_J, swivel_friction_moment)
from .frames import (R_O_to_Oprime, R_unit_O_to_Oprime, cross_rows, piston_axis_angles,
                     pitch_circle_points, radial_direction, rows_times)
from .hydraulic import (annular_gap_K, elastic_gap_leakage_factor, heated_viscosity_factor,
                        hydraulic_diameter, laminar_mass_flow, laminar_pressure_drop,
                        orifice_mass_flow, poiseuille_pipe_K, poppet_flow_area,
                        pressure_opening_area, radial_land_K, reference_density,
                        spherical_land_K, throttling_temperature_rise, upstream,
                        volumetric_flow, walther_viscosity)
from .mechanical import coulomb_friction, end_stop_force, friction_torque, penalty_stop_force
from .smoothing import (VALVE_RAMP_SMOOTHING, hyperbolic_pos, safe_div, smooth_abs,
                        smooth_floor, smooth_max, smooth_min, smooth_norm_rows, smooth_pos,
                        smooth_ramp, smooth_saturation, smooth_sign, softplus, tanh_step,
                        tanhc)

__all__ = [
    # smoothing
    "VALVE_RAMP_SMOOTHING", "hyperbolic_pos", "safe_div", "smooth_abs", "smooth_floor",
    "smooth_max", "smooth_min", "smooth_norm_rows", "smooth_pos", "smooth_ramp",
    "smooth_saturation", "smooth_sign", "softplus", "tanh_step", "tanhc",
    # frames
    "R_O_to_Oprime", "R_unit_O_to_Oprime", "cross_rows", "piston_axis_angles",
    "pitch_circle_points", "radial_direction", "rows_times",
    # hydraulic
    "annular_gap_K", "elastic_gap_leakage_factor", "heated_viscosity_factor",
    "hydraulic_diameter", "laminar_mass_flow", "laminar_pressure_drop", "orifice_mass_flow",
    "poiseuille_pipe_K", "poppet_flow_area", "pressure_opening_area", "radial_land_K",
    "reference_density", "spherical_land_K", "throttling_temperature_rise", "upstream",
    "volumetric_flow", "walther_viscosity",
    # mechanical
    "coulomb_friction", "end_stop_force", "friction_torque", "penalty_stop_force",
    # bent-axis unit
    "annular_sector_area", "annular_sector_centroid", "bent_axis_ball_centres_O",
    "bent_axis_stroke", "block_churning_moment", "gap_viscous_moment",
    "geometric_displacement", "periodic_table", "piston_angles", "piston_bore_viscous_force",
    "piston_churning_moment", "pressure_load_friction_moment", "servo_position",
    "slot_overlap_area", "spherical_zone_lateral_J", "swivel_friction_moment",
    # bearings
    "bearing_L10", "bearing_equivalent_load", "bent_axis_bearing_loads",
    "skf_tapered_friction_moments", "tapered_pair_axial_loads",
]
