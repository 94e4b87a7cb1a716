"""The n_p displacement chambers of a bent-axis unit, one vectorised component.

Kinematics (the seed's Eq. 12 in the form of benchmark B1; one home:
``laws.bent_axis_stroke``). Piston i (i = 0 .. n_p-1) sits at the angle

    phi_i = phi + 2 pi i / n_p + theta_0,          phi = shaft angle (Rotary port ``shaft``)

with phi_i = 0 at inner dead centre (smallest volume). Its stroke from inner dead centre and
its chamber volume are

    x_i = R_A (1 - cos phi_i) sin beta,    V_i = V_dead + A_pi x_i,    A_pi = pi D_pi^2 / 4.

dV_i/dt is ``m.der(V_i)``: the exact chain rule over phi (der(phi) = w, written once by the
rotary connection) and, for ``bentaxis.VariableChamberSet``, over beta(t) (a signal), so
dV/dt = A_pi R_A [sin(phi_i) sin(beta) w + (1 - cos phi_i) cos(beta) dbeta/dt].
(The seed writes Eq. 12 with -R_a (1 - cos) sin(beta) for its negative beta of Fig. 2; here
beta > 0 is the magnitude of the bent-axis angle, which gives the same volumes.)

``kinematics: stroke`` (the full hydro-mechanical unit): x_i comes from the signal input
``stroke_in`` instead, the strokes of ``bentaxis.PistonSet`` along the bore axes, so the
chambers and the piston bodies share one kinematics and the fluid's work
sum (p_i - p_case) dV_i/dt is exactly the power of the head forces (tests/test_full_unit.py).
(With ``state: mass`` the initial masses are then solved at t0 so that every chamber starts
at p0 with the pistons' volume: initial equations, solver/init.py.)

Pressure build-up (Eq. 1 with the density law Eq. 2), mass-conserving form per chamber:

    d(rho(p_i) V_i)/dt = m_A,i + m_B,i + m_case,i        (mass flows INTO the chamber)

with p_i the pressure at the three width-n_p ports ``A``, ``B`` (toward the valve plate) and
``case`` (the leak paths toward the case: piston/bore and ball-joint gaps). Written on
rho V, it holds for any density law of the fluid (no separate "dp/dt = B/V (...)" with a B
that might disagree with rho(p)); how exactly the stored mass is kept depends on the
integrated variable:

Integrated variable (``state``). ``pressure`` (default): der(rho(p_i) V_i) expands by the
chain rule to (rho/B) V dp_i/dt + rho dV_i/dt, the pressures are the states and the model
is an ODE (CVODES). The mass rho(p_i) V_i is then kept to the tolerance on p_i, i.e. to a
relative accuracy ~ (rtol p + atol_p) / B(p): excellent for a liquid (B ~ 1e9 Pa), poor in
cavitation, where B(p) ~ p drops to a few hundred Pa with ``fluid.MineralOil`` (1 Pa of
error is 0.5 % of the mass). ``mass``: the chamber masses m_i are the states,
dm_i/dt = sum of mass flows (a linear invariant: a closed chamber keeps its mass to
round-off, and the BDF conserves the total mass exchanged), and p_i solves
rho(p_i) V_i = m_i, an implicit equation per chamber (a DAE, IDAS). Use it for pumps that
cavitate. Its initial masses are rho(p0) V_i at the start angle of this component's
``shaft.phi`` (default 0: phase the pistons with theta_0, not with the drive's start angle).

Torque and power (sign convention)
----------------------------------
The pistons' back faces see the case pressure p_case (scalar port ``housing``). The kinematic
torque that the fluid exerts on the shaft, in the direction of positive phi, is

    M_kin = sum_i (p_i - p_case) dV_i/dphi = sum_i (p_i - p_case) A_pi R_A sin(beta) sin(phi_i).

The Rotary port's ``tau`` is, as for every component, the torque acting INTO the component
through the flange, so the chamber set writes

    shaft.tau = -M_kin.

(``kinematic_torque: false`` writes shaft.tau = 0 instead, for the hydro-mechanical model in
which the piston bodies transmit the pressure forces to the shaft; M_kin stays an output.)

Power into the component through the shaft is tau w = -M_kin w. Motor mode (M_kin w > 0): the
unit delivers M_kin w to the load (tau w < 0, the load or dynamometer receives +M_kin).
Pump mode (M_kin w < 0): the drive puts power in. This holds for both directions of rotation.

Virtual-work identity (checked in tests/test_bentaxis_fluid.py): the fluid's work on the
pistons equals the mechanical power,

    sum_i (p_i - p_case) dV_i/dt = M_kin w + M_beta dbeta/dt,
    M_beta = sum_i (p_i - p_case) dV_i/dbeta
           = sum_i (p_i - p_case) A_pi R_A (1 - cos phi_i) cos(beta)

(M_beta: the fluid's moment about the tilting axis, work on the displacement mechanism; zero
work for a fixed plate). The case fluid is displaced by the pistons: the component delivers the
mass rho(p_case) d(sum_i V_i)/dt into the ``housing`` node (zero for a fixed plate and
n_p >= 2, as sum_i sin(phi_i) = 0; non-zero while beta changes), so power and mass balance
hold at the case as well.

Variables p (chamber pressures), mass (rho(p_i) V_i). Outputs: V, dV (= dV/dt), x (stroke),
M_kin, M_beta (variable plate), P_fluid = sum (p_i - p_case) dV_i/dt,
P_shaft = M_kin w; integrals int_M_kin (N m s, mean torque over a window by differences) and
W_shaft (J). Signal outputs ``angle`` (phi_i) and ``stroke`` (x_i) feed the valve plate and
the piston gaps, so the phasing is defined in one place.
"""
from __future__ import annotations

