"""Laws of the bent-axis unit (the seed's sections 1-6 and appendices A, C, D).

* Kinematics (section 2.1): the piston angles theta_i = phi + theta_0 + 2 pi i / n_p
  (``piston_angles``), the ball-joint centres of Eq. 10 (``bent_axis_ball_centres_O``), the
  stroke and chamber volume of Eq. 12 (``bent_axis_stroke``) and the geometric displacement
  V_g = n_p A_pi 2 R_A sin(beta) (``geometric_displacement``).
* Valve-plate timing (Fig. 1's A_A,i, A_B,i): tables periodic in the shaft angle
  (``periodic_table``) and the exact overlap of a round-ended block opening with a kidney
  (``slot_overlap_area``).
* Pistons (section 2.2): the bore gap force of Eq. 17 (``piston_bore_viscous_force``) and
  the churning moment of Eq. 20 (``piston_churning_moment``); their Coulomb friction
  (Eq. 18-19) is ``laws.coulomb_friction``.
* Cylinder block and valve plates (section 3, 5, 6; appendix A): areas and centroids of the
  annular sectors of Eq. 26-27 and 30-31 (``annular_sector_area``,
  ``annular_sector_centroid``), the lateral projection of a spherical zone of Eq. 28
  (``spherical_zone_lateral_J``), the viscous moment of the gap of Eq. 32
  (``gap_viscous_moment``) and the block's churning of Eq. 33 (``block_churning_moment``).
* Variable displacement (section 5): the servo position of Eq. 34 (``servo_position``) and
  the cover's swivel friction of Eq. 35 (``swivel_friction_moment``).
* Lumped loss of a fluid-only unit model: the piston and ball-joint Coulomb friction as a
  fraction of the theoretical torque (``pressure_load_friction_moment``, for
  ``effects.PressureLoadFriction``).
"""
from __future__ import annotations

import math

import casadi as ca

from .frames import R_unit_O_to_Oprime, pitch_circle_points
from .smoothing import smooth_norm_rows, smooth_sign


# ----------------------------------------------------------------------------- kinematics
def piston_angles(phi, theta_0, n_p):
    """Angular positions theta_i = phi + theta_0 + 2 pi i / n_p of the n_p pistons (an (n_p, 1)
    column), the seed's "shifting the i-th piston by k 2 pi / n_p" (section 1.2)."""
    return phi + theta_0 + ca.DM([2 * math.pi * i / n_p for i in range(n_p)])


def bent_axis_ball_centres_O(theta_i, R_A):
    """Seed Eq. (10), the vector in the fixed frame O: the ball-joint centres A_i on the shaft
    flange, OA_i = (-R_A sin theta_i, R_A cos theta_i, 0) (rows; theta_i an (n, 1) column).
    In O' (the port frame): OA_i' = OA_i R^T with R = ``R_unit_O_to_Oprime(beta)``; then
    z'_A = R_A cos(theta_i) sin(beta), the largest at theta_i = 0 (inner dead centre: the
    ball is closest to the block), and the piston stroke along z' is Eq. (12)'s
    R_A (1 - cos theta_i) sin(beta). The block's contact points B_i in phase with A_i (the
    seed's assumption of section 2) are (-R_B sin theta_i, R_B cos theta_i, z'_B) in O'."""
    return pitch_circle_points(R_A, theta_i, 0)


def bent_axis_stroke(phi, R_A, beta):
    """Piston stroke from inner dead centre of a bent-axis unit (the seed's Eq. 12 form):
    x = R_A (1 - cos phi) sin beta, phi = 0 at inner dead centre (smallest chamber volume).

    The chamber volume is V = V_dead + A_pi x; dV/dphi = A_pi R_A sin(phi) sin(beta) and
    dV/dbeta = A_pi R_A (1 - cos phi) cos(beta). (The seed writes Eq. 12 with -R_a ... sin beta
    for its negative beta, Fig. 2; here beta > 0 is the magnitude of the bent-axis angle.)
    Broadcasts over an (n_p, 1) column of angles."""
    return R_A * (1 - ca.cos(phi)) * ca.sin(beta)


