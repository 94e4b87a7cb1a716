# Operating map of the SH7V55-like hydro-mechanical motor on the seed's Fig. 14 rig
# (sh7v55_motor_rig.yaml): `hydrospice map netlists/sh7v55_motor_rig.yaml`.
#
# Motor, port B high: the supply sets p_B = p_tank + dp, the dynamometer the speed, the
# plate's bent-axis angle beta0 the displacement (x = sin(beta0) / sin(25 deg)). The torque is
# the one on the dynamometer (the pistons, block, shaft and bearings with their friction
# in between), so eta_hm holds the mechanical losses; the block's losses (P_loss) and the
# gaps' leakages are reported one by one (losses: auto).
netlist: sh7v55_motor_rig.yaml
map:
  mode: motor
  speed: dyno.w0
  p_high: supply.p
  p_low: tank.p
  displacement: {param: unit.plate.beta0, law: sin, max: 25 deg}
  follow:
    hose_B.p0: p_high
    hose_A.p0: p_low
  outputs:
    Q_high: unit.meter_B.mass          # into the unit at B (high pressure)
    Q_low: -unit.meter_A.mass          # out of the unit at A
    Q_drain: unit.meter_case.mass      # out of the case port
    torque: dyno.flange.tau            # on the dynamometer (> 0: motor)
    p_high_port: unit.vol_B.p          # efficiencies with dp at the unit's ports (ISO 4409:
    p_low_port: unit.vol_A.p           #   measured next to the unit, not at the sources)
  meters: {Q_high: B, Q_low: A, Q_drain: case}   # the unit's ports the flows are metered at
  losses: auto
  ripple: {torque: dyno.flange.tau, flow: unit.meter_B.Q}
  grid:
    speed: [250, 500, 750, 1000, 1500, 2000]
    dp: [25, 50, 100, 150, 200, 225]
    displacement: [0.25, 0.5, 0.75, 1.0]
  # jit: C-compiled integrator, kept in the on-disk cache (solver.integrate.make_integrator):
  # ~4 s of gcc once per machine and model structure, then 0.03 s to load per worker.
  # rtol 1e-8: at 1e-7 the near-zero torque of 25 % / 25 bar / 2000 rpm needs 31 periods.
  # settle 0.15 (about one pitch, 54 of the 360 output steps) before the counted periods:
  # the hoses' transient after a warm start dies in it, so 2 periods converge instead of 3
  # (the means agree with the 3-period answer to 1e-7, the traces are rotated onto the same
  # phase: analysis.periodic.PeriodicRunner.run).
  periodic: {period: revolution, tol: 1.0e-5, n_per_period: 360, rtol: 1.0e-8, atol: 1.0e-8,
             jit: true, settle: 0.15}
