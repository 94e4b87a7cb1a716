"""bentaxis.Shaft (seed section 4, appendix B: Eq. B3-B7) against hand lever calculations
and an independent numpy recomputation of its equilibrium, torque and bearing loads.

The rig (PistonSet + Shaft + a test-only block that is a ground for forces + prescribed
chamber pressures + speed source) is the one of test_bentaxis_pistons.py.
"""
import math

import numpy as np
import pytest

from hydrospice.solver import build, simulate
from test_bentaxis_pistons import (FULL_BLOCK, FULL_PISTON, FULL_SHAFT, OFF, P_CASE, R_A,
                                   SHAFT_OFF, T_RAMP, TOL, W, A_pos, R_OOp, one_turn, port,
                                   rig, thetas)

# bearing geometry: the Shaft defaults
L_C1, L_C2, A1, A2 = -0.10, -0.03, 0.015, 0.015
Y, X, E = 1.6, 0.4, 0.37
C1, C2 = 80e3, 120e3
RHO_B = 850.0 * math.exp(1e5 / 1.5e9)
NU_B = 0.03 / RHO_B


def centres(arrangement):
    """Section 4: effective load centres b_1, b_2."""
    if arrangement == "O":
        return L_C1 - A1, L_C2 + A2
    return L_C1 + A1, L_C2 - A2


def to_O(v):
    """Rows in O' -> O (v_O = R^T v_O')."""
    return v @ R_OOp()


def A_O(th):
    return np.stack([-R_A * np.sin(th), R_A * np.cos(th), 0 * th], -1)


def skf_pair(F1r, F2r, K_a, arrangement):
    """SKF axial loads of the adjusted pair; 'pos' bearing (takes K_a > 0): O -> C1, X -> C2."""
    i1, i2 = 0.5 * F1r / Y, 0.5 * F2r / Y
    if arrangement == "O":
        return np.maximum(i1, i2 + K_a), np.maximum(i2, i1 - K_a)
    return np.maximum(i1, i2 - K_a), np.maximum(i2, i1 + K_a)


def P_eq(Fr, Fa):
    return np.where(Fa > E * Fr, X * Fr + Y * Fa, Fr)


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def inertial():
    model = build(rig(piston=dict(FULL_PISTON, friction=False), shaft=FULL_SHAFT,
                      block=FULL_BLOCK))
    return model, one_turn(model)


@pytest.fixture(scope="module")
def full():
    model = build(rig(piston=FULL_PISTON, shaft=FULL_SHAFT, block=FULL_BLOCK, t_ramp=T_RAMP))
    return model, one_turn(model, t_ramp=T_RAMP, rtol=1e-11, atol=1e-7)


def radial_only(arrangement, F=(800.0, -300.0), z_E=-0.15):
    """No pressure difference, massless frictionless pistons, no weight: the bearings carry
    only the external radial force F at E."""
    model = build(rig(arrangement=arrangement, piston=OFF,
                      shaft=dict(SHAFT_OFF, F_ext_x=F[0], F_ext_y=F[1], z_E=z_E),
                      press=dict(p_lo=P_CASE, p_hi=P_CASE)))
    return simulate(model, t_end=0.005, n_out=6, **TOL)


# ----------------------------------------------------------------------------- tests
def test_positions_and_rigid_shaft(inertial):
    """Eq. 10 (A_i in O'), O at the origin, flange and drive on one angle."""
    model, res = inertial
    th = thetas(res)
    assert np.allclose(port(res, "sh.A.r", 7), A_pos(th), atol=1e-15)
    for a in "xyz":
        assert np.max(np.abs(res[f"sh.O.r.{a}"])) == 0.0
    assert np.allclose(res["sh.flange.phi"], res["sh.drive.phi"], atol=0)
    assert np.allclose(th[0], res["src.flange.phi"], atol=0)
    assert np.allclose(th[3] - th[0], 3 * 2 * math.pi / 7)


