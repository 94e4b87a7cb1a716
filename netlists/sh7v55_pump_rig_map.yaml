# Operating map of the SH7V55-like hydro-mechanical unit as a PUMP on its test rig
# (sh7v55_pump_rig.yaml): `hydrospice map netlists/sh7v55_pump_rig.yaml`.
#
# Pump, port A high: the dynamometer drives the shaft in +phi at the map's speed, the unit
# sucks from the tank (p_low, 1 bar absolute) at B and delivers into the load (p_high =
# p_low + dp) at A; the plate's bent-axis angle beta0 sets the displacement
# (x = sin(beta0) / sin(25 deg)). Signs (hydrospice.analysis.maps, bentaxis/efficiency.py):
# Q_high is the flow OUT of the unit at its delivery port A (the PortMeter counts a -> b =
# into the unit, hence the "-"), Q_low the flow INTO it at the suction port B, Q_drain the
# flow out of the case; at periodic state Q_low = Q_high + Q_drain (mass / rho0). torque is
# the one the drive delivers to the shaft (dyno.tau = -dyno.flange.tau, > 0 for a pump), with
# the pistons, block, shaft and bearings and their friction in between, so
# eta_v = Q_high / Q_th, eta_hm = M_th / torque, eta_t = dp Q_high / (torque w); P_mech is the
# drive's power, P_hyd = dp Q_high the hydraulic power delivered, P_loss their difference.
# dp is the one at the unit's ports (p_high_port - p_low_port, cycle means: port A above the
# load by the delivery hose's drop, 0.2 bar at 61 L/min, port B below the tank by the
# suction hose's, 0.014 bar), as on the motor rig: the rig's lines are not the unit's. The
# block's and the bodies' losses (P_loss_*, powers) and the gaps' leakages (Q_loss_*) are
# reported one by one (losses: auto). (P_hyd counts the flow as mass / rho0, the volume at
# p_ref = 0: 0.5 % above the flow exergy the oil carries at 150 bar, so P_loss is below
# the unit's dissipation by that much; tests/test_pump_rig.py closes the exact balance.)
netlist: sh7v55_pump_rig.yaml
map:
  mode: pump
  speed: dyno.w0
  p_high: load.p
  p_low: tank.p
  displacement: {param: unit.plate.beta0, law: sin, max: 25 deg}
  # start values near the answer (cold starts of the map's chains): the delivery side at
  # p_high, the suction side at p_low, the chambers at p_high (as the rig's own start)
  follow:
    hose_A.p0: p_high
    unit.vol_A.p0: p_high
    unit.chambers.p0: p_high
    hose_B.p0: p_low
    unit.vol_B.p0: p_low
  outputs:
    Q_high: -unit.meter_A.mass         # out of the unit at A (delivery, high pressure)
    Q_low: unit.meter_B.mass           # into the unit at B (suction)
    Q_drain: unit.meter_case.mass      # out of the case port
    torque: dyno.tau                   # delivered by the drive to the shaft (> 0: pump)
    p_high_port: unit.vol_A.p          # efficiencies with dp at the unit's ports (ISO 4409:
    p_low_port: unit.vol_B.p           #   measured next to the unit, not at the sources)
  meters: {Q_high: A, Q_low: B, Q_drain: case}   # the unit's ports the flows are metered at
  losses: auto
  ripple: {torque: dyno.tau, flow: -unit.meter_A.Q}
  grid:
    speed: [250, 500, 750, 1000, 1500, 2000]
    dp: [25, 50, 100, 150, 200, 225]
    displacement: [0.25, 0.5, 0.75, 1.0]
  # the motor map's settings (sh7v55_motor_rig_map.yaml): JIT-compiled integrator from the
  # on-disk cache, rtol 1e-8 (cycle means to ~1e-7), settle 0.15 of a revolution (about one
  # pitch) before the counted periods, so a warm-started point converges in 2 periods
  periodic: {period: revolution, tol: 1.0e-5, n_per_period: 360, rtol: 1.0e-8, atol: 1.0e-8,
             jit: true, settle: 0.15}
