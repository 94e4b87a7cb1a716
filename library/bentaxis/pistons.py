"""The n_p pistons of a bent-axis unit: ONE vectorised component (the seed's section 2).

Conventions: docs/bentaxis-mechanics.md. Every vector is a row of an (n_p, 3) SX matrix in
the rotated frame O' (Eq. 6); nothing loops over the pistons.

Kinematics (section 2.1)
------------------------
A_i (ball-joint centre) comes from the shaft (``shaft.A``, Eq. 10). B_i is the seed's "centre
of rotation of the piston axis with respect to the chamber axis": the centre of the tapered
piston's head (its ring) in the bore. It lies on the bore axis, whose lateral position the
cylinder block defines (``block.B``, r_x', r_y' on the pitch circle), at the fixed distance
L_pi from A_i along the rigid piston, so this component writes its depth:

    z'_B,i = z'_A,i + sqrt(L_pi^2 - |(B_i - A_i)_x'y'|^2),   z_P,i = (B_i - A_i) / L_pi,

whence delta_i = asin(z_P,y'), lambda_i = atan2(z_P,x', z_P,z') (the third column of
R_P->O', Eq. 9; ``laws.piston_axis_angles``). The centre of mass (Eq. 11) is

    OG_i' = OA_i' + |AG| z_P,i       (= OA_i' + R_P->O' (0, 0, |AG|)).

Velocities and accelerations are exact time derivatives of these expressions (``m.der``,
twice): the structural analysis differentiates the shaft's Eq. 10 and the block's position
equations twice (Pantelides) and the speed source once, so der(w) is the imposed
acceleration. The acceleration is absolute: G is expressed in the fixed frame O
(OG = OG' R, R = R_O->O'), differentiated twice and rotated back, so a varying beta(t)
(variable plate) adds its transport terms exactly.

Stroke and chamber volume (the energy-consistent form of Eq. 12). The piston's head slides
along the bore relative to the block with v_sl,i = dz'_B,i/dt (> 0: into the bore; the block
turns about z', so its own points have no z' velocity). The stroke from inner dead centre is

    x_i = z_B0 - z'_B,i      (signal output ``stroke``; z_B0 = z'_B at inner dead centre at
                              the design angle, a parameter written next to the geometry)

and the chambers take V_i = V_dead + A_pi x_i from it (``ChamberSet`` with
``kinematics: stroke``), so that the fluid's work sum (p_i - p_ca) dV_i/dt is exactly the
power of the head forces below. Eq. 12, R_A (1 - cos th_i) sin(beta), is this stroke with the
piston's tilt neglected (they differ by ~0.1 % of the stroke for the SH7V55 geometry); at
part displacement the dead volume grows by A_pi (z_B0 - z'_B,IDC(beta)), as in a unit whose
block swivels about O.

Guided length (Eq. 17) and length outside the chamber (Eq. 20): l_c,i = max(L_pc0 - x_i,
L_min) (L_pc0 the guided length at inner dead centre, the same law as ``PistonGap``) and
l_i = max(L_pi - l_c,i - D_sph/2, 0). The angular velocity of the piston axis is
Omega_i = z_P x dz_P/dt (its x', y' components are the seed's -d(delta)/dt and d(lambda)/dt
to first order: delta is a rotation about -x', Eq. 8).

Forces on piston i (section 2.2, Table 1 names)
-----------------------------------------------
* weight (Eq. 13): F_g = m_pi R_O->O' g_O, at G (g_O: gravity in O, parameters g_x, g_y, g_z);
* inertia (d'Alembert, Table 2's F_pi,t): F_t = -m_pi a_G, at G;
* pressures (Eq. 14-16). A uniform pressure on the closed surface of a body has no
  resultant, so the case pressure p_ca enters as the reference of every pressure:
      F_prB = -(p_ch - p_ca) A_pi e_z'   at B_i               (Eq. 14 with Eq. 15's case part)
      F_prA = (p_sph - p_ca) (A_prf + A_prm / 2) z_P   at A_i (Eq. 16: full zone at p_sph,
                                                               medium zone linear to p_ca)
  with p_sph = p_ch (the ball recess is fed through the piston bore). This is the seed's
  Eq. 14 + 15 + 16 with Eq. 15's sign taken so that the case pressure pushes the piston back
  out (as written, Eq. 15 and 16 would give a net force under a uniform pressure) and the
  seed's D_sph area of Eq. 15 split into A_prf + A_prm. DEVIATION from Eq. 14: the seed
  directs the head force along z_P; here it is along the bore axis z'. The head seals on the
  bore along a circle in the plane normal to the bore axis (a ring or a spherical head in a
  cylinder), so the resultant of the chamber pressure on the piston is along z' through B_i,
  and only this direction makes its power equal to the fluid's work p dV/dt with V from the
  same kinematics (the must-show of virtual work; along z_P the lateral part p A_pi sin(tilt)
  would work on the turning block without a volume change, a net energy source of ~1 % of
  the power). ``pressure_direction: piston`` keeps the seed's z_P (not energy-consistent).
  F_prB acts at B_i and F_prA on the axis: neither has a moment about B_i.
* gap force of the bore (Eq. 17), along z': F_visc,z' = -pi((D+h)^2-D^2)/4 (p_ch - p_ca)
  - pi mu D l_c v_sl / h (``laws.piston_bore_viscous_force``; mu = fluid.mu at the mean gap
  pressure). ``viscous: false`` drops Eq. 17. The pressure part works on the sliding piston;
  its fluid counterpart is the Couette flow the piston drags through the gap, which
  ``PistonGap`` adds when its ``v`` input gets this component's ``v_sl`` (A_ann v_sl with
  the same annulus area A_ann = pi((D+h)^2-D^2)/4, so the two close the energy balance).
* dry friction with the block (Eq. 19), along z': F_fr,z' = -f_pi_cb |F_cb| tanh(v_Bz'/v_s),
  |F_cb| = sqrt(F_cb,x'^2 + F_cb,y'^2 + eps_F^2) (``laws.smooth_norm_rows``,
  ``laws.coulomb_friction``; over-estimates the normal load by at most eps_F).
  ``friction: false`` drops Eq. 18 and 19 structurally (f = 0 as parameters keeps the
  nonlinear loop, solved by IDAS).
* block contact: F_cb,x', F_cb,y' (unknowns). The port ``B`` carries the whole force of the
  block (and its bore film) on the piston: B.f = (F_cb,x', F_cb,y', F_visc,z' + F_fr,z'),
  so the reactions of Eq. 17 and 19 reach the block by the connection (Eq. 19, 22).
* shaft: A.f = F_(sh-pi),i, 3 unknowns. It is the whole force the shaft's socket exerts on the
  piston: metal contact plus the ball-joint film, F_prA (the film acts on the socket with the
  opposite force, which the shaft receives through the connection). The contact part is
  F_c = A.f - F_prA (output ``F_sh_c``).
* ball-joint friction moment (Eq. 18): it opposes the rotation of the piston RELATIVE TO ITS
  SOCKET, which turns with the shaft: Omega_rel = Omega_i - omega e_z (e_z the shaft axis),
  taken normal to the piston axis (the piston's spin about its own axis is not modelled, so
  the moment has no component along z_P and does no work on the spin):
      M_fr = -f_pi_sh |F_c| D_sph/2 Omega_perp / sqrt(|Omega_perp|^2 + w_s^2),
      Omega_perp = Omega_rel - (Omega_rel . z_P) z_P          (|F_c| smooth, eps_F).
  The seed writes Eq. 18 as one torque per plane (y'z', x'z') with the signs of the rates
  d(delta)/dt, d(lambda)/dt; this is the same law written as one vector on the relative
  rotation, so that it dissipates f |F_c| D_sph/2 |Omega_perp| >= 0 in every direction.
  (The ball swivels in its socket at about omega sin(beta): the rates of delta and lambda,
  which are the axis's wobble in O', would miss most of that sliding.) An optional viscous
  joint moment M_visc = -c_sj Omega_perp (Eq. 24's M_(sh-pi)visc, not specified by the seed;
  default 0). A.t = M_fr + M_visc.

Equilibrium (Table 2), 5 equations per piston in the 5 unknowns F_(sh-pi) (3), F_cb,x', y':

    Eq. 23:  F_g + F_t + F_prB + A.f + B.f = 0                                (x', y', z')
    Eq. 24:  [B_iG_i x (F_g + F_t) + B_iA_i x A.f + A.t - I_pi alpha_i]_(x', y') = 0

alpha_i = z_P x d2z_P/dt2 (angular acceleration of the axis; I_pi the transverse moment of
inertia about G; the seed's I_B lambda'' with the translational part already in B G x F_t);
the spin about the piston axis is not modelled. Every moment about B_i is normal to z_P (the
forces act at points of the axis, A.t is normal to z_P), so the x', y' rows of Eq. 24 are
the whole moment balance. With friction the block is implicit and nonlinear (|F_c|, |F_cb|
of the unknowns): it stays an algebraic loop for IDAS, one per piston.

Rotary port ``drive`` (the shaft's speed node): tau = sum_i -M_cl,i, the churning moment of
Eq. 20 (``laws.piston_churning_moment``, rho at the case pressure, R_m the mean radius of the
pistons about the axis) that the shaft supplies (seed: not in the piston equilibrium but in
the shaft's Eq. B7).

Balancing factors (section 7.1), with the forces' components along z_P (+: pulling the piston
away from the shaft) and absolute pressures (1 under a uniform pressure):
    k_stat = [p_ch A_prf + (p_ch + p_ca)/2 A_prm + p_ca (A_pi - A_prf - A_prm)] / (p_ch A_pi)
    k_dyn  = sum of the positive z_P components of every force except the shaft's
             (hydrostatic as above, weight, inertia, block contact and friction)
             / |sum of the negative ones|;   k_dyn < 1: the piston is held against the shaft.

Power (tests/test_full_unit.py closes the unit's balance with them): ``P_pr`` = the power
of the pressure forces on the pistons, ``dV_ax`` = -A_pi e_z' . v_B (the displacement rate
conjugate to the head force; = the chambers' dV/dt at a fixed angle), ``P_loss_joint`` = the
ball-joint dissipation -A.t . Omega_rel, ``P_loss_bore`` = the dissipation of Eq. 17's shear
and Eq. 19, ``P_loss_churn`` = Eq. 20's, ``P_annulus`` = the work of Eq. 17's pressure part
on the pistons.
"""
from __future__ import annotations

