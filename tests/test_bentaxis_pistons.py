"""bentaxis.PistonSet (seed section 2, Table 2) against hand results and an independent numpy
recomputation of its kinematics and equilibrium.

The rig: PistonSet + Shaft, a test-only block (``test.BlockGround``: places the bore axes on
its pitch circle in phase with A_i and takes any force, a ground for forces; the pistons put
their head centres B_i on these axes at |A_i B_i| = L_pi), test-only chamber
pressures p_i(theta) (``test.ChamberPressures``: high on one half turn), a case pressure
source, a constant beta and a speed source at the flange. The numpy side recomputes the
positions from Eq. 10 and the block geometry, derivatives by finite differences in theta
(constant speed), and every force term from its law.
"""
import math

import casadi as ca
import numpy as np
import pytest

import hydrospice.library  # noqa: F401
from hydrospice.components import Component, Param
from hydrospice.library.laws import cross_rows
from hydrospice.ports import FrameForce, Hydraulic, Rotary
from hydrospice.solver import Circuit, build, simulate

W = 150.0                       # rad/s
BETA = math.radians(25.0)
R_A, R_B = 0.0328, 0.0312      # R_B != R_A: both delta and lambda vary
L_PI, Z_B0, L_PC0 = 0.07, 0.0837, 0.054   # PistonSet defaults: |A B|, z'_B at IDC, l_c at IDC
D_SPH, L_MIN = 0.016, 1e-3
D_PI = 0.020
A_PI = math.pi / 4 * D_PI ** 2
P_CASE = 2e5
TOL = dict(rtol=1e-10, atol=1e-10)
OFF = dict(m_pi=0, friction=False, C_d=0, g_y=0, viscous=False)     # virtual-work case
SHAFT_OFF = dict(m_sh=0, g_y=0, f_roll=0, mu_sl=0)


# ----------------------------------------------------------------------------- test-only bodies
def _angles(comp, m):
    n = comp.n_p
    return comp.drive.phi + ca.DM([2 * math.pi * i / n for i in range(n)]) + comp.theta_0


class BlockGround(Component, type_name="test.BlockGround"):
    """Cylinder block reduced to its kinematics: bore axes through (-R_B sin th_i, R_B cos th_i)
    in O' (in phase with A_i), any contact force taken by the ground, turning with the shaft
    (the z' moment of the contact forces returns to the speed node); prescribed pivot
    force."""
    n_p = Param("1", 7, "pistons", structural=True)
    B = FrameForce("O'", "n_p")
    O = FrameForce("O'", optional=True)
    drive = Rotary()
    R_B = Param("m", R_B)
    theta_0 = Param("rad", 0.0)
    Fx = Param("N", 0.0)
    Fy = Param("N", 0.0)
    Fz = Param("N", 0.0)

    def equations(self, m):
        th = _angles(self, m)
        m.eq(self.B.r[:, 0:2], ca.horzcat(-self.R_B * ca.sin(th), self.R_B * ca.cos(th)), "B")
        m.eq(self.O.f, ca.horzcat(self.Fx, self.Fy, self.Fz), "pivot")   # shaft on block
        # it turns with the shaft: the z' moment of the contact forces goes to the speed node
        # (as the real block's synchronising torque does)
        B = ca.horzcat(self.B.r[:, 0:2], 0 * th)
        m.eq(self.drive.tau, -ca.sum1(cross_rows(B, self.B.f)[:, 2]), "synchronised")


class ChamberPressures(Component, type_name="test.ChamberPressures"):
    """p_i = p_lo + (p_hi - p_lo) (1 + tanh(sin th_i / width)) / 2: high on one half turn."""
    n_p = Param("1", 7, "pistons", structural=True)
    ch = Hydraulic("n_p")
    drive = Rotary()
    p_lo = Param("Pa", P_CASE)
    p_hi = Param("Pa", 200e5)
    width = Param("1", 0.2)
    theta_0 = Param("rad", 0.0)
    sharp = Param("1", False, "ideal timing: p_hi exactly on 0 < th_i < pi", structural=True)

    def equations(self, m):
        th = _angles(self, m)
        if self.sharp:
            m.eq(self.ch.p, ca.if_else(ca.sin(th) > 0, self.p_hi, self.p_lo), "p")
        else:
            m.eq(self.ch.p, self.p_lo + (self.p_hi - self.p_lo) * 0.5 *
                 (1 + ca.tanh(ca.sin(th) / self.width)), "p")
        m.eq(self.drive.tau, 0, "free")


