"""The shaft of a bent-axis unit and its two tapered roller bearings (the seed's section 4 and
appendix B, Eq. B3-B7).

Conventions: docs/bentaxis-mechanics.md. The ports are in O'; the shaft's equilibrium is
written in the fixed frame O (rows: v_O = v_O' R, R = ``laws.R_unit_O_to_Oprime(beta)``).

Positions the shaft defines
---------------------------
* ``A`` (width n_p): the ball-joint centres, Eq. 10 (``laws.bent_axis_ball_centres_O``):
  OA_i = (-R_A sin theta_i, R_A cos theta_i, 0) in O, theta_i = phi + 2 pi i / n_p + theta_0
  (phi = drive.phi; theta_i = 0 at inner dead centre, the phasing of ``bentaxis.ChamberSet``),
  written in O' as A.r = OA_i R^T.
* ``O``: the central pivot's ball centre, O.r = 0 (optional port: a unit without a pivot).

Rigid shaft: flange.phi = drive.phi (each rotary node writes its own w = der(phi)).

Bearing geometry (section 4, Fig. 8): the bearings' effective load centres on the z axis,
    O arrangement: b_1 = l_C1 - |a_1|,  b_2 = l_C2 + |a_2|
    X arrangement: b_1 = l_C1 + |a_1|,  b_2 = l_C2 - |a_2|
(l_C1, l_C2 < 0 the bearing positions, a_1, a_2 > 0 their pressure-centre offsets; with the
rear bearing C1 (l_C1 < l_C2) the O arrangement widens the effective span). The structural
parameter ``arrangement`` switches. Bearing k pushes the shaft axially towards
sign(b_k - l_Ck): the one whose centre is moved to -z (O: C1, X: C2) takes K_a > 0.

Equilibrium (Table 6), forces ON the shaft, in O:
    B3:  F_C1 + F_C2 + sum_i F_A,i + F_O + m_sh g + F_ext = 0            (x, y, z)
    B4:  [sum_i OA_i x F_A,i + sum_i M_A,i + OC_1 x F_C1 + OC_2 x F_C2
          + OG_sh x m_sh g + OE x F_ext]_(x, y) = 0
F_A,i, M_A,i = the ports' A.f, A.t (the pistons' reactions, Eq. 21: -F_(sh-pi)); F_O = O.f
(the block's pivot reaction, Eq. 25); C_k = (0, 0, b_k), E = (0, 0, z_E), G_sh = (0, 0, z_G).
(The seed's B3 writes sum F_(pi-cb),i: the piston forces on the shaft are meant.) Unknowns:
F_C1x, F_C1y, F_C2x, F_C2y and the axial sum F_C1z + F_C2z; K_a = -(F_C1z + F_C2z) (B5);
F_Ckr = sqrt(F_Ckx^2 + F_Cky^2 + eps_F^2) (B6, smoothed by eps_F for the derivative of the
SKF load terms at zero load; ``laws.smooth_norm_rows``).

Torque (Eq. B7), moments ON the shaft about z, the flange's torque (tau into the shaft):
    M_torque = flange.tau = -(M_pi_sh + M_pi_sh_fr + M_bodies + M_ss + M_rr + M_sl
                              + M_drag) + J_sh dw/dt
* M_pi_sh    = sum_i (OA_i x F_A,i)_z        piston reaction moment
* M_pi_sh_fr = sum_i (M_A,i)_z               ball-joint friction moments (Eq. 18) about z
* M_bodies   = drive.tau                     what the bodies on the speed node take: piston
                                             churning (Eq. 20, the seed's M_pi_fr), block
                                             friction and churning (M_cb_fr; Eq. 32-33) and
                                             the block's synchronising torque (the z' moment
                                             of the piston contacts, block.M_cb_sync)
* M_ss   = -(M_ss0 tanh(w/w_s) + c_ss w)     shaft seal: constant + speed term
                                             (``laws.friction_torque``)
* M_rr, M_sl  = -tanh(w/w_s) sum_k M_rr,k, M_sl,k: SKF model of each tapered roller bearing
  (``laws.skf_tapered_friction_moments``: M_rr = f_roll R1 d_m^2.38 (F_r + R2 Y F_a)^0.31
  (nu n)^0.6, M_sl = mu_sl S1 d_m^0.82 (F_r + S2 Y F_a), SKF catalogue units; nu = the
  fluid's kinematic viscosity at the pressure p_b of the bearings' oil)
* M_drag = -c_drag w                         drag of the shaft in the case oil
Power: flange.tau * w (into the shaft).

Bearing loads and life: per bearing the axial load F_a,k of the adjusted pair under K_a
(``laws.tapered_pair_axial_loads``, SKF), the equivalent dynamic load
P_k = X F_r + Y F_a if F_a / F_r > e else F_r (``laws.bearing_equivalent_load``) and the basic
rating life L10_k = (C_k / P_k)^(10/3) (10^6 revolutions) and L10h_k (hours at |n|).
"""
from __future__ import annotations

