"""bentaxis.CylinderBlock (the seed's section 3, appendix A) against hand results.

The block is tested alone: test-only components prescribe the chamber pressures (``ch``),
the piston forces on port ``B`` (a known force, nothing else), the pivot point O (r = 0 and
nothing else) and the plate's contact point (r on z' and nothing else). Every equilibrium is
re-checked in numpy from the results' terms (A1-A2), the areas by hand, Eq. 32 and Eq. 33 by
numerical quadrature.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad

import hydrospice.library  # noqa: F401
from hydrospice.components import Component, Param
from hydrospice.library import laws
from hydrospice.library.bentaxis.block import CylinderBlock
from hydrospice.ports import Frame, FrameForce, Hydraulic
from hydrospice.ports.errors import HydrospiceError, ParameterError, StructureError
from hydrospice.solver import Circuit, build, simulate

N_P = 7
W = 2 * math.pi * 1500 / 60
MU = 0.03           # fluid.ConstantOil default viscosity


# ----------------------------------------------------------------------------- test-only parts
class ChamberPressures(Component, type_name="test_block.ChamberPressures"):
    """Prescribes the n_p chamber pressures (takes whatever flow)."""
    n_p = Param("1", N_P, "number of chambers", structural=True)
    a = Hydraulic("n_p")
    p = Param("Pa", [1e5] * N_P, "pressures", array=True)

    def equations(self, m):
        m.eq(self.a.p, self.p, "pressure")


class PistonForces(Component, type_name="test_block.PistonForces"):
    """Applies the known forces F_(pi-cb),i on the block at B_i, with the heads at the depth
    z_B on the bore axes (the block defines the axes, the pistons the depth)."""
    n_p = Param("1", N_P, "number of pistons", structural=True)
    B = FrameForce("O'", "n_p")
    z_B = Param("m", 0.040, "depth of the heads on the bore axes")
    fx = Param("N", [0.0] * N_P, "", array=True)
    fy = Param("N", [0.0] * N_P, "", array=True)
    fz = Param("N", [0.0] * N_P, "", array=True)

    def equations(self, m):
        m.eq(self.B.r[:, 2], ca.repmat(self.z_B, self.n_p, 1), "depth")
        # this component's f is the force ON it; the block receives the opposite
        m.eq(self.B.f, -ca.horzcat(self.fx, self.fy, self.fz), "force")


class PivotPoint(Component, type_name="test_block.PivotPoint"):
    """The pivot centre O at the origin; takes whatever force."""
    O = FrameForce("O'")

    def equations(self, m):
        m.eq(self.O.r, ca.horzcat(0, 0, 0), "position")


class PlatePoint(Component, type_name="test_block.PlatePoint"):
    """The plate's contact point (0, 0, L) on z'; takes whatever force and moment."""
    cb = Frame("O'")
    L = Param("m", 0.1, "z' of the contact point")

    def equations(self, m):
        m.eq(self.cb.r, ca.horzcat(0, 0, self.L), "position")


def rig(p_ch, f=(0.0, 0.0, 0.0), p_A=300e5, p_B=1e5, p_case=2e5, beta=0.35, block=None):
    c = Circuit("block")
    c.add("blk", "bentaxis.CylinderBlock", **(block or {}))
    c.add("chp", "test_block.ChamberPressures", p=list(p_ch))
    fx, fy, fz = (np.broadcast_to(np.asarray(v, float), (N_P,)).tolist() for v in f)
    c.add("pis", "test_block.PistonForces", fx=fx, fy=fy, fz=fz)
    c.add("piv", "test_block.PivotPoint")
    L = (block or {}).get("L_OM", 0.03) + (block or {}).get("L_cb", 0.07)
    c.add("vp", "test_block.PlatePoint", L=L)
    c.add("spd", "mechanical.SpeedSource", w0=W)
    c.add("b", "signal.Constant", k=beta)
    c.add("sA", "hydraulic.PressureSource", p=p_A)
    c.add("sB", "hydraulic.PressureSource", p=p_B)
    c.add("sC", "hydraulic.PressureSource", p=p_case)
    for a, b in (("blk.ch", "chp.a"), ("blk.B", "pis.B"), ("blk.O", "piv.O"),
                 ("blk.vp", "vp.cb"), ("blk.drive", "spd.flange"), ("blk.beta", "b.y"),
                 ("blk.pA", "sA.a"), ("blk.pB", "sB.a"), ("blk.case", "sC.a")):
        c.connect(a, b)
    return c


def run(c, t_end=2e-3, n_out=5):
    return simulate(build(c), t_end=t_end, n_out=n_out, rtol=1e-10, atol=1e-10)


def vec(res, name):
    """(n_t, 3) from a 3-vector output or port variable."""
    if f"{name}.x" in res:
        return np.stack([res[f"{name}.{a}"] for a in "xyz"], axis=1)
    return np.stack([res[f"{name}[{k}]"] for k in range(3)], axis=1)


def rows(res, name):
    """(n_t, n_p, 3) of a width-n_p 3D port variable."""
    return np.stack([np.stack([res[f"{name}[{i}].{a}"] for a in "xyz"], axis=1)
                     for i in range(N_P)], axis=1)


def residuals(res):
    """A1 and A2 recomputed from the result's terms; returns (res_F, res_M, largest term)."""
    z = np.zeros_like(res.t)
    zf = lambda k: np.stack([z, z, res[f"blk.{k}"]], axis=1)      # noqa: E731
    F_terms = [vec(res, "blk.F_cb_g"), zf("F_cb_push"), zf("F_cb_pull"),
               vec(res, "blk.F_cb_tilt"), zf("F_cb_ca"), rows(res, "blk.B.f").sum(axis=1),
               vec(res, "blk.O.f"), vec(res, "blk.vp.f")]
    M_pi = np.cross(rows(res, "blk.B.r"), rows(res, "blk.B.f")).sum(axis=1)
    tz = np.stack([z, z, res["blk.M_cb_cl"] + res["blk.drive.tau"]], axis=1)
    M_terms = [vec(res, "blk.M_cb_g"), vec(res, "blk.M_cb_push"), vec(res, "blk.M_cb_pull"),
               vec(res, "blk.M_cb_tilt"), M_pi, np.cross(vec(res, "blk.O.r"), vec(res, "blk.O.f")),
               np.cross(vec(res, "blk.vp.r"), vec(res, "blk.vp.f")), vec(res, "blk.vp.t"), tz]
    big = max(np.abs(np.array(F_terms)).max(), np.abs(np.array(M_terms)).max())
    return sum(F_terms), sum(M_terms), big, F_terms, M_terms