def rig(n_p=7, arrangement="O", piston=None, shaft=None, block=None, press=None, theta_0=0.0,
        w=W, t_ramp=0.0):
    c = Circuit("bentaxis_mech")
    c.add("src", "mechanical.SpeedSource", w0=f"{w} rad/s", t_ramp=t_ramp, profile="smooth")
    c.add("beta", "signal.Constant", k=BETA)
    c.add("pis", "bentaxis.PistonSet", dict(n_p=n_p, **(piston or {})))
    c.add("sh", "bentaxis.Shaft", dict(n_p=n_p, arrangement=arrangement, R_A=R_A,
                                       theta_0=theta_0, **(shaft or {})))
    c.add("blk", "test.BlockGround", dict(n_p=n_p, theta_0=theta_0, **(block or {})))
    c.add("pch", "test.ChamberPressures", dict(n_p=n_p, theta_0=theta_0, **(press or {})))
    c.add("case", "hydraulic.PressureSource", p=P_CASE)
    c.connect("src.flange", "sh.flange")
    c.connect("sh.drive", "pis.drive", "blk.drive", "pch.drive")
    c.connect("sh.A", "pis.A")
    c.connect("pis.B", "blk.B")
    c.connect("blk.O", "sh.O")
    c.connect("beta.y", "sh.beta", "pis.beta")
    c.connect("pch.ch", "pis.ch")
    c.connect("case.a", "pis.case")
    return c


def one_turn(model, n_out=41, t_ramp=0.0, **kw):
    """One revolution at constant speed W, after a smooth speed ramp of t_ramp (outputs
    from the end of the ramp on, plus t = 0)."""
    grid = t_ramp + np.linspace(0, 2 * math.pi / W, n_out)
    if t_ramp > 0:
        grid = np.concatenate([[0.0], grid])
    res = simulate(model, grid=grid, **{**TOL, **kw})
    if t_ramp > 0:
        res = type(res)(res.t[1:], res.names, res.units, res.data[:, 1:], res.wall_s, res.stats,
                        res.name)
    return res


# ----------------------------------------------------------------------------- numpy side
def R_OOp(beta=BETA):
    """Eq. 6 at the seed's signed angle -beta (library convention: beta is the magnitude)."""
    c, s = math.cos(-beta), math.sin(-beta)
    return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])


def A_pos(th):
    """Eq. 10 in O' (rows), th an array of angles."""
    A_O = np.stack([-R_A * np.sin(th), R_A * np.cos(th), 0 * th], -1)
    return A_O @ R_OOp().T


def B_pos(th):
    """Head centres: on the bore axis, at |A B| = L_pi from the ball centre."""
    A = A_pos(th)
    lat = np.stack([-R_B * np.sin(th), R_B * np.cos(th)], -1)
    rho2 = np.sum((lat - A[..., :2]) ** 2, -1)
    return np.concatenate([lat, (A[..., 2] + np.sqrt(L_PI ** 2 - rho2))[..., None]], -1)


def axis(th):
    """Unit piston axis and the stroke x = z_B0 - z'_B from inner dead centre."""
    d = B_pos(th) - A_pos(th)
    return d / L_PI, Z_B0 - B_pos(th)[..., 2]


def e_z_Op(beta=BETA):
    """The shaft axis z in O'."""
    return R_OOp(beta) @ np.array([0, 0, 1.0])


def G_pos(th, L_AG):
    z, _ = axis(th)
    return A_pos(th) + L_AG * z


