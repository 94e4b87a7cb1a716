"""Small helpers shared by the hydraulic components (not physical laws: see ``laws.py``)."""


def reference_density(fluid):
    """The fluid's reference density rho0 when it has one (for reporting volumetric flows at
    reference conditions, as ``hydraulic.Orifice`` does), else None."""
    try:
        return fluid.rho0
    except AttributeError:
        return None


def volumetric(fluid, mdot, rho_local):
    """Volumetric flow for outputs: mdot / rho0 if the fluid has a reference density, else
    mdot / rho_local."""
    rho0 = reference_density(fluid)
    return mdot / (rho_local if rho0 is None else rho0)


def orifice_branch(m, comp, A, area_doc="opening area"):
    """Port equations of a two-port variable orifice a -> b of area A (the seed's Eq. 3,
    ``laws.orifice_mass_flow`` with the component's Cq_max, lambda_crit): the flow, mass
    conservation, and the outputs A and Q. Returns the mass flow a -> b."""
    from hydrospice.library.laws import orifice_mass_flow
    mdot = orifice_mass_flow(comp.fluid, comp.a.p, comp.b.p, A, comp.Cq_max, comp.lambda_crit)
    m.eq(comp.a.m, mdot, "flow")
    m.eq(comp.a.m + comp.b.m, 0, "mass")
    m.output("A", A, "m^2", area_doc)
    m.output("Q", volumetric(comp.fluid, mdot, comp.fluid.rho(comp.a.p)), "m^3/s",
             "volumetric flow a -> b")
    return mdot
