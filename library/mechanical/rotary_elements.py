"""Massless rotary couplings between two flanges a and b: spring, damper, friction.

All three transmit one torque: the torque acting on the element through flange a is
tau_a = tau(.), and tau_a + tau_b = 0 (no inertia). With the relative motion of a against b,
phi_rel = phi_a - phi_b and w_rel = w_a - w_b,

* ``RotarySpring``:   tau = c (phi_rel - phi_rel0)           (linear torsion spring)
* ``RotaryDamper``:   tau = d w_rel                          (viscous damper)
* ``RotaryFriction``: tau = T_c tanh(w_rel / w_s) + d w_rel  (Coulomb + viscous)

A positive tau is the torque the element takes from flange a; the body connected at a feels
-tau (the element brakes a when a turns faster than b). To act against the ground, connect b
to a ``mechanical.FixedRotary``.

Friction regularisation: the Coulomb law tau = T_c sign(w_rel) is set-valued at w_rel = 0
(stiction). It is replaced by the smooth T_c tanh(w_rel / w_s), exact to within
T_c (1 - tanh(3)) = 0.5 % for |w_rel| > 3 w_s; below, the element acts like a very stiff
viscous damper of slope T_c / w_s, so a body under a torque below T_c creeps at
w ~ w_s * artanh(T / T_c) instead of sticking. Pick w_s well below the speeds of interest;
a small w_s makes the model stiff (the BDF handles it, with short steps at reversals).
The law is ``laws.friction_torque`` (also the shaft seals' law).
"""
from hydrospice.components import Component, Param
from hydrospice.library.laws import friction_torque
from hydrospice.ports import Rotary


class RotarySpring(Component, type_name="mechanical.RotarySpring"):
    """Torsion spring: tau_a = c (phi_a - phi_b - phi_rel0) = -tau_b."""
    a = Rotary()
    b = Rotary()
    c = Param("N*m/rad", 1e3, "torsional stiffness", min=0)
    phi_rel0 = Param("rad", 0.0, "unloaded relative angle phi_a - phi_b")

    def equations(self, m):
        tau = self.c * (self.a.phi - self.b.phi - self.phi_rel0)
        m.eq(self.a.tau, tau, "spring")
        m.eq(self.a.tau + self.b.tau, 0, "balance")
        m.output("tau", tau, "N*m", "spring torque (taken from a)")


class RotaryDamper(Component, type_name="mechanical.RotaryDamper"):
    """Viscous damper: tau_a = d (w_a - w_b) = -tau_b."""
    a = Rotary()
    b = Rotary()
    d = Param("N*m*s/rad", 1.0, "viscous damping coefficient", min=0)

    def equations(self, m):
        tau = self.d * (self.a.w - self.b.w)
        m.eq(self.a.tau, tau, "damper")
        m.eq(self.a.tau + self.b.tau, 0, "balance")
        m.output("tau", tau, "N*m", "damping torque (taken from a)")
        m.output("P_loss", tau * (self.a.w - self.b.w), "W", "dissipated power")


class RotaryFriction(Component, type_name="mechanical.RotaryFriction"):
    """Coulomb + viscous friction, tanh-regularised: tau_a = T_c tanh(w_rel/w_s) + d w_rel."""
    a = Rotary()
    b = Rotary()
    T_c = Param("N*m", 1.0, "Coulomb (sliding) friction torque", min=0)
    d = Param("N*m*s/rad", 0.0, "viscous friction coefficient", min=0)
    w_s = Param("rad/s", 0.01, "regularisation speed of the tanh", min=1e-12)

    def equations(self, m):
        w_rel = self.a.w - self.b.w
        tau = friction_torque(self.T_c, self.d, w_rel, self.w_s)
        m.eq(self.a.tau, tau, "friction")
        m.eq(self.a.tau + self.b.tau, 0, "balance")
        m.output("tau", tau, "N*m", "friction torque (taken from a)")
        m.output("P_loss", tau * w_rel, "W", "dissipated power")