def d_dt(f, th, k=1, h=1e-3):
    """k-th time derivative at constant speed W of f(theta) by 6th-order central differences."""
    if k == 1:
        c = [(-3, -1 / 60), (-2, 3 / 20), (-1, -3 / 4), (1, 3 / 4), (2, -3 / 20), (3, 1 / 60)]
        return sum(w * f(th + j * h) for j, w in c) * W / h
    c = [(-3, 1 / 90), (-2, -3 / 20), (-1, 3 / 2), (0, -49 / 18), (1, 3 / 2), (2, -3 / 20),
         (3, 1 / 90)]
    return sum(w * f(th + j * h) for j, w in c) * W ** 2 / h ** 2


def vec(res, name):
    """(n_p, n_t, 3) from the three outputs name_x, name_y, name_z."""
    return np.stack([res[f"{name}_{a}"] for a in "xyz"], -1)


def port(res, name, n):
    return np.stack([np.stack([res[f"{name}[{i}].{a}"] for a in "xyz"], -1) for i in range(n)])


def thetas(res):
    return res["sh.theta"]                      # (n_p, n_t)


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def frictionless():
    out = {}
    for n_p in (7, 9):
        model = build(rig(n_p=n_p, piston=OFF, shaft=SHAFT_OFF))
        out[n_p] = (model, one_turn(model))
    return out


FULL_PISTON = dict(A_prf=1.2e-4, A_prm=0.6e-4, I_pi=2e-5, c_sj=1e-3, m_pi=0.12,
                   f_pi_sh=0.08, f_pi_cb=0.06, C_d=1.0, g_x=3.0, g_y=-9.81, g_z=1.0)
FULL_SHAFT = dict(J_sh=0.01, M_ss0=0.5, c_ss=1e-3, c_drag=2e-3, F_ext_x=500.0,
                  F_ext_y=-200.0, F_ext_z=300.0, g_x=3.0, g_y=-9.81, g_z=1.0)
FULL_BLOCK = dict(Fx=30.0, Fy=-20.0, Fz=-2000.0)
#: the friction runs start from rest (smooth speed ramp): IDAS starts with the algebraic
#: derivatives at 0, which fails when the Table 2 reactions move fast at t = 0 (see report)
T_RAMP = 0.02


@pytest.fixture(scope="module")
def inertial():
    """Mass, rotary inertia, weight, Eq. 16-17, viscous joint, churning on; Coulomb friction
    off structurally: Table 2 explicit (an ODE), so equilibrium holds to round-off."""
    model = build(rig(piston=dict(FULL_PISTON, friction=False), shaft=FULL_SHAFT,
                      block=FULL_BLOCK))
    return model, one_turn(model)


@pytest.fixture(scope="module")
def full():
    model = build(rig(piston=FULL_PISTON, shaft=FULL_SHAFT, block=FULL_BLOCK, t_ramp=T_RAMP))
    return model, one_turn(model, t_ramp=T_RAMP, rtol=1e-11, atol=1e-7)


# ----------------------------------------------------------------------------- tests
def test_structure_differentiates_through_the_speed_source(frictionless, full):
    """m.der twice on the port positions: Pantelides differentiates Eq. 10 and the block's
    position equations twice and the speed source once (der(w) = the imposed acceleration);
    the only state is the shaft angle. Without friction Table 2 is solved explicitly (an ODE
    for CVODES); with friction it is one implicit loop of 8 per piston (IDAS)."""
    model, _ = frictionless[7]
    st = model.structure
    names = st.eq_names
    assert "der(src.speed)" in names
    assert "der(der(sh.eq10[0]))" in names and "der(der(blk.B[0]))" in names
    assert [st.name(v) for v in st.states] == ["src.flange.phi"]
    assert model.is_ode
    model, _ = full
    st = model.structure
    loops = [b for b in st.loops if any("pis.eq23" in st.eq_names[e] for e in b[0])]
    assert len(loops) == 7 and all(len(b[0]) == 8 for b in loops)
    assert len(model.z) == 7 * 8


