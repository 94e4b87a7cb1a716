"""End stops: mechanical.HardStop, a smooth penalty contact between a flange and the ground.

Theory. Free travel between x_min and x_max; beyond, the stop pushes back like a stiff
spring-damper (Kelvin-Voigt penalty contact, as Amesim's and Modelica's elasto-gap stops).
With the penetrations delta_lo = x_min - x and delta_hi = x - x_max, the force on the body
along +x is

    F = c p(delta_lo) - d v s(delta_lo)  -  [c p(delta_hi) + d v s(delta_hi)]

(``laws.penalty_stop_force``), where p(delta) = (delta + sqrt(delta^2 + eps^2)) / 2
(``laws.hyperbolic_pos``) is a smooth max(delta, 0) (C-infinity; p(0) = eps/2,
p = delta + eps^2/(4 delta) + ... in contact, p ~ eps^2 / (4 |delta|) in free travel, so the
stop exerts c eps^2/(4 |delta|) far from contact: negligible for a small eps) and
s(delta) = (1 + tanh(delta / eps)) / 2 (``laws.tanh_step``) a smooth step that switches the
damping on only in contact. (Not ``laws.end_stop_force``, the C1 stop of the valves and the
servo piston: that one is exactly zero in free travel.) The stop takes -F through its
flange: flange.f = -F. eps is a numerical regularisation length, small against the expected
penetration (~ m g / c for a resting body). Kelvin-Voigt damping can pull briefly at
separation (F < 0 while leaving); choose d below the critical 2 sqrt(c m) if that matters.
"""
from hydrospice.components import Component, Param
from hydrospice.library.laws import penalty_stop_force
from hydrospice.ports import Translational
from hydrospice.ports.errors import ParameterError


class HardStop(Component, type_name="mechanical.HardStop"):
    """Penalty end stops at x_min and x_max (stiffness c, damping d in contact)."""
    flange = Translational(doc="the guided body")
    x_min = Param("m", -1e3, "lower end of free travel")
    x_max = Param("m", 1e3, "upper end of free travel")
    c = Param("N/m", 1e8, "contact stiffness", min=0)
    d = Param("N*s/m", 1e3, "contact damping", min=0)
    eps = Param("m", 1e-7, "regularisation length of the contact", min=1e-15)

    def validate(self):
        if self.values["x_min"] >= self.values["x_max"]:
            raise ParameterError("x_min must be below x_max", component=self.name, item="x_min")

    def equations(self, m):
        F = penalty_stop_force(self.flange.x, self.flange.v, self.x_min, self.x_max, self.c,
                               self.d, self.eps)
        m.eq(self.flange.f, -F, "contact")
        m.output("F", F, "N", "contact force on the body along +x")
