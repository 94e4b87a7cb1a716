"""Extra leakage of the unit's gaps that a constant-film model misses, from the ports A and B
to the case (``connect: {A: unit.A, B: unit.B, case: unit.case}``). Both act on eta_v and on
the drain flow, grow faster than linearly with pressure and do not depend on speed (as flows;
relative to the theoretical flow they fall with speed).

The rigid gaps of the model carry Q = K_ref dp / mu (``laws.laminar_mass_flow``), K_ref the
unit's total leakage conductance times mu (m^3; ``hydrospice diagnose`` takes it from the
calibrated model: drain flow x mu / dp). The effects add

* ``effects.ElasticGapLeakage``: the gap heights grow elastically with the pressure they seal,
  h = h0 (1 + k dp), so Q ~ h^3 grows by (1 + k dp)^3 (``laws.elastic_gap_leakage_factor``):
  extra flow K_ref ((1 + k dp)^3 - 1) dp / mu; k (1/Pa) is the free parameter;
* ``effects.HeatedGapLeakage``: the leakage heats the oil in the gap by the throttling
  temperature rise xi dp / (rho c_p) (``laws.throttling_temperature_rise``; xi: the part of the
  heat that stays in the film), the viscosity drops, mu = mu0 exp(-alpha dT)
  (``laws.heated_viscosity_factor``): extra flow K_ref (exp(alpha xi dp/(rho c_p)) - 1) dp / mu;
  xi (0..1) is the free parameter.

Each port's pressure difference to the case drives its own term (whichever port is the
high-pressure one leaks). Integrals ``mass_A``, ``mass_B`` (mass taken at A and B) and
``mass_case`` (mass given to the case), kg.
"""
from __future__ import annotations

from hydrospice.components import Component, Param
import casadi as ca

from hydrospice.library.laws import (elastic_gap_leakage_factor, heated_viscosity_factor,
                                     laminar_mass_flow, reference_density,
                                     throttling_temperature_rise)
from hydrospice.ports import Hydraulic


class _ExtraLeakage(Component):
    A = Hydraulic(doc="port A of the unit")
    B = Hydraulic(doc="port B of the unit")
    case = Hydraulic(doc="case (drain) of the unit")
    K_ref = Param("m^3", 1e-13, "leakage conductance x mu of the unit's rigid gaps", min=0)

    def factor(self, dp):
        raise NotImplementedError

    def equations(self, m):
        pc = self.case.p
        flows = []
        for port in (self.A, self.B):
            dp = port.p - pc
            flows.append(laminar_mass_flow(self.fluid, port.p, pc, self.K_ref * self.factor(dp)))
        mA, mB = flows
        m.eq(self.A.m, mA, "flow_A")
        m.eq(self.B.m, mB, "flow_B")
        m.eq(self.case.m, -(mA + mB), "flow_case")
        rho0 = reference_density(self.fluid)
        if rho0 is not None:
            m.output("Q", (mA + mB) / rho0, "m^3/s", "extra leakage into the case (mass / rho0)")
        m.integral("mass_A", mA, "kg", "mass taken at port A")
        m.integral("mass_B", mB, "kg", "mass taken at port B")
        m.integral("mass_case", mA + mB, "kg", "mass given to the case")


class ElasticGapLeakage(_ExtraLeakage, type_name="effects.ElasticGapLeakage"):
    """Extra leakage of gaps that open elastically with pressure, h = h0 (1 + k dp)."""
    k = Param("1/Pa", 0.0, "relative gap growth per pascal", min=0)

    def factor(self, dp):
        return elastic_gap_leakage_factor(self.k, dp)


class HeatedGapLeakage(_ExtraLeakage, type_name="effects.HeatedGapLeakage"):
    """Extra leakage from the viscosity drop of the oil heated by throttling in the gaps."""
    xi = Param("1", 0.0, "part of the throttling heat that stays in the gap film", min=0)
    alpha = Param("1/K", 0.03, "viscosity-temperature coefficient, mu = mu0 exp(-alpha dT)",
                  min=0)
    c_p = Param("J/(kg*K)", 1900.0, "specific heat of the oil", min=1e-6)

    def factor(self, dp):
        rho = self.fluid.rho(self.case.p)
        dT = self.xi * throttling_temperature_rise(ca.fmax(dp, 0), rho, self.c_p)
        return heated_viscosity_factor(self.alpha, dT) - 1