def test_kinematics_against_numpy(frictionless):
    """A_i, B_i, z_P, delta, lambda (Eq. 8-9), G (Eq. 11), its acceleration, the stroke and
    the sliding velocity against the numpy recomputation (finite differences at constant
    speed)."""
    model, res = frictionless[7]
    th = thetas(res)
    assert np.allclose(port(res, "pis.A.r", 7), A_pos(th), atol=1e-14)
    assert np.allclose(port(res, "pis.B.r", 7), B_pos(th), atol=1e-14)
    z, x = axis(th)
    assert np.allclose(vec(res, "pis.z_P"), z, atol=1e-14)
    assert np.allclose(res["pis.x"], x, atol=1e-14)
    assert np.allclose(res["pis.delta"], np.arcsin(z[..., 1]), atol=1e-14)
    assert np.allclose(res["pis.lambda"], np.arctan2(z[..., 0], z[..., 2]), atol=1e-14)
    # R_P->O' (Eq. 9) of these angles maps (0, 0, 1) to z_P
    d, lam = res["pis.delta"], res["pis.lambda"]
    z9 = np.stack([np.sin(lam) * np.cos(d), np.sin(d), np.cos(lam) * np.cos(d)], -1)
    assert np.allclose(z9, z, atol=1e-14)
    L_AG = 0.02
    assert np.allclose(vec(res, "pis.G"), G_pos(th, L_AG), atol=1e-14)
    a_fd = d_dt(lambda t: G_pos(t, L_AG), th, k=2)
    a = vec(res, "pis.a_G")
    assert np.max(np.abs(a - a_fd)) < 1e-7 * np.max(np.abs(a))
    assert np.max(np.abs(a)) > 0.5 * W ** 2 * R_A           # centripetal order of magnitude
    v_fd = d_dt(lambda t: B_pos(t)[..., 2], th)
    assert np.max(np.abs(res["pis.v_sl"] - v_fd)) < 1e-8 * np.max(np.abs(v_fd))
    # the stroke between the dead centres (outputs at th = 0 and pi) is Eq. 12's
    # 2 R_A sin(beta) exactly (the tilt is the same at both); in between they differ by the
    # tilt's cosine
    stroke = res["pis.x"][0].max() - res["pis.x"][0].min()
    assert stroke == pytest.approx(2 * R_A * math.sin(BETA), rel=1e-12)
    x12 = R_A * (1 - np.cos(th)) * math.sin(BETA)
    x_idc = Z_B0 - B_pos(np.zeros(1))[0, 2]
    assert np.max(np.abs(x - x_idc - x12)) < 2e-3 * 2 * R_A * math.sin(BETA)


@pytest.mark.parametrize("n_p", [7, 9])
def test_virtual_work_identity(frictionless, n_p):
    """Friction, churning, weight and piston mass off: the power the unit delivers at the
    flange equals the work rate of the chamber pressures, sum_i (p_ch,i - p_ca) dV_i/dt, with
    V_i = V_dead + A_pi x_i from the same kinematics (numpy: the head's depth on its bore
    axis), to 1e-6 at every output time. 7 <-> 9 pistons is the one-line change n_p.
    Massless and frictionless, a piston is a two-force member: the socket pushes along its
    axis, and the block takes the lateral part of the head force, -dp A_pi z_P,x'y' /
    z_P,z', which does no work (the head slides along z' only)."""
    model, res = frictionless[n_p]
    th = thetas(res)
    z, _ = axis(th)
    dV = -A_PI * d_dt(lambda t: B_pos(t)[..., 2], th)
    dp = res["pis.ch.p"] - res["case.a.p"]
    P_fluid = np.sum(dp * dV, 0)
    P_out = -res["sh.M_torque"] * res["src.flange.w"]         # delivered to the dynamometer
    assert np.allclose(res["src.tau"], res["sh.M_torque"], atol=1e-9)
    assert np.max(np.abs(P_out - P_fluid)) < 1e-6 * np.max(np.abs(P_fluid))
    assert np.max(np.abs(res["pis.P_pr"] - P_fluid)) < 1e-6 * np.max(np.abs(P_fluid))
    F_cb = port(res, "pis.B.f", n_p)
    lat = -(dp * A_PI / z[..., 2])[..., None] * z[..., :2]
    assert np.max(np.abs(F_cb[..., :2] - lat)) < 1e-9 * np.max(np.abs(dp)) * A_PI
    assert np.max(np.abs(F_cb[..., 2])) < 1e-9
    assert np.mean(P_out) > 0                                  # motor: high pressure on 0..pi
    # against Eq. 12 (the chamber set's kinematic torque, the tilt neglected): the mean
    # agrees to the tilt's effect on the stroke's shape
    dV12 = A_PI * R_A * math.sin(BETA) * np.sin(th) * W
    P12 = np.sum(dp * dV12, 0)
    assert np.mean(P_out) == pytest.approx(np.mean(P12), rel=0.01)