@pytest.mark.parametrize("case", ["inertial", "full"])
def test_B3_B4_equilibrium_recomputed(case, request):
    """Eq. B3 (x, y, z) and B4 (x, y about O) recomputed in numpy in the fixed frame O from the
    port forces and moments (pistons, pivot), weight, external force and the solved bearing
    reactions at the section 4 load centres; residual < 1e-9 of the largest term."""
    model, res = request.getfixturevalue(case)
    th = thetas(res)
    n_t = len(res.t)
    b1, b2 = centres("O")
    s = FULL_SHAFT
    F_A = to_O(port(res, "sh.A.f", 7))                      # (n, t, 3), on the shaft
    M_A = to_O(port(res, "sh.A.t", 7))
    F_O = to_O(np.stack([res[f"sh.O.f.{a}"] for a in "xyz"], -1))
    assert np.allclose(F_O, -to_O(np.array([FULL_BLOCK[k] for k in ("Fx", "Fy", "Fz")])),
                       atol=1e-12)
    Wt = np.broadcast_to(3.0 * np.array([s["g_x"], s["g_y"], s["g_z"]]), (n_t, 3))
    F_ext = np.broadcast_to(np.array([s["F_ext_x"], s["F_ext_y"], s["F_ext_z"]]), (n_t, 3))
    F_C1 = np.stack([res["sh.F_C1x"], res["sh.F_C1y"], 0 * res.t], -1)
    F_C2 = np.stack([res["sh.F_C2x"], res["sh.F_C2y"], 0 * res.t], -1)
    F_Cz = np.stack([0 * res.t, 0 * res.t, res["sh.F_Cz"]], -1)
    forces = [F_C1, F_C2, F_Cz, F_A.sum(0), F_O, Wt, F_ext]
    big = max(np.max(np.abs(f)) for f in forces)
    assert np.max(np.abs(sum(forces))) < 1e-9 * big                          # B3

    def on_axis(z):
        return np.array([0.0, 0.0, z])
    moments = [np.cross(A_O(th), F_A).sum(0), M_A.sum(0), np.cross(on_axis(b1), F_C1),
               np.cross(on_axis(b2), F_C2), np.cross(on_axis(-0.06), Wt),
               np.cross(on_axis(-0.15), F_ext)]
    bigm = max(np.max(np.abs(m[..., :2])) for m in moments)
    assert np.max(np.abs(sum(moments)[..., :2])) < 1e-9 * bigm                # B4
    # B5, B6
    assert np.allclose(res["sh.K_a"], -res["sh.F_Cz"], atol=0)
    assert np.allclose(res["sh.F_C1r"], np.hypot(res["sh.F_C1x"], res["sh.F_C1y"]), rtol=1e-12)
    assert np.max(np.abs(res["sh.K_a"])) > 1e4 and np.min(res["sh.F_C2r"]) > 1e3


@pytest.mark.parametrize("case", ["inertial", "full"])
def test_B7_torque_terms_recomputed(case, request):
    """Eq. B7: the flange torque is minus the sum of every moment on the shaft about z, each
    term recomputed: piston reaction moments from Eq. 10 positions x port forces, joint
    friction moments, the bodies on the speed node (churning, the test block's synchronising
    torque), seal, SKF rolling and sliding
    friction from the bearing loads, drag; the speed is constant (no J dw/dt)."""
    model, res = request.getfixturevalue(case)
    th = thetas(res)
    s = FULL_SHAFT
    F_A = to_O(port(res, "sh.A.f", 7))
    M_A = to_O(port(res, "sh.A.t", 7))
    M_pi_sh = np.cross(A_O(th), F_A)[..., 2].sum(0)
    M_pi_sh_fr = M_A[..., 2].sum(0)
    assert np.allclose(res["sh.M_pi_sh"], M_pi_sh, rtol=1e-12, atol=1e-9)
    assert np.allclose(res["sh.M_pi_sh_fr"], M_pi_sh_fr, rtol=1e-12, atol=1e-12)
    bodies = res["pis.M_cl"].sum(0) - res["blk.drive.tau"]    # churning + block's sync torque
    assert np.allclose(res["sh.M_bodies"], bodies, rtol=1e-12)
    sg = np.tanh(W / 0.1)
    M_ss = -(s["M_ss0"] * sg + s["c_ss"] * W)
    M_drag = -s["c_drag"] * W
    F1r, F2r, K_a = res["sh.F_C1r"], res["sh.F_C2r"], res["sh.K_a"]
    F1a, F2a = skf_pair(F1r, F2r, K_a, "O")
    assert np.allclose(res["sh.F_C1a"], F1a, rtol=1e-12)
    assert np.allclose(res["sh.F_C2a"], F2a, rtol=1e-12)
    assert np.allclose(res["sh.F_C2a"] - res["sh.F_C1a"], -K_a, rtol=1e-9)   # C2 takes K_a < 0
    n = W * 60 / (2 * math.pi)

    def skf(Fr, Fa, dm):
        G_rr = 1.76e-6 * (dm * 1e3) ** 2.38 * (Fr + 10.9 * Y * Fa) ** 0.31
        G_sl = 0.017 * (dm * 1e3) ** 0.82 * (Fr + 2.0 * Y * Fa)
        return 1.0 * G_rr * (NU_B * 1e6 * n) ** 0.6 * 1e-3, 0.002 * G_sl * 1e-3
    rr1, sl1 = skf(F1r, F1a, 0.055)
    rr2, sl2 = skf(F2r, F2a, 0.065)
    M_rr, M_sl = -sg * (rr1 + rr2), -sg * (sl1 + sl2)
    assert np.allclose(res["sh.M_rr"], M_rr, rtol=1e-10)
    assert np.allclose(res["sh.M_sl"], M_sl, rtol=1e-10)
    assert np.allclose(res["sh.M_ss"], M_ss, rtol=1e-12)
    assert np.allclose(res["sh.M_drag"], M_drag, rtol=1e-12)
    assert np.max(np.abs(res["sh.M_J"])) < 1e-9
    total = -(M_pi_sh + M_pi_sh_fr + bodies + M_ss + M_rr + M_sl + M_drag)
    assert np.max(np.abs(res["sh.M_torque"] - total)) < 1e-9 * np.max(np.abs(M_pi_sh))
    assert np.allclose(res["src.tau"], res["sh.M_torque"], rtol=1e-12)
    # every loss takes power from the flange (motor: less torque delivered)
    for k in ("sh.M_ss", "sh.M_rr", "sh.M_sl", "sh.M_drag", "pis.M_cl"):
        assert np.all(res[k] < 0)
    if case == "full":
        assert np.max(np.abs(M_pi_sh_fr)) > 1e-3        # joint friction reaches the shaft


