# Closed-circuit hydrostatic transmission with the FULL hydro-mechanical bent-axis units
# (issue #9, circuit 2): a variable SH7V55-like pump (netlists/sh7v55_unit.yaml, its plate
# set to beta_p by the ideal positioner: X1, X2 left to the internal bleeds) on a
# speed-variable electric drive (induction motor on a frequency converter) drives a FIXED
# SH7V55-like motor (sh7v55_unit_fixed.yaml) with a flywheel and a friction load.
#
#   emotor === [eff_p] === pump.shaft        pump.A --[eff_p]-- lineA --[eff_m]-- motor.B
#   motor.shaft === [eff_m] === wheel === load (Coulomb + viscous) === ground
#   pump.B, motor.A -- lineB;  charge pump -> chargeline -> checkA / checkB -> lineA / lineB
#   charge relief 20 bar -> tank; cross-port reliefs 350 bar lineA <-> lineB; cases -> tank
#
# Both units turn in +phi for a positive supply frequency: the pump then delivers from B to
# A, line A feeds the motor's B port (a motor with B high turns in +phi, the unit's
# convention). The drive's frequency profile f_rel(t) (Table1D) takes both units through
# the four quadrants:
#   0 .. t1        forward acceleration: pump in pump mode, motor in motor mode, line A high
#   t2 .. t3       the frequency falls through zero to -1: forward BRAKING (the flywheel
#                  drives the motor, which pumps: line B high; the pump runs as a motor and
#                  the induction motor regenerates), then reverse acceleration (both units
#                  turn in -phi, line B high: pump mode / motor mode reversed)
#   t4 .. t5       the frequency returns to zero: reverse braking (line A high again)
# Pressures are absolute. Efficiencies: eff_p, eff_m (hydraulic.EfficiencyMeter, means over
# ~30 ms; they are 0 while a unit's two powers have opposite signs, near the reversals).
#
# bench/hst_transient.py runs the first 2 s with the acceleration profile only (f_rel 0 -> 1
# over 0.6 s, then held).
name: fullunit_hst
description: speed-variable drive -> full variable bent-axis pump -> full fixed bent-axis motor with flywheel, charge and cross-port reliefs; four quadrants

parameters:
  n_sync: 1000 rpm          # drive: 6-pole motor, 50 Hz at f_rel = 1
  beta_p: 20 deg            # pump displacement setting: V_g = 61 sin(20)/sin(25) = 49.3 cm^3
  p_charge: 21 bar          # charge pressure (absolute): the charge relief's setting
  p0: 21 bar                # initial loop pressure
  J_load: 1 kg*m^2          # flywheel (vehicle inertia at the motor shaft)

fluid: {type: fluid.ConstantOil, rho0: 850 kg/m^3, B: 1.5e9 Pa, mu0: 0.03 Pa*s, p_ref: 0 Pa}

components:
  # drive: frequency profile (fraction of 50 Hz) on the induction motor
  f_cmd: {type: signal.Table1D, t: [0, 0.6, 1.0, 1.6, 2.0, 2.6, 3.0], y_data: [0, 1, 1, -1, -1, 0, 0]}
  emotor: {type: mechanical.InductionMotor, w_sync: $n_sync, phi0: 15 deg}
  eff_p: {type: hydraulic.EfficiencyMeter, tau_f: 0.03 s, P_eps: 500 W}
  pump: {type: subcircuit, netlist: sh7v55_unit.yaml, parameters: {beta: $beta_p, p0_A: $p0, p0_B: $p0, p0_chambers: $p0}}
  # loop lines: 1 L each (hoses), pressures the states
  lineA: {type: hydraulic.Volume, V: 1 L, p0: $p0}
  lineB: {type: hydraulic.Volume, V: 1 L, p0: $p0}
  motor: {type: subcircuit, netlist: sh7v55_unit_fixed.yaml, parameters: {p0_A: $p0, p0_B: $p0, p0_chambers: $p0}}
  eff_m: {type: hydraulic.EfficiencyMeter, V_g: 60.97 cm^3/rev, tau_f: 0.03 s, P_eps: 500 W}
  wheel: {type: mechanical.Inertia, J: $J_load, phi0: 15 deg}   # motor angle: no chamber trapped at t = 0
  load: {type: mechanical.RotaryFriction, T_c: 40 N*m, d: 0.5 N*m*s/rad, w_s: 1 rad/s}
  ground: {type: mechanical.FixedRotary}
  # charge circuit: 15 L/min into the low-pressure line through the check valves
  charge: {type: hydraulic.FlowSource, Q: 15 L/min}
  chargeline: {type: hydraulic.Volume, V: 0.2 L, p0: $p0}
  charge_relief: {type: hydraulic.ReliefValve, p_crack: 20 bar, dp_band: 2 bar, A_max: 10 mm^2}
  checkA: {type: hydraulic.CheckValve, p_crack: 0.5 bar, A_max: 20 mm^2}
  checkB: {type: hydraulic.CheckValve, p_crack: 0.5 bar, A_max: 20 mm^2}
  reliefAB: {type: hydraulic.ReliefValve, p_crack: 350 bar, dp_band: 10 bar, A_max: 20 mm^2}
  reliefBA: {type: hydraulic.ReliefValve, p_crack: 350 bar, dp_band: 10 bar, A_max: 20 mm^2}
  tank: {type: hydraulic.PressureSource, p: 1 bar}

connections:
  - [f_cmd.y, emotor.f_rel]
  - [emotor.flange, eff_p.s_a]
  - [eff_p.s_b, pump.shaft]
  - [pump.A, eff_p.hp_a]
  - [eff_p.hp_b, lineA.a, eff_m.hp_b, checkA.b, reliefAB.a, reliefBA.b]
  - [motor.B, eff_m.hp_a]
  - [pump.B, lineB.a, eff_p.lp, motor.A, checkB.b, reliefAB.b, reliefBA.a, eff_m.lp]
  - [motor.shaft, eff_m.s_b]
  - [eff_m.s_a, wheel.a]
  - [wheel.b, load.a]
  - [load.b, ground.flange]
  - [charge.a, chargeline.a, checkA.a, checkB.a, charge_relief.a]
  - [charge_relief.b, tank.a, pump.case, motor.case]

simulation: {t_end: 3.0 s, n_out: 3001, rtol: 1.0e-6, atol: 1.0e-6, jit: false}
plots: [lineA.p, lineB.p, emotor.w, wheel.w, emotor.tau, eff_m.tau, reliefAB.Q, reliefBA.Q, charge_relief.Q, eff_p.eta_t, eff_m.eta_t]
