"""Test-rig instrumentation of a hydrostatic unit inside a circuit: hydraulic.EfficiencyMeter.

An ideal (lossless) flow meter in the high-pressure line, a pressure tap on the low-pressure
line and an ideal torque meter in the shaft line, as on a unit test bench:

    hp_a.p = hp_b.p,  hp_a.m + hp_b.m = 0      (flow meter, Q = hp_a.m / rho0, a -> b)
    lp.m = 0                                     (pressure tap)
    s_a.phi = s_b.phi,  s_a.tau + s_b.tau = 0    (torque meter, massless; power a -> b)

Powers (signed): P_hyd = (p_hp - p_lp) Q, the hydraulic power carried a -> b through the
flow meter above the low-pressure line; P_mech = s_a.tau w, the mechanical power carried
a -> b through the torque meter. Wire every unit, pump or motor, the same way: s_b on the
unit's shaft, hp_a on the unit's port (the one that delivers in pump mode), lp on its other
port's line. Then P_mech > 0, P_hyd > 0 is the pump quadrant and P_mech < 0, P_hyd < 0 the
motor quadrant (power from the fluid to the shaft), whichever port is high and whichever
way the shaft turns, so the same meter follows a unit through all four quadrants.

Efficiencies (ISO 4391 terms, ``bentaxis.efficiency``) need MEAN values of rippling
quantities: the meter low-passes them with first-order lags of time constant tau_f (states
P_hyd_f, P_mech_f, Q_f, w_f: tau_f dy/dt = y_inst - y), so the efficiencies are those
of the last ~tau_f, and a transient shows with that lag:

    pump  (P_mech_f > 0):  eta_t = P_hyd_f / P_mech_f
    motor (P_mech_f < 0):  eta_t = P_mech_f / P_hyd_f

(0 when the two powers have opposite signs - the unit then takes power at both ends, e.g.
passing through zero speed or pressure - or when either is below P_eps). With V_g > 0 (a
fixed-displacement unit) also eta_v = Q_f / Q_th (pump) or Q_th / Q_f (motor) with
Q_th = V_g |w_f| / 2 pi, and eta_hm = eta_t / eta_v. The integrals E_hyd, E_mech are the exact energies passed.
"""
import casadi as ca

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import safe_div, volumetric_flow
from hydrospice.ports import Hydraulic, Rotary


def _power_ratio(a, b, eps):
    """a / b where both powers exceed eps in magnitude (else 0: no efficiency is defined
    while a unit passes through zero speed or zero pressure)."""
    return ca.if_else(ca.fabs(a) > eps, safe_div(a, b, eps), 0.0)


class EfficiencyMeter(Component, type_name="hydraulic.EfficiencyMeter"):
    """Ideal flow meter (HP line) + pressure tap (LP line) + torque meter (shaft): powers and
    low-passed total (and, with V_g, volumetric and hydro-mechanical) efficiency."""
    hp_a = Hydraulic(doc="flow meter inlet (HP line)")
    hp_b = Hydraulic(doc="flow meter outlet")
    lp = Hydraulic(doc="pressure tap on the low-pressure line (no flow)")
    s_a = Rotary(doc="torque meter flange a")
    s_b = Rotary(doc="torque meter flange b")
    tau_f = Param("s", 0.05, "time constant of the mean values", min=1e-9)
    V_g = Param("m^3/rad", 0.0, "displacement of a fixed unit (0: no eta_v, eta_hm)", min=0)
    P_eps = Param("W", 100.0, "mean powers below this give efficiency 0", min=0)
    P_hyd_f = Var("W", 0.0, "mean hydraulic power a -> b", nominal=1e4)
    P_mech_f = Var("W", 0.0, "mean mechanical power a -> b", nominal=1e4)
    Q_f = Var("m^3/s", 0.0, "mean flow a -> b", nominal=1e-3)
    w_f = Var("rad/s", 0.0, "mean speed", nominal=100.0)

    def equations(self, m):
        m.eq(self.hp_a.p, self.hp_b.p, "pressure")
        m.eq(self.hp_a.m + self.hp_b.m, 0, "mass")
        m.eq(self.lp.m, 0, "tap")
        m.eq(self.s_a.phi, self.s_b.phi, "angle", kind="connection")
        m.eq(self.s_a.tau + self.s_b.tau, 0, "torque")
        Q = volumetric_flow(self.fluid, self.hp_a.m, self.fluid.rho(self.hp_a.p))
        dp = self.hp_a.p - self.lp.p
        w = self.s_a.w
        P_hyd = dp * Q
        P_mech = self.s_a.tau * w
        for y, x in ((self.P_hyd_f, P_hyd), (self.P_mech_f, P_mech), (self.Q_f, Q),
                     (self.w_f, w)):
            m.eq(self.tau_f * m.der(y), x - y, "lag")
        pump = self.P_mech_f > 0
        same = self.P_mech_f * self.P_hyd_f > 0
        eta_t = ca.if_else(same, ca.if_else(pump,
                                            _power_ratio(self.P_hyd_f, self.P_mech_f, self.P_eps),
                                            _power_ratio(self.P_mech_f, self.P_hyd_f, self.P_eps)),
                           0)
        m.output("Q", Q, "m^3/s", "flow a -> b (mass / rho0)")
        m.output("dp", dp, "Pa", "p_hp - p_lp")
        m.output("tau", self.s_a.tau, "N*m", "torque passed a -> b")
        m.output("P_hyd", P_hyd, "W", "hydraulic power dp Q")
        m.output("P_mech", P_mech, "W", "mechanical power tau w")
        m.output("eta_t", eta_t, "1", "total efficiency (means over ~tau_f)")
        Q_th = self.V_g * ca.fabs(self.w_f)
        eta_v = ca.if_else(pump, safe_div(ca.fabs(self.Q_f), Q_th, 1e-12),
                           safe_div(Q_th, ca.fabs(self.Q_f), 1e-12))
        m.output("eta_v", ca.if_else(same, eta_v, 0), "1",
                 "volumetric efficiency (V_g > 0; means over ~tau_f)")
        m.output("eta_hm", ca.if_else(same, safe_div(eta_t, eta_v, 1e-9), 0), "1",
                 "hydro-mechanical efficiency eta_t / eta_v")
        m.integral("E_hyd", P_hyd, "J", "hydraulic energy dp Q passed a -> b")
        m.integral("E_mech", P_mech, "J", "mechanical energy passed a -> b")