@pytest.mark.parametrize("n_p", [7, 9])
def test_ideal_timing_mean_torque_is_V_g_dp_over_2_pi(n_p):
    """Ideal timing (each chamber at p_hi exactly over its expansion 0 < th_i < pi, at p_ca
    over its compression; incompressible: the pressures are prescribed), friction, churning,
    weight and piston mass off: the mean torque over a revolution is V_g dp / (2 pi),
    V_g = n_p A_pi 2 R_A sin(beta), to 1e-6. The torque is continuous (the pressures switch
    at the dead centres, where dV/dth = 0) and smooth between the switching angles, multiples
    of pi / n_p, so Simpson's rule on a grid through them is exact to ~1e-10."""
    model = build(rig(n_p=n_p, piston=OFF, shaft=SHAFT_OFF, press=dict(sharp=True)))
    per = 40                                             # intervals per switching segment
    res = simulate(model, grid=np.linspace(0, 2 * math.pi / W, 2 * n_p * per + 1), **TOL)
    M = -res["sh.M_torque"].reshape(-1)
    h = (2 * math.pi / W) / (2 * n_p * per)
    seg = [M[k * per:(k + 1) * per + 1] for k in range(2 * n_p)]
    integral = sum(h / 3 * (s_[0] + 4 * s_[1:-1:2].sum() + 2 * s_[2:-1:2].sum() + s_[-1])
                   for s_ in seg)
    M_mean = integral / (2 * math.pi / W)
    V_g = n_p * A_PI * 2 * R_A * math.sin(BETA)
    dp = 200e5 - P_CASE
    assert M_mean == pytest.approx(V_g * dp / (2 * math.pi), rel=1e-6)


def test_uniform_pressure_exerts_no_force():
    """p_ch = p_ca everywhere: Eq. 14-16 cancel (a closed surface), k_stat = 1 (absolute
    pressures), no torque."""
    model = build(rig(piston=dict(OFF, A_prf=1.2e-4, A_prm=0.6e-4), shaft=SHAFT_OFF,
                      press=dict(p_lo=P_CASE, p_hi=P_CASE)))
    res = simulate(model, t_end=0.01, n_out=5, **TOL)
    assert np.max(np.abs(port(res, "pis.A.f", 7))) < 1e-9
    assert np.allclose(res["pis.k_stat"], 1.0, rtol=1e-12)
    assert np.max(np.abs(res["sh.M_torque"])) < 1e-9


