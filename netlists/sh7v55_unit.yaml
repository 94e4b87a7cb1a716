# SH7V55-like variable-displacement bent-axis unit, FULL hydro-mechanical model (the seed's
# Fig. 12): one sub-netlist used like a component.
#
#   unit: {type: subcircuit, netlist: "hydrospice:sh7v55_unit.yaml",
#          parameters: {h_CV: 12 um, f_pi_sh: 0.1}}
#   connections: [[line.b, unit.B], [unit.A, tank.a], [unit.case, drain.a],
#                 [dyno.flange, unit.shaft]]
#
# Exposed ports
#   A, B    main ports (hydraulic). Motor with B high turns in +phi (the seed's Fig. 14).
#   case    drain (hydraulic): leakages out of the case.
#   shaft   output flange (rotary) of the shaft.
#   beta    the bent-axis angle (signal output, rad): position feedback for a control.
#   X1, X2  displacement-control ports (hydraulic): the two servo-piston chambers. Inside,
#           each is bled to the case through an orifice, so a parent may leave them
#           unconnected (then the servo is unpressurised and the ideal positioner of the
#           steady plate, plate.F_hold, carries the whole positioning force F_act) or feed
#           them from its own control circuit. The fixed-plate variant
#           sh7v55_unit_fixed.yaml has the same exposed ports except X1, X2, so a rig that
#           leaves X1, X2 alone switches fixed <-> variable by its `netlist:` line.
#
# Inside (names as in the seed's Table 1 where they exist)
#   fluid part: meters (PortMeter: exact mean flows from their `mass` integrals), port
#     volumes, valve-plate timing (table), chamber set with kinematic_torque: false (the
#     mechanical model alone carries the torque), piston/bore, ball-joint and valve-plate
#     leakages;
#   mechanics: PistonSet (Table 2), Shaft with two tapered roller bearings (Table 6, B3-B7),
#     CylinderBlock (Table 5, H_2 by appendix A.1: h2_assumption plane), variable valve
#     plate (Table 7, steady mode: beta = beta0, servo force unknown) with its ServoPiston
#     (Fig. 10).
#
# Every body reads beta from the plate's signal and the angle and speed
# from one rotary node (the shaft's drive).
# Overrides from a parent: every value below is a netlist parameter (`unit.h_CV: 12 um`);
# structural switches: arrangement (O | X), n_p, h2_assumption (plane | none), plate_mode
# (steady | dynamic), friction, state. The component parameters not listed here are the
# library defaults (hydrospice doc TYPE) and can be overridden by path
# (`unit.pistons.v_s: 2e-3`).
#
# Sources of the values: "seed" = the seed paper (section 7.1, Fig. 13: SH7V55, 61 cm^3/rev
# at the maximum angle 25 deg); "B1" = benchmark B1 (shared/benchmarks, the 7-piston 61 cm^3
# unit of netlists/b1_bent_axis_fluid.yaml); "lit" = literature ranges the seed cites
# [31, 36, 41] and Ivantysyn & Ivantysynova (2001); "design" = a designer's choice from
# catalogue-typical proportions of a 60 cm^3 bent-axis unit, stated with its reasoning.
# Geometric identities that YAML cannot compute (no arithmetic) are written next to the
# value and checked by tests/test_full_unit.py (test_unit_parameters_are_consistent).
#
# Energy: one kinematics for the chambers and the piston bodies (PistonSet.stroke ->
# chambers.stroke_in), the head force along the bore axis, a plate force without a moment
# about z', Eq. 18 against the socket's rotation and the Couette flow of the bore gaps make
# the unit energy-consistent: hydraulic power in = shaft power + the listed losses to ~1e-5
# (tests/test_full_unit.py, test_power_balance_*).
#
description: SH7V55-like variable bent-axis unit, full hydro-mechanical model (seed Fig. 12)

