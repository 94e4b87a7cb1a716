"""Valve plates of a bent-axis unit, mechanical side: the seed's sections 5 and 6, appendices C
and D (Tables 7 and 8). (The fluid side, the timing of the kidneys, is ``valveplate.py``.)

* ``bentaxis.ValvePlateFixed`` -- fixed displacement (section 6, Table 8, Eq. D11-D12): the
  cover holds the plate; unknowns F_(co-vp) (3), x'_H5, y'_H5 (H_5 on the plate's rear face)
  and M_(co-vp)z'.
* ``bentaxis.ValvePlateVariable`` -- variable displacement (section 5, Table 7, Eq. 34-35):
  the plate swivels about the x' axis through O on the cover's circular track (radius
  |OK'|) and is positioned by the servo piston through the guide pin's ball C. Unknowns
  F_(co-vp) (3) (through the swivel axis), the cover's transport moments M_(co-vp)y', z' and
  either the servo force (``mode: steady``) or beta(t) (``mode: dynamic``).

Ports (frame O')
----------------
``cb`` Frame("O'"): the block contact; the plate DEFINES r = (0, 0, L_vp) (the point of the
z' axis at L_OM + L_cb of the block, appendix A.1); f, t = the block's force and moment on
the plate (the reaction of the block's F_(vp-cb) and its moment, which holds the viscous
moment M_(cb-vp)visc of Eq. 32). ``pA``, ``pB``, ``case``: hydraulic, pressures only (m = 0).
``beta`` SignalOut (rad): the plate's angle, read by every body of the unit. The variable
plate has ``servo`` Translational (the servo piston's rod; x along the servo axis, f the
servo's force on the plate along +x).

Pressure areas (a designer's geometry; the seed's Fig. 9 and 11 are not in the text)
-------------------------------------------------------------------------------------
Front face (towards the block, apex at z' = L_vp): the concave sphere R_sph matching the
block. From the axis: case pressure inside R_1; inner land R_1..R_2; kidney band R_2..R_3;
outer land R_3..R_4; case pressure R_4..R_vp (outer radius). The band holds kidney A
(piston angles thA_start..thA_end, pressure p_A), kidney B (thB_start..thB_end, p_B) and the
two bridges between them ((p_A + p_B)/2); the lands beside each of these four angular
regions are at the mean of the region's pressure and p_ca (linear pressure trends, section
6's assumption). Rear face (towards the cover, z' = L_vp + t_vp): the two port holes
(diameter d_port, centres on R_port at the kidneys' bisectors) at p_A, p_B, a sealing ring
around each (d_port..d_seal) at (p_X + p_ca)/2, and the rest of the rear face at p_ca.

  F_vp_push (front, +z' towards the cover) = sum_regions p_k A_k
  F_vp_pull (rear, -z' away from the cover) = -sum_regions p_k A_k

each at its region's centroid (annular sectors: ``laws.annular_sector_centroid``; the rest
of the rear face from the first moments). The spherical front face also takes lateral forces,
region by region p_k 2 sin(a_k/2) J_k e(psi_k) (``laws.spherical_zone_lateral_J``), along
the region's bisector, acting at (0, 0, z_c + (b^3 - a^3)/(3 J)) (z_c = L_vp - R_sph, the
sphere's centre). With all pressures equal the net pressure force and moment vanish (the
areas close the plate's surface; tested).

Angles: the piston-angle convention of the unit (0 at inner dead centre; the point at angle
psi is (-r sin psi, r cos psi)); defaults as ``ValvePlateGeometry``.

Weight: m_vp g (g in the fixed frame O, rotated with ``R_unit_O_to_Oprime``) at
(0, y_G, z_G) in O'.
"""
from __future__ import annotations

import math

import casadi as ca

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import (R_unit_O_to_Oprime, annular_sector_area,
                                     annular_sector_centroid, cross_rows, radial_direction,
                                     safe_div, servo_position, spherical_zone_lateral_J,
                                     swivel_friction_moment)
