# Variable bent-axis MOTOR with its displacement control (issue #9, circuit 3): the FULL
# hydro-mechanical SH7V55-like unit (netlists/sh7v55_unit.yaml) with the dynamic valve
# plate (plate_mode: dynamic: beta is a state of the swivel, moved by the servo piston of
# the seed's Fig. 10 through the unit's control ports X1, X2) and a pressure controller of
# the "HA" kind (high-pressure related control: the motor swivels to a LARGER displacement
# when the operating pressure exceeds the setting, so that at steady state the operating
# pressure is the setting and the displacement is the one that carries the load torque).
#
#   supply (constant flow Q_s) --> line --> motor.B          motor.A --> tank
#   relief (350 bar) line -> tank;  motor.case --> tank
#   motor.shaft === eff === drum (inertia) === load (torque step) ; drum === drag (friction) === ground
#   control: X2 <-- line (constant push to smaller beta, area A_2 = A_1 / 2)
#            X1 <-- cvalve.A ; cvalve.P <-- line, cvalve.T --> tank
#            cvalve.u = K (p_line - p_set(t))    (psens -> err (Sum) -> gain)
#
# The servo integrates the valve flow, so the loop is an integral controller on pressure:
# p_line settles at p_set + the small offset that keeps X1's valve edge open against the
# unit's internal bleed X1 -> case. The load is Coulomb (60 N m) + viscous (1 N m s/rad)
# friction, plus a torque step. Events:
#   0 .. t_set    p_set = 50 bar is below what the load needs at full displacement: the
#                 controller drives the plate to its maximum stop (x_servo_max: 25.05 deg)
#                 and the pressure is set by the load (~125 bar)
#   t_set         DISPLACEMENT STEP: p_set -> 200 bar; X1 is drained, beta falls until the
#                 motor carries the load at 200 bar (V_g = 2 pi T / (dp eta_hm), ~18 deg)
#   t_load        PRESSURE-CONTROLLED RESPONSE: the load torque steps up by 30 N m; the
#                 pressure rises, the controller swivels out until p_line is back at p_set
# beta is the plate's state motor.plate.beta.u (plotted); the unit exposes it as the signal
# port beta, but this controller uses only the pressure, as a hydraulic HA control does.
name: fullunit_motor_control
description: full variable bent-axis motor, dynamic plate, servo and pressure (HA-type) displacement control; displacement step and load step

parameters:
  Q_s: 30 L/min             # supply flow (an ideal constant-flow pump)
  p_set0: 50e5              # pressure setting before t_set (Pa, a signal value)
  dp_set: 150e5             # setting step at t_set (Pa): 50 -> 200 bar
  t_set: 0.3 s
  T_load: 60 N*m            # Coulomb friction of the load (plus 1 N m s/rad viscous)
  t_load: 0.65 s
  K_p: 5.0e-7               # controller gain (1/Pa): valve fully open at 20 bar error

# mineral oil with entrained air and its cavitation floor
# (pressure states, B(p) of the mixture): a chamber closed in a dead band while the plate swivels out
# expands and would otherwise go to -100 bar with the constant-modulus oil
fluid: {type: fluid.MineralOil}

components:
  supply: {type: hydraulic.FlowSource, Q: $Q_s}
  line: {type: hydraulic.Volume, V: 1 L, p0: 1 bar}
  relief: {type: hydraulic.ReliefValve, p_crack: 350 bar, dp_band: 10 bar, A_max: 20 mm^2}
  tank: {type: hydraulic.PressureSource, p: 1 bar}
  # x_servo_max: 50.8 mm = z_C sin(25.05 deg): the maximum-displacement stop just above 25 deg;
  # A_bleed 0.1 mm^2 (the unit's default 0.8 mm^2 bleeds ~5 L/min per chamber at 100 bar)
  motor: {type: subcircuit, netlist: sh7v55_unit.yaml, parameters: {plate_mode: dynamic, beta: 25 deg, x_servo_max: 50.8 mm, A_bleed: 0.1 mm^2}}
  eff: {type: hydraulic.EfficiencyMeter, tau_f: 0.03 s}
  # a light drum (0.02 kg m^2): the hydro-mechanical mode (line compliance x drum inertia,
  # V_g / sqrt(J V/B) ~ 60 rad/s) is then damped by the viscous load (zeta ~ 0.4) and well
  # above the pressure loop; phi0: no chamber trapped at t = 0
  drum: {type: mechanical.Inertia, J: 0.02 kg*m^2, phi0: 15 deg}
  # load: Coulomb + viscous friction (T_load, resists either way, does not drive the drum
  # backwards at standstill) and a torque step of -30 N m (resisting) at t_load
  drag: {type: mechanical.RotaryFriction, T_c: $T_load, d: 1.0 N*m*s/rad, w_s: 1 rad/s}
  ground: {type: mechanical.FixedRotary}
  load: {type: mechanical.TorqueSource}
  load_cmd: {type: signal.Step, offset: 0, height: -30, t0: $t_load}   # N m
  # pressure controller and its 3-way pilot valve
  psens: {type: hydraulic.PressureSensor}
  p_set: {type: signal.Step, offset: $p_set0, height: $dp_set, t0: $t_set}
  err: {type: signal.Sum, k1: 1, k2: -1}
  gain: {type: signal.Gain, k: $K_p}
  cvalve: {type: hydraulic.ControlValve3Way, A_max: 1 mm^2, A_leak: 1e-4 mm^2}

connections:
  - [supply.a, line.a, relief.a, eff.hp_b, psens.a, cvalve.P, motor.X2]
  - [eff.hp_a, motor.B]
  - [motor.A, eff.lp, tank.a, relief.b, motor.case, cvalve.T]
  - [motor.shaft, eff.s_b]
  - [eff.s_a, drum.a]
  - [drum.b, drag.a, load.flange]
  - [drag.b, ground.flange]
  - [load_cmd.y, load.tau_in]
  - [psens.y, err.u1]
  - [p_set.y, err.u2]
  - [err.y, gain.u]
  - [gain.y, cvalve.u]
  - [cvalve.A, motor.X1]

simulation: {t_end: 1.0 s, n_out: 1001, rtol: 1.0e-6, atol: 1.0e-6, jit: false}
plots: [line.p, motor.plate.beta.u, drum.w, eff.tau, motor.servo.p_1, cvalve.u.u, cvalve.Q_PA, motor.meter_case.Q, eff.eta_t]
