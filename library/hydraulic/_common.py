"""Port equations shared by the hydraulic components (the laws themselves: ``laws``)."""
from hydrospice.library.laws import orifice_mass_flow, volumetric_flow


def orifice_branch(m, comp, A, area_doc="opening area"):
    """Port equations of a two-port variable orifice a -> b of area A (the seed's Eq. 3,
    ``laws.orifice_mass_flow`` with the component's Cq_max, lambda_crit): the flow, mass
    conservation, and the outputs A and Q. Returns the mass flow a -> b."""
    mdot = orifice_mass_flow(comp.fluid, comp.a.p, comp.b.p, A, comp.Cq_max, comp.lambda_crit)
    m.eq(comp.a.m, mdot, "flow")
    m.eq(comp.a.m + comp.b.m, 0, "mass")
    m.output("A", A, "m^2", area_doc)
    m.output("Q", volumetric_flow(comp.fluid, mdot, comp.fluid.rho(comp.a.p)), "m^3/s",
             "volumetric flow a -> b")
    return mdot
