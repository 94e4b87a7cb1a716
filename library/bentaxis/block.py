"""Cylinder block of a bent-axis unit: the seed's section 3 and appendix A (Table 5, Eq. A1-A2).

The block (with the central pivot, rigidly joined to it as in the seed) turns about its axis
z' at the shaft speed omega; it is quasi-static: its force and moment equilibrium about the
pivot centre O, in the frame O' (docs/bentaxis-mechanics.md), determines the unknown reaction
of the valve plate and, when the contact point saturates, the lateral reaction of the shaft.

Ports (frame O', O at the origin)
---------------------------------
* ``B`` FrameForce("O'", n_p): piston / bore contacts. The block DEFINES the bore axes: the
  x', y' of r = OB_i', on the pitch circle R_m, in phase with the ball joints A_i (Eq. 10 form,
  ``laws.pitch_circle_points``): (B_i)_x'y' = (-R_m sin th_i, R_m cos th_i); the depth z'_B,i
  of the piston head on its bore axis is the pistons' (``PistonSet``),
  th_i = phi + theta_0 + 2 pi i / n_p (phi the shaft angle at ``drive``; 0 at inner dead
  centre with the unit's rotation ``laws.R_unit_O_to_Oprime``). f = F_(pi-cb),i (the pistons'
  force on the block, their friction reaction included).
* ``O`` FrameForce("O'"): the central pivot; r is defined by the shaft (0). f = F_(sh-cb):
  F_(sh-cb)z' = F_sp = F_pre + k_sp dx_sp (the pivot spring, section 3.1.1, pushes the block
  towards the plate), F_(sh-cb)x', y' = 0 unless H_2 saturates (below).
* ``vp`` Frame("O'"): the valve-plate contact; r defined by the plate (the point of the z'
  axis at L_OM + L_cb). f = F_(vp-cb), t = its moment about r: the plate's axial force acts
  at H_2, its lateral force at the axis point of the rear plane (see "Plate force and
  energy"), plus the viscous moment of the gap (Eq. 32):
      t = (H_2 - r) x (0, 0, F_(vp-cb)z') + (0, 0, M_cb_visc).
* ``ch`` (n_p), ``pA``, ``pB``, ``case``: hydraulic, pressures only (m = 0).
* ``drive`` Rotary: reads phi, omega; tau = the synchronising torque the shaft puts on the
  block so that it turns with the shaft: the unknown of the z' row of A2,
  tau = -(M_cb_visc + M_cb_cl + sum_i (OB_i x F_(pi-cb),i)_z'). It carries the block's losses
  (Eq. B7's M_cb_fr; M_cb_visc, M_cb_cl < 0 for omega > 0) and returns to the shaft the power
  the pistons' contact forces put into the block (outputs M_cb_sync, P_contact).
* ``beta`` SignalIn: the bent-axis angle (weight rotated with ``R_unit_O_to_Oprime``, Eq. 13).

Geometry (a designer's parameterisation; the seed's Fig. 7 is not in the text)
-------------------------------------------------------------------------------
Front face at z' = L_OM, rear face (a convex spherical cap of radius R_sph whose apex is at
z' = L_OM + L_cb on the axis: sphere centre z_c = L_OM + L_cb - R_sph; R_sph = L_OM + L_cb
puts it at O, the self-aligning design) against the valve plate. Radii on the rear face, from
the axis: inner sealing land R_1..R_2, kidney band R_2..R_3 (where the chamber openings
are), outer sealing land R_3..R_4; the rear face inside R_1 (the pivot bore) and outside R_4
(relieved) is at case pressure. Bores of diameter D_bore on the pitch circle R_m. Openings of
the chambers on the rear face: ellipses (the seed's "elliptical area") centred on the port
pitch radius R_p = (R_2 + R_3)/2, radial semi-axis (R_3 - R_2)/2 (they span the kidney band),
tangential semi-axis a_open. Sector i of the rear face lies between openings i and i+1
(angle alpha = 2 pi / n_p, bisector th_i + alpha/2). The areas, z' projections:

  A_cb4 = pi D_bore^2 / 4           bore floor (chamber pressure p_i pushes towards the plate)
  A_cb5 = pi a_open (R_3 - R_2)/2   opening on the rear face (no block surface: -p_i A_cb5)
  A_cb1 = alpha (R_2^2 - R_1^2)/2   inner land sector,  mean pressure (pbar_i + p_ca) / 2
  A_cb2 = alpha (R_3^2 - R_2^2)/2 - A_cb5   bridge between two openings,  pbar_i
  A_cb3 = alpha (R_4^2 - R_3^2)/2   outer land sector,  mean pressure (pbar_i + p_ca) / 2
  A_cbF = pi D_cb^2/4 - n_p A_cb4   front face at case pressure (towards the plate)
  A_cbR = pi R_1^2 + pi (D_cb^2/4 - R_4^2)   rear face at case pressure (away from the plate)

pbar_i = (p_i + p_i+1)/2: the mean of the two chambers bounding the sector (the seed's "mean
pressure defined by the boundary conditions", linear trend, no logarithmic profile).
Eq. 27 push: F_cb_push = sum_i p_i (A_cb4 - A_cb5) (+z'); Eq. 26 pull:
F_cb_pull = -sum_i (A_cb1 p1_i + A_cb2 pbar_i + A_cb3 p3_i) (-z'); Eq. 29 case:
F_cb_ca = p_ca (A_cbF - A_cbR). Points of application (Varignon, Eq. 30-31): A_cb4 at the bore
axis (R_m), A_cb5 at the opening centre (R_p), sectors at their centroids
(``laws.annular_sector_centroid``; the bridge's = the band sector's minus the two half
ellipses', each half's centroid 4 a_open / (3 pi) off the sector edge, flat-ellipse
approximation). H_1F, H_1R = M / F (x', y'; z' is immaterial for z' forces, reported in the
rear plane). With every pressure equal the areas close the block's surface: the net
hydrostatic force and moment are zero (tested).

Eq. 28 tilt: the spherical zone R_1..R_4 projects laterally (``laws.spherical_zone_lateral_J``);
the half on kidney A's side (bisector psi_A, the piston angle of the plate's kidney A) is at
p_A in the band and (p_A + p_ca)/2 on the lands, the other half at p_B, so that
F_cb_tilt = (p_B - p_A) A_cb6 e(psi_A), A_cb6 = 2 [J_band + (J_in + J_out)/2], e(psi) =
(-sin psi, cos psi, 0) (the case-pressure parts cancel). It acts at G_Ac6 = (0, 0, z_6) with
z_6 = z_c + sum w (b^3 - a^3)/3 / sum w J (the lateral force's centroid on the sphere).

Eq. 32: viscous moment of the spherical gap h_CV over the lands (inner, outer: full turn)
and over the block's bridges in the kidney band where they face the plate's bridges (angle
2 pi - 2 kidney_span, times the fraction of the band that is block surface); closed form of
``laws.gap_viscous_moment`` (``gap_shape``: spherical, or flat = the seed's r dr dtheta).
Eq. 33: churning ``laws.block_churning_moment`` (D_cb, h_ca, L_cb). Viscosity at p_ca.
Mixed friction of the sealing face (the seed's calibration unknown f_(cb-vp), section 7; the
seed writes no law for it): a Coulomb moment on the plate's axial force at the middle of the
face, M_cb_fr = -f_cb_vp |F_(vp-cb)z'| R_fr tanh(omega / w_s), R_fr = (R_1 + R_4)/2 unless
given; it adds to Eq. 32's moment (default f_cb_vp = 0: the film alone).

Equilibrium (Table 5) and the position of H_2 (appendix A.1), ``h2_assumption``
-------------------------------------------------------------------------------
Known: weight F_cb_g at G_cb (0, 0, L_OM + G_frac L_cb), push, pull, tilt, case forces,
piston forces at B_i, spring F_sp at O, churning and drive torques. Unknown: F_(vp-cb) (3),
F_(sh-cb)x', y', H_2 = (x_H2, y_H2, L_OM + L_cb), the drive torque: 8 unknowns, 6 equations
A1-A2.

* ``none``: no assumption; the model is under-determined by 2 (structure check reports it).
* ``plane`` (A.1): H_2 lies in the x'y'-parallel plane at L_OM + L_cb. The Vars x_H2, y_H2
  are the point of the equilibrium with F_(sh-cb)x', y' = 0 (two equations:
  y_H2 F0_z - z_H F0_y + M_E,x = 0, z_H F0_x - x_H2 F0_z + M_E,y = 0 with F0 = -F_E the
  plate force that balances the known forces F_E, moments M_E about O). The contact point is
  H_2 = (x_H2, y_H2) rho_s / rho, rho = |(x_H2, y_H2)|, rho_s = ``smooth_saturation``(rho,
  R_contact, sat_width R_contact): the radial projection onto the contact disc (C1 corner).
  The six equations A1-A2 are then written with this H_2 and determine F_(vp-cb) (3),
  F_(sh-cb)x', y' and the drive torque: inside the disc they give F_(sh-cb)x', y' = 0 exactly (the
  seed's first step); saturated, the plate's lateral force changes so that the moment about
  x', y' is carried at the boundary, and the shaft reactions F_(sh-cb)x', y' restore the
  force balance (the seed's "reintroduction of the shaft reactions"). 8 equations, 8
  unknowns, all explicit or small linear loops (solved symbolically at build time).
  ``saturate: false``: the pure A.1 (H_2 free, F_(sh-cb)x', y' = 0). H_2 is M / F_z: the
  plate's axial reaction must not vanish (the pivot spring preload keeps it away from 0).

Plate force and energy (a documented choice). The block turns about z' and the plate does
not, so any moment of the plate's force about z' would take power out of the block without a
loss to show for it. A lubricated face of revolution about z' (the spherical face here) is
pushed normal to itself, and such forces have no moment about z'; so the plate's force is
taken as its axial part F_(vp-cb)z' at H_2 (the centre of pressure of the film, which is what
the appendix A.1 plane locates) and its lateral part through the axis point of the rear
plane, and its only moment about z' is Eq. 32's viscous one. The x', y' moments are the same
as with the whole force at H_2 (they depend on the lateral force's z' only), so A.1's H_2 is
unchanged. Where the seed balances the block's z' moments by a plate reaction, here the
block turns with the shaft (as if synchronised by the pistons or a joint) and the z' row of
A2 gives the synchronising torque at ``drive``.

Deviations and assumptions (documented choices): the lateral force of the inclined channels is neglected (as in the
seed); the block's inertia about x' is neglected when beta varies (quasi-static).
"""
from __future__ import annotations