from hydrospice.ports import Frame, Hydraulic, SignalOut, Translational
from hydrospice.ports.errors import ParameterError

from .geometry import SH7V55_GEOMETRY as GEOM


def _zF(Fz):
    return ca.horzcat(0, 0, Fz)


class _PlateBody(Component):
    """Common part of the two valve plates: ports, geometry, pressure forces, weight."""
    cb = Frame("O'", doc="block contact (r defined here); f, t: the block's action")
    pA = Hydraulic(doc="port A pressure (no flow)")
    pB = Hydraulic(doc="port B pressure (no flow)")
    case = Hydraulic(doc="case pressure (no flow)")
    beta = SignalOut("rad", optional=True, doc="bent-axis angle (magnitude)")

    L_vp = Param("m", GEOM.L_vp, "z' of the block contact point (= block L_OM + L_cb)", min=0)
    t_vp = Param("m", 0.015, "plate thickness (rear face at L_vp + t_vp)", min=0)
    R_vp = Param("m", 0.055, "plate outer radius", min=0)
    R_sph = Param("m", GEOM.R_sph, "radius of the spherical front face (concave)", min=0)
    R_1 = Param("m", GEOM.R_1, "inner land, inner radius", min=0)
    R_2 = Param("m", GEOM.R_2, "inner land outer radius = kidney inner radius", min=0)
    R_3 = Param("m", GEOM.R_3, "kidney outer radius = outer land inner radius", min=0)
    R_4 = Param("m", GEOM.R_4, "outer land, outer radius", min=0)
    thA_start = Param("rad", math.radians(190.0), "kidney A first tip (piston angle)")
    thA_end = Param("rad", math.radians(350.0), "kidney A last tip")
    thB_start = Param("rad", math.radians(10.0), "kidney B first tip")
    thB_end = Param("rad", math.radians(170.0), "kidney B last tip")
    d_port = Param("m", 0.016, "diameter of the port holes in the rear face", min=0)
    d_seal = Param("m", 0.024, "outer diameter of the sealing ring around each port", min=0)
    R_port = Param("m", 0.028, "radius of the port-hole centres", min=0)
    m_vp = Param("kg", 1.5, "plate mass", min=0)
    y_G = Param("m", 0.0, "centre of mass, y' in O'")
    z_G = Param("m", 0.107, "centre of mass, z' in O'")
    g_x = Param("m/s^2", 0.0, "gravity in the fixed frame O, x")
    g_y = Param("m/s^2", -9.81, "gravity in the fixed frame O, y")
    g_z = Param("m/s^2", 0.0, "gravity in the fixed frame O, z")

    def _validate_geometry(self):
        v, nm = self.values, self.name
        if not 0 <= v["R_1"] < v["R_2"] < v["R_3"] < v["R_4"] < v["R_vp"]:
            raise ParameterError("need R_1 < R_2 < R_3 < R_4 < R_vp", component=nm, item="R_4")
        if v["R_4"] >= v["R_sph"]:
            raise ParameterError("R_sph must exceed R_4", component=nm, item="R_sph")
        sA, eA, sB, eB = v["thA_start"], v["thA_end"], v["thB_start"], v["thB_end"]
        if not sB < eB < sA < eA < sB + 2 * math.pi:
            raise ParameterError("kidney angles must satisfy thB_start < thB_end < thA_start "
                                 "< thA_end < thB_start + 360 deg", component=nm,
                                 item="thA_start")
        if not v["d_port"] < v["d_seal"]:
            raise ParameterError("d_seal must exceed d_port", component=nm, item="d_seal")
        if v["R_port"] + v["d_seal"] / 2 > v["R_vp"]:
            raise ParameterError("the port seals leave the plate", component=nm, item="R_port")
        dpsi = (sA + eA) / 2 - (sB + eB) / 2
        if 2 * v["R_port"] * abs(math.sin(dpsi / 2)) <= v["d_seal"]:
            raise ParameterError("the sealing rings of the two ports overlap", component=nm,
                                 item="d_seal")

    # ------------------------------------------------------------------ pressure loads
    def pressure_loads(self):
        """Dict of the pressure forces (1, 3) and their moments about O (1, 3): push, pull,
        tilt (lateral), with the outputs' names."""
        pA, pB, pc = self.pA.p, self.pB.p, self.case.p
        R1, R2, R3, R4 = self.R_1, self.R_2, self.R_3, self.R_4
        z_f = self.L_vp
        z_r = self.L_vp + self.t_vp
        z_c = self.L_vp - self.R_sph
        sA, eA, sB, eB = self.thA_start, self.thA_end, self.thB_start, self.thB_end
        regions = [(sA, eA, pA), (sB, eB, pB), (eB, sA, (pA + pB) / 2),
                   (eA, sB + 2 * math.pi, (pA + pB) / 2)]
        F_push = ca.SX.zeros(1, 3)
        M_push = ca.SX.zeros(1, 3)
        F_lat = ca.SX.zeros(1, 3)
        M_lat = ca.SX.zeros(1, 3)
        J = {}
        for (a, b) in ((R1, R2), (R2, R3), (R3, R4)):
            J[(a, b)] = spherical_zone_lateral_J(self.R_sph, a, b)
        for (a0, a1, P) in regions:
            span = a1 - a0
            psi = (a0 + a1) / 2
            for (a, b, Pk) in ((R1, R2, (P + pc) / 2), (R2, R3, P), (R3, R4, (P + pc) / 2)):
                A = annular_sector_area(a, b, span)
                r = annular_sector_centroid(a, b, span) * radial_direction(psi) + _zF(z_f)
                F = _zF(Pk * A)
                F_push += F
                M_push += cross_rows(r, F)
                Jk = J[(a, b)]
                Fl = Pk * 2 * ca.sin(span / 2) * Jk * radial_direction(psi)
                F_lat += Fl
                M_lat += cross_rows(_zF(z_c + (b ** 3 - a ** 3) / (3 * Jk)), Fl)
        # case pressure inside R_1 and outside R_4 on the front (on the axis)
        F = _zF(pc * (math.pi * R1 ** 2 + math.pi * (self.R_vp ** 2 - R4 ** 2)))
        F_push += F
        M_push += cross_rows(_zF(z_f), F)
        # rear face
        A_p = math.pi * self.d_port ** 2 / 4
        A_s = math.pi * (self.d_seal ** 2 - self.d_port ** 2) / 4
        F_pull = ca.SX.zeros(1, 3)
        M_pull = ca.SX.zeros(1, 3)
        first = ca.SX.zeros(1, 3)
        for psi, P in (((sA + eA) / 2, pA), ((sB + eB) / 2, pB)):
            c = self.R_port * radial_direction(psi) + _zF(z_r)
            F = _zF(-(P * A_p + (P + pc) / 2 * A_s))
            F_pull += F
            M_pull += cross_rows(c, F)
            first += (A_p + A_s) * self.R_port * radial_direction(psi)
        A_rest = math.pi * self.R_vp ** 2 - 2 * (A_p + A_s)
        c_rest = -first / A_rest + _zF(z_r)
        F = _zF(-pc * A_rest)
        F_pull += F
        M_pull += cross_rows(c_rest, F)
        return dict(F_push=F_push, M_push=M_push, F_pull=F_pull, M_pull=M_pull,
                    F_tilt=F_lat, M_tilt=M_lat)

    def common(self, m, beta):
        """Ports without flow, block contact point, pressure and weight loads; returns
        (F_known, M_known) about O (everything but the block, cover, servo)."""
        m.eq(self.pA.m, 0, "pA_noflow")
        m.eq(self.pB.m, 0, "pB_noflow")
        m.eq(self.case.m, 0, "case_noflow")
        m.eq(self.cb.r, ca.horzcat(0, 0, self.L_vp), "cb_position")
        m.eq(self.beta.u, beta, "beta")
        L = self.pressure_loads()
        g_O = ca.vertcat(self.g_x, self.g_y, self.g_z)
        F_g = (self.m_vp * ca.mtimes(R_unit_O_to_Oprime(beta), g_O)).T
        M_g = cross_rows(ca.horzcat(0, self.y_G, self.z_G), F_g)
        F_cb, M_cb = self.cb.f, cross_rows(self.cb.r, self.cb.f) + self.cb.t
        for k in ("push", "pull"):
            m.output(f"F_vp_{k}", L[f"F_{k}"][2], "N", f"hydrostatic {k} force (z')")
            m.output(f"M_vp_{k}", L[f"M_{k}"], "N*m", f"moment of F_vp_{k} about O")
        m.output("F_vp_tilt", L["F_tilt"], "N", "lateral force of the spherical face")
        m.output("M_vp_tilt", L["M_tilt"], "N*m", "its moment about O")
        m.output("F_vp_g", F_g, "N", "weight in O'")
        m.output("M_vp_g", M_g, "N*m", "moment of the weight about O")
        m.output("M_cb_vp", M_cb, "N*m", "moment of the block's action about O")
        F_known = F_g + L["F_push"] + L["F_pull"] + L["F_tilt"] + F_cb
        M_known = M_g + L["M_push"] + L["M_pull"] + L["M_tilt"] + M_cb
        return F_known, M_known


