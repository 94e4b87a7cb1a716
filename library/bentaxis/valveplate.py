"""Valve plate timing: the 2 n_p variable orifices between the port volumes and the chambers.

Both valve plates have the same ports and equations, and differ only in how the opening areas
A_A,i(phi_i) and A_B,i(phi_i) are obtained, so a netlist swaps one for the other in one line:

* ``bentaxis.ValvePlateTable``: areas from tables of area against piston angle in degrees
  (as exported from CAD), periodic over 360 deg, linear (``laws.periodic_table``).
* ``bentaxis.ValvePlateGeometry``: areas from a parametric kidney-port geometry (below).

Ports: ``A``, ``B`` (scalar, toward the port-A / port-B volumes), ``cA``, ``cB`` (width n_p,
toward the chambers: connect to ``ChamberSet.A`` / ``.B``), ``angle`` (signal, width n_p: the
piston angles phi_i from ``ChamberSet.angle``, 0 at inner dead centre).

Flows (Eq. 3, ``laws.orifice_mass_flow``, upstream density and viscosity):

    m_B,i = orifice(p_B -> p_i, A_B,i),   m_A,i = orifice(p_i -> p_A, A_A,i),
    B.m = sum_i m_B,i,  cB.m = -m_B,i,   cA.m = m_A,i,  A.m = -sum_i m_A,i.

Variables mA, mB (per chamber mass flows); outputs A_A, A_B (areas), Q_A (volume flow
delivered into port A through the plate, sum m_A,i / rho0) and Q_B (from port B into the
chambers). (Mean port flows: meter them with ``bentaxis.PortMeter``.)

Kidney geometry (ValvePlateGeometry)
------------------------------------
Everything lives on the pitch circle of radius R_p, developed into a straight line (arc
length s = R_p * angle; the curvature across the slot width is neglected, w << R_p).
Angles are piston angles phi_i as in the area tables (0 at inner dead centre, increasing
with the shaft angle): with the defaults, kidney B spans the expansion stroke (0-180 deg)
and kidney A the compression stroke.

* Valve-plate kidney X (X = A, B): a round-ended slot (stadium) whose tips are at the angles
  thX_start < thX_end (the kidney may straddle 0: angles are wrapped).
* Cylinder-block opening (the kidney in the block at each chamber): a stadium of tip-to-tip
  arc length L_c, centred at phi_i.
* Both slots are given the width w = min(w_k, w_c) (the narrower slot governs the passage),
  end radius r = w/2, with the tips kept where they are. The overlap of two collinear
  stadiums of equal width is exact (``laws.slot_overlap_area``): with L the signed overlap of
  the two centre segments (kidney [start + r, end - r], opening phi_i +- (L_c/2 - r), in arc
  length), A = pi r^2 + 2 r L for L >= 0, the lens of the two end circles for -2r < L < 0,
  0 beyond; C1 in L. L itself, a min minus a max, has corners where the opening starts or
  stops being inside the kidney (the trapezoid corners of a timing table): there the min
  and max are rounded over the arc length ``edge_round`` (``laws.smooth_min``, ``smooth_max``,
  exact outside it, a rounded edge in reality). The area is thus C1 in phi: smooth opening
  and closing, no kink. Full opening (opening inside the kidney by more than edge_round):
  A_full = pi r^2 + 2 r (L_c - 2r).
* Relief grooves (silencing notches) ahead of the kidney start (``lead``, length in angle
  notchX_lead_len, cross-section notchX_lead_area at the kidney) and behind its end (``trail``),
  in parallel with the kidney. The groove's controlling section is its cross-section where
  the block opening's tip is: ``notch_shape: triangular`` (groove section growing linearly
  from 0 at the notch tip to the full section at the kidney: A = A_n s/L_n) or ``constant``
  (constant section A_n, reached over the first 10 % of the groove). It fades out linearly
  while the opening's other tip sweeps the groove (the opening then overlaps the kidney
  itself, and the groove is bypassed). The ramps have C1 corners (``laws.smooth_ramp``,
  10 %). Lengths of 0 switch a groove off.

Defaults: the timing of benchmark B1's tables with rounded corners (opening 20 deg long at
R_p = 32.8 mm, kidney B tips at 20 and 160 deg: opening from 10 to 30 deg, closing from 150 to
170 deg; kidney A the same 180 deg later; full area 80 mm^2 with w = 8.28 mm).

``ValvePlateGeometry.areas(values, phi)`` evaluates the same area law numerically (for
plotting, or to tabulate it for a ``ValvePlateTable``: tabulated finely, the two plates give
the same results, checked in tests/test_bentaxis_fluid.py).
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import (orifice_mass_flow, periodic_table, reference_density,
                                     slot_overlap_area, smooth_max, smooth_min, smooth_ramp)
from hydrospice.ports import Hydraulic, SignalIn
from hydrospice.ports.errors import ParameterError
from hydrospice.ports.units import parse_quantity

from .geometry import SH7V55_GEOMETRY as GEOM

#: fraction of a constant-section groove over which its section builds up
CONSTANT_NOTCH_RAMP = 0.1
#: relative width of the rounded corners of the groove ramps (laws.smooth_ramp)
NOTCH_CORNER = 0.1


def _wrap(a):
    """Angle difference wrapped to [-pi, pi)."""
    return a - 2 * math.pi * ca.floor((a + math.pi) / (2 * math.pi))


class _ValvePlate(Component):
    """Common ports and orifice equations of the valve plates (see the module docstring)."""
    n_p = Param("1", GEOM.n_p, "number of pistons (chambers)", structural=True, min=1)
    A = Hydraulic(doc="port-A volume side")
    B = Hydraulic(doc="port-B volume side")
    cA = Hydraulic("n_p", doc="chamber side of the port-A openings")
    cB = Hydraulic("n_p", doc="chamber side of the port-B openings")
    angle = SignalIn("rad", width="n_p", doc="piston angles phi_i (0 at inner dead centre)")
    Cq_max = Param("1", 0.7, "maximum flow coefficient", min=0, max=1)
    lambda_crit = Param("1", 1000.0, "critical flow number", min=1e-6)
    mA = Var("kg/s", 0.0, "mass flows chamber i -> port A", width="n_p", fixed=False,
             nominal=1.0)
    mB = Var("kg/s", 0.0, "mass flows port B -> chamber i", width="n_p", fixed=False,
             nominal=1.0)

    def opening_areas(self, phi):
        """(A_A, A_B): (n_p, 1) SX areas at the piston angles phi (rad)."""
        raise NotImplementedError

    def equations(self, m):
        A_A, A_B = self.opening_areas(self.angle.u)
        f = self.fluid
        pA, pB = self.A.p, self.B.p
        pc_A, pc_B = self.cA.p, self.cB.p
        # the flows are variables: solved once, shared by the chamber and port equations
        m_A, m_B = self.mA, self.mB
        m.eq(m_B, orifice_mass_flow(f, pB, pc_B, A_B, self.Cq_max, self.lambda_crit), "orificeB")
        m.eq(m_A, orifice_mass_flow(f, pc_A, pA, A_A, self.Cq_max, self.lambda_crit), "orificeA")
        m.eq(self.cB.m, -m_B, "flowB")
        m.eq(self.B.m, ca.sum1(m_B), "massB")
        m.eq(self.cA.m, m_A, "flowA")
        m.eq(self.A.m, -ca.sum1(m_A), "massA")
        rho0 = reference_density(f)
        m.output("A_A", A_A, "m^2", "opening areas chamber i - port A")
        m.output("A_B", A_B, "m^2", "opening areas port B - chamber i")
        if rho0 is not None:
            m.output("Q_A", ca.sum1(m_A) / rho0, "m^3/s", "flow into port A (mass / rho0)")
            m.output("Q_B", ca.sum1(m_B) / rho0, "m^3/s", "flow out of port B (mass / rho0)")


class ValvePlateTable(_ValvePlate, type_name="bentaxis.ValvePlateTable"):
    """Valve plate with opening areas from tables of area (m^2) against piston angle (deg),
    periodic over 360 deg, linear interpolation; Eq. 3 orifices between port A/B (scalar) and
    the n_p chambers. Tables need not start at 0 or end at 360: they are extended
    periodically. The tables are data (structural: fixed at build time, any length; long
    CAD tables are looked up by binary search); the factors k_A, k_B scale them
    (calibration, sweeps without rebuilding). See the module docstring."""
    phi_A = Param("deg", [0.0, 360.0], "angles of the area_A table (degrees)", structural=True)
    area_A = Param("m^2", [0.0, 0.0], "opening areas chamber - port A at phi_A",
                   structural=True)
    phi_B = Param("deg", [0.0, 360.0], "angles of the area_B table (degrees)", structural=True)
    area_B = Param("m^2", [0.0, 0.0], "opening areas port B - chamber at phi_B",
                   structural=True)
    k_A = Param("1", 1.0, "scale factor of the area_A table", min=0)
    k_B = Param("1", 1.0, "scale factor of the area_B table", min=0)

    def validate(self):
        for x, y in (("phi_A", "area_A"), ("phi_B", "area_B")):
            for key, unit in ((x, "deg"), (y, "m^2")):
                vals = self.values[key]
                if not isinstance(vals, (list, tuple)):
                    raise ParameterError(f"expected a list of values in {unit}",
                                         component=self.name, item=key)
                try:
                    self.values[key] = [parse_quantity(v, unit) for v in vals]
                except ParameterError as e:
                    raise ParameterError(e.message, component=self.name, item=key) from None
            xs, ys = self.values[x], self.values[y]
            if len(xs) != len(ys):
                raise ParameterError(f"{x} has {len(xs)} angles but {y} has {len(ys)} areas",
                                     component=self.name, item=y)
            if len(xs) < 2 or any(b < a for a, b in zip(xs, xs[1:])):
                raise ParameterError("angles must be at least two, non-decreasing",
                                     component=self.name, item=x)
            if xs[-1] - xs[0] > 360.0:
                raise ParameterError("the table spans more than 360 degrees",
                                     component=self.name, item=x)
            if min(ys) < 0:
                raise ParameterError("areas must not be negative", component=self.name,
                                     item=y)

    @staticmethod
    def periodic_points(xs, ys):
        """Table over exactly [0, 360] (degrees) by periodic extension, like np.interp with
        period=360: points shifted into [0, 360), sorted, closed by the wrap-around segment."""
        xs = [float(x) for x in xs]
        ys = [float(y) for y in ys]
        if xs[0] == 0.0 and xs[-1] == 360.0:
            return xs, ys
        pts = sorted(((x % 360.0, k) for k, x in enumerate(xs)), key=lambda t: t[0])
        xw = [p[0] for p in pts]
        yw = [ys[p[1]] for p in pts]
        # value at 0 (= 360) on the segment from the last point to the first (+360)
        x0, x1 = xw[-1] - 360.0, xw[0]
        y0, y1 = yw[-1], yw[0]
        y_at0 = y1 if x1 == x0 else y0 + (y1 - y0) * (0.0 - x0) / (x1 - x0)
        return [0.0] + xw + [360.0], [y_at0] + yw + [y_at0]

    def opening_areas(self, phi):
        deg = phi * (180.0 / math.pi)
        out = []
        for x, y, k in (("phi_A", "area_A", self.k_A), ("phi_B", "area_B", self.k_B)):
            xs, ys = self.periodic_points(self.values[x], self.values[y])
            out.append(k * periodic_table(deg, xs, ys))
        return out[0], out[1]


class ValvePlateGeometry(_ValvePlate, type_name="bentaxis.ValvePlateGeometry"):
    """Valve plate with kidney ports of a parametric geometry: overlap of the cylinder-block
    opening (stadium of length L_c, width w_c) with the valve-plate kidney (stadium between
    the tip angles th*_start, th*_end, width w_k) on the pitch circle R_p (exact C1 overlap of
    equal-width stadiums, w = min(w_k, w_c)), plus optional relief grooves (silencing notches)
    ahead of / behind each kidney. See the module docstring."""
    notch_shape = Param("1", "triangular", "relief-groove section: triangular | constant",
                        structural=True, choices=("triangular", "constant"))
    R_p = Param("m", GEOM.R_A, "pitch radius of the ports", min=1e-6)
    w_k = Param("m", 8.28e-3, "valve-plate kidney width", min=1e-9)
    w_c = Param("m", 8.28e-3, "cylinder-block opening width", min=1e-9)
    L_c = Param("m", 11.45e-3, "cylinder-block opening length (tip to tip, arc)", min=1e-9)
    edge_round = Param("m", 0.5e-3, "rounding of the opening/closing edges (arc length)",
                       min=1e-9)
    thA_start = Param("rad", math.radians(200.0), "kidney A first tip (piston angle)")
    thA_end = Param("rad", math.radians(340.0), "kidney A last tip")
    thB_start = Param("rad", math.radians(20.0), "kidney B first tip")
    thB_end = Param("rad", math.radians(160.0), "kidney B last tip")
    notchA_lead_len = Param("rad", 0.0, "groove ahead of kidney A: length (angle)", min=0)
    notchA_lead_area = Param("m^2", 0.0, "groove ahead of kidney A: section at the kidney",
                             min=0)
    notchA_trail_len = Param("rad", 0.0, "groove behind kidney A: length", min=0)
    notchA_trail_area = Param("m^2", 0.0, "groove behind kidney A: section", min=0)
    notchB_lead_len = Param("rad", 0.0, "groove ahead of kidney B: length (angle)", min=0)
    notchB_lead_area = Param("m^2", 0.0, "groove ahead of kidney B: section at the kidney",
                             min=0)
    notchB_trail_len = Param("rad", 0.0, "groove behind kidney B: length", min=0)
    notchB_trail_area = Param("m^2", 0.0, "groove behind kidney B: section", min=0)

    def validate(self):
        v = self.values
        w = min(v["w_k"], v["w_c"])
        if v["L_c"] < w:
            raise ParameterError(f"the block opening is shorter ({v['L_c']:g} m) than wide "
                                 f"({w:g} m)", component=self.name, item="L_c")
        for X in "AB":
            span = (v[f"th{X}_end"] - v[f"th{X}_start"]) * v["R_p"]
            if span < w:
                raise ParameterError(f"kidney {X} is shorter ({span:g} m of arc) than wide "
                                     f"({w:g} m)", component=self.name, item=f"th{X}_end")
            if v[f"th{X}_end"] - v[f"th{X}_start"] >= 2 * math.pi:
                raise ParameterError(f"kidney {X} spans a full turn", component=self.name,
                                     item=f"th{X}_end")

    @staticmethod
    def area_law(phi, g, shape="triangular"):
        """(A_A, A_B) at piston angles ``phi`` (SX or DM column) for the geometry values ``g``
        (a mapping name -> SX symbol or float). The one implementation of the geometry."""
        R = g["R_p"]
        e = g["edge_round"]
        r = ca.fmin(g["w_k"], g["w_c"]) / 2
        hc = g["L_c"] / 2 - r                    # half centre segment of the opening (arc)
        tip_c = g["L_c"] / (2 * R)               # half tip-to-tip length of the opening (rad)
        out = []
        for X in "AB":
            th_s, th_e = g[f"th{X}_start"], g[f"th{X}_end"]
            mid = (th_s + th_e) / 2
            hk = (th_e - th_s) / 2 * R - r       # half centre segment of the kidney (arc)
            d = _wrap(phi - mid) * R             # opening centre relative to kidney centre
            L = smooth_min(hk, d + hc, e) - smooth_max(-hk, d - hc, e)
            A = slot_overlap_area(L, r)
            for end, sgn in (("lead", 1), ("trail", -1)):
                Ln, An = g[f"notch{X}_{end}_len"], g[f"notch{X}_{end}_area"]
                Lsafe = ca.fmax(Ln, 1e-12)
                if end == "lead":    # groove [th_s - Ln, th_s]; the opening comes from below
                    near = _wrap(phi + tip_c - (th_s - Ln))   # leading tip into the groove
                    far = _wrap(th_s - (phi - tip_c))         # trailing tip before the kidney
                else:                # groove [th_e, th_e + Ln]; mirror image
                    near = _wrap((th_e + Ln) - (phi - tip_c))
                    far = _wrap((phi + tip_c) - th_e)
                if shape == "triangular":
                    f_in = smooth_ramp(near / Lsafe, NOTCH_CORNER)
                else:
                    f_in = smooth_ramp(near / (CONSTANT_NOTCH_RAMP * Lsafe), NOTCH_CORNER)
                f_out = smooth_ramp(far / Lsafe, NOTCH_CORNER)
                A = A + ca.if_else(Ln > 0, An * f_in * f_out, 0)
            out.append(A)
        return out[0], out[1]

    _GEOMETRY = ("R_p", "w_k", "w_c", "L_c", "edge_round",
                 "thA_start", "thA_end", "thB_start", "thB_end",
                 "notchA_lead_len", "notchA_lead_area", "notchA_trail_len", "notchA_trail_area",
                 "notchB_lead_len", "notchB_lead_area", "notchB_trail_len", "notchB_trail_area")

    def opening_areas(self, phi):
        g = {k: getattr(self, k) for k in self._GEOMETRY}
        return self.area_law(phi, g, self.notch_shape)

    @classmethod
    def areas(cls, values: dict, phi):
        """Numeric (A_A, A_B) arrays at the piston angles ``phi`` (rad, array) for SI
        ``values`` (defaults for the missing ones): to plot the timing or to tabulate it for
        a ValvePlateTable."""
        decl = cls.parameters()
        g = {k: float(values.get(k, decl[k].default)) for k in cls._GEOMETRY}
        shape = values.get("notch_shape", decl["notch_shape"].default)
        ph = ca.DM(np.asarray(phi, float).ravel())
        a, b = cls.area_law(ph, g, shape)
        return np.array(ca.DM(a)).ravel(), np.array(ca.DM(b)).ravel()
