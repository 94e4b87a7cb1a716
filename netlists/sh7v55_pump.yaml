# The SH7V55-like bent-axis unit (FULL hydro-mechanical model, fixed plate:
# netlists/sh7v55_unit_fixed.yaml) as a drop-in for hydraulic.IdealPumpMotor: the same port
# names and senses (a suction, b delivery, shaft, for a shaft turning in +phi), plus the
# unit's case drain, which the ideal pump does not have. So a standard-library circuit
# swaps its ideal pump for the full unit with ONE line, e.g. in pump_relief_load.yaml:
#
#   pump: {type: subcircuit, netlist: "hydrospice:sh7v55_pump.yaml", parameters: {beta: 7.97 deg}, connect: {case: tank.a}}
#
# (tests/test_circuits_full_unit.py does exactly that). Inside, a -> unit.B and b -> unit.A:
# the unit turning in +phi pumps from B to A (a motor with B high turns in +phi). beta sets
# the displacement V_g = 61 cm^3 sin(beta) / sin(25 deg) (7.97 deg: 20 cm^3/rev); the unit's
# power balance closes at every displacement (docs/bentaxis-mechanics.md).
description: SH7V55-like full bent-axis unit as a drop-in pump (ports a, b, shaft like hydraulic.IdealPumpMotor, plus case)

parameters:
  beta: 25 deg            # displacement angle (the unit's beta)
  p0: 1 bar               # initial pressures of the unit's volumes

components:
  unit: {type: subcircuit, netlist: sh7v55_unit_fixed.yaml, parameters: {beta: $beta, p0_A: $p0, p0_B: $p0, p0_chambers: $p0}}

ports:
  a: unit.B
  b: unit.A
  shaft: unit.shaft
  case: unit.case
