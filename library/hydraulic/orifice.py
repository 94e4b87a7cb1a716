"""Fixed orifice: the seed's Eq. (3) flow-number law between ports a and b.

Theory: ``hydrospice.library.laws.orifice_mass_flow`` (Amesim's tanh transition from the
laminar to the turbulent regime at the critical flow number lambda_crit). Works for any
port width: a width-n orifice is n orifices in parallel branches.
"""
from hydrospice.components import Component, Param
from hydrospice.library.laws import orifice_mass_flow, volumetric_flow
from hydrospice.ports import Hydraulic


class Orifice(Component, type_name="hydraulic.Orifice"):
    """Orifice of area A (Eq. 3): m = rho_u Cq_max tanh(2 lambda/lambda_crit) A sqrt(2|dp|/rho_u)."""
    n = Param("1", 1, "width (number of parallel orifices)", structural=True, min=1)
    a = Hydraulic("n", doc="inlet (positive flow a -> b)")
    b = Hydraulic("n", doc="outlet")
    A = Param("m^2", 1e-5, "opening area", min=0)
    Cq_max = Param("1", 0.7, "maximum flow coefficient", min=0, max=1)
    lambda_crit = Param("1", 1000.0, "critical flow number", min=1e-6)

    def equations(self, m):
        mdot = orifice_mass_flow(self.fluid, self.a.p, self.b.p, self.A, self.Cq_max,
                                 self.lambda_crit)
        m.eq(self.a.m, mdot, "flow")
        m.eq(self.a.m + self.b.m, 0, "mass")
        m.output("Q", volumetric_flow(self.fluid, mdot, self.fluid.rho(self.a.p)), "m^3/s",
                 "volumetric flow a -> b at reference density")
