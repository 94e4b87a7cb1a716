"""Rigid rotating body: mechanical.Inertia.

Theory. A rigid body turning about a fixed axis with moment of inertia J has one angle phi
and one speed w = dphi/dt. Both flanges are the same rigid shaft end, so
phi_a = phi_b = phi, and Euler's law for the axis is

    J dw/dt = tau_a + tau_b

with tau_a, tau_b the torques acting on the body through its flanges (through variables are
positive *into* the component). The kinematic relation w = der(phi) is not written here: the
rotary connection set of flange a writes it once (ports.domains.ROTARY identity), and the one
of flange b writes w_b = der(phi), which then only defines the speed seen at b.

The equalities phi_a = phi, phi_b = phi and w_a = w are written as *alias* equations
(``kind="connection"``): the structural analysis substitutes them, so a chain of shafts
joined flange to flange shares one angle symbol. Two inertias joined rigidly are then a
genuine index-2 system (two speeds for one angle); Pantelides' algorithm and the dummy
derivatives reduce it to one body of summed inertia.

Start values (as Modelica's ``fixed = false`` default): phi0 and w0 are the initial values
when phi and w are states, the usual free body. When the circuit imposes them (a speed
source on the shaft, a second inertia joined rigidly, which leaves one speed state for the
pair) the index reduction makes them algebraic and their values follow from the constraint;
their start values are then only guesses and are not checked.
"""
from hydrospice.components import Component, Param, Var
from hydrospice.ports import Rotary
from hydrospice.ports.errors import ParameterError


class Inertia(Component, type_name="mechanical.Inertia"):
    """Rotating mass J: phi_a = phi_b = phi, J dw/dt = tau_a + tau_b (w = der(phi))."""
    a = Rotary(doc="flange a (shaft end)")
    b = Rotary(optional=True, doc="flange b (other shaft end; free if unconnected)")
    J = Param("kg*m^2", 1.0, "moment of inertia (> 0)", min=0)
    phi0 = Param("rad", 0.0, "initial angle")
    w0 = Param("rad/s", 0.0, "initial speed")
    phi = Var("rad", "phi0", "angle of the body", fixed=False)
    w = Var("rad/s", "w0", "angular speed of the body", fixed=False)

    def validate(self):
        if self.values["J"] <= 0:
            raise ParameterError("the moment of inertia must be positive", component=self.name,
                                 item="J")

    def equations(self, m):
        m.eq(self.a.phi, self.phi, "phi_a", kind="connection")
        m.eq(self.b.phi, self.phi, "phi_b", kind="connection")
        m.eq(self.a.w, self.w, "w_a", kind="connection")
        m.eq(self.J * m.der(self.w), self.a.tau + self.b.tau, "momentum")
        m.output("E_kin", 0.5 * self.J * self.w ** 2, "J", "kinetic energy")
