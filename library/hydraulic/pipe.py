"""Lumped hydraulic pipe (one cell, Amesim HL000/HL030-like).

The pipe of length L and inner diameter d is split into two half-volumes at its ends (the
capacities, states p_a and p_b, mass-conserving like ``hydraulic.Volume``,
d(rho(p) V/2)/dt = sum of mass flows in, V = pi d^2 L / 4) joined by one flow element
carrying the mass flow mdot (a -> b):

* ``inertia: true`` (default): the fluid column's momentum, with mdot a state:

      (L / A) d(mdot)/dt = p_a - p_b - dp_f(mdot),   A = pi d^2 / 4,

  i.e. the hydraulic inertance L_h = rho L / A for the volumetric flow Q = mdot / rho
  (rho taken constant along the column; convective terms neglected) and the laminar
  Hagen-Poiseuille friction dp_f = R Q, R = 128 mu L / (pi d^4)
  (``laws.laminar_pressure_drop`` with ``laws.poiseuille_pipe_K``). With the end
  capacities C = V / (2 B) this is the LC line of lumped transmission-line models: a pipe
  closed by volumes rings at omega^2 = (1/C_a + 1/C_b) / L_h (e.g. Merritt, Hydraulic Control
  Systems, 1967, ch. 4; Watton, Fundamentals of Fluid Power Control, 2009, ch. 2).
* ``inertia: false``: no inertance, mdot = laminar Hagen-Poiseuille flow between the two
  half-volumes (``laws.laminar_mass_flow``).

Turbulent friction and frequency-dependent friction are not modelled (laminar flow is the
small-pipe, high-viscosity case; for Re > ~2300 the friction is underestimated). Because the
ends are capacities, a pipe end must not be tied to an imposed pressure (a
``hydraulic.PressureSource``) without a resistance in between, as in Amesim.
"""
import math

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import (laminar_mass_flow, laminar_pressure_drop,
                                     poiseuille_pipe_K, volumetric_flow)
from hydrospice.ports import Hydraulic


class Pipe(Component, type_name="hydraulic.Pipe"):
    """Lumped pipe: half-volumes at both ends, laminar friction and (optional) inertance."""
    a = Hydraulic(doc="end a (positive flow a -> b inside the pipe)")
    b = Hydraulic(doc="end b")
    L = Param("m", 1.0, "length", min=1e-6)
    d = Param("m", 0.01, "inner diameter", min=1e-6)
    inertia = Param("1", True, "include the fluid inertance (flow rate becomes a state)",
                    structural=True)
    p0 = Param("Pa", 1e5, "initial pressure at both ends")
    p_a = Var("Pa", "p0", "pressure of the half-volume at end a", nominal=1e6)
    p_b = Var("Pa", "p0", "pressure of the half-volume at end b", nominal=1e6)
    mdot = Var("kg/s", 0.0, "mass flow a -> b through the pipe", nominal=0.1)

    def equations(self, m):
        f = self.fluid
        A = math.pi * self.d ** 2 / 4
        V_half = A * self.L / 2
        K = poiseuille_pipe_K(self.d, self.L)
        m.eq(self.a.p, self.p_a, "port_a")
        m.eq(self.b.p, self.p_b, "port_b")
        m.eq(m.der(f.rho(self.p_a) * V_half), self.a.m - self.mdot, "mass_a")
        m.eq(m.der(f.rho(self.p_b) * V_half), self.b.m + self.mdot, "mass_b")
        if self.inertia:
            m.eq(self.L / A * m.der(self.mdot),
                 self.p_a - self.p_b - laminar_pressure_drop(f, self.p_a, self.p_b, self.mdot, K),
                 "momentum")
        else:
            m.eq(self.mdot, laminar_mass_flow(f, self.p_a, self.p_b, K), "friction")
        m.output("Q", volumetric_flow(f, self.mdot, f.rho(self.p_a)), "m^3/s",
                 "volumetric flow a -> b")