import math

import casadi as ca

from hydrospice.components import Component, Param, Var
from hydrospice.library.laws import (R_unit_O_to_Oprime, bearing_equivalent_load, bearing_L10,
                                     bent_axis_ball_centres_O, cross_rows, friction_torque,
                                     piston_angles, skf_tapered_friction_moments,
                                     smooth_norm_rows, smooth_sign, tapered_pair_axial_loads)
from hydrospice.ports import Frame, FrameForce, Rotary, SignalIn
from hydrospice.ports.errors import ParameterError

from .geometry import SH7V55_GEOMETRY as GEOM, SKF_TAPERED_ROLLER as SKF


class Shaft(Component, type_name="bentaxis.Shaft"):
    """Shaft with two tapered roller bearings in O or X arrangement (appendix B, Eq. B3-B7):
    defines the ball-joint positions (Eq. 10) and O; bearing reactions, K_a, the flange
    torque with every loss term, bearing loads and L10 life. See the module docstring."""
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    A = Frame("O'", "n_p", doc="ball joints A_i: r = Eq. 10; f, t = piston reactions")
    O = FrameForce("O'", optional=True, doc="central pivot: r = 0; f = block's reaction")
    flange = Rotary(doc="to the load / dynamometer")
    drive = Rotary(doc="speed node of the rotating bodies (pistons, block)")
    beta = SignalIn("rad", doc="bent-axis angle (magnitude)")

    arrangement = Param("1", "O", "bearing arrangement O (back-to-back) or X (face-to-face)",
                        structural=True, choices=("O", "X"))
    R_A = Param("m", GEOM.R_A, "pitch radius of the ball joints (Eq. 10)", min=1e-6)
    theta_0 = Param("rad", 0.0, "angle of piston 0 at shaft angle 0")
    l_C1 = Param("m", -0.10, "position of bearing C1 on z (negative)")
    l_C2 = Param("m", -0.03, "position of bearing C2 on z (negative)")
    a_1 = Param("m", 0.015, "pressure-centre offset of bearing C1", min=0)
    a_2 = Param("m", 0.015, "pressure-centre offset of bearing C2", min=0)
    m_sh = Param("kg", 3.0, "shaft mass", min=0)
    z_G = Param("m", -0.06, "centre of mass of the shaft on z")
    g_x = Param("m/s^2", 0.0, "gravity in O, x")
    g_y = Param("m/s^2", -9.81, "gravity in O, y")
    g_z = Param("m/s^2", 0.0, "gravity in O, z")
    F_ext_x = Param("N", 0.0, "external force on the shaft at E, x (O)")
    F_ext_y = Param("N", 0.0, "external force on the shaft at E, y (O)")
    F_ext_z = Param("N", 0.0, "external force on the shaft at E, z (O)")
    z_E = Param("m", -0.15, "point E of the external force on z")
    J_sh = Param("kg*m^2", 0.0, "moment of inertia of the shaft", min=0)
    M_ss0 = Param("N*m", 0.0, "shaft seal: constant moment", min=0)
    c_ss = Param("N*m*s/rad", 0.0, "shaft seal: speed coefficient", min=0)
    c_drag = Param("N*m*s/rad", 0.0, "shaft drag coefficient", min=0)
    f_roll = Param("1", 1.0, "rolling friction coefficient (SKF phi_ish phi_rs)", min=0)
    mu_sl = Param("1", 0.002, "sliding friction coefficient of the bearings (SKF)", min=0)
    R1 = Param("1", SKF.R1, "SKF geometry constant R1 (tapered roller series)", min=0)
    R2 = Param("1", SKF.R2, "SKF geometry constant R2", min=0)
    S1 = Param("1", SKF.S1, "SKF geometry constant S1", min=0)
    S2 = Param("1", SKF.S2, "SKF geometry constant S2", min=0)
    d_m1 = Param("m", 0.055, "mean diameter of bearing C1", min=1e-6)
    d_m2 = Param("m", 0.065, "mean diameter of bearing C2", min=1e-6)
    C_1 = Param("N", 80e3, "basic dynamic load rating of bearing C1", min=1e-9)
    C_2 = Param("N", 120e3, "basic dynamic load rating of bearing C2", min=1e-9)
    X = Param("1", SKF.X, "radial factor X (F_a / F_r > e)", min=0)
    Y = Param("1", SKF.Y, "axial factor Y (F_a / F_r > e)", min=1e-6)
    e = Param("1", SKF.e, "limit e of F_a / F_r", min=0)
    p_b = Param("Pa", 1e5, "pressure of the bearings' oil (its viscosity: the fluid's)", min=0)
    w_s = Param("rad/s", 0.1, "speed scale of the smooth sign of the losses", min=1e-12)
    eps_F = Param("N", 1e-3, "smoothing of the radial-load magnitudes", min=1e-12)

    F_C1x = Var("N", 0.0, "bearing C1 on the shaft, x", fixed=False)
    F_C1y = Var("N", 0.0, "bearing C1 on the shaft, y", fixed=False)
    F_C2x = Var("N", 0.0, "bearing C2 on the shaft, x", fixed=False)
    F_C2y = Var("N", 0.0, "bearing C2 on the shaft, y", fixed=False)
    F_Cz = Var("N", 0.0, "axial force of both bearings on the shaft F_C1z + F_C2z",
               fixed=False)

    def validate(self):
        v = self.values
        sgn = -1 if v["arrangement"] == "O" else 1
        b1 = v["l_C1"] + sgn * abs(v["a_1"])
        b2 = v["l_C2"] - sgn * abs(v["a_2"])
        if abs(b1 - b2) < 1e-9:
            raise ParameterError("the bearings' effective load centres b_1, b_2 coincide: "
                                 "the shaft's moment balance (B4) has no lever",
                                 component=self.name, item="l_C2")

    def equations(self, m):
        R = R_unit_O_to_Oprime(self.beta.u)
        phi, w = self.drive.phi, self.drive.w
        theta = piston_angles(phi, self.theta_0, self.n_p)
        A_O = bent_axis_ball_centres_O(theta, self.R_A)               # Eq. 10 in O
        m.eq(self.A.r, ca.mtimes(A_O, R.T), "eq10")
        m.eq(self.O.r, 0, "pivot")
        m.eq(self.flange.phi, phi, "rigid")
        b1, b2, pos_is_1 = self._load_centres()
        F_A, M_A, F_O, M_pi = self._equilibrium(m, R, A_O, b1, b2)
        L = self._bearing_loads(pos_is_1, w)
        T = self._torque(m, w, M_pi, M_A, L)
        self._outputs(m, w, theta, b1, b2, F_A, F_O, L, T)

    def _load_centres(self):
        """Effective load centres b_1, b_2 of the bearings on z (section 4) and whether C1
        is the bearing that takes K_a > 0."""
        if self.arrangement == "O":
            b1, b2 = self.l_C1 - ca.fabs(self.a_1), self.l_C2 + ca.fabs(self.a_2)
            return b1, b2, True      # C1's centre moved to -z: it takes K_a > 0
        b1, b2 = self.l_C1 + ca.fabs(self.a_1), self.l_C2 - ca.fabs(self.a_2)
        return b1, b2, False

    def _equilibrium(self, m, R, A_O, b1, b2):
        """B3, B4 (forces on the shaft, in O); returns the piston forces and moments in O,
        the pivot force and the piston reaction moments OA_i x F_A,i."""
        F_A = ca.mtimes(self.A.f, R)                                   # (n, 3)
        M_A = ca.mtimes(self.A.t, R)
        F_O = ca.mtimes(self.O.f, R)                                   # (1, 3)
        g = ca.horzcat(self.g_x, self.g_y, self.g_z)
        W = self.m_sh * g
        F_ext = ca.horzcat(self.F_ext_x, self.F_ext_y, self.F_ext_z)
        F_C1 = ca.horzcat(self.F_C1x, self.F_C1y, 0)
        F_C2 = ca.horzcat(self.F_C2x, self.F_C2y, 0)
        sumF = ca.sum1(F_A) + F_O + W + F_ext
        m.eq(F_C1[0:2] + F_C2[0:2] + sumF[0:2], 0, "B3_xy")
        m.eq(self.F_Cz + sumF[2], 0, "B3_z")

        def at_axis(z, F):          # (0, 0, z) x F
            return ca.horzcat(-z * F[1], z * F[0], 0)

        M_pi = cross_rows(A_O, F_A)                                    # (n, 3)
        sumM = (ca.sum1(M_pi) + ca.sum1(M_A) + at_axis(b1, F_C1) + at_axis(b2, F_C2)
                + at_axis(self.z_G, W) + at_axis(self.z_E, F_ext))
        m.eq(sumM[0:2], 0, "B4")
        return F_A, M_A, F_O, M_pi

    def _bearing_loads(self, pos_is_1, w):
        """B5, B6, the axial loads of the adjusted pair and the SKF moments of each bearing."""
        K_a = -self.F_Cz                                               # B5
        F_1r = smooth_norm_rows(ca.horzcat(self.F_C1x, self.F_C1y), self.eps_F)   # B6 (smooth)
        F_2r = smooth_norm_rows(ca.horzcat(self.F_C2x, self.F_C2y), self.eps_F)
        if pos_is_1:
            F_1a, F_2a = tapered_pair_axial_loads(F_1r, F_2r, K_a, self.Y)
        else:
            F_2a, F_1a = tapered_pair_axial_loads(F_2r, F_1r, K_a, self.Y)
        nu = self.fluid.nu(self.p_b)
        n_rpm = w * 60 / (2 * math.pi)
        Mrr1, Msl1 = skf_tapered_friction_moments(F_1r, F_1a, self.Y, self.d_m1, nu, n_rpm,
                                                  self.f_roll, self.mu_sl, self.R1, self.R2,
                                                  self.S1, self.S2)
        Mrr2, Msl2 = skf_tapered_friction_moments(F_2r, F_2a, self.Y, self.d_m2, nu, n_rpm,
                                                  self.f_roll, self.mu_sl, self.R1, self.R2,
                                                  self.S1, self.S2)
        return dict(K_a=K_a, F_1r=F_1r, F_2r=F_2r, F_1a=F_1a, F_2a=F_2a, n_rpm=n_rpm,
                    Mrr=Mrr1 + Mrr2, Msl=Msl1 + Msl2)

    def _torque(self, m, w, M_pi, M_A, L):
        """Eq. B7 (moments on the shaft about z); returns its terms."""
        sg = smooth_sign(w, self.w_s)
        T = dict(M_pi_sh=ca.sum1(M_pi[:, 2]), M_pi_sh_fr=ca.sum1(M_A[:, 2]),
                 M_bodies=self.drive.tau,
                 M_ss=-friction_torque(self.M_ss0, self.c_ss, w, self.w_s),
                 M_rr=-sg * L["Mrr"], M_sl=-sg * L["Msl"], M_drag=-self.c_drag * w,
                 M_J=self.J_sh * m.der(w))
        losses = T["M_ss"] + T["M_rr"] + T["M_sl"] + T["M_drag"]
        m.eq(self.flange.tau, -(T["M_pi_sh"] + T["M_pi_sh_fr"] + T["M_bodies"] + losses)
             + T["M_J"], "B7")
        return T

    def _outputs(self, m, w, theta, b1, b2, F_A, F_O, L, T):
        """Every Eq. B7 term, the reactions, the bearing loads and their life."""
        m.output("M_torque", self.flange.tau, "N*m", "torque into the shaft at the flange (B7)")
        m.output("M_pi_sh", T["M_pi_sh"], "N*m", "piston reaction moment about z")
        m.output("M_pi_sh_fr", T["M_pi_sh_fr"], "N*m", "piston friction reaction moment about z")
        m.output("M_bodies", T["M_bodies"], "N*m", "moment of the bodies on the speed node "
                 "(piston churning, block losses and synchronising torque)")
        for nm, M, what in (("seal", "M_ss", "shaft seal"), ("rolling", "M_rr", "bearing rolling"),
                            ("sliding", "M_sl", "bearing sliding"), ("drag", "M_drag", "drag")):
            m.output(f"P_loss_{nm}", -T[M] * w, "W", f"power of the {what} friction (B7)")
        m.output("M_ss", T["M_ss"], "N*m", "shaft seal moment")
        m.output("M_rr", T["M_rr"], "N*m", "bearing rolling friction moment (SKF)")
        m.output("M_sl", T["M_sl"], "N*m", "bearing sliding friction moment (SKF)")
        m.output("M_drag", T["M_drag"], "N*m", "shaft drag moment")
        m.output("M_J", T["M_J"], "N*m", "inertia torque J dw/dt")
        m.output("P", self.flange.tau * w, "W", "power into the shaft at the flange")
        m.output("theta", theta, "rad", "piston angles theta_i")
        m.output("b_1", b1, "m", "effective load centre of bearing C1")
        m.output("b_2", b2, "m", "effective load centre of bearing C2")
        m.output("K_a", L["K_a"], "N", "axial load on the bearings (B5)")
        m.output("F_C1r", L["F_1r"], "N", "radial load of bearing C1 (B6)")
        m.output("F_C2r", L["F_2r"], "N", "radial load of bearing C2 (B6)")
        m.output("F_C1a", L["F_1a"], "N", "axial load of bearing C1 (SKF pair)")
        m.output("F_C2a", L["F_2a"], "N", "axial load of bearing C2 (SKF pair)")
        P1 = bearing_equivalent_load(L["F_1r"], L["F_1a"], self.X, self.Y, self.e)
        P2 = bearing_equivalent_load(L["F_2r"], L["F_2a"], self.X, self.Y, self.e)
        m.output("P_1", P1, "N", "equivalent dynamic load of bearing C1")
        m.output("P_2", P2, "N", "equivalent dynamic load of bearing C2")
        L1, L2 = bearing_L10(self.C_1, P1), bearing_L10(self.C_2, P2)
        m.output("L10_1", L1, "1", "basic rating life of C1, 10^6 revolutions")
        m.output("L10_2", L2, "1", "basic rating life of C2, 10^6 revolutions")
        rpm = ca.fmax(ca.fabs(L["n_rpm"]), 1e-9)
        m.output("L10h_1", L1 * 1e6 / (60 * rpm), "h", "basic rating life of C1, hours")
        m.output("L10h_2", L2 * 1e6 / (60 * rpm), "h", "basic rating life of C2, hours")
        for j, ax in enumerate("xyz"):
            m.output(f"F_pi_{ax}", ca.sum1(F_A[:, j]), "N", f"sum of the piston forces, {ax} (O)")
            m.output(f"F_O_{ax}", F_O[j], "N", f"pivot force on the shaft, {ax} (O)")