import math

import casadi as ca

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import bent_axis_stroke, piston_angles
from hydrospice.ports import Hydraulic, Rotary, SignalIn, SignalOut
from hydrospice.ports.errors import ParameterError

from .geometry import SH7V55_GEOMETRY as GEOM


class _Chambers(Component):
    """Common part of ChamberSet and VariableChamberSet (everything but where beta comes from)."""
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    A = Hydraulic("n_p", doc="chamber side of the valve plate's port-A openings")
    B = Hydraulic("n_p", doc="chamber side of the valve plate's port-B openings")
    case = Hydraulic("n_p", optional=True, doc="chamber side of the leak paths to the case")
    housing = Hydraulic(doc="case volume behind the pistons: p_case of M_kin, displaced mass")
    shaft = Rotary(doc="shaft (cylinder block) angle phi and speed w; tau = -M_kin")
    angle = SignalOut("rad", width="n_p", optional=True,
                      doc="piston angles phi_i (0 at inner dead centre)")
    stroke = SignalOut("m", width="n_p", optional=True,
                       doc="piston strokes x_i from inner dead centre")
    stroke_in = SignalIn("m", width="n_p", default=0.0,
                         doc="strokes from a mechanical piston model (kinematics: stroke; "
                         "PistonSet.stroke); must be connected in that mode")
    D_pi = Param("m", GEOM.D_pi, "piston diameter", min=1e-6)
    R_A = Param("m", GEOM.R_A, "pitch radius of the piston ball joints", min=1e-6)
    V_dead = Param("m^3", GEOM.V_dead, "chamber volume at inner dead centre", min=1e-12)
    theta_0 = Param("rad", 0.0, "angle of piston 0 at shaft angle 0")
    p0 = Param("Pa", 1e5, "initial pressure of every chamber")
    kinematic_torque = Param("1", True, "put -M_kin on the shaft (fluid-only model); false "
                             "when a mechanical piston model carries the pressure forces",
                             structural=True)
    kinematics = Param("1", "eq12", "chamber volumes from Eq. 12 (eq12) or from the strokes "
                       "of a mechanical piston model at stroke_in (stroke: the same kinematics "
                       "as the piston bodies, energy-consistent)", structural=True,
                       choices=("eq12", "stroke"))
    state = Param("1", "pressure", "integrated variable: pressure (ODE, fast) or mass "
                  "(DAE, mass-exact, for cavitation)", structural=True,
                  choices=("pressure", "mass"))
    p = Var("Pa", "p0", "chamber pressures", width="n_p", nominal=1e6)
    mass = Var("kg", 0.0, "fluid mass in each chamber, rho(p_i) V_i", width="n_p",
               nominal=1e-2)

    def beta_expr(self):
        raise NotImplementedError

    def validate(self):
        if self.values["kinematics"] == "stroke" and self.values["kinematic_torque"]:
            raise ParameterError("kinematics: stroke takes the volumes from a mechanical "
                                 "piston model, which carries the torque: set "
                                 "kinematic_torque: false", component=self.name,
                                 item="kinematic_torque")

    def bind(self, table, fluid=None):
        super().bind(table, fluid)
        if self.state == "mass" and fluid is not None:
            # the masses are the states: initial value rho(p0) V_i(0), V_i at the start angle
            # of this component's shaft.phi (default 0) and, for a variable plate, the start
            # value of its beta signal
            sym = lambda nm: table.vars[table.index[f"{self.name}.{nm}"]]  # noqa: E731
            phi0 = ca.SX(sym("shaft.phi").start)
            beta0 = ca.SX(sym("beta.u").start) if self.variable_beta else self.beta
            for k in range(self.n_p):
                suffix = f"[{k}]" if self.n_p > 1 else ""
                pv, mv = sym(f"p{suffix}"), sym(f"mass{suffix}")
                phi_k = phi0 + 2 * math.pi * k / self.n_p + self.theta_0
                V0 = self.V_dead + math.pi / 4 * self.D_pi ** 2 * bent_axis_stroke(
                    phi_k, self.R_A, beta0)
                mv.start = fluid.rho(ca.SX(pv.start)) * V0
                mv.fixed, pv.fixed = True, False
                if self.kinematics == "stroke":
                    # V(0) comes from the pistons: the masses are solved at t0 so that the
                    # chambers start at p0 (initial equations, solver/init.py)
                    mv.fixed, mv.init_free = False, True
                    pv.init_pin = True

    def equations(self, m):
        n = self.n_p
        beta = self.beta_expr()
        phi_i = piston_angles(self.shaft.phi, self.theta_0, n)   # (n, 1)
        A_pi = math.pi / 4 * self.D_pi ** 2
        if self.kinematics == "stroke":
            x = self.stroke_in.u
        else:
            x = bent_axis_stroke(phi_i, self.R_A, beta)
        V = self.V_dead + A_pi * x
        p_case = self.housing.p
        m.eq(self.A.p, self.p, "pA")
        m.eq(self.B.p, self.p, "pB")
        m.eq(self.case.p, self.p, "pcase")
        m_in = self.A.m + self.B.m + self.case.m
        if self.state == "pressure":
            # der() acts on rho(p_i) V_i: the pressures are the states (Eq. 1-2)
            m.eq(self.mass, self.fluid.rho(self.p) * V, "stored")
            m.eq(m.der(self.fluid.rho(self.p) * V), m_in, "mass")
        else:
            # the masses are the states; p_i solves rho(p_i) V_i = m_i (one Newton each)
            m.eq(self.fluid.rho(self.p) * V, self.mass, "stored")
            m.eq(m.der(self.mass), m_in, "mass")
        dV_dphi = ca.jacobian(V, self.shaft.phi)                 # exact partials of Eq. 12
        M_kin = ca.sum1((self.p - p_case) * dV_dphi)
        m.eq(self.shaft.tau, -M_kin if self.kinematic_torque else 0, "torque")
        m.eq(self.housing.m, -self.fluid.rho(p_case) * m.der(ca.sum1(V)), "displaced")
        m.eq(self.angle.u, phi_i, "angle")
        m.eq(self.stroke.u, x, "stroke")
        dV = m.der(V)
        w = self.shaft.w
        m.output("V", V, "m^3", "chamber volumes")
        m.output("dV", dV, "m^3/s", "chamber volume rates dV_i/dt")
        m.output("x", x, "m", "piston strokes from inner dead centre")
        m.output("M_kin", M_kin, "N*m", "kinematic torque of the fluid on the shaft (+phi)")
        m.output("P_fluid", ca.sum1((self.p - p_case) * dV), "W",
                 "work rate of the fluid on the pistons, sum (p_i - p_case) dV_i/dt")
        m.output("P_shaft", M_kin * w, "W", "mechanical power delivered to the shaft")
        m.integral("int_M_kin", M_kin, "N*m*s", "time integral of M_kin")
        m.integral("W_shaft", M_kin * w, "J", "work delivered to the shaft")
        if self.variable_beta and self.kinematics == "eq12":
            dV_dbeta = ca.jacobian(V, beta)
            M_beta = ca.sum1((self.p - p_case) * dV_dbeta)
            m.output("M_beta", M_beta, "N*m",
                     "fluid moment on the tilting mechanism, sum (p_i - p_case) dV_i/dbeta")
            m.output("P_beta", M_beta * m.der(beta), "W", "work rate on the tilting mechanism")

    variable_beta = False