P_CH = [20e5, 1e5, 1e5, 5e5, 300e5, 300e5, 290e5]   # kidney A (piston angles 190-350 deg) at p_A


# ----------------------------------------------------------------------------- equilibrium
def test_equilibrium_residuals_and_plane_assumption():
    f = (np.linspace(-400, 400, N_P), np.linspace(300, -200, N_P), 30.0)
    res = run(rig(P_CH, f=f, block=dict(R_contact=0.05, F_pre=3000.0)))
    rF, rM, big, F_terms, _ = residuals(res)
    assert big > 1e4
    assert np.abs(rF).max() < 1e-9 * big and np.abs(rM).max() < 1e-9 * big
    # appendix A.1: H_2 in the plane L_OM + L_cb, inside the contact disc, no shaft reaction
    H2 = vec(res, "blk.H2")
    assert np.allclose(H2[:, 2], 0.10)
    assert np.all(res["blk.r_H2"] < 0.05 * 0.98)
    assert np.allclose(res["blk.r_H2"], np.hypot(res["blk.x_H2"], res["blk.y_H2"]))
    assert np.abs(res["blk.O.f.x"]).max() < 1e-9 * big
    assert np.abs(res["blk.O.f.y"]).max() < 1e-9 * big
    assert np.allclose(res["blk.O.f.z"], 3000.0)                     # pivot spring F_pre
    # the port moment: the plate's axial force at H_2, its lateral force at the axis point
    # of the rear plane (no moment about z'), and the viscous moment (Eq. 32)
    t, r_vp, F_vp = vec(res, "blk.vp.t"), vec(res, "blk.vp.r"), vec(res, "blk.vp.f")
    z = np.zeros_like(res.t)
    F_ax = np.stack([z, z, F_vp[:, 2]], 1)
    F_lat = np.stack([F_vp[:, 0], F_vp[:, 1], z], 1)
    r_lat = np.stack([z, z, H2[:, 2]], 1)
    tr = np.cross(H2 - r_vp, F_ax) + np.cross(r_lat - r_vp, F_lat)
    assert np.allclose(t[:, :2], tr[:, :2], rtol=0, atol=1e-9 * big)
    assert np.allclose(t[:, 2], res["blk.M_cb_visc"], rtol=0, atol=1e-9 * big)
    # the x', y' moments are those of the whole force at H_2 (A.1's H_2 is unchanged)
    whole = np.cross(H2, F_vp)
    assert np.allclose((np.cross(r_vp, F_vp) + t)[:, :2], whole[:, :2], rtol=0,
                       atol=1e-9 * big)
    # bore axes on the pitch circle, in phase with theta_i (Eq. 10 form); depth the pistons
    B = rows(res, "blk.B.r")
    th = res["spd.flange.phi"][:, None] + 2 * np.pi * np.arange(N_P) / N_P
    assert np.allclose(B[..., 0], -0.0328 * np.sin(th), atol=1e-12)
    assert np.allclose(B[..., 1], 0.0328 * np.cos(th), atol=1e-12)
    assert np.allclose(B[..., 2], 0.040)
    # the drive supplies the block's losses (Eq. 32 + 33) and takes the z' moment of the
    # piston forces (the synchronising torque)
    M_pi_z = np.cross(B, rows(res, "blk.B.f")).sum(axis=1)[:, 2]
    assert np.allclose(res["blk.drive.tau"], -(res["blk.M_cb_visc"] + res["blk.M_cb_cl"]
                                               + M_pi_z), rtol=1e-12, atol=1e-9 * big)
    assert np.allclose(res["blk.M_cb_sync"], -M_pi_z, rtol=1e-12, atol=1e-9 * big)
    assert np.abs(M_pi_z).max() > 1.0
    assert np.all(res["blk.P_loss"] > 0)