parameters:
  # --- kinematics and displacement ------------------------------------------------------
  n_p: 7                  # seed/B1: 7 pistons (structural; 9 is the usual alternative)
  D_pi: 20 mm             # B1: piston diameter
  R_A: 32.8 mm            # B1: pitch radius of the ball joints on the shaft flange
  beta: 25 deg            # seed Fig. 13: maximum angle -> V_g = n_p pi/4 D_pi^2 2 R_A sin(beta)
                          #   = 60.97 cm^3/rev (the seed's 61 cc/rev)
  theta_0: 0 deg          # phase of piston 0 (0: at inner dead centre at shaft angle 0)
  R_B: 31.3 mm            # design: pitch radius of the bores at the block face,
                          #   R_A (1 + cos beta_max) / 2 = 31.26 mm: the bore circle between the
                          #   ball circle R_A and its projection R_A cos(beta) on the block, so
                          #   the tapered piston tilts symmetrically (max tilt ~1.5 mm / s)
  L_OM: 30 mm             # design: O -> block front face along z' = plane of the bore mouths.
                          #   Ball centre to bore mouth at inner dead centre: 16.2 mm = ball
                          #   radius 8 mm + 8 mm neck
  L_cb: 70 mm             # design: block length >= guided length at IDC (53.8 mm) + dead
                          #   volume length (V_dead / A_pi = 15.9 mm)
  # --- fluid part ------------------------------------------------------------------------
  V_dead: 5 cm^3          # B1: chamber volume at inner dead centre (bore end + kidney channel)
  V_port_A: 50 cm^3       # B1: port volume A (end-cover channel)
  V_port_B: 50 cm^3       # B1: port volume B
  p0_A: 1 bar             # initial pressures (absolute); a rig passes its own
  p0_B: 1 bar
  p0_chambers: 1 bar
  Cq_max: 0.7             # B1: valve-plate orifices, Eq. 3
  lambda_crit: 1000       # B1: critical flow number, Eq. 3
  phi_A: [0, 190, 210, 330, 350, 360]   # B1: opening area of kidney A against the piston
  area_A: [0, 0, 80e-6, 80e-6, 0, 0]    #   angle (deg, m^2): 20 deg ramps, 80 mm^2 open
  phi_B: [0, 10, 30, 150, 170, 360]     # B1: kidney B (expansion stroke: B is the motor
  area_B: [0, 0, 80e-6, 80e-6, 0, 0]    #   inlet turning in +phi)
  state: pressure         # chamber state: pressure (ODE states) or mass (cavitating pumps)
  # --- leakage gaps (constant film heights, the seed's calibration unknowns) -------------
  h_PC: 20 um             # lit 10-25 um: piston / bore radial clearance (Q_L-PC and Eq. 17)
  L_pi: 70 mm             # design: ball centre A_i -> head centre B_i (the piston's pivot in
                          #   its bore, the seed's B_i): the guided length l_c goes from 53.8 mm
                          #   (IDC) to 26.1 mm (ODC) = 1.3 D_pi, the usual minimum
  L_pc0: 53.84 mm         # = z_B0 - L_OM: the guided length at IDC (bore mouth at L_OM), for Eq. 17
                          #   (PistonSet) and the leakage Q_L-PC (PistonGap): l_c = L_pc0 - stroke
  z_B0: 83.844 mm         # = R_A sin(beta) + sqrt(L_pi^2 - (R_B - R_A cos beta)^2): z' of the head
                          #   centre at inner dead centre, where the chamber holds V_dead (stroke 0)
  h_SJ: 10 um             # lit ~10 um: ball-joint gap
  D_sph: 16 mm            # design: ball diameter 0.8 D_pi (usual 0.75-0.85 D_pi)
  R_s: 8 mm               # = D_sph / 2: the ball radius of the ball-joint leakage
  r_rec: 3 mm             # design: radius of the hydrostatic recess at the ball's apex (fed at
                          #   chamber pressure through the piston bore)
  r_seat: 6 mm            # design: outer radius of the ball's bearing land in the socket
                          #   (0.75 R_s: the socket wraps the ball to ~48 deg)
  d_bore: 1.5 mm          # design: piston central bore (feeds the recess)
  L_bore: 0 mm            # the bore's resistance is not counted (PistonSet takes the recess at
                          #   chamber pressure, so the leakage model does the same)
  h_CV: 15 um             # lit 10-20 um: block / valve-plate film (leakages Q_L-A, Q_L-B and the
                          #   viscous moment Eq. 32)
  # --- piston bodies (seed section 2) ------------------------------------------------------
  m_pi: 0.12 kg           # design: steel piston 20 x 55 mm, 10 mm lightening bore, 16 mm ball
  I_pi: 4.5e-5 kg*m^2     # design: transverse inertia about G ~ m L^2 / 12 with L = 70 mm
  L_AG: 22 mm             # design: ball centre -> centre of mass (ball + neck + skirt)
  A_prf: 28.3 mm^2        # = pi r_rec^2: full-pressure zone on the ball (Eq. 16)
  A_prm: 84.8 mm^2        # = pi (r_seat^2 - r_rec^2): land, linear pressure trend (Eq. 16);
                          #   static balancing factor (A_prf + A_prm/2) / A_pi = 0.225 at
                          #   p_case = 0 (the ball joint is a torque-transmitting contact, only
                          #   partly relieved)
  f_pi_sh: 0.08           # lit 0.05-0.1: ball / socket mixed friction (Eq. 18)
  f_pi_cb: 0.06           # lit 0.05-0.1: piston / bore mixed friction (Eq. 19)
  C_d: 1.0                # seed Eq. 20 churning drag coefficient: order 1 (a calibration
                          #   unknown of the seed; no value given)
  friction: true          # Coulomb friction of Eq. 18-19 (false: Table 2 linear, an ODE)
  # --- shaft and bearings (seed section 4, appendix B) ----------------------------------
  arrangement: O          # seed Fig. 20: tapered roller bearings in O arrangement (or X)
  l_C1: -100 mm           # design: rear bearing (output side) on z; the pair spans ~2 shaft
  l_C2: -30 mm            #   diameters; front bearing right behind the ball-joint flange
  a_1: 15 mm              # design: pressure-centre offsets of 40-50 mm tapered roller
  a_2: 15 mm              #   bearings (SKF 320xx / 322xx: a ~ 12-20 mm)
  d_m1: 55 mm             # design (library defaults): mean diameters (d + D)/2 of a
  d_m2: 65 mm             #   40 x 70 mm and a 50 x 80 mm bearing
  C_1: 80 kN              # library defaults, of the order of the dynamic ratings of 40-50 mm
  C_2: 120 kN             #   bore tapered roller bearings (light to medium series; not a
                          #   specific catalogue item); the front bearing C2 takes the thrust
  Y: 1.6                  # SKF tapered roller bearing, e = 0.37 series: Y = 0.4 cot(alpha)
  e: 0.37                 # SKF: e = 1.5 tan(alpha), contact angle alpha ~ 14 deg
  X: 0.4                  # SKF: radial factor for F_a / F_r > e
  m_sh: 3.0 kg            # design: 40 mm shaft, 200 mm long, with a 90 x 20 mm flange
  z_G: -60 mm             # design: its centre of mass on z
  J_sh: 2.0e-3 kg*m^2     # design: flange + shaft (0 would do: the dynamometer imposes w)
  M_ss0: 0.3 N*m          # lit: radial lip seal on a 40 mm shaft, 0.2-0.5 N m
  f_roll: 1.0             # SKF model rolling-friction factor (seed calibration unknown)
  mu_sl: 0.002            # SKF model sliding friction coefficient, well lubricated (EHL)
  # --- cylinder block (seed section 3, appendix A) --------------------------------------
  h2_assumption: plane    # appendix A.1 (none: Table 5 as it is, under-determined by 2)
  D_cb: 96 mm             # design: bores R_B + D_pi/2 = 41.3 mm + 6.7 mm wall
  R_1: 21 mm              # design: sealing face: inner land R_1..R_2, kidney band R_2..R_3,
  R_2: 23.5 mm            #   outer land R_3..R_4 (2.5 mm lands). Hydrostatic balance of
  R_3: 32.5 mm            #   the block (pull / push areas) = 0.90 with the openings below
  R_4: 35 mm
  a_open: 5 mm            # design: tangential semi-axis of the elliptical chamber openings
                          #   (area pi 5 x 4.5 = 71 mm^2 ~ B1's 80 mm^2 kidney area)
  R_sph: 100 mm           # design: spherical sealing face centred at O (self-aligning):
                          #   R_sph = L_OM + L_cb
  R_contact: 35 mm        # = R_4: H_2 stays on the sealing face (appendix A.1)
  m_cb: 3.0 kg            # design: steel block 96 x 70 mm with 7 bores, and the centre pin
  F_pre: 1000 N           # design: centre-pin spring preload (0.5-2 kN typical)
  k_sp: 1.0e+5 N/m        # design: centre-pin spring rate
  h_ca: 5 mm              # design: radial clearance block / casing (Eq. 33)
  f_cb_vp: 0.0            # seed calibration unknown f_(cb-vp): mixed friction of the sealing
                          #   face on the plate's axial force (0: the film alone, Eq. 32)
  # --- valve plate (seed sections 5-6) -------------------------------------------------------
  L_vp: 100 mm            # = L_OM + L_cb: the plate's contact point on z'
  t_vp: 15 mm             # design: plate thickness
  R_vp: 55 mm             # design: plate outer radius
  d_port: 16 mm           # design: port holes (61 L/min at 1000 rpm: 5 m/s)
  d_seal: 24 mm           # design: sealing ring around each port hole
  R_port: 28 mm           # design: port holes on the kidney pitch radius (R_2 + R_3)/2
  m_vp: 1.5 kg            # design: steel plate 110 x 15 mm with the port holes
  z_G_vp: 107.5 mm        # = L_vp + t_vp / 2: the plate's centre of mass on z'
  plate_mode: steady      # steady (beta = beta0, servo force unknown) | dynamic (beta a state)
  z_C: 120 mm             # design: guide-pin ball centre on z' (5 mm behind the rear face)
  r_OK: 115 mm            # = L_vp + t_vp: the cover's track under the plate's rear face
  x_servo_min: 0 mm       # design: minimum-displacement stop of the servo (0: beta = 0); a
                          #   V_g,min stop is x = z_C sin(beta_min)
  x_servo_max: 52.6 mm    # design: servo stroke 0 .. z_C sin(26 deg) (beta 0 .. 26 deg; the
                          #   maximum-displacement stop just beyond beta = 25 deg)
  f_a: 0.1                # lit: plate / cover mixed friction (Eq. 35)
  # --- servo piston (seed Fig. 10) -----------------------------------------------------------
  A_servo_1: 1257 mm^2    # design: 40 mm control piston (chamber 1, X1, pushes to beta max)
  A_servo_2: 628 mm^2     # design: 2:1 differential (chamber 2, X2, pushes to beta min)
  A_bleed: 0.8 mm^2       # design: 1 mm bleed orifices X1 -> case, X2 -> case
  p0_servo: 1 bar         # initial servo chamber pressures