def table2_residuals(res, p):
    """Eq. 23 and Eq. 24 recomputed in numpy: (force residual, largest force term, moment
    residual (x', y'), largest moment term)."""
    th = thetas(res)
    z, _ = axis(th)
    L_AG = 0.02
    G = G_pos(th, L_AG)
    A, B = A_pos(th), B_pos(th)
    g_Op = R_OOp() @ np.array([p["g_x"], p["g_y"], p["g_z"]])
    F_g = p["m_pi"] * np.broadcast_to(g_Op, G.shape)
    F_t = -p["m_pi"] * d_dt(lambda t: G_pos(t, L_AG), th, k=2)
    dp = (res["pis.ch.p"] - res["case.a.p"])[..., None]
    F_prB = -dp * A_PI * np.array([0, 0, 1.0])                 # along the bore axis
    F_prA = dp * (p["A_prf"] + p["A_prm"] / 2) * z
    F_sh, F_cb = port(res, "pis.A.f", 7), port(res, "pis.B.f", 7)
    M_A = port(res, "pis.A.t", 7)
    terms = [F_g, F_t, F_prB, F_sh, F_cb]
    big = max(np.max(np.abs(t)) for t in terms)
    assert np.allclose(vec(res, "pis.F_t"), F_t, rtol=0, atol=1e-9 * big)
    assert np.allclose(vec(res, "pis.F_g"), F_g, rtol=0, atol=1e-12 * big)
    assert np.allclose(vec(res, "pis.F_prB"), F_prB, rtol=0, atol=1e-12 * big)
    assert np.allclose(vec(res, "pis.F_prA"), F_prA, rtol=0, atol=1e-12 * big)
    assert np.allclose(vec(res, "pis.F_sh_c"), F_sh - F_prA, rtol=0, atol=1e-12 * big)
    # Eq. 24 about B_i (x', y'); rotary inertia I alpha with alpha = z_P x d2 z_P / dt2
    alpha = np.cross(z, d_dt(lambda t: axis(t)[0], th, k=2))
    mom = [np.cross(G - B, F_g + F_t), np.cross(A - B, F_sh), M_A, -p["I_pi"] * alpha]
    bigm = max(np.max(np.abs(t[..., :2])) for t in mom)
    assert np.max(np.abs(np.sum(M_A * z, -1))) < 1e-12 * max(bigm, 1.0)   # normal to z_P
    return (np.max(np.abs(sum(terms))), big, np.max(np.abs(sum(mom)[..., :2])), bigm,
            F_cb)


def test_table2_equilibrium_recomputed(inertial):
    """Mass, rotary inertia, weight, spherical-end pressure, Eq. 17, viscous joint moment and
    churning on: Eq. 23 and Eq. 24 recomputed in numpy from independently computed terms
    (kinematics by finite differences, weight, inertia, pressures) and the solved reactions;
    residual < 1e-9 of the largest term at every output time."""
    model, res = inertial
    assert model.is_ode
    rF, big, rM, bigm, F_cb = table2_residuals(res, dict(FULL_PISTON, friction=False))
    assert rF < 1e-9 * big and rM < 1e-9 * bigm
    assert np.max(np.abs(F_cb[..., :2])) > 10          # the block takes inertia and weight


def test_table2_equilibrium_with_friction(full):
    """With the Coulomb friction of Eq. 18-19 the Table 2 blocks are implicit (IDAS): the
    same recomputation holds to the algebraic accuracy of the run (atol 1e-7 in N and N m:
    the tightest the IDAS start-up accepts, see the report), i.e. < 1e-9 of the largest
    force and < 1e-8 of the largest moment term."""
    model, res = full
    rF, big, rM, bigm, F_cb = table2_residuals(res, FULL_PISTON)
    assert rF < 1e-9 * big and rM < 1e-8 * bigm
    # the socket turns about z, which is tilted about x' from the piston axes (~z'): the
    # joint friction is mostly about y', with x' and z' parts from the tilt of each piston
    assert np.max(np.abs(res["pis.F_fr"])) > 0.5 and np.max(np.abs(res["pis.M_fr_y"])) > 0.5
    assert np.max(np.abs(res["pis.M_fr_x"])) > 0.05 and np.max(np.abs(res["pis.M_fr_z"])) > 0.01