def test_saturated_contact_point_brings_in_the_shaft_reactions():
    # a large lateral piston force gives a moment the plate cannot carry inside R_contact
    f = (2000.0, -3000.0, 0.0)
    res = run(rig(P_CH, f=f, block=dict(R_contact=0.03, sat_width=0.02)))
    rF, rM, big, _, _ = residuals(res)
    assert np.abs(rF).max() < 1e-9 * big and np.abs(rM).max() < 1e-9 * big
    free = np.hypot(res["blk.x_H2"], res["blk.y_H2"])
    assert np.all(free > 0.03 * 1.03)                    # the free point is outside ...
    assert np.allclose(res["blk.r_H2"], 0.03, rtol=1e-12)  # ... H_2 on the boundary
    H2 = vec(res, "blk.H2")
    assert np.allclose(H2[:, 0] * res["blk.y_H2"], H2[:, 1] * res["blk.x_H2"], atol=1e-15)
    assert np.all(H2[:, 0] * res["blk.x_H2"] > 0)         # radial projection
    F_sh = np.hypot(res["blk.O.f.x"], res["blk.O.f.y"])
    assert np.all(F_sh > 100.0)
    # hand check of the saturated step (appendix A.1): with H_2 on the boundary the plate's
    # lateral force carries the moments about x', y', the shaft the rest of the force
    zR = 0.10
    rFk, rMk, _, F_terms, M_terms = residuals(res)
    FE = sum(F_terms[:6])
    Fvp = vec(res, "blk.vp.f")
    ME = sum(M_terms[:5])              # moments of the known forces (O.r = 0)
    Fy_hand = (H2[:, 1] * Fvp[:, 2] + ME[:, 0]) / zR
    Fx_hand = (H2[:, 0] * Fvp[:, 2] - ME[:, 1]) / zR
    assert np.allclose(Fvp[:, 0], Fx_hand, rtol=1e-9)
    assert np.allclose(Fvp[:, 1], Fy_hand, rtol=1e-9)
    assert np.allclose(vec(res, "blk.O.f")[:, :2], -(FE[:, :2] + Fvp[:, :2]), rtol=1e-9)