def geometric_displacement(n_p, D_pi, R_A, beta):
    """Geometric displacement per revolution V_g = n_p A_pi 2 R_A sin(beta), A_pi = pi D^2/4
    (the full stroke of Eq. 12 is 2 R_A sin beta)."""
    return n_p * math.pi / 4 * D_pi ** 2 * 2 * R_A * ca.sin(beta)


# ----------------------------------------------------------------------------- valve-plate timing
def periodic_table(x_deg, xs_deg, ys, period=360.0):
    """Linear interpolation in a table periodic over ``period`` (degrees).

    ``xs_deg`` ascending from 0 to ``period`` (Python numbers); values beyond are wrapped.
    ``ys`` numbers or SX symbols (table values as parameters). With the wrapped abscissa
    xw = x - period floor(x / period), a telescoping sum of clamped segment ramps, a plain SX
    expression (no Python in the residual):

        y(x) = y_0 + sum_k (y_{k+1} - y_k) clip((xw - x_k) / (x_{k+1} - x_k), 0, 1),

    exact linear interpolation, 6 operations per segment; segments of constant numeric value
    cost nothing and give exactly their value; a zero-length segment is a step.
    (A CasADi ``interpolant`` call node would be O(log n), but the assembly copies call nodes
    with every substitution, which made a 1441-point table 6x slower than this sum.)"""
    xw = x_deg - period * ca.floor(x_deg / period)
    n = len(xs_deg)
    numeric = all(isinstance(y, (int, float)) for y in ys)
    out = ys[0] + 0 * xw
    for k in range(n - 1):
        x0, x1 = float(xs_deg[k]), float(xs_deg[k + 1])
        dy = ys[k + 1] - ys[k]
        if numeric and dy == 0:
            continue
        if x1 > x0:
            ramp = ca.fmin(ca.fmax((xw - x0) * (1.0 / (x1 - x0)), 0), 1)
        else:
            ramp = ca.if_else(xw >= x0, 1, 0)
        out = out + dy * ramp
    return out


def slot_overlap_area(L, r):
    """Overlap area of two round-ended slots (stadiums) of equal width 2 r whose centre lines
    lie on one straight line, as a function of L = the signed overlap length of their centre
    segments (L = min(b1, b2) - max(a1, a2) for segments [a1, b1], [a2, b2]):

        L >= 0:          A = pi r^2 + 2 r L          (the overlap is itself a stadium)
        -2r < L < 0:     A = 2 r^2 acos(g / 2r) - (g/2) sqrt(4 r^2 - g^2),  g = -L
                         (the lens of the two end circles at centre distance g)
        L <= -2r:        A = 0.

    C1 everywhere (slope 2 r at L = 0 from both sides, slope 0 at L = -2r): a smooth
    valve-plate timing. Works on SX and on floats. The three branches are separate so that
    the derivative is finite everywhere (acos and sqrt are singular at g = 2r, where the
    branch A = 0 is the one taken)."""
    g = ca.fmin(ca.fmax(-L, 0), 2 * r)
    c = ca.if_else(g < 2 * r, g / (2 * r), 0.5)      # away from acos' singularity at 1
    s = ca.if_else(g < 2 * r, 4 * r * r - g * g, 1.0)
    lens = 2 * r * r * ca.acos(c) - g / 2 * ca.sqrt(s)
    return ca.if_else(L >= 0, math.pi * r * r + 2 * r * L, ca.if_else(g < 2 * r, lens, 0))


