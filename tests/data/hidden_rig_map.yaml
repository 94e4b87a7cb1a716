# Rig spec of the diagnosis tests' rig (hidden_rig.yaml): which parameters set the operating
# point and which outputs are the unit's flows, torque and port pressures (analysis.rigspec).
# Motor with port B high; a pump point (or a negative speed) runs the same rig with port A
# high (analysis.rig.Rig.quadrant).
netlist: hidden_rig.yaml
map:
  mode: motor
  speed: dyno.w0
  p_high: src_B.p
  p_low: src_A.p
  displacement: {param: unit.chambers.beta, law: sin, max: 25 deg}
  follow:
    unit.vol_B.p0: p_high
    unit.chambers.p0: p_high
    unit.vol_A.p0: p_low
  outputs:
    Q_high: unit.meter_B.mass          # into the unit at B (high pressure)
    Q_low: -unit.meter_A.mass          # out of the unit at A (the meter counts inflow)
    Q_drain: unit.meter_case.mass      # out of the case port
    torque: -dyno.tau                  # shaft torque delivered to the dynamometer
    p_high_port: unit.vol_B.p          # efficiencies with dp at the unit's ports
    p_low_port: unit.vol_A.p
  meters: {Q_high: B, Q_low: A, Q_drain: case}
  losses: none
  # the fluid model is strictly n_p-symmetric: one piston pitch is a period. tol 1e-4 of the
  # theoretical values: 0.05 of the 0.2 % noise of the diagnosis data
  periodic: {period: pitch, tol: 1.0e-4, n_per_period: 24, rtol: 1.0e-6, atol: 1.0e-6,
             floor: 0.01}
