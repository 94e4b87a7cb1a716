"""Ideal pressure and flow sources, and the tank."""
from hydrospice.components import Component, Param
from hydrospice.ports import Hydraulic


class PressureSource(Component, type_name="hydraulic.PressureSource"):
    """Imposes the pressure p at port a (absorbs or delivers any flow)."""
    a = Hydraulic()
    p = Param("Pa", 1e5, "imposed absolute pressure", min=0)

    def equations(self, m):
        m.eq(self.a.p, self.p, "pressure")
        m.output("Q", -self.a.m / self.fluid.rho(self.p), "m^3/s",
                 "volumetric flow delivered into the circuit")


class Tank(PressureSource, type_name="hydraulic.Tank"):
    """Reservoir at constant pressure (default atmospheric)."""


class FlowSource(Component, type_name="hydraulic.FlowSource"):
    """Imposes the volumetric flow Q (at the fluid's density at port pressure) out of port a."""
    a = Hydraulic()
    Q = Param("m^3/s", 1e-4, "imposed volumetric flow into the circuit")

    def equations(self, m):
        m.eq(-self.a.m, self.fluid.rho(self.a.p) * self.Q, "flow")
