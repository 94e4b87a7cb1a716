"""Laminar leakages of a bent-axis unit (the seed's section 1.1): every one is
``laws.laminar_mass_flow`` m = rho_u K / mu_u (p_a - p_b) with its own geometric factor K
(m^3), upstream density and viscosity from the fluid model. Constant film heights, as in the
seed (the gap heights are the calibration unknowns h_PC, h_SJ, h_CV of its section 7).

* ``bentaxis.PistonGap``    Q_L-PC,i: piston / cylinder-block bore, chamber i -> case.
* ``bentaxis.BallJointGap`` Q_L-SC,i: chamber i -> piston's central bore -> spherical
  ball-joint gap in the shaft flange -> case.
* ``bentaxis.PlateGap``     Q_L-A, Q_L-B: block / valve-plate sealing lands, port volume ->
  case (one instance per port).

The per-piston gaps have a width-n_p port ``a`` (the chambers: ``ChamberSet.case``) and a
scalar port ``b`` (the case) that collects their sum. Every gap reports its flow (``Q`` per
element, mass / rho0) and the integral ``mass`` (kg) of its total flow into the case; the
total drain Q_Dr is metered at the unit's case port (``bentaxis.PortMeter``).
"""
from __future__ import annotations

import math

import casadi as ca

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import (annular_gap_K, laminar_mass_flow, poiseuille_pipe_K,
                                     radial_land_K, reference_density, spherical_land_K)
from hydrospice.ports import Hydraulic, SignalIn
from hydrospice.ports.errors import ParameterError

from .geometry import SH7V55_GEOMETRY as GEOM


def _report(m, fluid, mdot):
    rho0 = reference_density(fluid)
    if rho0 is not None:
        m.output("Q", mdot / rho0, "m^3/s", "leakage a -> b (mass / rho0)")
    m.output("m", mdot, "kg/s", "leakage mass flow a -> b")
    m.integral("mass", ca.sum1(mdot), "kg", "leaked mass into the case (total)")


class _PerPistonGap(Component):
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    a = Hydraulic("n_p", doc="chamber side (ChamberSet.case)")
    b = Hydraulic(doc="case side (sum of the n_p leakages)")
    mdot = Var("kg/s", 0.0, "leakage mass flows a -> b", width="n_p", fixed=False)

    def conductance(self):
        raise NotImplementedError

    def drag_flow(self):
        """Volume flow a -> b that the moving walls drag through the gap (Couette); 0."""
        return 0

    def equations(self, m):
        K = self.conductance()
        mdot = self.mdot          # a variable: solved once, shared by both ports' balances
        Q_c = self.drag_flow()
        m.eq(mdot, laminar_mass_flow(self.fluid, self.a.p, self.b.p, K)
             + self.fluid.rho((self.a.p + self.b.p) / 2) * Q_c, "gap")
        m.eq(self.a.m, mdot, "flow")
        m.eq(self.b.m, -ca.sum1(mdot), "mass")
        m.output("K", K, "m^3", "geometric factor K = G mu")
        _report(m, self.fluid, mdot)


