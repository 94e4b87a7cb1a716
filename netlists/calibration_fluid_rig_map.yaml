# Rig spec (docs/rig.md, hydrospice.analysis.rigspec) of the calibration rig calibration_fluid_rig.yaml: which
# parameters set the operating point and which outputs give the efficiencies. Used by the
# calibration problems calibration_fluid_*.yaml (rig: {map: calibration_fluid_rig_map.yaml})
# and by `hydrospice map netlists/calibration_fluid_rig.yaml`.
#
# Motor, port B high; the dynamometer prescribes the speed, so the shaft torque dyno.tau
# includes the lumped friction fric (T_c, d) - which changes no fluid state.
netlist: calibration_fluid_rig.yaml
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
    Q_low: -unit.meter_A.mass          # out of the unit at A
    Q_drain: unit.meter_case.mass      # out of the case port
    torque: -dyno.tau                  # shaft torque delivered to the dynamometer (with friction)
    p_high_port: unit.vol_B.p          # efficiencies with dp at the unit's ports
    p_low_port: unit.vol_A.p
  meters: {Q_high: B, Q_low: A, Q_drain: case}   # the unit's ports the flows are metered at
  losses: none
  grid:
    speed: [500, 1000, 1500, 2000]
    dp: [50, 100, 150, 200]
    displacement: [0.5, 0.75, 1.0]
  periodic: {period: revolution, tol: 1.0e-5, n_per_period: 144, rtol: 1.0e-8, atol: 1.0e-8}