import math

import casadi as ca

from hydrospice.components import Component, Param
from hydrospice.library.laws import (R_unit_O_to_Oprime, coulomb_friction, cross_rows,
                                     piston_axis_angles, piston_bore_viscous_force,
                                     piston_churning_moment, rows_times, smooth_norm_rows)
from hydrospice.ports import Frame, FrameForce, Hydraulic, Rotary, SignalIn, SignalOut
from hydrospice.ports.errors import ParameterError

from .geometry import SH7V55_GEOMETRY as GEOM


def output3(m, name, M, unit, doc=""):
    """Declare the x', y', z' columns of an (n, 3) matrix as three outputs name_x, _y, _z."""
    for j, ax in enumerate("xyz"):
        m.output(f"{name}_{ax}", M[:, j], unit, f"{doc} ({ax}')")


class PistonSet(Component, type_name="bentaxis.PistonSet"):
    """The n_p pistons (seed section 2, Table 2): kinematics from the ports A (shaft) and B
    (block), Eq. 11-24 per piston, vectorised. See the module docstring."""
    n_p = Param("1", GEOM.n_p, "number of pistons", structural=True, min=1)
    A = Frame("O'", "n_p", doc="ball joints A_i (r from the shaft); f = F_(sh-pi), t = Eq. 18")
    B = FrameForce("O'", "n_p", doc="head centres B_i (r x', y' from the block: the bore "
                   "axes; z' from here); f = F_(cb-pi)")
    ch = Hydraulic("n_p", doc="chamber pressures p_ch,i (sensing: no flow)")
    case = Hydraulic(doc="case pressure p_ca (sensing: no flow)")
    drive = Rotary(doc="shaft speed node: theta, omega; tau = churning (Eq. 20)")
    beta = SignalIn("rad", doc="bent-axis angle (magnitude)")
    stroke = SignalOut("m", width="n_p", optional=True,
                       doc="strokes x_i = z_B0 - z'_B,i (to ChamberSet.stroke_in, PistonGap)")
    v_sl = SignalOut("m/s", width="n_p", optional=True,
                     doc="sliding velocities in the bores (to PistonGap.v: Couette flow)")

    D_pi = Param("m", GEOM.D_pi, "piston diameter", min=1e-6)
    m_pi = Param("kg", 0.12, "piston mass", min=0)
    I_pi = Param("kg*m^2", 0.0, "transverse moment of inertia about G (Eq. 24)", min=0)
    L_AG = Param("m", 0.02, "distance |A_i G_pi,i| from the ball centre to G (Eq. 11)", min=0)
    L_pi = Param("m", 0.07, "ball centre A_i to the head centre B_i (rigid piston length)",
                 min=1e-6)
    z_B0 = Param("m", 0.0837, "z' of B_i at inner dead centre at the design angle (stroke 0)")
    L_pc0 = Param("m", 0.054, "guided length at inner dead centre (l_c = L_pc0 - x, Eq. 17)",
                  min=0)
    L_min = Param("m", 1e-3, "smallest guided length", min=1e-9)
    D_sph = Param("m", 0.016, "ball diameter of the spherical end (Eq. 18, 20)", min=0)
    A_prf = Param("m^2", 0.0, "full-pressure area on the spherical end (Eq. 16)", min=0)
    A_prm = Param("m^2", 0.0, "medium-pressure area on the spherical end (Eq. 16)", min=0)
    h_pi_cb = Param("m", 15e-6, "radial gap piston / bore (Eq. 17)", min=1e-12)
    f_pi_sh = Param("1", 0.05, "friction coefficient ball joint / shaft (Eq. 18)", min=0)
    f_pi_cb = Param("1", 0.05, "friction coefficient piston / bore (Eq. 19)", min=0)
    c_sj = Param("N*m*s/rad", 0.0, "viscous moment coefficient of the ball joint (Eq. 24)",
                 min=0)
    C_d = Param("1", 1.0, "drag coefficient of the churning losses (Eq. 20)", min=0)
    R_m = Param("m", GEOM.R_A, "mean radius of the pistons about the axis (Eq. 20)", min=0)
    g_x = Param("m/s^2", 0.0, "gravity in the fixed frame O, x")
    g_y = Param("m/s^2", -9.81, "gravity in the fixed frame O, y")
    g_z = Param("m/s^2", 0.0, "gravity in the fixed frame O, z")
    v_s = Param("m/s", 1e-3, "velocity scale of the smooth sign (Eq. 19)", min=1e-12)
    w_s = Param("rad/s", 1e-2, "angular-velocity scale of the smooth sign (Eq. 18)",
                min=1e-12)
    eps_F = Param("N", 1e-3, "smoothing of the force magnitudes (Eq. 18, 19)", min=1e-12)
    viscous = Param("1", True, "include the bore gap force of Eq. 17", structural=True)
    pressure_direction = Param("1", "bore", "direction of the head force Eq. 14: bore (z', "
                               "energy-consistent) or piston (z_P, the seed's literal form)",
                               structural=True, choices=("bore", "piston"))
    friction = Param("1", True, "include the Coulomb friction of Eq. 18 and 19 (false: the "
                     "Table 2 blocks are linear and solved symbolically)", structural=True)

    def validate(self):
        v = self.values
        if v["A_prf"] + v["A_prm"] > math.pi / 4 * v["D_pi"] ** 2 * (1 + 1e-12):
            raise ParameterError("A_prf + A_prm exceeds the piston area pi D_pi^2 / 4",
                                 component=self.name, item="A_prm")

    def equations(self, m):
        R = R_unit_O_to_Oprime(self.beta.u)               # O -> O' (Eq. 6)
        k = self._kinematics(m, R)
        f = self._forces(k, R)
        A, B, G = self.A.r, k["B"], k["G"]
        F_g, F_t, F_prB = f["F_g"], f["F_t"], f["F_prB"]

        # --- port laws and equilibrium (Table 2)
        m.eq(self.B.f[:, 2], f["F_visc"] + f["F_fr"], "bore_axial")   # Eq. 17 + 19
        m.eq(self.A.t, f["M_fr"] + f["M_visc"], "joint_moment")       # Eq. 18
        m.eq(F_g + F_t + F_prB + self.A.f + self.B.f, 0, "eq23")      # Eq. 23
        BG, BA = G - B, A - B
        M_B = (cross_rows(BG, F_g + F_t) + cross_rows(BA, self.A.f) + self.A.t
               - self.I_pi * k["alpha"])
        m.eq(M_B[:, 0:2], 0, "eq24")                                  # Eq. 24
        m.eq(self.stroke.u, k["x"], "stroke")
        m.eq(self.v_sl.u, k["v_sl"], "sliding_velocity")
        m.eq(self.ch.m, 0, "ch_sensing")
        m.eq(self.case.m, 0, "case_sensing")
        rho_ca = self.fluid.rho(self.case.p)
        M_cl = piston_churning_moment(self.C_d, rho_ca, k["w"], self.R_m, self.D_pi, k["l_i"])
        m.eq(self.drive.tau, -ca.sum1(M_cl), "churning")              # Eq. 20
        self._outputs(m, k, f, M_cl)

    def _kinematics(self, m, R):
        """The head on its bore axis at |A_i B_i| = L_pi (written here), the piston axis,
        Eq. 11 and its exact derivatives (absolute, in O), stroke, guided lengths and the
        rotation of the piston relative to its socket."""
        n = self.n_p
        A = self.A.r                                       # (n, 3), O'
        d_xy = self.B.r[:, 0:2] - A[:, 0:2]                # bore axis - ball centre, x'y'
        z_B = A[:, 2] + ca.sqrt(self.L_pi ** 2 - ca.sum2(d_xy * d_xy))
        m.eq(self.B.r[:, 2], z_B, "head_on_bore_axis")     # |A_i B_i| = L_pi
        B = ca.horzcat(self.B.r[:, 0:2], z_B)
        zP = (B - A) / self.L_pi                           # piston axis
        delta, lam = piston_axis_angles(zP)

        # --- kinematics (Eq. 11 and its exact derivatives, absolute in O)
        G = A + self.L_AG * zP                             # Eq. 11
        G_O = ca.mtimes(G, R)                              # rows: OG = R^T OG'
        a_G = ca.mtimes(m.der(m.der(G_O)), R.T)            # absolute acceleration in O'
        zP_O = ca.mtimes(zP, R)
        dzP_O = m.der(zP_O)
        Om = ca.mtimes(cross_rows(zP_O, dzP_O), R.T)       # angular velocity of the axis
        alpha = ca.mtimes(cross_rows(zP_O, m.der(dzP_O)), R.T)
        v_B = ca.mtimes(m.der(ca.mtimes(B, R)), R.T)       # absolute velocity of B_i, in O'
        v_A = ca.mtimes(m.der(ca.mtimes(A, R)), R.T)
        v_sl = m.der(z_B)                                  # relative to the bore, into it > 0
        x = self.z_B0 - z_B                                # stroke from inner dead centre
        l_c = ca.fmax(self.L_pc0 - x, self.L_min)
        l_i = ca.fmax(self.L_pi - l_c - self.D_sph / 2, 0)
        w = self.drive.w
        e_z = ca.mtimes(R, ca.DM([0, 0, 1])).T             # shaft axis in O' (row)
        Om_rel = Om - ca.repmat(w * e_z, n, 1)             # piston relative to its socket
        Om_perp = Om_rel - rows_times(ca.sum2(Om_rel * zP), zP)
        return dict(z_B=z_B, B=B, zP=zP, delta=delta, lam=lam, G=G, a_G=a_G, Om=Om,
                    alpha=alpha, v_B=v_B, v_A=v_A, v_sl=v_sl, x=x, l_c=l_c, l_i=l_i, w=w,
                    Om_rel=Om_rel, Om_perp=Om_perp)

    def _forces(self, k, R):
        """Weight, inertia, pressures, the bore gap and the friction (Eq. 13-19)."""
        n, zP, v_sl, Om_perp = self.n_p, k["zP"], k["v_sl"], k["Om_perp"]
        g_O = ca.horzcat(self.g_x, self.g_y, self.g_z)
        F_g = ca.repmat(self.m_pi * ca.mtimes(g_O, R.T), n, 1)        # Eq. 13
        F_t = -self.m_pi * k["a_G"]
        p_ch, p_ca = self.ch.p, self.case.p
        A_pi = math.pi / 4 * self.D_pi ** 2
        dp = p_ch - p_ca
        e_head = zP if self.pressure_direction == "piston" else \
            ca.repmat(ca.DM([[0, 0, 1]]), n, 1)
        F_prB = rows_times(-dp * A_pi, e_head)                        # Eq. 14 (+15)
        F_prA = rows_times(dp * (self.A_prf + self.A_prm / 2), zP)    # Eq. 16
        F_cb_xy = self.B.f[:, 0:2]
        N_cb = smooth_norm_rows(F_cb_xy, self.eps_F)
        if self.friction:
            F_fr = coulomb_friction(self.f_pi_cb, N_cb, v_sl, self.v_s)   # Eq. 19
        else:
            F_fr = ca.DM.zeros(n, 1)
        A_ann = math.pi * ((self.D_pi + self.h_pi_cb) ** 2 - self.D_pi ** 2) / 4
        if self.viscous:
            mu = self.fluid.mu((p_ch + p_ca) / 2)
            F_visc = piston_bore_viscous_force(self.D_pi, self.h_pi_cb, mu, k["l_c"], dp, v_sl)
            F_ann = -A_ann * dp
        else:
            F_visc = F_ann = ca.DM.zeros(n, 1)
        F_c = self.A.f - F_prA                                        # socket contact
        N_c = smooth_norm_rows(F_c, self.eps_F)
        k_fr = self.f_pi_sh * N_c * self.D_sph / 2
        if self.friction:                                             # Eq. 18 (vector form)
            M_fr = rows_times(-k_fr / smooth_norm_rows(Om_perp, self.w_s), Om_perp)
        else:
            M_fr = ca.DM.zeros(n, 3)
        M_visc = -self.c_sj * Om_perp
        return dict(F_g=F_g, F_t=F_t, F_prB=F_prB, F_prA=F_prA, F_fr=F_fr, F_visc=F_visc,
                    F_ann=F_ann, F_c=F_c, N_c=N_c, M_fr=M_fr, M_visc=M_visc, A_pi=A_pi)

    def _outputs(self, m, k, f, M_cl):
        """Kinematics, forces, balancing factors (section 7.1) and powers."""
        zP, z_B, x, w, v_sl, alpha = k["zP"], k["z_B"], k["x"], k["w"], k["v_sl"], k["alpha"]
        delta, lam, Om, G, a_G, l_c, l_i = (k["delta"], k["lam"], k["Om"], k["G"], k["a_G"],
                                           k["l_c"], k["l_i"])
        v_B, v_A, Om_rel = k["v_B"], k["v_A"], k["Om_rel"]
        F_g, F_t, F_prB, F_prA, A_pi = f["F_g"], f["F_t"], f["F_prB"], f["F_prA"], f["A_pi"]
        F_visc, F_fr, F_ann, F_c, N_c = f["F_visc"], f["F_fr"], f["F_ann"], f["F_c"], f["N_c"]
        M_fr, M_visc = f["M_fr"], f["M_visc"]
        p_ch, p_ca = self.ch.p, self.case.p
        m.output("z_B", z_B, "m", "z' of the head centres B_i")
        m.output("x", x, "m", "strokes from inner dead centre")
        output3(m, "z_P", zP, "1", "piston axis")
        m.output("delta", delta, "rad", "piston angle delta_i (Eq. 8)")
        m.output("lambda", lam, "rad", "piston angle lambda_i (Eq. 8)")
        output3(m, "Omega", Om, "rad/s", "angular velocity of the piston axis")
        output3(m, "G", G, "m", "centre of mass OG_i' (Eq. 11)")
        output3(m, "a_G", a_G, "m/s^2", "acceleration of G_i")
        m.output("v_sl", v_sl, "m/s", "sliding velocity in the bore v_Bz' (into the bore > 0)")
        m.output("l_c", l_c, "m", "guided length (Eq. 17)")
        m.output("l", l_i, "m", "piston length outside the chamber (Eq. 20)")
        output3(m, "F_g", F_g, "N", "weight (Eq. 13)")
        output3(m, "F_t", F_t, "N", "inertia force -m a_G")
        output3(m, "F_prB", F_prB, "N", "chamber pressure force (Eq. 14)")
        output3(m, "F_prA", F_prA, "N", "spherical-end pressure force (Eq. 15-16)")
        m.output("F_ch", p_ch * A_pi, "N", "chamber pressure force on the piston head, "
                 "absolute (Eq. 14 magnitude)")
        m.output("F_visc", F_visc + 0 * z_B, "N", "bore gap force along z' (Eq. 17)")
        m.output("F_fr", F_fr, "N", "dry friction with the block along z' (Eq. 19)")
        output3(m, "F_cb", self.B.f, "N", "force of the block on the piston")
        output3(m, "F_sh", self.A.f, "N", "force of the shaft on the piston (contact + film)")
        output3(m, "F_sh_c", F_c, "N", "contact part of the shaft force (Eq. 18's F_(sh-pi))")
        m.output("N_sh", N_c, "N", "|F_sh_c| (smooth)")
        output3(m, "M_fr", M_fr, "N*m", "ball-joint friction moment (Eq. 18)")
        output3(m, "M_visc", M_visc, "N*m", "ball-joint viscous moment")
        output3(m, "M_inertia", -self.I_pi * alpha, "N*m", "rotary inertia moment -I alpha")
        m.output("M_cl", M_cl, "N*m", "churning moment about z' (Eq. 20)")
        away_h = (p_ch * self.A_prf + (p_ch + p_ca) / 2 * self.A_prm
                  + p_ca * (A_pi - self.A_prf - self.A_prm))
        toward_h = p_ch * A_pi
        m.output("k_stat", away_h / ca.fmax(toward_h, 1e-30), "1",
                 "static balancing factor (section 7.1)")
        comps = [ca.sum2(F * zP) for F in (F_g, F_t, self.B.f)]
        pos = away_h + sum(ca.fmax(c, 0) for c in comps)
        neg = toward_h - sum(ca.fmin(c, 0) for c in comps)
        m.output("k_dyn", pos / ca.fmax(neg, 1e-30), "1", "dynamic balancing factor (7.1)")
        m.output("dV_ax", -A_pi * v_B[:, 2], "m^3/s",
                 "displacement rate conjugate to the head force, -A_pi e_z'.v_B")
        m.output("P_pr", ca.sum1(ca.sum2(F_prB * v_B) + ca.sum2(F_prA * v_A)), "W",
                 "power of the pressure forces on the pistons (Eq. 14-16)")
        m.output("P_loss_joint", -ca.sum1(ca.sum2(self.A.t * Om_rel)), "W",
                 "dissipation in the ball joints (Eq. 18 and M_visc), -A.t . Omega_rel")
        m.output("P_loss_bore", -ca.sum1((F_visc - F_ann + F_fr) * v_sl), "W",
                 "dissipation at the bores: Eq. 17's shear and Eq. 19")
        m.output("P_loss_churn", -ca.sum1(M_cl) * w, "W", "power of the churning (Eq. 20)")
        m.output("P_annulus", ca.sum1(F_ann * v_sl), "W",
                 "work of Eq. 17's pressure part on the pistons (its Couette flow's)")
