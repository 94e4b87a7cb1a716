# Test rig of the seed's Fig. 14 with the SH7V55-like unit as a hydraulic motor, port B the
# high-pressure port, at the operating point of the seed's Fig. 13:
#   p_IN = 150 bar, p_OUT = 0 bar (gauge), maximum displacement (beta = 25 deg, 61 cm^3/rev),
#   n = 1000 rpm, literature values of the friction factors and gap heights (the unit's
#   defaults, netlists/sh7v55_unit.yaml).
#
#   supply (p_in) --line_B--> [hose_B] --> unit.B      unit.A --> [hose_A] --line_A--> tank (p_out)
#   unit.case --> drain (p_case)                        dyno (speed n) === unit.shaft
#
# Pressures are absolute in the model: 150 bar gauge = 151 bar. The dynamometer imposes the
# speed from t = 0 (no ramp: the quasi-static bodies start consistently, the chambers start
# at the inlet pressure and those on kidney A blow down within the first 1-2 ms); the
# hydraulic time constants are below 0.1 ms, so the unit is periodic from the second
# revolution on (tests/test_full_unit.py checks revolution-to-revolution changes).
#
# Outputs (plots: below): output torque on the dynamometer dyno.flange.tau (> 0: motor;
# = -unit.shaft.M_torque) with its n_p-fold ripple, the pressure of chamber 0, the
# equivalent dynamic loads P_1, P_2 of the two bearings, the static and dynamic balancing
# factors of piston 0. The same quantities against the shaft angle over the last
# revolution (the seed's Fig. 13 layout): python -m hydrospice.analysis.unit_plots.
#
# One-line variants (tests/test_full_unit.py runs all but the part displacement):
#   --set unit.arrangement=X        bearings in X arrangement
#   --set unit.n_p=9                9 pistons (V_g x 9/7)
#   --set unit.plate_mode=dynamic   beta a state of the swivel (Eq. 35 friction holds it)
#   --set unit.beta="12.5 deg"      part displacement
#   fixed-displacement plate: `netlist: sh7v55_unit_fixed.yaml` in the unit line below,
#   the SH11C-like unit: `netlist: sh11c_unit.yaml` (a sub-netlist instance's file cannot
#   be overlaid; the exposed ports the rig uses are the same).
name: sh7v55_motor_rig
description: SH7V55-like bent-axis motor on the test rig of the seed's Fig. 14 (Fig. 13 point)

parameters:
  p_in: 151 bar            # seed Fig. 13: p_IN = 150 bar gauge
  p_out: 1 bar             # seed Fig. 13: p_OUT = 0 bar gauge
  p_case: 1 bar            # drain to the tank at atmospheric pressure
  n: 1000 rpm              # seed Fig. 13
  phi_start: 15 deg        # shaft angle at t = 0: no chamber between the kidneys (the dead
                           #   bands +-10 deg around the dead centres), so no chamber starts
                           #   closed at the inlet pressure and expands into tension
  A_line: 200 mm^2         # rig hoses: 16 mm bore fittings (0.2 bar at 61 L/min)
  V_hose: 300 cm^3         # rig hoses: 1.5 m of 16 mm bore, each side

fluid: {type: fluid.ConstantOil, rho0: 850 kg/m^3, B: 1.5e9 Pa, mu0: 0.03 Pa*s, p_ref: 0 Pa}

components:
  supply: {type: hydraulic.PressureSource, p: $p_in}
  line_B: {type: hydraulic.Orifice, A: $A_line}
  hose_B: {type: hydraulic.Volume, V: $V_hose, p0: $p_in}
  hose_A: {type: hydraulic.Volume, V: $V_hose, p0: $p_out}
  line_A: {type: hydraulic.Orifice, A: $A_line}
  tank: {type: hydraulic.PressureSource, p: $p_out}
  drain: {type: hydraulic.PressureSource, p: $p_case}
  dyno: {type: mechanical.SpeedSource, w0: $n, start: {flange.phi: $phi_start}}
  unit: {type: subcircuit, netlist: sh7v55_unit.yaml, parameters: {p0_A: $p_out, p0_B: $p_in, p0_chambers: $p_in}}

connections:
  - [supply.a, line_B.a]
  - [line_B.b, hose_B.a, unit.B]
  - [unit.A, hose_A.a, line_A.a]
  - [line_A.b, tank.a]
  - [unit.case, drain.a]
  - [dyno.flange, unit.shaft]

# three revolutions at 1000 rpm, an output every degree of shaft angle. rtol/atol 1e-6:
# pressures (nominal 1e6 Pa) to ~1 Pa. jit: false - the C compilation costs more than it
# saves on a run this short (bench/full_unit_revolution.py).
simulation: {t_end: 0.18 s, n_out: 1081, rtol: 1.0e-6, atol: 1.0e-6, jit: false}
plots:
  - dyno.flange.tau          # output torque (N m) and its ripple
  - unit.chambers.p[0]       # pressure of chamber 0
  - unit.shaft.P_1           # equivalent dynamic load of bearing C1 (rear)
  - unit.shaft.P_2           # equivalent dynamic load of bearing C2 (front)
  - unit.pistons.k_stat[0]   # static balancing factor of piston 0 (section 7.1)
  - unit.pistons.k_dyn[0]    # dynamic balancing factor of piston 0