class ValvePlateFixed(_PlateBody, type_name="bentaxis.ValvePlateFixed"):
    """Fixed-displacement valve plate (section 6, Table 8): D11 F_vp_g + F_vp_pull + F_vp_push
    + F_cb_vp + F_co_vp = 0, D12 (about O, all three axes) OG_vp x F_vp_g + moments of the
    pressure forces + OH_2 x F_cb_vp (+ the block's moment, which holds M_cb_vp_visc) +
    OH_5 x F_co_vp + (0, 0, M_co_vp_z) = 0, with H_5 = (x_H5, y_H5, L_vp + t_vp) on the rear
    face: 6 equations, 6 unknowns (x_H5, y_H5 = moment / F_co_vp,z': the cover's axial
    reaction must not vanish). Outputs beta0 on ``beta``. See the module docstring."""
    beta0 = Param("rad", GEOM.beta_max, "bent-axis angle of the unit (magnitude)",
                  min=0, max=math.pi / 2)
    F_co_vp = Var("N", 0.0, "cover reaction on the plate", size=3, fixed=False, nominal=1e3)
    x_H5 = Var("m", 0.0, "H_5 x' (rear face)", fixed=False, nominal=0.01)
    y_H5 = Var("m", 0.0, "H_5 y' (rear face)", fixed=False, nominal=0.01)
    M_co_vp_z = Var("N*m", 0.0, "cover reaction moment about z'", fixed=False, nominal=10.0)

    def validate(self):
        self._validate_geometry()

    def equations(self, m):
        F_known, M_known = self.common(m, self.beta0)
        F = self.F_co_vp
        H5 = ca.horzcat(self.x_H5, self.y_H5, self.L_vp + self.t_vp)
        m.eq(F_known + F, 0, "D11")
        m.eq(M_known + cross_rows(H5, F) + ca.horzcat(0, 0, self.M_co_vp_z), 0, "D12")
        m.output("H5", H5, "m", "point of application of F_co_vp")


