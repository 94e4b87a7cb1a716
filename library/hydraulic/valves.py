"""Directly pressure-operated valves: relief valves (static and dynamic) and the check valve.

Static characteristic (``ReliefValve``, ``CheckValve``)
-------------------------------------------------------
The valve is an orifice (the seed's Eq. 3, ``laws.orifice_mass_flow``: flow-number law with
Amesim's tanh laminar/turbulent transition) whose area is a function of the pressure
difference dp = p_a - p_b across it (``laws.pressure_opening_area``):

    A(dp) = A_leak + (A_max - A_leak) * ramp((dp - p_crack) / dp_band),

ramp = a C1 clamp to [0, 1] (exactly 0 below the cracking pressure p_crack, exactly linear
inside the band apart from corners of 5 % of the band, exactly 1 above p_crack + dp_band).
The valve has no dynamics: the poppet is assumed to follow the pressure instantly, which is
the steady-state characteristic (pressure override) of a real valve, cf. Simcenter Amesim's
RV00 / CV00 submodels and Merritt, Hydraulic Control Systems (1967), ch. 3. The leakage area
A_leak keeps the valve from being structurally closed (so a closed valve still has a finite
laminar conductance and never leaves a node without a flow path). Reverse flow (dp < 0)
sees only A_leak: a check valve blocks, a relief valve acts as a check valve backwards.

Dynamic relief valve (``ReliefValveDynamic``)
---------------------------------------------
A poppet (or a spool end) of mass M, lift x >= 0, velocity v, internal to the component:

    dx/dt = v
    M dv/dt = (p_a - p_b) A_seat - (F0 + k x) - c v + F_stop(x, v)

with the seat area A_seat = pi d_seat^2 / 4, the spring preload F0 = p_crack A_seat (so the
poppet lifts when dp exceeds p_crack), spring rate k and viscous damping c. The end stops
at x = 0 (seat) and x = x_max are smooth penalty spring-dampers (``laws.end_stop_force``:
stiffness k_stop, damping c_stop faded in over the first w = 1e-3 x_max of penetration; the
force is C1 in x and continuous, so no events are needed; the seated poppet sinks into the
seat by about (F0 - dp A_seat) / k_stop). Flow forces (Bernoulli jet force), the volume
swept by the poppet and cavitation are neglected. The metered flow is an orifice of area

    poppet:  A = A_leak + pi d_seat sin(half_angle) x+      (conical poppet, laws.poppet_flow_area)
    spool:   A = A_leak + w_area x+                         (spool port of area gradient w_area)

with x+ = smooth_pos(x, w) (C1, exactly x for x >= w): the area never becomes negative when
the poppet sinks into its seat. At steady state (v = 0, 0 < x < x_max) the pressure
difference is (F0 + k x) / A_seat with x the lift that passes the flow: the force-balance
pressure, rising above p_crack with the flow by k x / A_seat (the pressure override).

Stability: a direct-acting relief valve on a small volume is a third-order loop (poppet
mass-spring, volume capacitance, flow gain of the opening) that chatters (a limit cycle
hitting the seat) when it is under-damped; real valves add a damping piston or orifice.
The damping c stands for it: with the defaults and 20 L/min into 0.1 L, c = 50 N s/m
chatters, c >= 200 N s/m settles (default 300).
"""
import math

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import (end_stop_force, poppet_flow_area,
                                     pressure_opening_area, smooth_pos)
from hydrospice.ports import Hydraulic
from hydrospice.ports.errors import ParameterError

from ._common import orifice_branch


class _PressureOpenedValve(Component):
    """Orifice whose area follows the static opening characteristic A(p_a - p_b)."""
    a = Hydraulic(doc="inlet (the protected / high-pressure side; positive flow a -> b)")
    b = Hydraulic(doc="outlet")
    p_crack = Param("Pa", 100e5, "cracking pressure difference p_a - p_b", min=0)
    dp_band = Param("Pa", 10e5, "pressure band from cracking to fully open", min=1e-3)
    A_max = Param("m^2", 1e-5, "fully open flow area", min=0)
    A_leak = Param("m^2", 1e-12, "leakage area (closed valve)", min=0)
    Cq_max = Param("1", 0.7, "maximum flow coefficient", min=0, max=1)
    lambda_crit = Param("1", 1000.0, "critical flow number", min=1e-6)

    def validate(self):
        if not self.values["A_leak"] < self.values["A_max"]:
            raise ParameterError("A_leak must be smaller than A_max", component=self.name,
                                 item="A_leak")

    def equations(self, m):
        dp = self.a.p - self.b.p
        A = pressure_opening_area(dp, self.p_crack, self.dp_band, self.A_max, self.A_leak)
        orifice_branch(m, self, A)


