"""Signal-driven hydraulic control elements: pressure sensor, variable throttle and the
3-way control valve of a servo (a displacement control's pilot valve).

* ``PressureSensor``: y = p at its port (no flow), so a pressure can drive signal blocks.
* ``VariableOrifice``: the seed's Eq. 3 (``laws.orifice_mass_flow``) with the area set by
  the signal u: A = A_leak + A_max smooth_ramp(u) (u clamped to [0, 1] with C1 corners of
  5 %, ``laws.smooth_ramp``), e.g. a load throttle or a directional valve's metering edge.
* ``ControlValve3Way``: a 3/3 proportional spool valve P, T -> A with the spool signal
  u in [-1, 1] (critical centre by default):

      A_PA = A_leak + A_max smooth_ramp((u - u_lap) / (1 - u_lap))
      A_AT = A_leak + A_max smooth_ramp((-u - u_lap) / (1 - u_lap))

  each metering edge an Eq. 3 orifice (P -> A, A -> T). u > 0 feeds the consumer A from the
  supply P, u < 0 drains it to T, |u| <= u_lap (the overlap, 0 = critical centre) leaves A
  held apart from the leakage areas. The pilot valve of a servo-controlled displacement
  (Ivantysyn & Ivantysynova, Hydrostatic Pumps and Motors, 2001, ch. 6; Merritt, Hydraulic
  Control Systems, 1967, ch. 5): no spool dynamics (the spool follows u instantly), no flow
  forces.
"""
from hydrospice.components import Component, Param
from hydrospice.library.laws import orifice_mass_flow, smooth_ramp, volumetric_flow
from hydrospice.ports import Hydraulic, SignalIn, SignalOut
from hydrospice.ports.errors import ParameterError

from ._common import orifice_branch


class PressureSensor(Component, type_name="hydraulic.PressureSensor"):
    """Pressure transducer: y = p at port a (no flow)."""
    a = Hydraulic(doc="measured node (no flow)")
    y = SignalOut("Pa", doc="measured pressure")

    def equations(self, m):
        m.eq(self.a.m, 0, "no_flow")
        m.eq(self.y.u, self.a.p, "measure")


class VariableOrifice(Component, type_name="hydraulic.VariableOrifice"):
    """Orifice of area A_leak + A_max clamp(u, 0, 1) set by the signal u (Eq. 3)."""
    a = Hydraulic(doc="inlet (positive flow a -> b)")
    b = Hydraulic(doc="outlet")
    u = SignalIn("1", default=1.0, doc="opening 0..1 (default 1: fully open)")
    A_max = Param("m^2", 1e-5, "fully open area", min=0)
    A_leak = Param("m^2", 1e-12, "leakage area (closed)", min=0)
    Cq_max = Param("1", 0.7, "maximum flow coefficient", min=0, max=1)
    lambda_crit = Param("1", 1000.0, "critical flow number", min=1e-6)

    def equations(self, m):
        A = self.A_leak + self.A_max * smooth_ramp(self.u.u)
        orifice_branch(m, self, A)


class ControlValve3Way(Component, type_name="hydraulic.ControlValve3Way"):
    """3/3 proportional control valve: u > 0 opens P -> A, u < 0 opens A -> T (Eq. 3 edges)."""
    P = Hydraulic(doc="supply")
    T = Hydraulic(doc="return (tank or case)")
    A = Hydraulic(doc="consumer (e.g. a servo chamber, X1)")
    u = SignalIn("1", default=0.0, doc="spool position -1..1 (0: centred)")
    A_max = Param("m^2", 2e-6, "area of each metering edge, fully open", min=0)
    A_leak = Param("m^2", 1e-10, "leakage area of each edge (centred spool)", min=0)
    u_lap = Param("1", 0.0, "overlap as a fraction of the spool stroke (0: critical centre)",
                  min=0, max=0.9)
    Cq_max = Param("1", 0.7, "maximum flow coefficient", min=0, max=1)
    lambda_crit = Param("1", 1000.0, "critical flow number", min=1e-6)

    def validate(self):
        if not self.values["A_leak"] < self.values["A_max"]:
            raise ParameterError("A_leak must be smaller than A_max", component=self.name,
                                 item="A_leak")

    def equations(self, m):
        u = self.u.u
        span = 1 - self.u_lap
        A_PA = self.A_leak + self.A_max * smooth_ramp((u - self.u_lap) / span)
        A_AT = self.A_leak + self.A_max * smooth_ramp((-u - self.u_lap) / span)
        m_PA = orifice_mass_flow(self.fluid, self.P.p, self.A.p, A_PA, self.Cq_max,
                                 self.lambda_crit)
        m_AT = orifice_mass_flow(self.fluid, self.A.p, self.T.p, A_AT, self.Cq_max,
                                 self.lambda_crit)
        m.eq(self.P.m, m_PA, "flow_P")
        m.eq(self.T.m, -m_AT, "flow_T")
        m.eq(self.A.m, m_AT - m_PA, "flow_A")
        m.output("A_PA", A_PA, "m^2", "opening P -> A")
        m.output("A_AT", A_AT, "m^2", "opening A -> T")
        m.output("Q_PA", volumetric_flow(self.fluid, m_PA, self.fluid.rho(self.P.p)), "m^3/s",
                 "flow P -> A")
        m.output("Q_AT", volumetric_flow(self.fluid, m_AT, self.fluid.rho(self.A.p)), "m^3/s",
                 "flow A -> T")