def test_saturate_false_is_the_pure_plane_assumption():
    f = (2000.0, -3000.0, 0.0)
    res = run(rig(P_CH, f=f, block=dict(R_contact=0.03, saturate=False)))
    rF, rM, big, _, _ = residuals(res)
    assert np.abs(rF).max() < 1e-9 * big and np.abs(rM).max() < 1e-9 * big
    assert np.all(res["blk.r_H2"] > 0.03)                # outside: nothing keeps it in
    assert np.abs(res["blk.O.f.x"]).max() == 0 and np.abs(res["blk.O.f.y"]).max() == 0


def test_no_assumption_is_under_determined_by_two():
    with pytest.raises(StructureError) as err:
        build(rig(P_CH, block=dict(h2_assumption="none")))
    msg = str(err.value)
    assert "under-determined by 2" in msg
    allowed = {"blk.O.f.x", "blk.O.f.y", "piv.O.f.x", "piv.O.f.y", "blk.x_H2", "blk.y_H2",
               "blk.drive.tau", "spd.flange.tau", "spd.tau", "blk.vp.t.x", "blk.vp.t.y", "blk.vp.t.z",
               "vp.cb.t.x", "vp.cb.t.y", "vp.cb.t.z"}
    assert len(err.value.free) == 2 and set(err.value.free) <= allowed, err.value.free
    for name in err.value.free:
        assert name in msg
    # the under-determined part holds the shaft reactions and the H_2 coordinates
    under = set(err.value.under_vars)
    assert {"blk.x_H2", "blk.y_H2"} <= under
    assert under & {"blk.O.f.x", "piv.O.f.x"} and under & {"blk.O.f.y", "piv.O.f.y"}


# ----------------------------------------------------------------------------- areas
def hand_areas(R1=0.021, R2=0.0235, R3=0.0325, R4=0.035, D_bore=0.020, D_cb=0.100):
    """Net projected areas of the block by hand (no use of the library)."""
    A_bores = N_P * math.pi * D_bore ** 2 / 4
    return dict(bores=A_bores, band=math.pi * (R3 ** 2 - R2 ** 2),
                lands=math.pi * (R2 ** 2 - R1 ** 2) + math.pi * (R4 ** 2 - R3 ** 2),
                front_case=math.pi * D_cb ** 2 / 4 - A_bores,
                rear_case=math.pi * R1 ** 2 + math.pi * (D_cb ** 2 / 4 - R4 ** 2))


@pytest.mark.parametrize("p_case", [0.0, 150e5])
def test_uniform_pressure_net_force_is_pressure_times_net_projected_area(p_case):
    p = 150e5
    block = dict(m_cb=0.0)
    res = run(rig([p] * N_P, p_A=p, p_B=p, p_case=p_case, block=block), n_out=3)
    h = hand_areas()
    # towards the plate: bore floors minus openings (+ case on the front); away: band at p,
    # lands at (p + p_case)/2 (+ case on the rear); the openings' areas cancel
    A_net = h["bores"] - h["band"] - h["lands"] / 2
    F_hand = p * A_net + p_case * (h["front_case"] - h["lands"] / 2 - h["rear_case"])
    F_hyd = res["blk.F_cb_push"] + res["blk.F_cb_pull"] + res["blk.F_cb_ca"]
    assert np.allclose(F_hyd, F_hand, rtol=1e-12, atol=1e-6)
    if p_case == p:
        assert np.allclose(F_hyd, 0.0, atol=1e-6)   # a closed surface at one pressure
    assert np.abs(vec(res, "blk.F_cb_tilt")).max() < 1e-9
    M = vec(res, "blk.M_cb_push") + vec(res, "blk.M_cb_pull") + vec(res, "blk.M_cb_tilt")
    assert np.abs(M).max() < 1e-7
    # the plate takes the spring and the net hydrostatic force
    assert np.allclose(res["blk.vp.f.z"], -(1000.0 + F_hand), rtol=1e-12)
    # static balance factor = pull / push areas (case at p_case on the lands' half)
    if p_case == 0.0:
        push = h["bores"] - N_P * math.pi * 5e-3 * 4.5e-3
        pull = h["band"] - N_P * math.pi * 5e-3 * 4.5e-3 + h["lands"] / 2
        assert np.allclose(res["blk.balance_static"], pull / push, rtol=1e-12)


