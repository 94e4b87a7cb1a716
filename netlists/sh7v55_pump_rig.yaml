# Test rig of the SH7V55-like unit (full hydro-mechanical model) as a PUMP: the counterpart
# of the motor rig sh7v55_motor_rig.yaml (the seed's Fig. 14), at the Fig. 13 point
# 150 bar gauge, 1000 rpm, maximum displacement (beta = 25 deg, 61 cm^3/rev), literature
# values of the friction factors and gap heights (the unit's defaults, sh7v55_unit.yaml).
#
#   tank (p_low) --line_B--> [hose_B] --> unit.B      unit.A --> [hose_A] --line_A--> load (p_high)
#      (suction)                                      (delivery)
#   unit.case --> drain (p_case)                      dyno (speed n, +phi) === unit.shaft
#
# Direction and ports. The dynamometer (an electric drive under speed control) turns the
# shaft in +phi, the direction a MOTOR with B high turns (sh7v55_unit.yaml). With theta_0 = 0
# piston i is at its inner dead centre at phi + 2 pi i / n_p = 0, so over 0..180 deg its
# chamber expands and over 180..360 deg it is displaced; the timing tables open kidney B over
# 10..170 deg and kidney A over 190..350 deg. Turning in +phi the unit therefore sucks at B
# and delivers at A: A is the high-pressure port of this rig, B the suction (the same
# rotation that a motor fed at B makes; the flow runs B -> A through the unit either way,
# only the sign of dp across it changes). Checked by `hydrospice run` (the mean of
# unit.meter_A.Q < 0: flow out of A) and in tests/test_pump_rig.py.
#
# Signs of the outputs. unit.meter_A.Q is the flow INTO the unit at A, so the delivered flow
# is -unit.meter_A.Q (< 0 in the plot below means delivery); unit.meter_B.Q > 0 is the
# suction flow, unit.meter_case.Q > 0 the drain. dyno.tau (= -dyno.flange.tau, the torque
# the drive delivers to the shaft) is > 0 for a pump: the drive supplies the power, dyno.P.
# The map spec (sh7v55_pump_rig_map.yaml) takes Q_high = -unit.meter_A.mass (out of the
# delivery port), Q_low = unit.meter_B.mass (into the suction port), torque = dyno.tau.
#
# Pressures are absolute in the model: 150 bar gauge = 151 bar; the tank is at atmospheric
# pressure (a self-priming pump, no boost). The speed is imposed from t = 0 (no ramp, as on
# the motor rig): the quasi-static bodies start consistently, the chambers start at the
# delivery pressure and those on kidney B blow down to the suction within 0.5 ms (the one
# at 169 deg, in B's closing ramp, is closed at 170 deg half way down and is refilled from
# A at 190 deg); the hydraulic time constants are ~0.1 ms, so the unit is periodic from
# the second revolution on (its mean torque and flow change by 2e-7 and 1e-5 from the
# second to the third; the map converges in 2 revolutions after a 0.15 settle).
#
# The suction line is larger than the delivery line (the usual design rule: < 1.5 m/s in a
# suction hose, 5-8 m/s in a pressure line): its drop at 2000 rpm (122 L/min) is 0.06 bar,
# so the suction port stays above 0.9 bar absolute over the map.
#
# The valve plate is the unit's (symmetric, 20 deg dead bands at the dead centres, no
# pre-compression or relief notches: a four-quadrant timing). As a pump, a chamber closed
# at 170 deg at suction pressure expands on to the outer dead centre and is re-compressed
# until A opens at 190 deg: fluid.ConstantOil has no cavitation floor, so it goes into
# tension, about 72 bar below the suction pressure (-81 bar absolute at 1000 rpm, whatever
# dp: unphysical, a real chamber would cavitate near 0 bar; the ball joint pulls the
# piston back with up to 2 kN then, see N_sh in the plots); it is then compressed by
# backflow from A (the 57 % peak-to-peak delivery-flow ripple). A chamber closed at 350 deg
# at delivery pressure is squeezed to ~360 bar at the inner dead centre. Both closed phases
# are elastic and nearly symmetric, so they do little to the cycle means; the dead bands
# themselves do: the chambers close 10 deg before the dead centres, so the unit sucks 2 %
# less than V_g n (Q_low < Q_th at every point; the motor rig's eta_v > 1 at low dp is the
# same effect). A cavitating variant: `fluid: {type: fluid.MineralOil}` and `state: mass`
# in the unit's parameters (chambers >= +0.1 bar; at 150 bar / 1000 rpm eta_hm within
# 2e-4, eta_v +0.2 %, mostly the leakage cut by that oil's pressure-dependent viscosity).
#
# Outputs (plots: below): the drive torque dyno.tau (> 0: the pump takes it) with its
# n_p-fold ripple, the delivered flow (unit.meter_A.Q, negative: out of A), the pressure of
# chamber 0 (the closed phases at the dead centres, see above), the delivery hose pressure,
# the bearing loads P_1, P_2, the ball-joint contact force of piston 0 and the case drain.
# The Fig. 13 layout over the last revolution:
# python -m hydrospice.analysis.unit_plots out/sh7v55_pump_rig (its torque is the one ON the
# dynamometer, dyno.flange.tau: negative for a pump).
#
# One-line variants are those of the motor rig (--set unit.beta="12.5 deg", unit.n_p=9,
# unit.arrangement=X, unit.plate_mode=dynamic; `netlist: sh7v55_unit_fixed.yaml` or
# `sh11c_unit.yaml` in the unit line below).
name: sh7v55_pump_rig
description: SH7V55-like bent-axis pump (full hydro-mechanical unit) driven by a dynamometer, 150 bar / 1000 rpm