def test_friction_laws(full):
    """Eq. 17 + 19 (B.f z') and Eq. 18 + viscous joint moment (A.t) recomputed from the
    solved forces and the numpy kinematics: Eq. 18 opposes the rotation of the piston
    relative to its socket (which turns with the shaft about z), normal to the piston axis."""
    model, res = full
    p = FULL_PISTON
    th = thetas(res)
    z, x = axis(th)
    F_cb = port(res, "pis.B.f", 7)
    v = d_dt(lambda t: B_pos(t)[..., 2], th)
    eps, v_s, w_s = 1e-3, 1e-3, 1e-2
    N_cb = np.sqrt(F_cb[..., 0] ** 2 + F_cb[..., 1] ** 2 + eps ** 2)
    F_fr = -p["f_pi_cb"] * N_cb * np.tanh(v / v_s)
    h, mu, l_c = 15e-6, 0.03, np.maximum(L_PC0 - x, L_MIN)
    dp = res["pis.ch.p"] - res["case.a.p"]
    F_visc = -math.pi * ((D_PI + h) ** 2 - D_PI ** 2) / 4 * dp - math.pi * mu * D_PI * l_c * v / h
    big = np.max(np.abs(F_visc))
    assert np.max(np.abs(res["pis.F_fr"] - F_fr)) < 1e-6 * big
    assert np.max(np.abs(F_cb[..., 2] - F_fr - F_visc)) < 1e-6 * big
    F_c = vec(res, "pis.F_sh_c")
    N_c = np.sqrt(np.sum(F_c ** 2, -1) + eps ** 2)
    Om = np.cross(z, d_dt(lambda t: axis(t)[0], th))
    assert np.max(np.abs(vec(res, "pis.Omega") - Om)) < 1e-8 * np.max(np.abs(Om))
    Om_rel = Om - W * e_z_Op()
    Om_perp = Om_rel - np.sum(Om_rel * z, -1)[..., None] * z
    nrm = np.sqrt(np.sum(Om_perp ** 2, -1) + w_s ** 2)[..., None]
    M = -p["f_pi_sh"] * N_c[..., None] * D_SPH / 2 * Om_perp / nrm - p["c_sj"] * Om_perp
    A_t = port(res, "pis.A.t", 7)
    assert np.max(np.abs(A_t - M)) < 1e-8 * np.max(np.abs(M))
    # the ball swivels in its socket at ~ w sin(beta): the joint dissipates f N D/2 |Om_perp|
    assert np.min(np.linalg.norm(Om_perp, axis=-1)) > 0.9 * W * math.sin(BETA)
    P_joint = -np.sum(A_t * Om_rel, -1).sum(0)
    assert np.allclose(res["pis.P_loss_joint"], P_joint, rtol=1e-8)
    assert np.all(P_joint > 0)


def test_churning_and_balancing_factors(inertial):
    """Eq. 20 (drive torque = sum of the churning moments the shaft supplies) and the
    section 7.1 balancing factors from their definitions."""
    model, res = inertial
    p = FULL_PISTON
    th = thetas(res)
    z, x = axis(th)
    l = np.maximum(L_PI - np.maximum(L_PC0 - x, L_MIN) - D_SPH / 2, 0)
    rho = 850.0 * math.exp(P_CASE / 1.5e9)
    M_cl = -0.5 * p["C_d"] * rho * W ** 2 * 0.0328 ** 3 * D_PI * l
    assert np.allclose(res["pis.M_cl"], M_cl, rtol=1e-10)
    assert np.allclose(res["pis.drive.tau"], -M_cl.sum(0), rtol=1e-10)
    # on the shaft: the churning and the test block's synchronising torque
    assert np.allclose(res["sh.M_bodies"], M_cl.sum(0) - res["blk.drive.tau"], rtol=1e-10)
    pc, pa = res["pis.ch.p"], res["case.a.p"]
    Af, Am = p["A_prf"], p["A_prm"]
    away = pc * Af + (pc + pa) / 2 * Am + pa * (A_PI - Af - Am)
    assert np.allclose(res["pis.k_stat"], away / (pc * A_PI), rtol=1e-12)
    comps = [np.sum(vec(res, n) * z, -1) for n in ("pis.F_g", "pis.F_t", "pis.F_cb")]
    pos = away + sum(np.maximum(c, 0) for c in comps)
    neg = pc * A_PI - sum(np.minimum(c, 0) for c in comps)
    assert np.allclose(res["pis.k_dyn"], pos / neg, rtol=1e-10)
    # high-pressure pistons: (A_prf + A_prm/2)/A_pi < k < 1 (held against the shaft)
    hp = pc > 150e5
    assert np.all(res["pis.k_stat"][hp] < 1) and np.all(res["pis.k_stat"][hp] > 0.4)