def test_areas_and_pressure_moments_against_a_grid_integration():
    """Pull force and moment of the rear face (Eq. 26, 30) against a direct numerical
    integration of the assumed pressure field over a fine polar grid (sector pressures, the
    chamber openings as holes)."""
    res = run(rig(P_CH, p_case=5e5), n_out=2)
    phi = res["spd.flange.phi"][-1]
    R1, R2, R3, R4, a, b, Rp = 0.021, 0.0235, 0.0325, 0.035, 5e-3, 4.5e-3, 0.028
    p = np.array(P_CH)
    pbar = (p + np.roll(p, -1)) / 2
    nt = 8400
    r = np.unique(np.concatenate([np.linspace(R1, R2, 200), np.linspace(R2, R3, 800),
                                  np.linspace(R3, R4, 200)]))   # cell edges on the radii
    rc, dr = (r[1:] + r[:-1]) / 2, np.diff(r)
    t = np.linspace(0, 2 * np.pi, nt + 1)
    tc = (t[1:] + t[:-1]) / 2
    RR, TT = np.meshgrid(rc, tc, indexing="ij")
    dA = RR * dr[:, None] * (t[1] - t[0])
    rel = (TT - phi) % (2 * np.pi)
    k = np.floor(rel / (2 * np.pi / N_P)).astype(int) % N_P          # sector index
    P = np.where((RR > R2) & (RR < R3), pbar[k], (pbar[k] + 5e5) / 2)
    X, Y = -RR * np.sin(TT), RR * np.cos(TT)
    hole = np.zeros_like(RR, bool)
    for i in range(N_P):
        th = phi + 2 * np.pi * i / N_P
        er = np.array([-np.sin(th), np.cos(th)])
        et = np.array([-np.cos(th), -np.sin(th)])
        dx, dy = X - Rp * er[0], Y - Rp * er[1]
        u, v = dx * et[0] + dy * et[1], dx * er[0] + dy * er[1]
        hole |= (u / a) ** 2 + (v / b) ** 2 < 1
    P = np.where(hole, 0.0, P)
    Fz = -(P * dA).sum()
    Mx, My = (Y * -P * dA).sum(), (-X * -P * dA).sum()
    assert res["blk.F_cb_pull"][-1] == pytest.approx(Fz, rel=5e-5)   # grid: ~1e-5
    M = vec(res, "blk.M_cb_pull")[-1]
    scale = abs(Fz) * R4
    assert abs(M[0] - Mx) < 5e-5 * scale and abs(M[1] - My) < 5e-5 * scale
    # Varignon points: H_1R = M / F
    H1R = vec(res, "blk.H1R")[-1]
    assert H1R[0] == pytest.approx(-My / Fz, abs=5e-5 * R4)
    assert H1R[1] == pytest.approx(Mx / Fz, abs=5e-5 * R4)