class ReliefValve(_PressureOpenedValve, type_name="hydraulic.ReliefValve"):
    """Relief valve, static characteristic: orifice of area A_leak .. A_max opening linearly
    (C1 corners) from p_a - p_b = p_crack over dp_band. See the module docstring."""


class CheckValve(_PressureOpenedValve, type_name="hydraulic.CheckValve"):
    """Check valve, static characteristic: free flow a -> b once p_a - p_b exceeds p_crack
    (area ramping to A_max over dp_band), blocked b -> a apart from the leakage area A_leak."""
    p_crack = Param("Pa", 0.5e5, "cracking pressure difference p_a - p_b", min=0)
    dp_band = Param("Pa", 0.5e5, "pressure band from cracking to fully open", min=1e-3)


class ReliefValveDynamic(Component, type_name="hydraulic.ReliefValveDynamic"):
    """Direct-acting relief valve with poppet dynamics: mass, spring (preload from p_crack,
    rate k), viscous damping, smooth penalty end stops at 0 and x_max; flow area of a conical
    poppet or a spool port. See the module docstring."""
    a = Hydraulic(doc="inlet (protected side; positive flow a -> b)")
    b = Hydraulic(doc="outlet (tank side)")
    opening = Param("1", "poppet", "flow-area law: 'poppet' (pi d sin(a) x) or 'spool' (w x)",
                    structural=True, choices=("poppet", "spool"))
    d_seat = Param("m", 6e-3, "seat diameter (pressure area pi d^2/4)", min=1e-6)
    p_crack = Param("Pa", 100e5, "cracking pressure difference (preload / seat area)", min=0)
    k = Param("N/m", 5e4, "spring rate", min=0)
    M = Param("kg", 0.02, "moving mass (poppet + 1/3 spring)", min=1e-9)
    c = Param("N*s/m", 300.0, "viscous damping (low values: chatter, see docstring)", min=0)
    x_max = Param("m", 3e-3, "maximum lift (upper end stop)", min=1e-9)
    half_angle = Param("rad", math.pi / 4, "poppet cone half-angle (opening: poppet)",
                       min=1e-3, max=math.pi / 2)
    w_area = Param("m", 5e-3, "area gradient dA/dx (opening: spool)", min=0)
    A_leak = Param("m^2", 1e-12, "leakage area (seated)", min=0)
    Cq_max = Param("1", 0.7, "maximum flow coefficient", min=0, max=1)
    lambda_crit = Param("1", 1000.0, "critical flow number", min=1e-6)
    k_stop = Param("N/m", 1e8, "end-stop contact stiffness", min=0)
    c_stop = Param("N*s/m", 2e3, "end-stop contact damping", min=0)
    x0 = Param("m", 0.0, "initial lift")
    x = Var("m", "x0", "poppet lift (0 = seated)", nominal=1e-3)
    v = Var("m/s", 0.0, "poppet velocity", nominal=0.1)

    def area(self):
        xp = smooth_pos(self.x, 1e-3 * self.x_max)
        if self.opening == "spool":
            return self.A_leak + self.w_area * xp
        return self.A_leak + poppet_flow_area(self.d_seat, xp, self.half_angle)

    def equations(self, m):
        A_seat = math.pi * self.d_seat ** 2 / 4
        F0 = self.p_crack * A_seat
        dp = self.a.p - self.b.p
        F_stop = end_stop_force(self.x, self.v, 0, self.x_max, self.k_stop, self.c_stop,
                                1e-3 * self.x_max)
        m.eq(m.der(self.x), self.v, "kinematics")
        m.eq(self.M * m.der(self.v), dp * A_seat - F0 - self.k * self.x - self.c * self.v
             + F_stop, "motion")
        A = self.area()
        orifice_branch(m, self, A, "flow area")
        m.output("F_stop", F_stop, "N", "end-stop force on the poppet (+ opening)")
