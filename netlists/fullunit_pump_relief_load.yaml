# Open circuit with the FULL hydro-mechanical bent-axis unit as the pump (issue #9, circuit 1):
#
#   emotor (induction motor, converter start) === [eff: test-bench meters] === pump.shaft
#   tank --> pump.B (suction)      pump.A (delivery) --line--> relief (dynamic poppet) --> tank
#                                                         `--> load (throttle, step) --> tank
#   pump.case --> tank (drain)
#
# The pump is netlists/sh7v55_unit_fixed.yaml (61 cm^3/rev, 25 deg) turning in +phi: kidney
# B is then its suction and A its delivery (the unit's convention: a MOTOR with B high turns
# in +phi, so the same rotation pumps from B to A). Pressures are absolute (tank 1 bar).
#
# Events (all in this file, all parameters below):
#   0 .. t_ramp     start-up: the converter ramps the supply frequency (Kloss curve, rotor
#                   inertia; the unit's bodies, the line and the poppet follow)
#   until t_step    the load throttle alone sets the pressure (~95 bar at ~88 L/min)
#   t_step          load step: the throttle closes by du_load (to 30 %); the pressure rises
#                   until the relief valve opens (cracking 180 bar) and takes the excess
#                   flow; it settles on the valve's force balance (p - p_T) A_seat = F0 + k x
#                   (tests/test_circuits_full_unit.py)
#
# Plots: line pressure, motor and pump speed, motor torque, relief lift and flow, load flow,
# case drain, the pump's total and volumetric efficiency (means over ~30 ms, eff.eta_t, eta_v).
name: fullunit_pump_relief_load
description: induction motor -> full bent-axis pump -> line -> dynamic relief valve and throttled load (step)

parameters:
  n_sync: 1500 rpm          # 4-pole motor on 50 Hz
  t_ramp: 0.15 s            # converter start ramp
  t_step: 0.45 s            # load step
  du_load: -0.7             # throttle opening step: 100 % -> 30 % of A_load
  A_load: 14 mm^2           # load throttle, fully open: ~95 bar at 88 L/min
  p_crack: 181 bar          # relief cracking pressure (absolute: 180 bar gauge)
  p_tank: 1 bar

fluid: {type: fluid.ConstantOil, rho0: 850 kg/m^3, B: 1.5e9 Pa, mu0: 0.03 Pa*s, p_ref: 0 Pa}

components:
  emotor: {type: mechanical.InductionMotor, w_sync: $n_sync, t_ramp: $t_ramp, phi0: 15 deg}
  pump: {type: subcircuit, netlist: sh7v55_unit_fixed.yaml}
  tank: {type: hydraulic.PressureSource, p: $p_tank}
  # 2 m of 20 mm bore hose (0.63 L), laminar friction; its end capacities are the line volume
  line: {type: hydraulic.Pipe, L: 2 m, d: 20 mm, inertia: false, p0: $p_tank}
  relief: {type: hydraulic.ReliefValveDynamic, p_crack: $p_crack, d_seat: 10 mm, k: 1e5 N/m, x_max: 3 mm, M: 0.02 kg, c: 300 N*s/m}
  load: {type: hydraulic.VariableOrifice, A_max: $A_load}
  load_cmd: {type: signal.Step, offset: 1.0, height: $du_load, t0: $t_step}
  # test-bench instrumentation of the pump (ideal flow and torque meters): powers, efficiencies
  eff: {type: hydraulic.EfficiencyMeter, V_g: 60.97 cm^3/rev, tau_f: 0.03 s}

connections:
  - [emotor.flange, eff.s_a]
  - [eff.s_b, pump.shaft]
  - [tank.a, pump.B, pump.case, relief.b, load.b, eff.lp]
  - [pump.A, eff.hp_a]
  - [eff.hp_b, line.a]
  - [line.b, relief.a, load.a]
  - [load_cmd.y, load.u]

simulation: {t_end: 0.8 s, n_out: 1601, rtol: 1.0e-6, atol: 1.0e-6, jit: false}
plots: [line.p_b, emotor.w, emotor.tau, relief.x, relief.Q, load.Q, pump.meter_case.Q, eff.eta_t, eff.eta_v]