# ----------------------------------------------------------------------------- Eq. 32, 33
def test_eq33_churning_against_quadrature():
    D, h, L = 0.100, 5e-3, 0.07
    R = D / 2

    def tau(r):          # shear of the linear profile v = w R (R + h - r)/h, tau = mu r dW/dr
        return -MU * W * R * (R + h) / (h * r)
    # the moment that dissipates the power of the profile: M w = -int tau^2/mu 2 pi r L dr
    P = quad(lambda r: tau(r) ** 2 / MU * 2 * np.pi * r * L, R, R + h, epsabs=0, epsrel=1e-13)[0]
    M = float(laws.block_churning_moment(MU, W, D, h, L))
    assert M == pytest.approx(-P / W, rel=1e-11)
    # the seed's printed form ln(1 - h/(R + h)) with the fraction R (R + h)/h restored
    seed = 2 * np.pi * L * MU * W * (R * (R + h) / h) ** 2 * np.log(1 - h / (R + h))
    assert M == pytest.approx(seed, rel=1e-12)
    # narrow-gap limit: Couette 2 pi mu w R^3 L / h
    hs = 1e-6
    assert float(laws.block_churning_moment(MU, W, D, hs, L)) == pytest.approx(
        -2 * np.pi * MU * W * R ** 3 * L / hs, rel=1e-4)
    res = run(rig(P_CH), n_out=2)
    assert res["blk.M_cb_cl"][-1] == pytest.approx(M, rel=1e-12)


def test_eq32_viscous_moment_against_quadrature():
    h, Rs, span = 20e-6, 0.1, 1.3
    for (r1, r2) in ((0.021, 0.0235), (0.0325, 0.035), (0.01, 0.08)):
        flat = quad(lambda r: r * (MU * W * r / h) * r, r1, r2, epsrel=1e-13)[0] * span
        sph = quad(lambda r: r * (MU * W * r / h) * r / np.sqrt(1 - (r / Rs) ** 2), r1, r2,
                   epsrel=1e-13)[0] * span
        assert float(laws.gap_viscous_moment(MU, W, h, r1, r2, span)) == pytest.approx(
            -flat, rel=1e-12)
        assert float(laws.gap_viscous_moment(MU, W, h, r1, r2, span, Rs)) == pytest.approx(
            -sph, rel=1e-10)
    # the block's land sectors: both lands all round, the band where it faces the plate's
    # bridges (2 pi - 2 x 160 deg) on the fraction of it that is block surface
    R1, R2, R3, R4 = 0.021, 0.0235, 0.0325, 0.035
    solid = 1 - N_P * np.pi * 5e-3 * 4.5e-3 / (np.pi * (R3 ** 2 - R2 ** 2))
    span_band = (2 * np.pi - 2 * np.radians(160.0)) * solid

    def sph(r1, r2, s):
        return -s * quad(lambda r: MU * W / h * r ** 3 / np.sqrt(1 - (r / Rs) ** 2), r1, r2,
                         epsrel=1e-13)[0]
    hand = sph(R1, R2, 2 * np.pi) + sph(R3, R4, 2 * np.pi) + sph(R2, R3, span_band)
    res = run(rig(P_CH), n_out=2)
    assert res["blk.M_cb_visc"][-1] == pytest.approx(hand, rel=1e-10)
    res_flat = run(rig(P_CH, block=dict(gap_shape="flat")), n_out=2)
    assert abs(res_flat["blk.M_cb_visc"][-1]) < abs(hand)      # the sphere adds area


def test_mixed_friction_of_the_sealing_face():
    """f_cb_vp (the seed's f_(cb-vp)): a Coulomb moment on the plate's axial force at the
    middle of the sealing face, by hand; it adds to the viscous moment in the port moment,
    the drive torque and the block's loss power (omega = 1500 rpm >> w_s: full sign)."""
    f = (np.linspace(-400, 400, N_P), np.linspace(300, -200, N_P), 30.0)
    base = run(rig(P_CH, f=f, block=dict(R_contact=0.05, F_pre=3000.0)))
    res = run(rig(P_CH, f=f, block=dict(R_contact=0.05, F_pre=3000.0, f_cb_vp=0.02)))
    F_z = res["blk.vp.f.z"]
    M_hand = -0.02 * np.sqrt(F_z ** 2 + 1e-6) * (0.021 + 0.035) / 2 * np.tanh(W / 0.1)
    assert np.allclose(res["blk.M_cb_fr"], M_hand, rtol=1e-12)
    assert np.all(M_hand < -1.0)
    assert np.allclose(res["blk.vp.t.z"], res["blk.M_cb_visc"] + M_hand, rtol=1e-12)
    assert np.allclose(res["blk.drive.tau"] - base["blk.drive.tau"], -M_hand, rtol=1e-9)
    assert np.allclose(res["blk.P_loss"] - base["blk.P_loss"], -M_hand * W, rtol=1e-9)
    assert np.allclose(F_z, base["blk.vp.f.z"], rtol=1e-12)     # the statics are unchanged
    rF, rM, big, _, _ = residuals(res)
    assert np.abs(rF).max() < 1e-9 * big and np.abs(rM).max() < 1e-9 * big