class ChamberSet(_Chambers, type_name="bentaxis.ChamberSet"):
    """n_p piston chambers of a bent-axis unit with a fixed bent-axis angle beta (parameter).

    V_i = V_dead + A_pi R_A (1 - cos phi_i) sin beta, phi_i = phi + 2 pi i/n_p + theta_0;
    d(rho(p_i) V_i)/dt = sum of mass flows in (Eq. 1-2); shaft.tau = -M_kin,
    M_kin = sum (p_i - p_case) A_pi R_A sin(beta) sin(phi_i). See the module docstring.
    """
    beta = Param("rad", GEOM.beta_max, "bent-axis angle", min=-math.pi / 2,
                 max=math.pi / 2)

    def beta_expr(self):
        return self.beta


class VariableChamberSet(_Chambers, type_name="bentaxis.VariableChamberSet"):
    """The chamber set of a variable-displacement unit: beta(t) from the signal input ``beta``
    (rad). dV/dt includes the dbeta/dt term exactly (m.der); the moment on the tilting
    mechanism M_beta = sum (p_i - p_case) dV_i/dbeta is an output. Otherwise as
    ``bentaxis.ChamberSet``."""
    beta = SignalIn("rad", doc="bent-axis angle beta(t)")
    variable_beta = True

    def beta_expr(self):
        return self.beta.u
