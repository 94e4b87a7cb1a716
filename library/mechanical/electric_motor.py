"""Prime mover: three-phase induction motor with its steady-state speed-torque curve and the
rotor inertia, on a fixed supply or a frequency converter (V/f): mechanical.InductionMotor.

Theory. The steady-state torque of an induction machine against its slip
s = (w_s - w) / w_s, with the stator resistance neglected, is Kloss's formula

    T(s) = 2 T_b / (s / s_b + s_b / s)

(T_b the breakdown (pull-out) torque at the breakdown slip s_b; e.g. Fischer,
Elektrische Maschinen, ch. 6; Boldea & Nasar, The Induction Machine Handbook, ch. 10).
On a frequency converter with constant flux (V/f control) the curve keeps its shape against
the slip SPEED dw = w_s - w, it only moves with the synchronous speed w_s (the breakdown
slip speed dw_b = s_b w_sync is the same at every frequency). Written with
x = dw / dw_b:

    T_em = 2 T_b x / (1 + x^2),     x = (w_s - w) / (s_b w_sync),
    w_s  = w_sync f_rel r(t)

which is Kloss's formula on the nominal supply (f_rel = 1, r = 1) and is smooth through
x = 0 (no division by the slip). f_rel is the optional signal input (supply frequency over
the nominal one, default 1; negative values reverse the rotating field); r(t) is the
converter's start ramp of the supply frequency over t_ramp (``profile`` linear or smooth, as
``mechanical.SpeedSource``; t_ramp = 0: direct-on-line start, r = 1). The curve is odd in x:
above w_s the machine generates (T_em < 0, regenerative braking).

The rotor is a rigid body of inertia J on the flange (as ``mechanical.Inertia``):

    J dw/dt = T_em + flange.tau,       flange.tau: the load's torque on the rotor

so the torque delivered to the load is tau = -flange.tau and the power converted from
electrical to mechanical (the air-gap power minus the rotor copper loss, s P_gap) is
P_em = T_em w. The electrical losses of the machine are not modelled: P_em is the
"shaft energy in" of the driven circuit (integral ``E_em``); ``E_shaft`` integrates the
power at the flange, so E_em = E_shaft + the rotor's kinetic energy change.

Limits: the steady-state curve (no electrical transients: the stator and rotor flux time
constants, ~10-50 ms, are below the mechanical ones of a motor-pump set); Kloss's formula
underestimates the direct-on-line starting torque of a real cage motor (deep-bar and
double-cage rotors start at 2-3 T_n), which the converter start (t_ramp > 0) avoids.

Rated data -> parameters: rated torque T_n at rated slip s_n and the catalogue ratio
k = T_b / T_n give s_b = s_n (k + sqrt(k^2 - 1)) (Kloss at s_n). Defaults: a 30 kW,
4-pole, 50 Hz IE3 motor (1475 rpm, T_n = 194 N m, T_b / T_n = 2.9, J = 0.32 kg m^2, typical
of catalogue data for frame 200L): s_n = 0.0167, s_b = 0.094, T_b = 563 N m.
"""
from hydrospice.components import Component, Param, Var
from hydrospice.ports import Rotary, SignalIn
from hydrospice.ports.errors import ParameterError

from .rotary_sources import ramp_profile


class InductionMotor(Component, type_name="mechanical.InductionMotor"):
    """Induction motor: Kloss speed-torque curve T = 2 T_b x/(1 + x^2), x = (w_s - w)/(s_b w_sync),
    and rotor inertia J; supply frequency ramp and optional frequency signal f_rel."""
    flange = Rotary(doc="output shaft (torque of the load on the rotor)")
    f_rel = SignalIn("1", default=1.0, doc="supply frequency / nominal frequency (default 1)")
    w_sync = Param("rad/s", 157.07963267948966, "synchronous speed at the nominal frequency "
                   "(e.g. '1500 rpm' for 4 poles at 50 Hz)", min=1e-6)
    T_b = Param("N*m", 563.0, "breakdown (pull-out) torque", min=1e-9)
    s_b = Param("1", 0.094, "breakdown slip (at the nominal frequency)", min=1e-6, max=1)
    J = Param("kg*m^2", 0.32, "rotor inertia (> 0)", min=0)
    t_ramp = Param("s", 0.0, "supply-frequency start ramp (0: direct on line)", min=0)
    profile = Param("1", "linear", "start ramp shape: linear or smooth (cubic)",
                    structural=True, choices=("linear", "smooth"))
    phi0 = Param("rad", 0.0, "initial rotor angle")
    w0 = Param("rad/s", 0.0, "initial rotor speed")
    phi = Var("rad", "phi0", "rotor angle", fixed=False)
    w = Var("rad/s", "w0", "rotor speed", fixed=False)

    def validate(self):
        if self.values["J"] <= 0:
            raise ParameterError("the rotor inertia must be positive", component=self.name,
                                 item="J")

    def equations(self, m):
        w_s = self.w_sync * self.f_rel.u * ramp_profile(m.t, self.t_ramp, self.profile)
        x = (w_s - self.w) / (self.s_b * self.w_sync)
        T_em = 2 * self.T_b * x / (1 + x * x)
        m.eq(self.flange.phi, self.phi, "phi", kind="connection")
        m.eq(self.flange.w, self.w, "w", kind="connection")
        m.eq(self.J * m.der(self.w), T_em + self.flange.tau, "momentum")
        m.output("T_em", T_em, "N*m", "electromagnetic torque (Kloss)")
        m.output("tau", -self.flange.tau, "N*m", "torque delivered to the load")
        m.output("w_s", w_s, "rad/s", "synchronous speed of the supply")
        m.output("slip", (w_s - self.w) / self.w_sync, "1",
                 "slip speed over the nominal synchronous speed")
        m.output("P_em", T_em * self.w, "W", "mechanical power converted (T_em w)")
        m.output("P", -self.flange.tau * self.w, "W", "power delivered at the flange")
        m.output("E_kin", 0.5 * self.J * self.w ** 2, "J", "kinetic energy of the rotor")
        m.integral("E_em", T_em * self.w, "J", "mechanical energy converted")
        m.integral("E_shaft", -self.flange.tau * self.w, "J", "energy delivered at the flange")
