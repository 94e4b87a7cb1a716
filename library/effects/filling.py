"""Incomplete filling of the chambers at high speed (pump mode), from a suction-side orifice.

A pump's chambers fill through the suction kidney. The most mass flow the suction side can
pass is that of an orifice of effective area A_s under the pressure difference between the
suction port and the pressure at which the oil releases vapour and air, p_v (Eq. 3,
``laws.orifice_mass_flow``). When the theoretical flow rho V_g |w| / (2 pi) exceeds it, the
chambers are not filled completely; the unfilled volume collapses at the start of the
delivery stroke and is not delivered, so both the flow drawn at the suction port and the flow
delivered at the high-pressure port fall by

    m_loss = smooth_pos(rho V_g |w| / (2 pi) - m_max),                 (above n_crit)

a loss of eta_v that is zero below the critical speed n_crit (where the two are equal) and
grows linearly beyond it, independent of the delivery pressure. (``laws.smooth_pos`` rounds
the corner over ``smooth`` of the theoretical flow.) It acts only while the unit pumps: with
w > 0 the unit sucks at B and delivers at A, so the loss is faded in by the pressure
difference p_delivery - p_suction over ``dp_band`` (a motor, whose low-pressure port is its
outlet, has none). The loss is a flow from the delivery port back to the suction port through
this component (``connect: {A: unit.A, B: unit.B, flange: unit.shaft}``); integrals
``mass_A``, ``mass_B`` (mass taken at A and B, kg).
"""
from __future__ import annotations

import math

import casadi as ca

from hydrospice.components import Component, Param
from hydrospice.library.bentaxis.geometry import SH7V55_GEOMETRY as GEOM
from hydrospice.library.laws import (geometric_displacement, orifice_mass_flow,
                                     reference_density, smooth_pos, smooth_ramp)
from hydrospice.ports import Hydraulic, Rotary


class IncompleteFilling(Component, type_name="effects.IncompleteFilling"):
    """Flow loss of a pump above the critical filling speed (suction orifice of area A_s)."""
    A = Hydraulic(doc="port A of the unit")
    B = Hydraulic(doc="port B of the unit")
    flange = Rotary(doc="the shaft node (speed only, no torque)")
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    D_pi = Param("m", GEOM.D_pi, "piston diameter", min=1e-6)
    R_A = Param("m", GEOM.R_A, "pitch radius of the ball joints", min=1e-6)
    beta = Param("rad", GEOM.beta_max, "bent-axis angle (follows the displacement)",
                 min=-math.pi / 2, max=math.pi / 2)
    A_s = Param("m^2", 1.0, "effective area of the suction path", min=1e-12)
    Cq = Param("1", 0.7, "discharge coefficient of the suction path", min=1e-6)
    lambda_crit = Param("1", 1000.0, "critical flow number (Eq. 3)", min=1e-6)
    p_v = Param("Pa", 0.2e5, "pressure at which the oil releases vapour and air", min=0)
    dp_band = Param("Pa", 1e5, "pressure band over which the pump mode fades in", min=1e-3)
    smooth = Param("1", 0.03, "corner width of the onset, fraction of the theoretical flow",
                   min=1e-6)

    def equations(self, m):
        w = self.flange.w
        fwd = w >= 0
        p_s = ca.if_else(fwd, self.B.p, self.A.p)          # suction port (pump mode)
        p_d = ca.if_else(fwd, self.A.p, self.B.p)          # delivery port
        V_g = geometric_displacement(self.n_p, self.D_pi, self.R_A, self.beta)
        rho_s = self.fluid.rho(p_s)
        m_th = rho_s * V_g * ca.fabs(w) / (2 * math.pi)
        m_max = orifice_mass_flow(self.fluid, p_s, self.p_v, self.A_s, self.Cq, self.lambda_crit)
        gate = smooth_ramp((p_d - p_s) / self.dp_band)
        m_loss = gate * smooth_pos(m_th - m_max, self.smooth * m_th + 1e-9)
        # delivery -> suction through this component
        mA = ca.if_else(fwd, m_loss, -m_loss)
        m.eq(self.A.m, mA, "flow_A")
        m.eq(self.A.m + self.B.m, 0, "mass")
        m.eq(self.flange.tau, 0, "no_torque")
        rho0 = reference_density(self.fluid)
        if rho0 is not None:
            m.output("Q_loss", m_loss / rho0, "m^3/s", "flow not delivered (mass / rho0)")
        m.output("filling", 1 - m_loss / (m_th + 1e-30), "1", "filling ratio")
        m.output("n_crit", m_max / (rho_s * V_g) * 60, "rev/min", "critical filling speed")
        m.integral("mass_A", mA, "kg", "mass taken at port A")
        m.integral("mass_B", -mA, "kg", "mass taken at port B")
