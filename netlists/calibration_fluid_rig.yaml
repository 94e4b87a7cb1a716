# Calibration rig (issue 7): the fluid model of the 7-piston bent-axis motor of benchmark B1
# on its test rig, plus lumped shaft friction, so that both efficiencies can be calibrated
# with the fluid-only model:
#
#   supply --line_B--> unit.B ... unit.A --line_A--> tank;  unit.case -> case;
#   dyno (speed source) -> unit.shaft <- fric (Coulomb T_c + viscous d) -> housing
#
# The dynamometer prescribes the speed, so the friction torque changes the shaft torque
# (dyno.tau, hence eta_hm) but not the fluid states: a calibration re-evaluates only the
# outputs on the stored periodic trajectory when only T_c or d change (analysis/fastpath.py
# finds this from the Jacobian sparsity of the ODE with respect to the parameters).
#
# Unlike B1, the piston / bore contact length varies with the stroke (L_pc_variable: true;
# guided length 32 mm at inner dead centre, 4.3 mm at outer dead centre at full displacement),
# which makes the piston-gap leakage depend on the displacement and so separates h_PC from
# h_CV in eta_v measured at several displacements; the ball joint leaks (h_SJ = 10 um).
# The displacement is set through unit.chambers.beta (fixed-displacement chambers, one
# angle per operating point): beta = asin(V_frac sin(beta_max)).
name: calibration_fluid_rig
description: B1 fluid rig with lumped shaft friction, for calibration (issue 7)

parameters:
  p_supply: 201 bar
  p_tank: 1 bar
  p_case: 1 bar
  Cq_max: 0.7
  lambda_crit: 1000.0
  n_rpm: 1000 rpm
  beta: 25 deg

fluid: {type: fluid.ConstantOil, rho0: 850.0, B: 1.5e+9, mu0: 0.030, p_ref: 0.0}

components:
  supply: {type: hydraulic.PressureSource, p: $p_supply}
  tank: {type: hydraulic.PressureSource, p: $p_tank}
  case: {type: hydraulic.PressureSource, p: $p_case}
  line_B: {type: hydraulic.Orifice, A: 80.0e-6, Cq_max: $Cq_max, lambda_crit: $lambda_crit}
  line_A: {type: hydraulic.Orifice, A: 80.0e-6, Cq_max: $Cq_max, lambda_crit: $lambda_crit}
  dyno: {type: mechanical.SpeedSource, w0: $n_rpm}
  fric: {type: mechanical.RotaryFriction, T_c: 1.5 N*m, d: 0.004 N*m*s/rad, w_s: 1.0 rad/s}
  housing: {type: mechanical.FixedRotary}
  unit:
    type: subcircuit
    netlist: bentaxis_fluid_unit.yaml
    parameters:
      n_p: 7
      D_pi: 0.020
      R_A: 0.0328
      beta: $beta
      V_dead: 5.0e-6
      V_port_A: 50.0e-6
      V_port_B: 50.0e-6
      p0_A: $p_tank
      p0_B: $p_supply
      p0_chambers: $p_supply
      Cq_max: $Cq_max
      lambda_crit: $lambda_crit
      h_PC: 25 um
      L_pc0: 32 mm
      L_pc_variable: true
      h_SJ: 10 um
      h_CV: 20 um
      k_plate: 6.0

connections:
  - [supply.a, line_B.a]
  - [line_B.b, unit.B]
  - [unit.A, line_A.a]
  - [line_A.b, tank.a]
  - [unit.case, case.a]
  - [dyno.flange, unit.shaft, fric.a]
  - [fric.b, housing.flange]

simulation: {t_end: 0.30 s, rtol: 1.0e-6, atol: 1.0e-6, n_out: 601}
plots: [unit.chambers.p, unit.vol_A.p, unit.vol_B.p, dyno.tau]