class ValvePlateVariable(_PlateBody, type_name="bentaxis.ValvePlateVariable"):
    """Variable-displacement valve plate (section 5, Table 7, Eq. 34-35).

    The plate swivels about the x' axis through O (the cover's circular track of radius
    |OK'| = r_OK is concentric with it), so the cover's normal reaction F_co_vp passes
    through the axis: it is written at O, with the cover's transport moments M_co_vp_y,
    M_co_vp_z (the seed's "equivalent transport moments to report F_co_vp on the z' axis")
    and, about x', only the mixed friction of Eq. 35,
    M_fr = f_a sqrt(F_co,y'^2 + F_co,z'^2) |OK'| opposing the swivel speed
    (``laws.swivel_friction_moment``, smooth sign over w_s). H_3 is reported on the plane
    z' = r_OK.

    Servo: the guide pin's ball centre C = (0, y_C, z_C) in O'; the servo axis has the
    direction (0, cos alpha_s, sin alpha_s) in O; servo position (Eq. 34,
    ``laws.servo_position``) x = O''C' + x_off, written on the ``servo`` port (the plate
    defines it; v = der(x) by the connection, i.e. Eq. 34 differentiated). The servo force on
    the plate is F_act_vp = F_s (0, u'_y, u'_z) (the axis in O', y' and z' components only) at
    C, F_s = servo.f (+ F_hold in steady mode).

    Table 7: translation x', y', z' and rotation y', z' (5 equations: F_co_vp, M_co_vp_y,
    M_co_vp_z). The sixth, about x':
    * ``mode: steady``: beta = beta0 (parameter); the moment balance about x' gives F_hold,
      the force an ideal positioner must add along the servo axis. Unconnected ``servo`` port
      (optional): F_hold is the whole servo force F_act; connected to a ``ServoPiston``:
      the force missing from its pressures.
    * ``mode: dynamic``: beta(t) a state, I beta'' + b beta' = Q_beta, with Q_beta = -sum M_x'
      + M_fr: the seed's I beta_s'' + b beta_s' = sum M_x' written for the magnitude beta =
      -beta_s (the unit's rotation O -> O' is by -beta about x, ``R_unit_O_to_Oprime``), so
      that a force F_s along the servo axis gives Q_beta = F_s dx/dbeta (virtual work; tested).

    ``validate``: the servo position of beta0 must lie in [x_servo_min, x_servo_max].
    """
    servo = Translational(optional=True, doc="servo piston rod (x along the servo axis)")
    mode = Param("1", "steady", "steady (beta fixed, servo force unknown) | dynamic (beta a "
                 "state)", structural=True, choices=("steady", "dynamic"))
    beta0 = Param("rad", math.radians(20.0), "beta (steady) / initial beta (dynamic)",
                  min=0, max=math.pi / 2)
    y_C = Param("m", 0.0, "guide pin ball centre C, y' in O'")
    z_C = Param("m", 0.120, "guide pin ball centre C, z' in O'")
    alpha_s = Param("rad", 0.0, "direction of the servo axis in O: (0, cos a, sin a)")
    x_off = Param("m", 0.0, "servo coordinate of O'' (x = O''C' + x_off)")
    x_servo_min = Param("m", 0.0, "servo stroke, lower end (servo coordinate)")
    x_servo_max = Param("m", 0.06, "servo stroke, upper end (servo coordinate)")
    r_OK = Param("m", 0.115, "radius |OK'| of the cover track (Eq. 35)", min=0)
    f_a = Param("1", 0.1, "friction factor plate / cover (Eq. 35)", min=0)
    w_s = Param("rad/s", 1e-3, "swivel speed of the smooth friction sign", min=1e-12)
    I = Param("kg*m^2", 0.05, "inertia of the swivelling assembly about x' through O", min=0)
    b = Param("N*m*s/rad", 50.0, "viscous damping of the swivel", min=0)

    F_co_vp = Var("N", 0.0, "cover reaction on the plate (through the swivel axis)", size=3,
                  fixed=False, nominal=1e3)
    M_co_vp_y = Var("N*m", 0.0, "cover transport moment about y'", fixed=False, nominal=10.0)
    M_co_vp_z = Var("N*m", 0.0, "cover transport moment about z'", fixed=False, nominal=10.0)

    def validate(self):
        self._validate_geometry()
        v = self.values
        if not v["x_servo_min"] < v["x_servo_max"]:
            raise ParameterError("x_servo_min must be below x_servo_max", component=self.name,
                                 item="x_servo_min")
        x = self.servo_x(v["beta0"], v)
        if not v["x_servo_min"] <= x <= v["x_servo_max"]:
            raise ParameterError(f"beta0 = {math.degrees(v['beta0']):g} deg puts the servo at "
                                 f"x = {x:g} m, beyond its stroke [{v['x_servo_min']:g}, "
                                 f"{v['x_servo_max']:g}] m", component=self.name, item="beta0")

    @staticmethod
    def servo_x(beta, v):
        """Numeric Eq. 34 for the values ``v`` (float)."""
        return float(servo_position(beta, v["y_C"], v["z_C"], v["alpha_s"])) + v["x_off"]

    def equations(self, m):
        dynamic = self.mode == "dynamic"
        if dynamic:
            beta = self._beta
            w_beta = self._w_beta
        else:
            beta = self.beta0
            w_beta = 0
        F_known, M_known = self.common(m, beta)
        u_O = ca.vertcat(0, ca.cos(self.alpha_s), ca.sin(self.alpha_s))
        u = ca.mtimes(R_unit_O_to_Oprime(beta), u_O).T
        C = ca.horzcat(0, self.y_C, self.z_C)
        m.eq(self.servo.x, servo_position(beta, self.y_C, self.z_C, self.alpha_s) + self.x_off,
             "servo_position")
        F_s = self.servo.f + (self._F_hold if not dynamic else 0)
        F_act = F_s * u
        M_act = cross_rows(C, F_act)
        F = self.F_co_vp
        m.eq(F_known + F_act + F, 0, "C_force")
        M_sum = M_known + M_act
        m.eq(M_sum[1] + self.M_co_vp_y, 0, "C_moment_y")
        m.eq(M_sum[2] + self.M_co_vp_z, 0, "C_moment_z")
        Q_fr = swivel_friction_moment(self.f_a, F[1], F[2], self.r_OK, w_beta, self.w_s)
        if dynamic:
            m.eq(m.der(beta), w_beta, "beta_rate")
            m.eq(self.I * m.der(w_beta) + self.b * w_beta, -M_sum[0] + Q_fr, "C_moment_x")
        else:
            m.eq(-M_sum[0], 0, "C_moment_x")
        m.output("F_act", F_s, "N", "servo force on the plate along the servo axis")
        m.output("F_act_vp", F_act, "N", "servo force on the plate in O' (y', z')")
        m.output("M_act", M_act, "N*m", "moment of the servo force about O")
        m.output("M_fr_x", -Q_fr, "N*m", "Eq. 35, x' component on the plate")
        m.output("M_x_sum", M_sum[0], "N*m", "sum of the x' moments but friction")
        m.output("x_servo", self.servo.x, "m", "servo position (Eq. 34)")
        m.output("H3", ca.horzcat(safe_div(self.r_OK * F[0] - self.M_co_vp_y, F[2]),
                                  safe_div(self.r_OK * F[1], F[2]), self.r_OK), "m",
                 "point of the cover reaction on the plane z' = |OK'|")

    def bind(self, table, fluid=None):
        super().bind(table, fluid)
        if self.values["mode"] == "dynamic":
            self._beta = table.new_var(f"{self.name}.beta_v", self.name, "rad",
                                       start=self.beta0, fixed=True, priority=2,
                                       doc="bent-axis angle (state)")
            self._w_beta = table.new_var(f"{self.name}.w_beta", self.name, "rad/s",
                                         start=0.0, fixed=True, priority=2,
                                         doc="d beta / dt (state)")
        else:
            self._F_hold = table.new_var(f"{self.name}.F_hold", self.name, "N", start=0.0,
                                         fixed=False, nominal=1e3,
                                         doc="holding force along the servo axis (steady)")