import math

import casadi as ca

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import (R_unit_O_to_Oprime, annular_sector_area,
                                     annular_sector_centroid, block_churning_moment,
                                     coulomb_friction, cross_rows, gap_viscous_moment,
                                     piston_angles, pitch_circle_points, radial_direction,
                                     safe_div, smooth_abs, smooth_saturation,
                                     spherical_zone_lateral_J)
from hydrospice.ports import FrameForce, Frame, Hydraulic, Rotary, SignalIn
from hydrospice.ports.errors import ParameterError

from .geometry import SH7V55_GEOMETRY as GEOM


def _col_sum(M):
    """(n, 3) -> (1, 3) sum of the rows."""
    return ca.sum1(M)


def _z_force(Fz, n):
    """(n, 1) column of z' forces -> (n, 3) force rows."""
    return ca.horzcat(ca.DM.zeros(n, 1), ca.DM.zeros(n, 1), Fz)


def block_geometry(g):
    """Areas (m^2), centroid radii and lateral-projection data of the block's faces from the
    geometry ``g`` (mapping name -> SX or float; n_p an int). See the module docstring."""
    n = g["n_p"]
    alpha = 2 * math.pi / n
    R1, R2, R3, R4 = g["R_1"], g["R_2"], g["R_3"], g["R_4"]
    b_open = (R3 - R2) / 2
    R_p = (R2 + R3) / 2
    out = {"alpha": alpha, "R_p": R_p}
    out["A4"] = math.pi * g["D_bore"] ** 2 / 4
    out["A5"] = math.pi * g["a_open"] * b_open
    out["A1"] = annular_sector_area(R1, R2, alpha)
    out["A3"] = annular_sector_area(R3, R4, alpha)
    A_band = annular_sector_area(R2, R3, alpha)
    out["A2"] = A_band - out["A5"]
    out["AF"] = math.pi * g["D_cb"] ** 2 / 4 - n * out["A4"]
    out["AR"] = math.pi * R1 ** 2 + math.pi * (g["D_cb"] ** 2 / 4 - R4 ** 2)
    out["c1"] = annular_sector_centroid(R1, R2, alpha)
    out["c3"] = annular_sector_centroid(R3, R4, alpha)
    # bridge: band sector minus the two half openings bounding it (moment along the bisector)
    half_open = out["A5"] * (R_p * math.cos(alpha / 2)
                             + 4 * g["a_open"] / (3 * math.pi) * math.sin(alpha / 2))
    out["c2"] = (A_band * annular_sector_centroid(R2, R3, alpha) - half_open) / out["A2"]
    # lateral projection of the spherical cap (Eq. 28), weights 1 (band), 1/2 (lands)
    Rs = g["R_sph"]
    J_in = spherical_zone_lateral_J(Rs, R1, R2)
    J_band = spherical_zone_lateral_J(Rs, R2, R3)
    J_out = spherical_zone_lateral_J(Rs, R3, R4)
    Jw = J_band + (J_in + J_out) / 2
    cubes = ((R3 ** 3 - R2 ** 3) + ((R2 ** 3 - R1 ** 3) + (R4 ** 3 - R3 ** 3)) / 2) / 3
    out["A6"] = 2 * Jw
    z_c = g["L_OM"] + g["L_cb"] - Rs
    out["z_c"] = z_c
    out["z6"] = z_c + cubes / Jw
    out["band_solid"] = 1 - n * out["A5"] / annular_sector_area(R2, R3, 2 * math.pi)
    return out


