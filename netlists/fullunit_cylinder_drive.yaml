# Cylinder drive fed by the FULL hydro-mechanical bent-axis pump (issue #9, circuit 4): the
# SH11C-like fixed unit (netlists/sh11c_unit.yaml, 11.6 cm^3/rev) on a 5.5 kW induction
# motor (converter start) feeds the cap side of a double-acting cylinder; the rod side
# returns to tank through a meter-out orifice; the rod pushes a 200 kg mass against a 2 kN
# load and stops at the end of its stroke (penalty end stop); the relief valve then takes
# the whole pump flow. As netlists/cylinder_drive.yaml, with the full unit and a motor.
#
#   emotor === [eff] === pump.shaft    tank --> pump.B (suction)    pump.case --> tank
#   pump.A --[eff]--> supply (line volume) --> cyl.A ;  cyl.B --> meter_out --> tank
#   supply --> relief (120 bar) --> tank ;  cyl.rod === mass === stop === force
#
# At ~1450 rpm the pump delivers ~16.6 L/min: the rod extends at ~Q eta_v / A_A ~ 0.22 m/s
# and reaches the stop (0.15 m) at ~0.8 s; then the line pressure rises to the relief
# valve's characteristic.
name: fullunit_cylinder_drive
description: induction motor -> full SH11C-like pump -> cylinder with mass load and end stop, relief valve

parameters:
  stroke: 0.15 m

fluid: {type: fluid.ConstantOil, rho0: 850 kg/m^3, B: 1.5e9 Pa, mu0: 0.03 Pa*s, p_ref: 0 Pa}

components:
  # 5.5 kW 4-pole: T_n = 36 N m at 1455 rpm (s_n = 3 %), T_b / T_n = 3, J = 0.02 kg m^2
  emotor: {type: mechanical.InductionMotor, w_sync: 1500 rpm, T_b: 108 N*m, s_b: 0.17, J: 0.02 kg*m^2, t_ramp: 0.1 s, phi0: 15 deg}
  eff: {type: hydraulic.EfficiencyMeter, V_g: 11.62 cm^3/rev, tau_f: 0.03 s}
  pump: {type: subcircuit, netlist: sh11c_unit.yaml}
  tank: {type: hydraulic.PressureSource, p: 1 bar}
  supply: {type: hydraulic.Volume, V: 0.3 L, p0: 1 bar}
  relief: {type: hydraulic.ReliefValve, p_crack: 120 bar, dp_band: 5 bar, A_max: 10 mm^2}
  cyl: {type: hydraulic.Cylinder, D_bore: 40 mm, d_rod: 25 mm, stroke: $stroke, c_visc: 500 N*s/m}
  meter_out: {type: hydraulic.Orifice, A: 3 mm^2}
  mass: {type: mechanical.Mass, m: 200 kg}
  stop: {type: mechanical.HardStop, x_min: 0 m, x_max: $stroke, c: 1e8 N/m, d: 1e5 N*s/m}
  force: {type: mechanical.ForceSource, F: -2000 N}

connections:
  - [emotor.flange, eff.s_a]
  - [eff.s_b, pump.shaft]
  - [tank.a, pump.B, pump.case, relief.b, meter_out.b, eff.lp]
  - [pump.A, eff.hp_a]
  - [eff.hp_b, supply.a, relief.a, cyl.A]
  - [cyl.B, meter_out.a]
  - [cyl.rod, mass.a, stop.flange, force.flange]

simulation: {t_end: 1.2 s, n_out: 1202, rtol: 1.0e-6, atol: 1.0e-6, jit: false}
plots: [cyl.p_A, cyl.p_B, mass.x, mass.v, relief.Q, emotor.w, emotor.tau, eff.eta_t, eff.eta_v]
