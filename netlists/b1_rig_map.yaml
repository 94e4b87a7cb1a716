# Operating map of benchmark B1's motor test rig (b1_bent_axis_fluid.yaml): which parameters
# set the operating point, and what to average. Used by `hydrospice map` (found beside the
# netlist: `hydrospice map netlists/b1_bent_axis_fluid.yaml`) and hydrospice.analysis.maps.
#
# Motor mode, port B high: the supply pressure source sets p_B = p_tank + dp, the dynamometer
# prescribes the speed, the bent-axis angle of the chamber set sets the displacement
# (x = sin(beta) / sin(25 deg)). The start pressures follow the point (short cold starts).
netlist: b1_bent_axis_fluid.yaml
map:
  mode: motor
  speed: dyno.w0
  p_high: supply.p
  p_low: tank.p
  displacement: {param: unit.chambers.beta, law: sin, max: 25 deg}
  follow:
    unit.vol_B.p0: p_high
    unit.chambers.p0: p_high
    unit.vol_A.p0: p_low
  outputs:
    Q_high: unit.meter_B.mass          # into the unit at B (high pressure)
    Q_low: -unit.meter_A.mass          # out of the unit at A (the meter counts inflow)
    Q_drain: unit.meter_case.mass      # out of the case port
    torque: unit.chambers.int_M_kin    # kinematic torque delivered to the shaft
    p_high_port: unit.vol_B.p          # efficiencies with dp at the unit's ports
    p_low_port: unit.vol_A.p
  meters: {Q_high: B, Q_low: A, Q_drain: case}   # the unit's ports the flows are metered at
  losses: auto                         # the gaps: unit.pgap/bjgap/gap_A/gap_B.mass
  ripple: {torque: unit.chambers.M_kin, flow: unit.meter_B.Q}
  grid:                                # the seed's map (Fig. 17/18)
    speed: [250, 500, 750, 1000, 1500, 2000]          # rpm
    dp: [25, 50, 100, 150, 200, 225]                   # bar
    displacement: [0.25, 0.5, 0.75, 1.0]
  periodic: {period: revolution, tol: 1.0e-5, n_per_period: 360, rtol: 1.0e-8, atol: 1.0e-8}
