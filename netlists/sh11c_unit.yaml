# SH11C-like FIXED-displacement bent-axis unit, full hydro-mechanical model (the seed's
# Fig. 12 with the fixed valve plate of section 6): one sub-netlist used like a component,
# with the same structure and exposed ports (A, B, case, shaft) as sh7v55_unit_fixed.yaml.
#
#   unit: {type: subcircuit, netlist: "hydrospice:sh11c_unit.yaml"}
#
# SIZE - AN ASSUMPTION: the seed names Dana's SH11C as its fixed-displacement reference unit
# but gives no size, and Dana's catalogue could not be checked here (it is not known whether
# "11" denotes a size or the series). This file assumes V_g = 11.6 cm^3/rev with 7 pistons
# at 25 deg, i.e. the SH7V55 geometry (sh7v55_unit.yaml)
# scaled by k = (11.6 / 61)^(1/3) = 0.575: lengths x k, areas x k^2, volumes and masses x k^3,
# inertias x k^5, bearing ratings ~ x k^1.8 (C ~ d^1.8), spring forces ~ x k^2. Film heights
# and friction factors are NOT scaled (they are set by tolerances and lubrication, the
# literature ranges are the same). Replace the values by the real unit's when known.
#
# Sources as in sh7v55_unit.yaml ("seed", "B1", "lit", "design"); "scaled" = the SH7V55
# value x the power of k given above. Geometric identities are checked by
# tests/test_full_unit.py.
#
description: SH11C-like fixed bent-axis unit (11.6 cm^3/rev assumed), full hydro-mechanical model