class PistonGap(_PerPistonGap, type_name="bentaxis.PistonGap"):
    """Annular gap between each piston and its bore (Q_L-PC,i), chamber -> case:
    K_i = pi D_pi h_PC^3 / (12 l_c,i) (1 + 1.5 eps^2) (``laws.annular_gap_K``; eps = relative
    eccentricity, 0: concentric), with the contact length varying with the stroke (Fig. 4):
    l_c,i = max(L_pc0 - x_i, L_min), L_pc0 = guided length at inner dead centre, x_i the
    piston stroke (signal ``stroke`` from ChamberSet.stroke; unconnected: x = 0). L_pc0 must
    exceed the full stroke 2 R_A sin(beta), or the floor L_min takes over (piston leaving its
    bore).
    ``variable_length: false`` keeps l_c = L_pc0 (benchmark B1) whatever the stroke.

    Couette flow: a piston sliding into its bore at v (signal ``v``, PistonSet.v_sl; > 0 into
    the bore) drags the film along, Q_c = -A_ann v from the case into the chamber, with
    A_ann = pi ((D_pi + h_PC)^2 - D_pi^2) / 4 (= pi D h (v/2) / v to first order in h: the
    film's mean velocity v/2 over its cross-section). It is the fluid counterpart of the
    pressure part of the seed's Eq. 17 on the piston (the same A_ann in PistonSet): with
    both, the piston's work on the film and the film's energy balance agree. Unconnected:
    v = 0 (no drag flow, benchmark B1)."""
    stroke = SignalIn("m", width="n_p", default=0.0,
                      doc="piston strokes from inner dead centre (ChamberSet.stroke)")
    v = SignalIn("m/s", width="n_p", default=0.0,
                 doc="piston sliding velocities into the bores (PistonSet.v_sl): Couette flow")
    D_pi = Param("m", GEOM.D_pi, "piston diameter", min=1e-6)
    h_PC = Param("m", 25e-6, "radial clearance piston / bore", min=0)
    L_pc0 = Param("m", 0.025, "piston / bore contact length at inner dead centre", min=1e-9)
    L_min = Param("m", 1e-3, "smallest contact length (floor of L_pc0 - x)", min=1e-9)
    ecc = Param("1", 0.0, "relative eccentricity of the piston in the bore", min=0, max=1)
    variable_length = Param("1", True, "contact length L_pc0 - x (true) or L_pc0 (false)",
                            structural=True)

    def drag_flow(self):
        A_ann = math.pi * ((self.D_pi + self.h_PC) ** 2 - self.D_pi ** 2) / 4
        return -A_ann * self.v.u

    def conductance(self):
        if not self.variable_length:
            return annular_gap_K(self.D_pi, self.h_PC, self.L_pc0) * (1 + 1.5 * self.ecc ** 2) \
                + ca.DM.zeros(self.n_p, 1)
        l_c = ca.fmax(self.L_pc0 - self.stroke.u, self.L_min)
        return annular_gap_K(self.D_pi, self.h_PC, l_c) * (1 + 1.5 * self.ecc ** 2)


class BallJointGap(_PerPistonGap, type_name="bentaxis.BallJointGap"):
    """Leakage through each piston's central bore and its ball joint (Q_L-SC,i), chamber ->
    case: the bore, a capillary of diameter d_bore and length L_bore
    (``laws.poiseuille_pipe_K`` pi d^4 / (128 L); L_bore = 0: no bore resistance), in series
    with the spherical gap of height h_SJ between the piston's ball (radius R_s) and its seat,
    from the bore exit (radius r_in from the ball's axis) to the seat rim (r_out):
    K_sph = 2 pi h^3 / (12 ln(tan(t_out/2) / tan(t_in/2))), t = asin(r / R_s)
    (``laws.spherical_land_K``). Series: K = 1 / (1/K_sph + 1/K_bore)."""
    h_SJ = Param("m", 10e-6, "ball-joint gap height", min=0)
    R_s = Param("m", 8e-3, "radius of the piston's spherical end", min=1e-6)
    r_in = Param("m", 1e-3, "radius of the bore exit on the ball (from the ball's axis)",
                 min=1e-9)
    r_out = Param("m", 6e-3, "radius of the seat rim (from the ball's axis)", min=1e-9)
    d_bore = Param("m", 1.5e-3, "diameter of the piston's central bore", min=1e-9)
    L_bore = Param("m", 0.0, "length of the bore counted as resistance (0: none)", min=0)

    def validate(self):
        v = self.values
        if not v["r_in"] < v["r_out"] <= v["R_s"]:
            raise ParameterError("need r_in < r_out <= R_s", component=self.name, item="r_out")

    def conductance(self):
        t_in = ca.asin(self.r_in / self.R_s)
        t_out = ca.asin(self.r_out / self.R_s)
        K_sph = spherical_land_K(t_in, t_out, self.h_SJ)
        inv_bore = 1 / poiseuille_pipe_K(self.d_bore, ca.fmax(self.L_bore, 1e-300))
        K = K_sph / (1 + K_sph * ca.if_else(self.L_bore > 0, inv_bore, 0))
        return K + ca.DM.zeros(self.n_p, 1)