fluid: {type: fluid.ConstantOil, rho0: 850 kg/m^3, B: 1.5e9 Pa, mu0: 0.03 Pa*s, p_ref: 0 Pa}
# (B1's oil: ISO VG 46 mineral oil at ~45 degC; used only when this file is run on its own -
#  the parent's fluid wins)

components:
  pistons:
    type: bentaxis.PistonSet
    n_p: $n_p
    D_pi: $D_pi
    m_pi: $m_pi
    I_pi: $I_pi
    L_AG: $L_AG
    L_pi: $L_pi
    z_B0: $z_B0
    L_pc0: $L_pc0
    D_sph: $D_sph
    A_prf: $A_prf
    A_prm: $A_prm
    h_pi_cb: $h_PC
    f_pi_sh: $f_pi_sh
    f_pi_cb: $f_pi_cb
    C_d: $C_d
    R_m: $R_A               # churning radius (Eq. 20): the pitch radius
    friction: $friction
  meter_A: {type: bentaxis.PortMeter}
  meter_B: {type: bentaxis.PortMeter}
  meter_case: {type: bentaxis.PortMeter}
  vol_A: {type: hydraulic.Volume, V: $V_port_A, p0: $p0_A}
  vol_B: {type: hydraulic.Volume, V: $V_port_B, p0: $p0_B}
  timing: {type: bentaxis.ValvePlateTable, n_p: $n_p, Cq_max: $Cq_max, lambda_crit: $lambda_crit, phi_A: $phi_A, area_A: $area_A, phi_B: $phi_B, area_B: $area_B}
  chambers:
    type: bentaxis.VariableChamberSet
    n_p: $n_p
    D_pi: $D_pi
    R_A: $R_A
    V_dead: $V_dead
    theta_0: $theta_0
    p0: $p0_chambers
    kinematics: stroke      # volumes from the pistons' strokes: one kinematics for fluid and bodies
    kinematic_torque: false # only the mechanical model (pistons -> shaft) carries torque
    state: $state
  # piston/bore leakage over the guided length l_c = L_pc0 - stroke (variable_length)
  pgap: {type: bentaxis.PistonGap, n_p: $n_p, D_pi: $D_pi, h_PC: $h_PC, L_pc0: $L_pc0, variable_length: true}
  bjgap: {type: bentaxis.BallJointGap, n_p: $n_p, h_SJ: $h_SJ, R_s: $R_s, r_in: $r_rec, r_out: $r_seat, d_bore: $d_bore, L_bore: $L_bore}
  # valve-plate leakage over the sealing lands of each kidney (160 deg), on the block's
  # spherical face: the same radii and film as the block's Eq. 32
  gap_A: {type: bentaxis.PlateGap, model: lands, shape: spherical, h_CV: $h_CV, span: 160 deg, r1: $R_1, r2: $R_2, r3: $R_3, r4: $R_4, R_sph: $R_sph}
  gap_B: {type: bentaxis.PlateGap, model: lands, shape: spherical, h_CV: $h_CV, span: 160 deg, r1: $R_1, r2: $R_2, r3: $R_3, r4: $R_4, R_sph: $R_sph}
  shaft:
    type: bentaxis.Shaft
    n_p: $n_p
    arrangement: $arrangement
    R_A: $R_A
    theta_0: $theta_0
    l_C1: $l_C1
    l_C2: $l_C2
    a_1: $a_1
    a_2: $a_2
    m_sh: $m_sh
    z_G: $z_G
    J_sh: $J_sh
    M_ss0: $M_ss0
    f_roll: $f_roll
    mu_sl: $mu_sl
    d_m1: $d_m1
    d_m2: $d_m2
    C_1: $C_1
    C_2: $C_2
    X: $X
    Y: $Y
    e: $e
  block:
    type: bentaxis.CylinderBlock
    n_p: $n_p
    h2_assumption: $h2_assumption
    R_m: $R_B
    theta_0: $theta_0
    L_OM: $L_OM
    L_cb: $L_cb
    D_cb: $D_cb
    D_bore: $D_pi
    R_1: $R_1
    R_2: $R_2
    R_3: $R_3
    R_4: $R_4
    a_open: $a_open
    R_sph: $R_sph
    R_contact: $R_contact
    psi_A: 270 deg          # bisector of kidney A (190..350 deg of the timing tables)
    kidney_span: 160 deg    # the kidneys of the timing tables
    h_CV: $h_CV
    h_ca: $h_ca
    f_cb_vp: $f_cb_vp
    m_cb: $m_cb
    F_pre: $F_pre
    k_sp: $k_sp
  plate:
    type: bentaxis.ValvePlateVariable
    mode: $plate_mode
    beta0: $beta
    L_vp: $L_vp
    t_vp: $t_vp
    R_vp: $R_vp
    R_sph: $R_sph
    R_1: $R_1
    R_2: $R_2
    R_3: $R_3
    R_4: $R_4
    thA_start: 190 deg      # kidneys as the timing tables (zero-area points)
    thA_end: 350 deg
    thB_start: 10 deg
    thB_end: 170 deg
    d_port: $d_port
    d_seal: $d_seal
    R_port: $R_port
    m_vp: $m_vp
    z_G: $z_G_vp
    z_C: $z_C
    x_servo_min: $x_servo_min   # servo coordinate x = z_C sin beta (x_off = 0)
    x_servo_max: $x_servo_max
    r_OK: $r_OK
    f_a: $f_a
  servo:
    type: bentaxis.ServoPiston
    A_1: $A_servo_1
    A_2: $A_servo_2
    x_min: $x_servo_min     # the servo's stroke = the plate's servo range
    x_max: $x_servo_max
    p0: $p0_servo
  bleed_1: {type: hydraulic.Orifice, A: $A_bleed}
  bleed_2: {type: hydraulic.Orifice, A: $A_bleed}

