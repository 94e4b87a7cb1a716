"""Ideal hydrostatic displacement unit (pump / motor), no losses.

Shaft ``shaft`` (Rotary: angle phi, speed w, torque tau INTO the component through the
shaft), hydraulic ports ``a`` and ``b`` (mass flow positive INTO the component), displacement
D [m^3/rad] scaled by the signal ``frac`` (fractional displacement, -1..1 for an
over-centre unit; default 1 when unconnected):

    Q   = D frac w                       volumetric displacement flow a -> b through the unit
    m_a = rho_in Q,   m_a + m_b = 0      mass form, rho_in = rho(p_a) if Q >= 0 else rho(p_b)
    tau = D frac (p_b - p_a)             torque into the unit through the shaft

Sign conventions (all quantities in the port directions of the framework):
* pump mode: the shaft drives (w > 0, tau > 0: mechanical power tau w flows in), fluid is
  drawn in at a (m_a > 0) and delivered at b (m_b < 0) against p_b > p_a;
* motor mode: flow enters at the high-pressure port and the unit delivers power to the
  shaft (tau w < 0), e.g. p_a > p_b with w > 0.
Power balance (ideal, exact): tau w = D frac w (p_b - p_a) = (p_b - p_a) Q, the hydraulic
power p_b Q_out - p_a Q_in with Q the volumetric flow at inlet conditions m_a / rho_in.
The mass form conserves mass exactly (the same mass leaves as enters); the density change
between inlet and outlet of a real unit (compression flow) is not modelled. Textbook ideal
unit: Merritt, Hydraulic Control Systems (1967), ch. 7; Ivantysyn & Ivantysynova (2001),
ch. 2; Amesim's PU001/MO001.
"""
import math

from hydrospice.components import Component, Param
from hydrospice.library.laws import upstream
from hydrospice.ports import Hydraulic, Rotary, SignalIn


class IdealPumpMotor(Component, type_name="hydraulic.IdealPumpMotor"):
    """Ideal pump/motor: Q = D frac w (a -> b), tau = D frac (p_b - p_a); tau w = (p_b - p_a) Q."""
    a = Hydraulic(doc="suction port in pump mode (flow enters here for D frac w > 0)")
    b = Hydraulic(doc="delivery port in pump mode")
    shaft = Rotary(doc="drive shaft (torque into the unit)")
    frac = SignalIn("1", default=1.0, doc="fractional displacement (default 1)")
    D = Param("m^3/rad", 1e-5 / (2 * math.pi), "displacement per radian", min=0)

    def equations(self, m):
        Dx = self.D * self.frac.u
        Q = Dx * self.shaft.w
        rho_in = upstream(Q, self.fluid.rho(self.a.p), self.fluid.rho(self.b.p))
        m.eq(self.a.m, rho_in * Q, "flow")
        m.eq(self.a.m + self.b.m, 0, "mass")
        m.eq(self.shaft.tau, Dx * (self.b.p - self.a.p), "torque")
        m.output("Q", Q, "m^3/s", "displacement flow a -> b (inlet conditions)")
        m.output("P_shaft", self.shaft.tau * self.shaft.w, "W", "mechanical power into the shaft")