class PlateGap(Component, type_name="bentaxis.PlateGap"):
    """Leakage of one kidney port across the block / valve-plate sealing lands (Q_L-A or
    Q_L-B), port volume -> case. ``model``:

    * ``k_plate`` (benchmark B1): K = k_plate h_CV^3 / 12, a lumped shape factor.
    * ``lands``: inner land r1 -> r2 and outer land r3 -> r4 around the kidney (r2 < r3 its
      radial edges), both over the kidney's angular span ``span``, in parallel:
      flat plate (``shape: flat``): K = span h^3 / (12 ln(r2/r1)) + span h^3 / (12 ln(r4/r3))
      (``laws.radial_land_K``, exact logarithmic radial flow); spherical plate (``shape:
      spherical``, sphere radius R_sph, radii measured from the axis): the same with
      ln(tan(t_k/2)) terms, t = asin(r / R_sph) (``laws.spherical_land_K``). The flow over the
      lands at the kidney ends (circumferential) is neglected.
    """
    a = Hydraulic(doc="port volume (A or B)")
    b = Hydraulic(doc="case")
    model = Param("1", "k_plate", "k_plate | lands", structural=True,
                  choices=("k_plate", "lands"))
    shape = Param("1", "flat", "flat | spherical (lands model)", structural=True,
                  choices=("flat", "spherical"))
    h_CV = Param("m", GEOM.h_CV, "block / valve-plate gap height", min=0)
    k_plate = Param("1", 6.0, "shape factor (k_plate model): K = k h^3 / 12", min=0)
    span = Param("rad", math.radians(140.0), "angular span of the kidney (lands model)",
                 min=0, max=2 * math.pi)
    r1 = Param("m", 0.022, "inner land, inner radius", min=1e-9)
    r2 = Param("m", 0.028, "inner land, outer radius (kidney inner edge)", min=1e-9)
    r3 = Param("m", 0.038, "outer land, inner radius (kidney outer edge)", min=1e-9)
    r4 = Param("m", 0.044, "outer land, outer radius", min=1e-9)
    R_sph = Param("m", GEOM.R_sph, "radius of the spherical valve plate (spherical shape)",
                  min=1e-6)

    def validate(self):
        v = self.values
        if self.values["model"] == "lands":
            if not v["r1"] < v["r2"] < v["r3"] < v["r4"]:
                raise ParameterError("need r1 < r2 < r3 < r4", component=self.name, item="r4")
            if v["shape"] == "spherical" and v["r4"] > v["R_sph"]:
                raise ParameterError("r4 must not exceed R_sph", component=self.name,
                                     item="R_sph")

    def conductance(self):
        h = self.h_CV
        if self.model == "k_plate":
            return self.k_plate * h ** 3 / 12
        if self.shape == "flat":
            return (radial_land_K(self.r1, self.r2, h, self.span)
                    + radial_land_K(self.r3, self.r4, h, self.span))
        t = [ca.asin(r / self.R_sph) for r in (self.r1, self.r2, self.r3, self.r4)]
        return (spherical_land_K(t[0], t[1], h, self.span)
                + spherical_land_K(t[2], t[3], h, self.span))

    def equations(self, m):
        K = self.conductance()
        mdot = laminar_mass_flow(self.fluid, self.a.p, self.b.p, K)
        m.eq(self.a.m, mdot, "flow")
        m.eq(self.a.m + self.b.m, 0, "mass")
        m.output("K", K, "m^3", "geometric factor K = G mu")
        _report(m, self.fluid, mdot)


class PortMeter(Component, type_name="bentaxis.PortMeter"):
    """Ideal flow meter (no pressure drop) at a port of the unit: a.p = b.p, the mass flow
    a -> b passes unchanged. Outputs Q (mass / rho0, the convention of the benchmark) and m;
    integral ``mass`` (kg), whose differences over a window give exact mean flows."""
    a = Hydraulic(doc="flow enters here")
    b = Hydraulic(doc="and leaves here")

    def equations(self, m):
        m.eq(self.a.p, self.b.p, "pressure")
        m.eq(self.a.m + self.b.m, 0, "mass")
        rho0 = reference_density(self.fluid)
        if rho0 is not None:
            m.output("Q", self.a.m / rho0, "m^3/s", "flow a -> b (mass / rho0)")
        m.output("m", self.a.m, "kg/s", "mass flow a -> b")
        m.integral("mass", self.a.m, "kg", "mass passed a -> b")