# ----------------------------------------------------------------------------- parameters
def test_parameter_checks():
    with pytest.raises(ParameterError) as err:
        CylinderBlock("blk", {"R_contact": 0.06})
    assert err.value.component == "blk" and err.value.item == "R_contact"
    assert "blk.R_contact" in str(err.value)
    c = Circuit("bad")
    with pytest.raises(HydrospiceError) as err:       # the netlist loader's bound check
        c.add("blk", "bentaxis.CylinderBlock", D_cb="-0.1 m")
    assert "blk.D_cb" in str(err.value) and "minimum" in str(err.value)
    with pytest.raises(ParameterError) as err:
        CylinderBlock("blk", {"R_2": 0.02})
    assert err.value.item == "R_4"


# ----------------------------------------------------------------------------- in the unit
def test_block_in_the_mechanical_unit_with_shaft_pistons_and_fixed_plate():
    """Interfaces of docs/bentaxis-mechanics.md: shaft (A_i, O), pistons (B_i forces), block,
    fixed plate (vp/cb) on one speed node and one beta signal; the block's A1-A2 hold with
    the real piston forces, action = reaction at the plate."""
    th = 2 * np.pi * np.arange(N_P) / N_P
    p_ch = [300e5 if math.radians(190) < t < math.radians(350) else 1e5 for t in th]
    c = Circuit("mech")
    c.add("shaft", "bentaxis.Shaft")
    c.add("pis", "bentaxis.PistonSet", friction=False)
    c.add("blk", "bentaxis.CylinderBlock", R_contact=0.05, F_pre=3000.0)
    c.add("vp", "bentaxis.ValvePlateFixed")
    c.add("chp", "test_block.ChamberPressures", p=p_ch)
    c.add("spd", "mechanical.SpeedSource", w0=W)
    for n, p in (("sA", 300e5), ("sB", 1e5), ("sC", 1e5)):
        c.add(n, "hydraulic.PressureSource", p=p)
    for ports in (("shaft.A", "pis.A"), ("pis.B", "blk.B"), ("blk.O", "shaft.O"),
                  ("blk.vp", "vp.cb"), ("shaft.drive", "pis.drive", "blk.drive"),
                  ("shaft.flange", "spd.flange"),
                  ("vp.beta", "shaft.beta", "pis.beta", "blk.beta"),
                  ("chp.a", "pis.ch", "blk.ch"), ("sA.a", "blk.pA", "vp.pA"),
                  ("sB.a", "blk.pB", "vp.pB"), ("sC.a", "blk.case", "vp.case", "pis.case")):
        c.connect(*ports)
    res = run(c, t_end=2e-3, n_out=3)
    rF, rM, big, _, _ = residuals(res)
    assert np.abs(rF).max() < 1e-9 * big and np.abs(rM).max() < 1e-9 * big
    assert np.allclose(vec(res, "blk.vp.f"), -vec(res, "vp.cb.f"))
    assert np.allclose(vec(res, "blk.vp.t"), -vec(res, "vp.cb.t"))
    assert np.all(res["blk.vp.f.z"] < 0) and np.all(res["vp.F_co_vp.z"] < 0)
    assert np.all(res["blk.r_H2"] < 0.05)
