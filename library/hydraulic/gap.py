"""Laminar gap (annular clearance, plate gap, capillary): linear pressure-flow law.

Theory: ``hydrospice.library.laws.laminar_mass_flow``, m = rho_u (K / mu_u) (p_a - p_b),
with the upstream density and viscosity from the fluid model. K = G mu [m^3] is the purely
geometric factor of the gap:

* ``geometry: K`` -- K given directly (identified from a leakage measurement, a data sheet
  leakage coefficient Q / dp times the viscosity of the test oil, ...);
* ``geometry: annular`` -- concentric annular gap of diameter D, radial clearance h and
  length L in the parallel-plate approximation (h << D), Hagen-Poiseuille between plates:
  K = pi D h^3 / (12 L) (``laws.annular_gap_K``; e.g. Merritt, Hydraulic Control Systems,
  1967, Eq. 3-52; Ivantysyn & Ivantysynova, Hydrostatic Pumps and Motors, 2001, ch. 6).
  An eccentricity e would multiply K by (1 + 1.5 (e/h)^2); not modelled.

Like Simcenter Amesim's laminar orifice / annular leakage submodels. Works for any port
width n (n parallel identical gaps).
"""
from hydrospice.components import Component, Param
from hydrospice.library.laws import annular_gap_K, laminar_mass_flow, volumetric_flow
from hydrospice.ports import Hydraulic
from hydrospice.ports.errors import ParameterError


class LaminarGap(Component, type_name="hydraulic.LaminarGap"):
    """Laminar gap, m = rho_u K / mu_u (p_a - p_b); K given or K = pi D h^3 / (12 L) (annular)."""
    n = Param("1", 1, "width (number of parallel gaps)", structural=True, min=1)
    geometry = Param("1", "K", "how K is given: 'K' directly, or 'annular' from D, h, L",
                     structural=True, choices=("K", "annular"))
    a = Hydraulic("n", doc="inlet (positive flow a -> b)")
    b = Hydraulic("n", doc="outlet")
    K = Param("m^3", 1e-15, "geometric factor G*mu = Q mu / dp (geometry: K)", min=0)
    D = Param("m", 0.02, "gap (bore) diameter (geometry: annular)", min=1e-9)
    h = Param("m", 10e-6, "radial clearance (geometry: annular)", min=1e-12)
    L = Param("m", 0.01, "gap length in the flow direction (geometry: annular)", min=1e-9)

    def validate(self):
        v = self.values
        if v["geometry"] == "annular" and not v["h"] < 0.1 * v["D"]:
            raise ParameterError(f"clearance h = {v['h']:g} m is not small against D = "
                                 f"{v['D']:g} m: the parallel-plate formula needs h << D",
                                 component=self.name, item="h")

    def conductance_times_mu(self):
        if self.geometry == "annular":
            return annular_gap_K(self.D, self.h, self.L)
        return self.K

    def equations(self, m):
        K = self.conductance_times_mu()
        mdot = laminar_mass_flow(self.fluid, self.a.p, self.b.p, K)
        m.eq(self.a.m, mdot, "flow")
        m.eq(self.a.m + self.b.m, 0, "mass")
        m.output("Q", volumetric_flow(self.fluid, mdot, self.fluid.rho(self.a.p)), "m^3/s",
                 "volumetric flow a -> b")
        m.output("K_eff", K + 0 * self.a.p, "m^3", "geometric factor in use")