# ----------------------------------------------------------------------------- pistons
def piston_bore_viscous_force(D_pi, h, mu, l_c, dp, v):
    """Seed Eq. (17): axial (z') force of the piston / bore gap on the piston,
    F = -pi ((D + h)^2 - D^2) / 4 dp - pi mu D l_c v / h,
    dp = p_ch - p_ca the pressure across the gap, v the sliding velocity of the piston relative
    to the block along z' (> 0 into the bore), l_c the guided (contact) length, h the gap. The
    shear term opposes the sliding (the seed writes it with its velocity sign, +)."""
    return -math.pi * ((D_pi + h) ** 2 - D_pi ** 2) / 4 * dp - math.pi * mu * D_pi * l_c * v / h


def piston_churning_moment(C_d, rho, w, R_m, D_pi, l):
    """Seed Eq. (20): churning moment of one piston rotating in the case oil, about z',
    M_cl = -1/2 C_d rho w^2 R_m^3 D_pi l, written with w |w| so that it opposes the rotation in
    both directions (l: the piston length outside the chamber)."""
    return -0.5 * C_d * rho * w * ca.fabs(w) * R_m ** 3 * D_pi * l


# ------------------------------------------------------------------ block and valve plates
def annular_sector_area(r1, r2, span):
    """Area of the annular sector r1 <= r <= r2 over the angle ``span`` (rad):
    span (r2^2 - r1^2) / 2."""
    return span * (r2 ** 2 - r1 ** 2) / 2


def annular_sector_centroid(r1, r2, span):
    """Distance from the centre to the centroid of an annular sector (on its bisector):
    (2/3) (r2^3 - r1^3) / (r2^2 - r1^2) * sin(span/2) / (span/2); 0 for a full ring."""
    return (2.0 / 3.0) * (r2 ** 3 - r1 ** 3) / (r2 ** 2 - r1 ** 2) * ca.sin(span / 2) / (span / 2)


def spherical_zone_lateral_J(R_sph, r1, r2):
    """J = int_{r1}^{r2} r^2 / sqrt(R^2 - r^2) dr = [R^2 asin(r/R) - r sqrt(R^2 - r^2)] / 2.

    Lateral projection of a zone of a sphere of radius R (axis z'): pressure p acting on the
    zone between the radii r1 < r2 from the axis, over an azimuthal sector of span a, gives a
    force perpendicular to the axis of magnitude p * 2 sin(a/2) * J along the sector's
    bisector (the element's normal has the radial component r / R, its area is
    R r dr dpsi / sqrt(R^2 - r^2)); a half zone (a = pi) has the lateral projection 2 J (the
    seed's A_cb6, Eq. 28). J -> (r2^3 - r1^3) / (3 R) for a large sphere."""
    def G(r):
        return 0.5 * (R_sph ** 2 * ca.asin(r / R_sph) - r * ca.sqrt(R_sph ** 2 - r ** 2))
    return G(r2) - G(r1)


def gap_viscous_moment(mu, omega, h, r1, r2, span, R_sph=None):
    """Seed Eq. (32): viscous moment about the axis of a gap of height h between a face
    rotating at omega and a fixed one, over the sector r1 <= r <= r2 of angular span ``span``:

        M = - int int r tau dA,    tau = mu omega r / h   (Couette shear, constant film)

    * flat face (``R_sph`` None, the seed's r dr dtheta):
      M = -mu omega / h * span (r2^4 - r1^4) / 4;
    * spherical face of radius R_sph (dA = r dr dtheta / sqrt(1 - r^2 / R^2), r measured from
      the axis):  M = -mu omega / h * span * [F(r2) - F(r1)],
      F(r) = -R (R^2 s - s^3 / 3), s = sqrt(R^2 - r^2)   (-> r^4 / 4 for a large sphere).

    The moment acts on the rotating face (it opposes omega); the fixed face takes -M."""
    if R_sph is None:
        return -mu * omega / h * span * (r2 ** 4 - r1 ** 4) / 4

    def F(r):
        s = ca.sqrt(R_sph ** 2 - r ** 2)
        return -R_sph * (R_sph ** 2 * s - s ** 3 / 3)
    return -mu * omega / h * span * (F(r2) - F(r1))