parameters:
  p_high: 151 bar          # delivery (load) pressure: the Fig. 13 point, 150 bar gauge
  p_low: 1 bar             # suction tank at atmospheric pressure (0 bar gauge)
  p_case: 1 bar            # case drain to the tank at atmospheric pressure
  n: 1000 rpm              # seed Fig. 13
  phi_start: 15 deg        # shaft angle at t = 0, as on the motor rig: no chamber in the dead
                           #   bands (+-10 deg around the dead centres, between the kidneys),
                           #   so none starts trapped - closed at the start pressure while it
                           #   expands (tension) or is displaced (a pressure spike). The
                           #   pistons are at 15 + k 51.4 deg: 15, 66, 118, 169 on kidney B
                           #   (169: in its closing ramp, 2.8 mm^2 open), 221, 272, 324 on A
  A_line: 200 mm^2         # delivery hose: 16 mm bore fittings (0.2 bar at 61 L/min), as the
                           #   motor rig's lines
  V_hose: 300 cm^3         # delivery hose: 1.5 m of 16 mm bore, as the motor rig
  A_suction: 800 mm^2      # design: suction hose 32 mm bore (1 1/4"), 1.3 m/s at 61 L/min
                           #   (0.014 bar at 61 L/min, 0.06 bar at 122 L/min)
  V_suction: 1200 cm^3     # design: 1.5 m of 32 mm bore

fluid: {type: fluid.ConstantOil, rho0: 850 kg/m^3, B: 1.5e9 Pa, mu0: 0.03 Pa*s, p_ref: 0 Pa}
# (the motor rig's oil: ISO VG 46 mineral oil at ~45 degC, benchmark B1)

components:
  tank: {type: hydraulic.PressureSource, p: $p_low}
  line_B: {type: hydraulic.Orifice, A: $A_suction}
  hose_B: {type: hydraulic.Volume, V: $V_suction, p0: $p_low}
  hose_A: {type: hydraulic.Volume, V: $V_hose, p0: $p_high}
  line_A: {type: hydraulic.Orifice, A: $A_line}
  load: {type: hydraulic.PressureSource, p: $p_high}
  drain: {type: hydraulic.PressureSource, p: $p_case}
  dyno: {type: mechanical.SpeedSource, w0: $n, start: {flange.phi: $phi_start}}
  unit: {type: subcircuit, netlist: sh7v55_unit.yaml, parameters: {p0_A: $p_high, p0_B: $p_low, p0_chambers: $p_high}}

connections:
  - [tank.a, line_B.a]
  - [line_B.b, hose_B.a, unit.B]
  - [unit.A, hose_A.a, line_A.a]
  - [line_A.b, load.a]
  - [unit.case, drain.a]
  - [dyno.flange, unit.shaft]

# three revolutions at 1000 rpm, an output every degree of shaft angle; rtol/atol 1e-6 and
# no JIT, as the motor rig (bench/full_unit_revolution.py)
simulation: {t_end: 0.18 s, n_out: 1081, rtol: 1.0e-6, atol: 1.0e-6, jit: false}
plots:
  - dyno.tau                 # drive torque taken by the pump (N m) and its ripple
  - unit.meter_A.Q           # flow into the unit at A (< 0: delivered) and its ripple
  - unit.chambers.p[0]       # pressure of chamber 0
  - hose_A.p                 # delivery pressure at the unit's port A
  - unit.shaft.P_1           # equivalent dynamic load of bearing C1 (rear)
  - unit.shaft.P_2           # equivalent dynamic load of bearing C2 (front)
  - unit.pistons.N_sh[0]     # ball-joint contact force of piston 0 (its retraction on suction)
  - unit.meter_case.Q        # case drain
# (not plotted: the balancing factors k_stat, k_dyn of section 7.1 divide by p_ch A_pi and
#  reach ~1e32 while a chamber is under the tension at the outer dead centre; over the
#  delivery stroke they are 0.227-0.230 and 0.228-0.234 at this point)
