# A copy of the project's benchmark spec B1 (shared/benchmarks/B1-bent-axis-fluid.yaml, with its
# description B1-bent-axis-fluid.md), kept here so that a clone of the repository runs
# bench/b1_scipy_reference.py and bench/b1_bent_axis_fluid.py on its own.
# Benchmark B1 parameters, SI units (angles in degrees where noted).
n_pistons: 7
D_pi: 0.020            # m, piston diameter
R_A: 0.0328            # m, pitch radius of the ball joints
beta_deg: 25.0         # deg, bent-axis angle (geometric displacement ~61 cm^3/rev)
V_dead: 5.0e-6         # m^3, chamber volume at inner dead centre
n_rpm: 1000.0
p_supply: 201.0e+5      # Pa
p_tank: 1.0e+5          # Pa
p_case: 1.0e+5          # Pa
B: 1.5e+9               # Pa, bulk modulus
rho0: 850.0            # kg/m^3, density at p_ref = 0
mu: 0.030              # Pa s
Cq_max: 0.7
lambda_crit: 1000.0
V_port_B: 50.0e-6      # m^3
V_port_A: 50.0e-6      # m^3
line_B_area: 80.0e-6   # m^2, supply line orifice
line_A_area: 80.0e-6   # m^2, return line orifice
h_pc: 25.0e-6          # m, piston/bore radial clearance
L_pc: 0.025            # m, piston/bore gap length
h_cv: 20.0e-6          # m, block/valve-plate gap height
k_plate: 6.0           # dimensionless shape factor of the plate gap (conductance = k*h^3/(12 mu))
t_end: 0.30            # s (5 revolutions at 1000 rpm)
# valve-plate timing tables: phi in degrees, area in m^2, linear interpolation, periodic
area_B:
  phi:  [0.0, 10.0, 30.0, 150.0, 170.0, 360.0]
  area: [0.0, 0.0, 80.0e-6, 80.0e-6, 0.0, 0.0]
area_A:
  phi:  [0.0, 190.0, 210.0, 330.0, 350.0, 360.0]
  area: [0.0, 0.0, 80.0e-6, 80.0e-6, 0.0, 0.0]
