"""Friction losses on the shaft of a unit, as torques taken from the shaft node.

* ``effects.ShaftSealFriction``: radial lip seal, T = T0 tanh(w / w_s) + c_w w
  (``laws.friction_torque``): a constant part from the lip's radial load and a part that
  grows with the sliding speed. Acts on eta_hm; its relative weight grows with speed for the
  c_w part and falls with pressure (the theoretical torque grows with dp).
* ``effects.PressureLoadFriction``: Coulomb friction at the piston / bore contacts and the
  ball joints. The contact normal forces scale with the piston force dp A_pi, so the
  friction moment is a fraction c of the theoretical torque: T = c |dp| V_g / (2 pi)
  (``laws.pressure_load_friction_moment``; V_g = ``laws.geometric_displacement``). A loss of
  eta_hm that is independent of speed and pressure.
* ``effects.BearingFriction``: the two tapered roller bearings of the shaft loaded by the
  piston forces (``laws.bent_axis_bearing_loads``: F = n_p/2 |dp| A_pi, axial F cos beta,
  radial F sin beta, split over the adjusted pair by ``laws.tapered_pair_axial_loads``),
  SKF friction model (``laws.skf_tapered_friction_moments``): rolling M_rr = f_roll G_rr
  (nu n)^0.6 (grows with load^0.31 and speed^0.6) and sliding M_sl = mu_sl G_sl (linear in
  the load). The detailed version with the full shaft equilibrium is ``bentaxis.Shaft``.

The hydraulic ports A and B of the last two only sense the unit's port pressures (no flow):
``connect: {flange: unit.shaft, A: unit.A, B: unit.B}``.
"""
from __future__ import annotations

import math

from hydrospice.components import Component, Param
from hydrospice.library.bentaxis.geometry import SH7V55_GEOMETRY as GEOM, SKF_TAPERED_ROLLER as SKF
from hydrospice.library.laws import (bent_axis_bearing_loads, friction_torque,
                                     geometric_displacement, pressure_load_friction_moment,
                                     skf_tapered_friction_moments, smooth_sign,
                                     tapered_pair_axial_loads)
from hydrospice.ports import Hydraulic, Rotary

from ._common import sensing, torque_loss


class ShaftSealFriction(Component, type_name="effects.ShaftSealFriction"):
    """Shaft seal friction, constant + speed: T = T0 tanh(w/w_s) + c_w w taken from the shaft."""
    flange = Rotary(doc="the shaft node (unit.shaft)")
    T0 = Param("N*m", 0.0, "constant (Coulomb) seal friction torque", min=0)
    c_w = Param("N*m*s/rad", 0.0, "speed coefficient of the seal friction", min=0)
    w_s = Param("rad/s", 0.1, "regularisation speed of the smooth sign", min=1e-12)

    def equations(self, m):
        torque_loss(m, self.flange, friction_torque(self.T0, self.c_w, self.flange.w,
                                                    self.w_s))


class _Geometry:
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    D_pi = Param("m", GEOM.D_pi, "piston diameter", min=1e-6)
    R_A = Param("m", GEOM.R_A, "pitch radius of the ball joints", min=1e-6)
    beta = Param("rad", GEOM.beta_max, "bent-axis angle (follows the displacement)",
                 min=-math.pi / 2, max=math.pi / 2)


class PressureLoadFriction(_Geometry, Component, type_name="effects.PressureLoadFriction"):
    """Coulomb friction of pistons and ball joints ~ pressure load: T = c |dp| V_g / (2 pi)."""
    flange = Rotary(doc="the shaft node (unit.shaft)")
    A = Hydraulic(doc="senses the pressure of port A (no flow)")
    B = Hydraulic(doc="senses the pressure of port B (no flow)")
    c = Param("1", 0.0, "friction moment as a fraction of the theoretical torque", min=0)
    w_s = Param("rad/s", 0.1, "regularisation speed of the smooth sign", min=1e-12)

    def equations(self, m):
        sensing(m, self.A, self.B)
        V_g = geometric_displacement(self.n_p, self.D_pi, self.R_A, self.beta)
        torque_loss(m, self.flange, pressure_load_friction_moment(
            self.c, self.B.p - self.A.p, V_g, self.flange.w, self.w_s))


class BearingFriction(Component, type_name="effects.BearingFriction"):
    """Tapered roller bearing pair loaded by the piston forces, SKF rolling + sliding friction."""
    flange = Rotary(doc="the shaft node (unit.shaft)")
    A = Hydraulic(doc="senses the pressure of port A (no flow)")
    B = Hydraulic(doc="senses the pressure of port B (no flow)")
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    D_pi = Param("m", GEOM.D_pi, "piston diameter", min=1e-6)
    beta = Param("rad", GEOM.beta_max, "bent-axis angle (follows the displacement)",
                 min=-math.pi / 2, max=math.pi / 2)
    f_roll = Param("1", 0.0, "rolling friction coefficient (SKF phi_ish phi_rs)", min=0)
    mu_sl = Param("1", 0.0, "sliding friction coefficient (SKF: 0.002 full film)", min=0)
    d_m = Param("m", 0.060, "mean diameter of the bearings", min=1e-6)
    Y = Param("1", SKF.Y, "axial factor Y of the bearings", min=1e-6)
    R1 = Param("1", SKF.R1, "SKF geometry constant R1 (tapered roller series)", min=0)
    R2 = Param("1", SKF.R2, "SKF geometry constant R2", min=0)
    S1 = Param("1", SKF.S1, "SKF geometry constant S1", min=0)
    S2 = Param("1", SKF.S2, "SKF geometry constant S2", min=0)
    p_b = Param("Pa", 1e5, "pressure of the bearings' oil (its viscosity: the fluid's)", min=0)
    w_s = Param("rad/s", 0.1, "regularisation speed of the smooth sign", min=1e-12)

    def equations(self, m):
        sensing(m, self.A, self.B)
        w = self.flange.w
        F_r, F_a = bent_axis_bearing_loads(self.B.p - self.A.p, self.n_p, self.D_pi, self.beta)
        Fa1, Fa2 = tapered_pair_axial_loads(F_r / 2, F_r / 2, F_a, self.Y)
        nu = self.fluid.nu(self.p_b)
        n_rpm = w * 30 / math.pi
        M = 0
        for Fa in (Fa1, Fa2):
            M_rr, M_sl = skf_tapered_friction_moments(F_r / 2, Fa, self.Y, self.d_m, nu, n_rpm,
                                                      self.f_roll, self.mu_sl, self.R1, self.R2,
                                                      self.S1, self.S2)
            M = M + M_rr + M_sl
        torque_loss(m, self.flange, M * smooth_sign(w, self.w_s))
        m.output("F_r", F_r, "N", "radial bearing load (both bearings)")
        m.output("F_a", F_a, "N", "axial load of the shaft")