parameters:
  # --- kinematics and displacement ------------------------------------------------------
  n_p: 7                  # assumption: 7 pistons as the SH7V55 (structural)
  D_pi: 11.5 mm           # scaled (20 mm x k)
  R_A: 18.9 mm            # scaled (32.8 mm x k)
  beta: 25 deg            # assumption: the same angle as the SH7V55's maximum ->
                          #   V_g = n_p pi/4 D_pi^2 2 R_A sin(beta) = 11.62 cm^3/rev
  theta_0: 0 deg          # phase of piston 0 (0: at inner dead centre at shaft angle 0)
  R_B: 18.0 mm            # R_A (1 + cos beta) / 2 = 18.01 mm (symmetric piston tilt)
  L_OM: 17.5 mm           # scaled (30 mm x k = 17.3): ball centre to bore mouth at IDC 9.55 mm = ball radius
                          #   4.6 mm + 4.9 mm neck
  L_cb: 40 mm             # guided length at IDC 30.4 mm + dead-volume length 9.6 mm
  # --- fluid part ------------------------------------------------------------------------
  V_dead: 1.0 cm^3        # scaled (5 cm^3 x k^3 = 0.95)
  V_port_A: 10 cm^3       # scaled (50 cm^3 x k^3 = 9.5)
  V_port_B: 10 cm^3
  p0_A: 1 bar             # initial pressures (absolute); a rig passes its own
  p0_B: 1 bar
  p0_chambers: 1 bar
  Cq_max: 0.7             # B1: valve-plate orifices, Eq. 3
  lambda_crit: 1000       # B1: critical flow number, Eq. 3
  phi_A: [0, 190, 210, 330, 350, 360]   # B1 timing (deg): 20 deg ramps, dead bands +-10 deg
  area_A: [0, 0, 26e-6, 26e-6, 0, 0]    # scaled area (80 mm^2 x k^2 = 26.5 mm^2)
  phi_B: [0, 10, 30, 150, 170, 360]
  area_B: [0, 0, 26e-6, 26e-6, 0, 0]
  state: pressure         # chamber state: pressure (ODE states) or mass (cavitating pumps)
  # --- leakage gaps (not scaled: tolerances) -----------------------------------------------
  h_PC: 15 um             # lit 10-25 um: piston / bore clearance (a small bore is held to the
                          #   tighter half of the range)
  L_pi: 39.9 mm           # scaled (70 mm x k = 40.3): ball centre -> head centre B_i;
                          #   guided length 30.4 mm (IDC) .. 14.4 mm
  L_pc0: 30.38 mm         # = z_B0 - L_OM: the guided length at IDC (bore mouth at L_OM), for Eq. 17
                          #   (PistonSet) and the leakage Q_L-PC (PistonGap): l_c = L_pc0 - stroke
  z_B0: 47.878 mm         # = R_A sin(beta) + sqrt(L_pi^2 - (R_B - R_A cos beta)^2): z' of the head
                          #   centre at inner dead centre, where the chamber holds V_dead (stroke 0)
  h_SJ: 10 um             # lit ~10 um: ball-joint gap
  D_sph: 9.2 mm           # 0.8 D_pi, as the SH7V55
  R_s: 4.6 mm             # = D_sph / 2
  r_rec: 1.7 mm           # scaled (3 mm x k)
  r_seat: 3.45 mm         # 0.75 R_s, as the SH7V55
  d_bore: 1.0 mm          # design: piston central bore
  L_bore: 0 mm            # not counted (recess at chamber pressure, as PistonSet assumes)
  h_CV: 12 um             # lit 10-20 um: block / valve-plate film (small unit: flatter face)
  # --- piston bodies -----------------------------------------------------------------------
  m_pi: 0.023 kg          # scaled (0.12 kg x k^3)
  I_pi: 2.8e-6 kg*m^2     # scaled (4.5e-5 kg m^2 x k^5)
  L_AG: 12.5 mm           # scaled (22 mm x k = 12.7)
  A_prf: 9.08 mm^2        # = pi r_rec^2 (Eq. 16)
  A_prm: 28.3 mm^2        # = pi (r_seat^2 - r_rec^2); static balancing factor 0.224
  f_pi_sh: 0.08           # lit 0.05-0.1 (Eq. 18), as the SH7V55
  f_pi_cb: 0.06           # lit 0.05-0.1 (Eq. 19)
  C_d: 1.0                # seed Eq. 20, order 1
  friction: true
  # --- shaft and bearings ------------------------------------------------------------------
  arrangement: O          # as the SH7V55 (seed Fig. 20)
  l_C1: -58 mm            # scaled (-100 mm x k)
  l_C2: -17 mm            # scaled (-30 mm x k)
  a_1: 9 mm               # scaled (15 mm x k = 8.6)
  a_2: 9 mm
  d_m1: 32 mm             # scaled (55 mm x k): a 25 x 40 mm bearing
  d_m2: 37 mm             # scaled (65 mm x k): a 25 x 50 mm bearing
  C_1: 30 kN              # scaled (80 kN x k^1.8 = 29.5)
  C_2: 45 kN              # scaled (120 kN x k^1.8 = 44)
  Y: 1.6                  # SKF, e = 0.37 series, as the SH7V55
  e: 0.37                 # SKF: e = 1.5 tan(alpha), contact angle alpha ~ 14 deg
  X: 0.4                  # SKF: radial factor for F_a / F_r > e
  m_sh: 0.6 kg            # scaled (3.0 kg x k^3 = 0.57)
  z_G: -35 mm             # scaled (-60 mm x k)
  J_sh: 1.3e-4 kg*m^2     # scaled (2e-3 kg m^2 x k^5)
  M_ss0: 0.15 N*m         # lit: lip seal on a 20-25 mm shaft
  f_roll: 1.0             # SKF model factor
  mu_sl: 0.002            # SKF model sliding friction, EHL
  # --- cylinder block -----------------------------------------------------------------------
  h2_assumption: plane    # appendix A.1
  D_cb: 55 mm             # R_B + D_pi/2 = 23.8 mm + 3.7 mm wall
  R_1: 12 mm              # scaled sealing face (21, 23.5, 32.5, 35 mm x k)
  R_2: 13.5 mm
  R_3: 18.7 mm
  R_4: 20.2 mm
  a_open: 2.9 mm          # scaled (5 mm x k): opening area 24 mm^2 ~ the 26 mm^2 kidney area
  R_sph: 57.5 mm          # = L_OM + L_cb (sphere centred at O)
  R_contact: 20.2 mm      # = R_4
  m_cb: 0.57 kg           # scaled (3.0 kg x k^3)
  F_pre: 330 N            # scaled (1000 N x k^2)
  k_sp: 5.75e+4 N/m       # scaled (1e5 N/m x k)
  h_ca: 3 mm              # scaled (5 mm x k = 2.9)
  f_cb_vp: 0.0            # seed calibration unknown f_(cb-vp): mixed friction of the sealing
                          #   face on the plate's axial force (0: the film alone, Eq. 32)
  # --- valve plate (fixed) --------------------------------------------------------------------
  L_vp: 57.5 mm           # = L_OM + L_cb
  t_vp: 9 mm              # scaled (15 mm x k = 8.6)
  R_vp: 32 mm             # scaled (55 mm x k = 31.6)
  d_port: 10 mm           # design: 11.6 L/min at 1000 rpm (35 L/min at 3000 rpm: 7.4 m/s)
  d_seal: 14 mm           # scaled (24 mm x k = 13.8)
  R_port: 16.1 mm         # (R_2 + R_3) / 2
  m_vp: 0.28 kg           # scaled (1.5 kg x k^3)
  z_G_vp: 62 mm           # = L_vp + t_vp / 2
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
    type: bentaxis.ValvePlateFixed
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
  - [pgap.b, bjgap.b, gap_A.b, gap_B.b, chambers.housing, meter_case.a, pistons.case, block.case, plate.case]
  # one speed node for every rotating body; the shaft's flange is the exposed port
  - [shaft.drive, pistons.drive, block.drive, chambers.shaft]
  # bodies (docs/bentaxis-mechanics.md)
  - [shaft.A, pistons.A]
  - [pistons.B, block.B]
  - [block.O, shaft.O]
  - [block.vp, plate.cb]
  - [plate.beta, pistons.beta, chambers.beta, shaft.beta, block.beta]

ports:
  A: meter_A.a
  B: meter_B.a
  case: meter_case.b
  shaft: shaft.flange
  beta: plate.beta        # the bent-axis angle (signal, rad)