def block_churning_moment(mu, omega, D_cb, h_ca, L_cb):
    """Seed Eq. (33): churning moment on the cylinder block (diameter D_cb, length L_cb)
    spinning at omega in the case oil, radial clearance h_ca to the casing:

        M_cl = 2 pi L mu omega (R (R + h) / h)^2 ln(1 - h / (R + h)),   R = D_cb / 2.

    (The seed's typeset Eq. 33 lost the fraction bar of R (R + h) / h; this is the expression
    that its derivation gives: the linear velocity profile v = omega R (R + h - r) / h of the
    seed's text, angular velocity W = v / r, shear tau = mu r dW/dr = -mu omega R (R + h) /
    (h r); the moment that dissipates the same power, M omega = -int tau^2 / mu 2 pi r L dr,
    is the expression above. It is negative for omega > 0 (opposes the rotation) and tends to
    the Couette value -2 pi mu omega R^3 L / h for h << R.) ln(1 - h/(R+h)) = -log1p(h/R)."""
    R = D_cb / 2
    return -2 * math.pi * L_cb * mu * omega * (R * (R + h_ca) / h_ca) ** 2 * ca.log1p(h_ca / R)


# ------------------------------------------------------------------ variable displacement
def servo_position(beta, y_C, z_C, alpha_s):
    """Seed Eq. (34): position of the servo piston of a variable bent-axis unit from beta.

    The guide pin's ball centre C is fixed to the valve plate, at (0, y_C, z_C) in O'; the
    servo axis is the line through O'' (the foot of the perpendicular from the swivel centre
    O onto the axis) with the direction u = (0, cos alpha_s, sin alpha_s) in the fixed frame
    O. The servo position is the distance O''C' to the projection C' of C onto the axis,
    O''C' = |O''C| cos(eps) (Eq. 34, eps the angle between O''C and the axis, |O''C| and eps
    from the triangles H O'' C and O O'' C), i.e. the projection

        x = (R_O'->O(beta) OC') . u,   O''C' = OC . u   (O''O . u = 0).

    It is exact when the ball slides freely in a cross bore of the servo piston (the seed's
    "small approximation" is the ball's offset along that bore). The rotation is the unit's
    (``R_unit_O_to_Oprime``, beta > 0 the magnitude of the bent-axis angle)."""
    R = R_unit_O_to_Oprime(beta).T
    C = ca.mtimes(R, ca.vertcat(0, y_C, z_C))
    return C[1] * ca.cos(alpha_s) + C[2] * ca.sin(alpha_s)


def swivel_friction_moment(f_a, F_y, F_z, r_OK, beta_dot, w_s, F_eps=1.0):
    """Seed Eq. (35): mixed friction moment of the cover on a swivelling valve plate about the
    swivel axis x', f_a * sqrt(F_co,y'^2 + F_co,z'^2) * |OK'|, opposing the swivel speed
    beta_dot (smooth sign ``smooth_sign`` over w_s rad/s; the magnitude ``smooth_norm_rows``,
    floored by F_eps newton). Returned as the moment that opposes d(beta)/dt, i.e. the
    generalised force on beta (the caller converts it to the x' component)."""
    N = smooth_norm_rows(ca.horzcat(F_y, F_z), F_eps)
    return -f_a * N * r_OK * smooth_sign(beta_dot, w_s)


# ----------------------------------------------------------------------------- lumped losses
def pressure_load_friction_moment(c, dp, V_g, w, w_s):
    """Coulomb friction at the piston / bore contacts and the ball joints of a fluid-only unit
    model as a moment proportional to the pressure load (the contact normal forces scale with
    the piston force dp A_pi, so their friction moment scales with the theoretical torque):
    T = c |dp| V_g / (2 pi) tanh(w / w_s), taken from the shaft (same sign as w); c is the
    friction moment as a fraction of the theoretical torque (a lumped f_(pi-cb) + f_(pi-sh)
    of the seed's Eq. 18-19)."""
    return c * ca.fabs(dp) * V_g / (2 * math.pi) * smooth_sign(w, w_s)