class CylinderBlock(Component, type_name="bentaxis.CylinderBlock"):
    """Cylinder block (with the central pivot) of a bent-axis unit: pressure forces Eq. 26-31,
    viscous and churning moments Eq. 32-33, equilibrium Table 5 (A1-A2) with the position of
    the plate reaction H_2 by appendix A.1 (``h2_assumption``). See the module docstring."""
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    h2_assumption = Param("1", "plane", "plane (appendix A.1) | none (Table 5 as it is: "
                          "under-determined by 2)", structural=True, choices=("plane", "none"))
    saturate = Param("1", True, "plane: keep H_2 on the contact disc R_contact (shaft "
                     "reactions take the rest)", structural=True)
    gap_shape = Param("1", "spherical", "Eq. 32 area element: spherical | flat",
                      structural=True, choices=("spherical", "flat"))

    B = FrameForce("O'", "n_p", doc="piston / bore contacts B_i (r x', y' defined here: the "
                   "bore axes; z' by the pistons)")
    O = FrameForce("O'", doc="central pivot at O (r from the shaft); f = F_sh_cb")
    vp = Frame("O'", doc="valve-plate contact (r from the plate); f = F_vp_cb, t = moment")
    ch = Hydraulic("n_p", doc="chamber pressures (no flow)")
    pA = Hydraulic(doc="port A pressure (no flow)")
    pB = Hydraulic(doc="port B pressure (no flow)")
    case = Hydraulic(doc="case pressure (no flow)")
    drive = Rotary(doc="shaft speed node: phi, omega; tau = synchronising torque (A2, z')")
    beta = SignalIn("rad", doc="bent-axis angle (magnitude)")

    # kinematics
    R_m = Param("m", GEOM.R_A, "pitch radius of the piston contacts B_i", min=0)
    theta_0 = Param("rad", 0.0, "phase of piston 0 (th_i = phi + theta_0 + 2 pi i / n_p)")
    # geometry
    L_OM = Param("m", GEOM.L_OM, "distance O -> block front face along z'", min=0)
    L_cb = Param("m", GEOM.L_cb, "block length", min=0)
    D_cb = Param("m", 0.100, "block outer diameter", min=0)
    D_bore = Param("m", GEOM.D_pi, "bore diameter (A_cb4)", min=0)
    R_1 = Param("m", GEOM.R_1, "inner land, inner radius", min=0)
    R_2 = Param("m", GEOM.R_2, "inner land outer radius = kidney band inner radius", min=0)
    R_3 = Param("m", GEOM.R_3, "kidney band outer radius = outer land inner radius", min=0)
    R_4 = Param("m", GEOM.R_4, "outer land, outer radius", min=0)
    a_open = Param("m", 5.0e-3, "tangential semi-axis of the elliptical openings (A_cb5)", min=0)
    R_sph = Param("m", GEOM.R_sph, "radius of the spherical rear face (convex)", min=0)
    R_contact = Param("m", 0.035, "radius of the contact disc for H_2 (appendix A.1)", min=0)
    sat_width = Param("1", 0.02, "half-width of the saturation corner / R_contact", min=1e-6,
                      max=0.5)
    psi_A = Param("rad", 1.5 * math.pi, "piston angle of the bisector of kidney A (tilt side)")
    kidney_span = Param("rad", math.radians(160.0), "angular span of each plate kidney "
                        "(no shear over it, Eq. 32)", min=0, max=math.pi)
    h_CV = Param("m", GEOM.h_CV, "block / valve-plate gap height (Eq. 32)", min=0)
    h_ca = Param("m", 5e-3, "radial clearance block / casing (Eq. 33)", min=0)
    f_cb_vp = Param("1", 0.0, "mixed-friction coefficient block / valve plate (the seed's "
                    "f_(cb-vp), section 7; 0: the film alone, Eq. 32)", min=0)
    R_fr = Param("m", 0.0, "radius of the mixed friction on the sealing face (0: the middle "
                 "of the face, (R_1 + R_4) / 2)", min=0)
    w_s = Param("rad/s", 0.1, "angular-velocity scale of the smooth sign of the friction",
                min=1e-9)
    eps_N = Param("N", 1e-3, "smoothing of the normal force's magnitude", min=1e-12)
    # mass and pivot spring
    m_cb = Param("kg", 3.0, "mass of block and pivot", min=0)
    G_frac = Param("1", 0.5, "centre of mass at L_OM + G_frac L_cb on z'", min=0, max=1)
    g_x = Param("m/s^2", 0.0, "gravity in the fixed frame O, x")
    g_y = Param("m/s^2", -9.81, "gravity in the fixed frame O, y")
    g_z = Param("m/s^2", 0.0, "gravity in the fixed frame O, z")
    F_pre = Param("N", 1000.0, "pivot spring force at its installed length", min=0)
    k_sp = Param("N/m", 1e5, "pivot spring rate", min=0)
    dx_sp = Param("m", 0.0, "extra compression of the pivot spring (shims, wear)")

    x_H2 = Var("m", 0.0, "H_2 x' (plane: before the saturation on R_contact)", fixed=False,
               nominal=0.01)
    y_H2 = Var("m", 0.0, "H_2 y' (plane: before the saturation on R_contact)", fixed=False,
               nominal=0.01)

    def validate(self):
        v, nm = self.values, self.name
        if v["R_contact"] > v["D_cb"] / 2:
            raise ParameterError(f"R_contact = {v['R_contact']:g} m is larger than the block "
                                 f"radius D_cb/2 = {v['D_cb'] / 2:g} m", component=nm,
                                 item="R_contact")
        if not 0 <= v["R_1"] < v["R_2"] < v["R_3"] < v["R_4"]:
            raise ParameterError("need R_1 < R_2 < R_3 < R_4", component=nm, item="R_4")
        if v["R_4"] > v["D_cb"] / 2:
            raise ParameterError("the outer land R_4 exceeds the block radius", component=nm,
                                 item="R_4")
        if v["R_4"] >= v["R_sph"]:
            raise ParameterError("R_sph must exceed R_4", component=nm, item="R_sph")
        if v["R_m"] + v["D_bore"] / 2 > v["D_cb"] / 2:
            raise ParameterError("the bores leave the block (R_m + D_bore/2 > D_cb/2)",
                                 component=nm, item="R_m")
        if v["a_open"] * 2 >= 2 * math.pi * v["R_2"] / v["n_p"]:
            raise ParameterError("the openings overlap (2 a_open >= 2 pi R_2 / n_p)",
                                 component=nm, item="a_open")
        if v["h_CV"] <= 0 or v["h_ca"] <= 0:
            raise ParameterError("gap heights must be positive", component=nm,
                                 item="h_CV" if v["h_CV"] <= 0 else "h_ca")

    @classmethod
    def geometry(cls, values: dict | None = None) -> dict:
        """Numeric areas / centroids for SI ``values`` (defaults for the missing ones)."""
        decl = cls.parameters()
        values = values or {}
        g = {k: values.get(k, p.default) for k, p in decl.items()}
        return {k: float(v) for k, v in block_geometry(g).items()}

    def equations(self, m):
        n = self.n_p
        g = {k: getattr(self, k) for k in ("R_1", "R_2", "R_3", "R_4", "D_bore", "a_open",
                                           "D_cb", "R_sph", "L_OM", "L_cb")}
        g["n_p"] = n
        geo = block_geometry(g)
        # ---------------------------------------------------------------- kinematics
        phi, w = self.drive.phi, self.drive.w
        th = piston_angles(phi, self.theta_0, n)
        m.eq(self.B.r[:, 0:2], pitch_circle_points(self.R_m, th, 0)[:, 0:2], "bore_axes")
        z_R = self.L_OM + self.L_cb                     # rear plane (H_2, H_1R)
        # ---------------------------------------------------------------- pressures (no flow)
        m.eq(self.ch.m, 0, "ch_noflow")
        m.eq(self.pA.m, 0, "pA_noflow")
        m.eq(self.pB.m, 0, "pB_noflow")
        m.eq(self.case.m, 0, "case_noflow")
        K = self._pressure_loads(geo, th, z_R)
        # ---------------------------------------------------------------- weight (Eq. 13 form)
        g_O = ca.vertcat(self.g_x, self.g_y, self.g_z)
        K["F_g"] = (self.m_cb * ca.mtimes(R_unit_O_to_Oprime(self.beta.u), g_O)).T
        r_G = ca.horzcat(0, 0, self.L_OM + self.G_frac * self.L_cb)
        K["M_g"] = cross_rows(r_G, K["F_g"])
        # ---------------------------------------------------------------- pistons
        K["F_pi"] = _col_sum(self.B.f)
        K["M_pi"] = _col_sum(cross_rows(self.B.r, self.B.f))
        losses = self._losses(geo, w)
        E = self._equilibrium(m, K, losses, z_R)
        self._outputs(m, geo, phi, w, th, z_R, K, losses, E)

    def _pressure_loads(self, geo, th, z_R):
        """Push (Eq. 27, 31), pull (Eq. 26, 30), tilt (Eq. 28) and case (Eq. 29) forces on
        the block and their moments about O."""
        n = self.n_p
        p = self.ch.p
        p_ca, p_A, p_B = self.case.p, self.pA.p, self.pB.p
        p_next = ca.vertcat(p[1:], p[0]) if n > 1 else p
        pbar = (p + p_next) / 2
        p_land = (pbar + p_ca) / 2
        th_mid = th + geo["alpha"] / 2
        # ---------------------------------------------------------------- push (Eq. 27, 31)
        F4 = _z_force(p * geo["A4"], n)
        F5 = _z_force(-p * geo["A5"], n)
        r4 = pitch_circle_points(self.R_m, th, z_R)
        r5 = pitch_circle_points(geo["R_p"], th, z_R)
        F_push = _col_sum(F4 + F5)
        M_push = _col_sum(cross_rows(r4, F4) + cross_rows(r5, F5))
        # ---------------------------------------------------------------- pull (Eq. 26, 30)
        F1 = _z_force(-p_land * geo["A1"], n)
        F2 = _z_force(-pbar * geo["A2"], n)
        F3 = _z_force(-p_land * geo["A3"], n)
        r1 = pitch_circle_points(geo["c1"], th_mid, z_R)
        r2 = pitch_circle_points(geo["c2"], th_mid, z_R)
        r3 = pitch_circle_points(geo["c3"], th_mid, z_R)
        F_pull = _col_sum(F1 + F2 + F3)
        M_pull = _col_sum(cross_rows(r1, F1) + cross_rows(r2, F2) + cross_rows(r3, F3))
        # ------------------------------------------------- tilt (Eq. 28), case (Eq. 29)
        e_A = radial_direction(self.psi_A)
        F_tilt = (p_B - p_A) * geo["A6"] * e_A
        r6 = ca.horzcat(0, 0, geo["z6"])
        M_tilt = cross_rows(r6, F_tilt)
        F_ca = ca.horzcat(0, 0, p_ca * (geo["AF"] - geo["AR"]))
        return dict(F_push=F_push, M_push=M_push, F_pull=F_pull, M_pull=M_pull,
                    F_tilt=F_tilt, M_tilt=M_tilt, F_ca=F_ca)

    def _losses(self, geo, w):
        """Viscous moment of the gap (Eq. 32), churning (Eq. 33) and the mixed friction of
        the sealing face: (M_visc, M_cl, M_fr) on the block about z'."""
        mu = self.fluid.mu(self.case.p)
        R_s = self.R_sph if self.gap_shape == "spherical" else None
        span_band = (2 * math.pi - 2 * self.kidney_span) * geo["band_solid"]
        M_visc = (gap_viscous_moment(mu, w, self.h_CV, self.R_1, self.R_2, 2 * math.pi, R_s)
                  + gap_viscous_moment(mu, w, self.h_CV, self.R_3, self.R_4, 2 * math.pi, R_s)
                  + gap_viscous_moment(mu, w, self.h_CV, self.R_2, self.R_3, span_band, R_s))
        M_cl = block_churning_moment(mu, w, self.D_cb, self.h_ca, self.L_cb)
        # mixed (metal-to-metal) friction of the sealing face, the seed's f_(cb-vp): on the
        # plate's axial force, at the middle of the face (or R_fr); Coulomb, smooth sign
        R_fr = ca.if_else(self.R_fr > 0, self.R_fr, (self.R_1 + self.R_4) / 2)
        M_fr = coulomb_friction(self.f_cb_vp, smooth_abs(self.vp.f[2], self.eps_N) * R_fr, w,
                                self.w_s)
        return M_visc, M_cl, M_fr

    def _contact_point(self, m, F_E, M_E, z_R):
        """x', y' of H_2 (appendix A.1, ``h2_assumption``), saturated on the contact disc."""
        xH, yH = self.x_H2, self.y_H2
        if self.h2_assumption == "plane" and self.saturate:
            F0 = -F_E
            m.eq(yH * F0[2] - z_R * F0[1] + M_E[0], 0, "H2_free_x")
            m.eq(z_R * F0[0] - xH * F0[2] + M_E[1], 0, "H2_free_y")
            Rc = self.R_contact
            wc = self.sat_width * Rc
            rho2 = xH * xH + yH * yH
            rho = ca.sqrt(ca.fmax(rho2, (Rc / 4) ** 2))
            gain = ca.if_else(rho2 <= (Rc - wc) ** 2, 1.0, smooth_saturation(rho, Rc, wc) / rho)
            return gain * xH, gain * yH
        if self.h2_assumption == "plane":
            m.eq(self.O.f[0], 0, "A1_shaft_x")
            m.eq(self.O.f[1], 0, "A1_shaft_y")
        return xH, yH

    def _equilibrium(self, m, K, losses, z_R):
        """Table 5 (A1-A2) with the pivot spring and the plate force at H_2."""
        M_visc, M_cl, M_fr = losses
        M_visc_fr = M_visc + M_fr
        F_sp = self.F_pre + self.k_sp * self.dx_sp
        m.eq(self.O.f[2], F_sp, "pivot_spring")
        F_sh = self.O.f
        F_vp = self.vp.f
        # known forces / moments about O (everything but the plate and the lateral shaft
        # reactions); the spring's moment with the shaft's r of O
        F_E = (K["F_g"] + K["F_push"] + K["F_pull"] + K["F_tilt"] + K["F_ca"] + K["F_pi"]
               + ca.horzcat(0, 0, F_sp))
        M_E = (K["M_g"] + K["M_push"] + K["M_pull"] + K["M_tilt"] + K["M_pi"]
               + cross_rows(self.O.r, ca.horzcat(0, 0, F_sp)) + ca.horzcat(0, 0, M_cl))
        hx, hy = self._contact_point(m, F_E, M_E, z_R)
        H2 = ca.horzcat(hx, hy, z_R)
        # axial part at H_2, lateral part at the axis point of the rear plane (no moment
        # about z' but Eq. 32's): see "Plate force and energy"
        r_lat = ca.horzcat(0, 0, z_R)
        transport = (cross_rows(H2 - self.vp.r, ca.horzcat(0, 0, F_vp[2]))
                     + cross_rows(r_lat - self.vp.r, ca.horzcat(F_vp[0], F_vp[1], 0)))
        m.eq(self.vp.t, transport + ca.horzcat(0, 0, M_visc_fr), "vp_moment")
        m.eq(F_E + F_vp + ca.horzcat(F_sh[0], F_sh[1], 0), 0, "A1")
        tau_drive = self.drive.tau
        M_sum = (M_E + cross_rows(self.vp.r, F_vp) + self.vp.t
                 + cross_rows(self.O.r, ca.horzcat(F_sh[0], F_sh[1], 0))
                 + ca.horzcat(0, 0, tau_drive))
        m.eq(M_sum, 0, "A2")
        return dict(F_sp=F_sp, H2=H2, hx=hx, hy=hy, M_visc_fr=M_visc_fr, tau_drive=tau_drive)

    def _outputs(self, m, geo, phi, w, th, z_R, K, losses, E):
        """Forces, moments, points of application, losses and balancing factors."""
        M_visc, M_cl, M_fr = losses
        F_push, F_pull, M_push, M_pull = K["F_push"], K["F_pull"], K["M_push"], K["M_pull"]
        F_tilt, F_ca, F_g, F_pi, M_pi = K["F_tilt"], K["F_ca"], K["F_g"], K["F_pi"], K["M_pi"]
        F_sp, hx, hy, M_visc_fr, tau_drive = (E["F_sp"], E["hx"], E["hy"], E["M_visc_fr"],
                                              E["tau_drive"])
        m.output("theta", th, "rad", "piston angles th_i")
        m.output("F_cb_push", F_push[2], "N", "Eq. 27 (z')")
        m.output("F_cb_pull", F_pull[2], "N", "Eq. 26 (z', negative)")
        m.output("F_cb_tilt", F_tilt, "N", "Eq. 28 (vector)")
        m.output("F_cb_ca", F_ca[2], "N", "Eq. 29 (z')")
        m.output("F_cb_g", F_g, "N", "weight in O'")
        m.output("M_cb_push", M_push, "N*m", "Eq. 31 about O")
        m.output("M_cb_pull", M_pull, "N*m", "Eq. 30 about O")
        m.output("M_cb_tilt", K["M_tilt"], "N*m", "OG_Ac6 x F_cb_tilt")
        m.output("M_cb_g", K["M_g"], "N*m", "OG_cb x F_cb_g")
        m.output("F_pi_cb", F_pi, "N", "sum of the piston forces on the block")
        m.output("M_pi_cb", M_pi, "N*m", "sum OB_i x F_pi_cb,i")
        m.output("F_sp", F_sp, "N", "pivot spring force")
        m.output("H1F", ca.horzcat(safe_div(-M_push[1], F_push[2]),
                                   safe_div(M_push[0], F_push[2]), z_R), "m",
                 "point of application of F_cb_push (Varignon)")
        m.output("H1R", ca.horzcat(safe_div(-M_pull[1], F_pull[2]),
                                   safe_div(M_pull[0], F_pull[2]), z_R), "m",
                 "point of application of F_cb_pull (Varignon)")
        m.output("H2", E["H2"], "m", "point of application of F_vp_cb")
        m.output("r_H2", ca.sqrt(hx * hx + hy * hy), "m", "radius of H_2")
        m.output("M_cb_visc", M_visc, "N*m", "Eq. 32 (on the block, z')")
        m.output("M_cb_cl", M_cl, "N*m", "Eq. 33 (on the block, z')")
        m.output("M_cb_fr", M_fr, "N*m", "mixed friction of the sealing face (f_cb_vp, z')")
        m.output("P_loss", -(M_visc_fr + M_cl) * w, "W", "power of the block's losses")
        m.output("M_cb_sync", tau_drive + M_visc_fr + M_cl, "N*m",
                 "synchronising part of the drive torque, -sum (OB_i x F_pi_cb,i)_z'")
        m.output("P_contact", M_pi[2] * w, "W",
                 "power of the pistons' contact forces on the block (returned by the drive)")
        m.output("balance_static", safe_div(-F_pull[2], F_push[2]), "1",
                 "|F_cb_pull| / F_cb_push")
        z_known = ca.vertcat(F_push[2], F_pull[2], F_tilt[2], F_ca[2], F_g[2], F_pi[2], F_sp)
        pos = ca.sum1(ca.fmax(z_known, 0))
        neg = ca.sum1(ca.fmax(-z_known, 0))
        m.output("balance_dynamic", safe_div(neg, pos), "1",
                 "known z' forces away from / towards the plate")
        for k in ("A1", "A2", "A3", "A4", "A5", "A6", "AF", "AR"):
            nm = "A_cb" + k[1:] if k not in ("AF", "AR") else "A_cb" + k[1]
            m.output(nm, geo[k] + 0 * phi, "m^2", "area (module docstring)")