connections:
  # fluid part
  - [meter_A.b, vol_A.a, timing.A, gap_A.a, block.pA, plate.pA]
  - [meter_B.b, vol_B.a, timing.B, gap_B.a, block.pB, plate.pB]
  - [timing.cA, chambers.A]
  - [timing.cB, chambers.B]
  - [chambers.angle, timing.angle]
  - [pistons.stroke, chambers.stroke_in, pgap.stroke]
  - [pistons.v_sl, pgap.v]          # Couette flow of the bore gaps (Eq. 17's pressure part)
  - [chambers.case, pgap.a, bjgap.a, pistons.ch, block.ch]
  - [pgap.b, bjgap.b, gap_A.b, gap_B.b, chambers.housing, meter_case.a, pistons.case, block.case, plate.case, bleed_1.b, bleed_2.b]
  # one speed node for every rotating body; the shaft's flange is the exposed port
  - [shaft.drive, pistons.drive, block.drive, chambers.shaft]
  # bodies (docs/bentaxis-mechanics.md)
  - [shaft.A, pistons.A]
  - [pistons.B, block.B]
  - [block.O, shaft.O]
  - [block.vp, plate.cb]
  - [plate.beta, pistons.beta, chambers.beta, shaft.beta, block.beta]
  # displacement control
  - [plate.servo, servo.rod]
  - [servo.a, bleed_1.a]
  - [servo.b, bleed_2.a]

ports:
  A: meter_A.a
  B: meter_B.a
  case: meter_case.b
  shaft: shaft.flange
  X1: servo.a
  X2: servo.b
  beta: plate.beta        # the bent-axis angle (signal, rad): feedback for a displacement control
