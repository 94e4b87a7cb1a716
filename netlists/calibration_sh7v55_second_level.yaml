# Second-level calibration (the seed's section 7.2.2, Eq. 38-39) of the full hydro-mechanical
# SH7V55-like motor on the seed's Fig. 14 rig (sh7v55_motor_rig.yaml, map spec
# sh7v55_motor_rig_map.yaml) with the seed's calibration unknowns:
#
#   hydrospice calibrate netlists/calibration_sh7v55_second_level.yaml
#
# 6 of the seed's 8 parameters (h_SJ fixed, see below; f_cb_vp, the block's sealing-face
# mixed friction unit.block.f_cb_vp, is 0 in these data: bench/calibration_sh7v55.py frees
# all 8). One gap height writes every model parameter
# it appears in (h_PC: the leakage and the viscous force of Eq. 17; h_CV: both kidneys'
# leakage and the block's viscous moment).
#
# The model's structure (analysis/fastpath.py) classifies: the gaps are state parameters
# (they act on eta_v), f_pi_cb and f_pi_sh enter only the pistons' mechanical equilibrium - an
# algebraic block the fluid states never see (re-solved by Newton on stored trajectories) -
# and C_d, f_roll are output-only. mode auto therefore decomposes: the gaps against eta_v,
# then the four frictions against eta_hm on the stored trajectories (no integration). The
# fluid ODE sees no algebraic unknown, so the gap stage integrates it alone (CVODES; the
# mechanics is not solved for eta_v) and the friction stage solves the mechanics by Newton
# on the stored grids (rig.periodic.ode_alone: auto); every reported optimum is confirmed
# by IDAS on the whole DAE. The 8-parameter, 36-point version of this problem is
# bench/calibration_sh7v55.py (the issue's 5-minute target).
#
# The measurements are synthetic (made by this model with h_PC = 18 um, f_pi_cb = 0.09,
# C_d = 1.4, f_roll = 0.7, the other values the unit's defaults, and 0.2 % noise). eta_v
# cannot tell h_SJ from h_CV (both leak in proportion to dp): h_SJ is fixed here.
name: sh7v55_second_level
description: second level, the seed's gaps and frictions on the full SH7V55 rig, synthetic data

rig:
  map: sh7v55_motor_rig_map.yaml
  periodic: {n_per_period: 144, settle_periods: 0, rtol: 1.0e-6, atol: 1.0e-6, jit: true}

measurements: ../tests/data/measurements_sh7v55_synthetic.csv
points: {calibration: csv, validation: csv}

parameters:
  h_PC: {targets: [unit.pgap.h_PC, unit.pistons.h_pi_cb], bounds: seed}
  h_CV: {targets: [unit.gap_A.h_CV, unit.gap_B.h_CV, unit.block.h_CV], bounds: seed}
  f_pi_cb: {targets: unit.pistons.f_pi_cb, bounds: seed}
  f_pi_sh: {targets: unit.pistons.f_pi_sh, bounds: seed}
  C_d: {targets: unit.pistons.C_d, bounds: seed}
  f_roll: {targets: unit.shaft.f_roll, bounds: seed}
fixed:
  unit.bjgap.h_SJ: 10 um

objective: {level: second, mode: auto}
optimizer: {algorithm: ga, population: 16, generations: 10, seed: 1, refine: nelder-mead,
            refine_maxfev: 40}
output: {dir: ../out/calibration/sh7v55_second_level}