@pytest.mark.parametrize("arrangement", ["O", "X"])
def test_pure_radial_force_hand_lever(arrangement):
    """Pure radial force F at E, nothing else: the two-bearing lever, F_C1 = -F (z_E - b_2) /
    (b_1 - b_2), F_C2 = F (z_E - b_1) / (b_1 - b_2) with the section 4 centres of the
    arrangement; K_a = 0, the axial loads are the induced 0.5 F_r / Y of the SKF pair; the
    equivalent loads and L10 by hand."""
    F, z_E = np.array([800.0, -300.0]), -0.15
    res = radial_only(arrangement, tuple(F), z_E)
    b1, b2 = centres(arrangement)
    F1 = -F * (z_E - b2) / (b1 - b2)
    F2 = F * (z_E - b1) / (b1 - b2)
    assert res["sh.b_1"][0] == pytest.approx(b1) and res["sh.b_2"][0] == pytest.approx(b2)
    assert np.allclose(res["sh.F_C1x"], F1[0], rtol=1e-10)
    assert np.allclose(res["sh.F_C1y"], F1[1], rtol=1e-10)
    assert np.allclose(res["sh.F_C2x"], F2[0], rtol=1e-10)
    assert np.allclose(res["sh.F_C2y"], F2[1], rtol=1e-10)
    assert np.max(np.abs(res["sh.K_a"])) < 1e-9
    assert np.max(np.abs(res["sh.M_torque"])) < 1e-9
    F1r, F2r = np.hypot(*F1), np.hypot(*F2)
    assert np.allclose(res["sh.F_C1r"], F1r, rtol=1e-9)
    Fa = max(0.5 * F1r / Y, 0.5 * F2r / Y)          # K_a = 0: both carry the larger induced
    assert np.allclose(res["sh.F_C1a"], Fa, rtol=1e-9)
    assert np.allclose(res["sh.F_C2a"], Fa, rtol=1e-9)
    P1, P2 = P_eq(F1r, Fa), P_eq(F2r, Fa)
    assert np.allclose(res["sh.P_1"], P1, rtol=1e-9)
    assert np.allclose(res["sh.P_2"], P2, rtol=1e-9)
    assert np.allclose(res["sh.L10_1"], (C1 / P1) ** (10 / 3), rtol=1e-9)
    n = W * 60 / (2 * math.pi)
    assert np.allclose(res["sh.L10h_2"], (C2 / P2) ** (10 / 3) * 1e6 / (60 * n), rtol=1e-9)


def test_O_and_X_arrangements_same_torque_other_bearing_loads():
    """The one-line change arrangement: O <-> X moves the load centres: with pressures on
    (bearing friction off) the torque is identical and the bearing reactions differ; both
    satisfy the same lever relations (B3, B4) for the same piston loads."""
    out = {}
    for arr in ("O", "X"):
        model = build(rig(arrangement=arr, piston=OFF, shaft=SHAFT_OFF))
        out[arr] = simulate(model, t_end=2 * math.pi / W, n_out=21, **TOL)
    o, x = out["O"], out["X"]
    assert np.allclose(o["sh.M_torque"], x["sh.M_torque"], rtol=1e-12, atol=1e-9)
    assert np.allclose(o["sh.K_a"], x["sh.K_a"], rtol=1e-12)          # axial sum: no lever
    d1 = np.abs(o["sh.F_C1r"] - x["sh.F_C1r"]) / o["sh.F_C1r"]
    assert np.min(d1) > 0.05
    # the same piston load (resultant and moment about O, x and y) carried by either lever
    def load(r):
        b1, b2 = r["sh.b_1"][0], r["sh.b_2"][0]
        F1 = np.stack([r["sh.F_C1x"], r["sh.F_C1y"]])
        F2 = np.stack([r["sh.F_C2x"], r["sh.F_C2y"]])
        return np.concatenate([F1 + F2, b1 * F1 + b2 * F2])
    assert np.allclose(load(o), load(x), rtol=1e-10, atol=1e-8)


def test_seven_and_nine_pistons():
    """The one-line change n_p: the mean torque over a revolution scales with n_p for the same
    per-piston pressure cycle (each piston does the same work per revolution)."""
    mean = {}
    for n_p in (7, 9):
        model = build(rig(n_p=n_p, piston=OFF, shaft=SHAFT_OFF))
        res = simulate(model, t_end=2 * math.pi / W, n_out=361, **TOL)
        assert np.asarray(res["sh.theta"]).shape == (n_p, 361)
        mean[n_p] = np.mean(res["sh.M_torque"][:-1])
    assert mean[9] / mean[7] == pytest.approx(9 / 7, rel=1e-6)
