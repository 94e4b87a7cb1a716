"""Churning (drag) losses of the rotating group in the case oil, as torques taken from the
shaft node. Both act on eta_hm and grow with speed; neither depends on pressure.

* ``effects.PistonChurning``: the seed's Eq. 20 (``laws.piston_churning_moment``) for each of
  the n_p pistons: M = 1/2 C_d rho w |w| R_m^3 D_pi l, the drag of a cylinder of diameter
  D_pi and length l (the part outside the block) moving at the speed w R_m through the oil;
  the drag coefficient C_d is the free parameter (a cylinder in cross flow: ~1). The loss
  grows with w^2.
* ``effects.BlockChurning``: the seed's Eq. 33 (``laws.block_churning_moment``): the
  cylinder block (diameter D_cb, length L_cb) spinning in the case oil with the radial
  clearance h_ca to the casing, viscous (Couette-like) shear, M ~ 2 pi mu w R^3 L / h for
  h << R: grows linearly with speed and with the viscosity; h_ca is the free parameter.

The oil's density and viscosity are the fluid's at the case pressure p_case.
"""
from __future__ import annotations

from hydrospice.components import Component, Param
from hydrospice.library.bentaxis.geometry import SH7V55_GEOMETRY as GEOM
from hydrospice.library.laws import block_churning_moment, piston_churning_moment
from hydrospice.ports import Rotary

from ._common import torque_loss


class PistonChurning(Component, type_name="effects.PistonChurning"):
    """Churning of the n_p pistons in the case oil, Eq. 20: M = n_p C_d rho w|w| R_m^3 D l / 2."""
    flange = Rotary(doc="the shaft node (unit.shaft)")
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    C_d = Param("1", 0.0, "drag coefficient of a piston", min=0)
    R_m = Param("m", GEOM.R_A, "radius of the pistons' path", min=1e-6)
    D_pi = Param("m", GEOM.D_pi, "piston diameter", min=1e-6)
    l = Param("m", 0.030, "length of the piston outside the block (in the case oil)", min=0)
    p_case = Param("Pa", 1e5, "case pressure (oil density)", min=0)

    def equations(self, m):
        rho = self.fluid.rho(self.p_case)
        M = piston_churning_moment(self.C_d, rho, self.flange.w, self.R_m, self.D_pi, self.l)
        torque_loss(m, self.flange, -self.n_p * M)


class BlockChurning(Component, type_name="effects.BlockChurning"):
    """Churning of the cylinder block in the case oil, Eq. 33 (viscous shear across h_ca)."""
    flange = Rotary(doc="the shaft node (unit.shaft)")
    D_cb = Param("m", 0.090, "outer diameter of the cylinder block", min=1e-6)
    L_cb = Param("m", GEOM.L_cb, "length of the cylinder block", min=0)
    h_ca = Param("m", 0.02, "radial clearance block / casing", min=1e-7)
    p_case = Param("Pa", 1e5, "case pressure (oil viscosity)", min=0)

    def equations(self, m):
        mu = self.fluid.mu(self.p_case)
        M = block_churning_moment(mu, self.flange.w, self.D_cb, self.h_ca, self.L_cb)
        torque_loss(m, self.flange, -M)
