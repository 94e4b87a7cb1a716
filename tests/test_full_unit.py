"""The full hydro-mechanical bent-axis unit (netlists/sh7v55_unit.yaml and variants) on the
motor test rig of the seed's Fig. 14 (netlists/sh7v55_motor_rig.yaml, the Fig. 13 point:
150 bar, 1000 rpm, maximum displacement).

* parameters of the unit files: the geometric identities written next to the values;
* periodic state: revolution-to-revolution change of the mean torque and flows;
* power balance over one revolution at periodic state, term by term from the components'
  outputs and port variables (flow exergy of the barotropic oil for the hydraulic side);
* equilibrium of every body at every output time, recomputed from the output terms;
* one-line variants: fixed <-> variable plate, O <-> X bearings, 7 <-> 9 pistons, SH11C,
  the dynamic plate;
* Table 5 without the appendix A.1 assumption: under-determined by 2 in block unknowns;
* the CLI's default run (the README's main command) is this rig.

Numbers are SI. ~25 s of CPU (nine builds of ~1.5 s, integrations of ~1 s each): 30-60 s
of wall time on the 2-core machine, depending on its load.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import hydrospice.library  # noqa: F401
from hydrospice.ports.errors import StructureError
from hydrospice.solver import build, simulate
from hydrospice.solver.netlist import load_netlist, load_netlist_text

NETLISTS = Path(__file__).resolve().parent.parent / "netlists"
RIG = NETLISTS / "sh7v55_motor_rig.yaml"
UNIT_LINE = "netlist: sh7v55_unit.yaml"
W = 1000 * 2 * math.pi / 60                  # rig speed, rad/s
T = 2 * math.pi / W                          # one revolution, s
PER_REV = 720                                # output points per revolution (0.5 deg)
U = "unit."


# ----------------------------------------------------------------------------- helpers
def load_rig(overrides=None, unit_file=None):
    """The rig, with overrides; ``unit_file`` replaces the one line naming the unit."""
    if unit_file is None:
        return load_netlist(RIG, overrides=overrides)
    text = RIG.read_text()
    assert text.count(UNIT_LINE) == 1
    return load_netlist_text(text.replace(UNIT_LINE, f"netlist: {unit_file}"), file=str(RIG),
                             overrides=overrides)


def run_revs(model, nrev, first=1, rtol=1e-8, atol=1e-8):
    """Integrate nrev revolutions from t = 0; outputs at t = 0 and every 0.5 deg of the
    revolutions first .. nrev - 1 (0-based)."""
    grid = np.concatenate([[0.0], np.linspace(first * T, nrev * T, (nrev - first) * PER_REV + 1)])
    return simulate(model, grid=grid, rtol=rtol, atol=atol)


class Window:
    """Values and trapezoidal means over revolution k (0-based) of a run_revs result."""

    def __init__(self, res, k, first=1):
        i0 = 1 + (k - first) * PER_REV
        self.sl = slice(i0, i0 + PER_REV + 1)
        self.res = res
        self.t = res.t[self.sl]
        assert self.t[0] == pytest.approx(k * T) and self.t[-1] == pytest.approx((k + 1) * T)

    def __call__(self, name):
        return np.asarray(self.res[name])[..., self.sl]

    def mean(self, y):
        return float(np.trapezoid(y, self.t) / (self.t[-1] - self.t[0]))


def rows3(w, name, n):
    """(n, n_t, 3) of a width-n 3D port variable name[i].x/y/z."""
    return np.stack([np.stack([w(f"{name}[{i}].{a}") for a in "xyz"], -1) for i in range(n)])


def out3(w, name):
    """(n, n_t, 3) of the outputs name_x, name_y, name_z (width n) or (n_t, 3) of name.x."""
    try:
        return np.stack([w(f"{name}_{a}") for a in "xyz"], -1)
    except KeyError:
        return np.stack([w(f"{name}.{a}") for a in "xyz"], -1)


def R_unit(beta):
    """laws.R_unit_O_to_Oprime: O -> O' (column vectors), the seed's Eq. 6 at -beta."""
    c, s = math.cos(beta), math.sin(beta)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def pval(model, name):
    return float(model.param_values[model.param_index(name)])


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def main():
    """The default rig: 3 revolutions, outputs on the 2nd and 3rd."""
    model = build(load_rig())
    return model, run_revs(model, 3)


# ----------------------------------------------------------------------------- the files
def _params(name):
    return yaml.safe_load((NETLISTS / name).read_text())["parameters"]


def _q(value, unit):
    """A netlist value (quantity string or number) in the SI unit ``unit``."""
    from hydrospice.ports.units import parse_quantity
    return parse_quantity(value, unit)


@pytest.mark.parametrize("name", ["sh7v55_unit.yaml", "sh7v55_unit_fixed.yaml",
                                  "sh11c_unit.yaml"])
def test_unit_parameters_are_consistent(name):
    """The identities the unit files state next to their values (YAML has no arithmetic)."""
    P = _params(name)
    m = lambda k: _q(P[k], "m")              # noqa: E731
    beta = math.radians(_q(P["beta"], "deg"))
    R_A, D = m("R_A"), m("D_pi")
    assert m("R_B") == pytest.approx(R_A * (1 + math.cos(beta)) / 2, abs=1e-4)
    s_idc = math.hypot(m("L_OM") - R_A * math.sin(beta), R_A * (1 - math.cos(beta)) / 2)
    z_B0 = R_A * math.sin(beta) + math.sqrt(m("L_pi") ** 2 - (m("R_B") - R_A * math.cos(beta)) ** 2)
    assert m("z_B0") == pytest.approx(z_B0, abs=1e-5)          # head centre at IDC
    assert m("L_pc0") == pytest.approx(z_B0 - m("L_OM"), abs=1e-5)   # guided length at IDC
    assert m("L_pi") - math.hypot(m("L_OM") + R_A * math.sin(beta),
                                  R_A * (1 - math.cos(beta)) / 2) > 1.2 * D   # guided at ODC
    assert s_idc > m("D_sph") / 2                                             # ball clears
    assert m("R_s") == pytest.approx(m("D_sph") / 2)
    assert m("L_vp") == pytest.approx(m("L_OM") + m("L_cb"))
    assert m("R_sph") == pytest.approx(m("L_vp"))                             # centred at O
    assert m("R_contact") == pytest.approx(m("R_4"))
    assert m("z_G_vp") == pytest.approx(m("L_vp") + m("t_vp") / 2)
    assert m("R_port") == pytest.approx((m("R_2") + m("R_3")) / 2, abs=1e-4)
    assert _q(P["A_prf"], "m^2") == pytest.approx(math.pi * m("r_rec") ** 2, rel=2e-3)
    assert _q(P["A_prm"], "m^2") == pytest.approx(
        math.pi * (m("r_seat") ** 2 - m("r_rec") ** 2), rel=2e-3)
    V_g = P["n_p"] * math.pi / 4 * D ** 2 * 2 * R_A * math.sin(beta)
    assert V_g == pytest.approx({"sh11c_unit.yaml": 11.6e-6}.get(name, 61e-6), rel=0.01)
    # dead volume + guided length fit the block; timing tables = plate kidneys (deg)
    assert m("L_cb") >= m("L_pc0") + _q(P["V_dead"], "m^3") / (math.pi / 4 * D ** 2) - 1e-4
    assert P["phi_A"][1] == 190 and P["phi_A"][4] == 350
    assert P["phi_B"][1] == 10 and P["phi_B"][4] == 170
    if "z_C" in P:                            # servo stroke holds the plate's beta
        x = m("z_C") * math.sin(beta)
        assert 0 < x < m("x_servo_max")
        assert m("r_OK") == pytest.approx(m("L_vp") + m("t_vp"))


def test_fixed_variant_is_the_variable_unit_with_another_plate():
    """sh7v55_unit_fixed.yaml = sh7v55_unit.yaml without the servo: same parameter values,
    same components and connections except the plate's type and the servo parts."""
    var = yaml.safe_load((NETLISTS / "sh7v55_unit.yaml").read_text())
    fix = yaml.safe_load((NETLISTS / "sh7v55_unit_fixed.yaml").read_text())
    pv, pf = var["parameters"], fix["parameters"]
    assert set(pf) < set(pv)
    assert {k: pv[k] for k in pf} == pf
    servo_parts = {"servo", "bleed_1", "bleed_2"}
    assert set(var["components"]) - set(fix["components"]) == servo_parts
    for name, spec in fix["components"].items():
        other = var["components"][name]
        if name == "plate":
            assert spec["type"] == "bentaxis.ValvePlateFixed"
            assert other["type"] == "bentaxis.ValvePlateVariable"
            assert {k: v for k, v in other.items() if k in spec and k != "type"} == \
                {k: v for k, v in spec.items() if k != "type"}
        else:
            assert spec == other, name
    strip = lambda conns: [[p for p in c if p.split(".")[0] not in servo_parts]   # noqa: E731
                           for c in conns]
    assert [c for c in strip(var["connections"]) if len(c) >= 2 and "plate.servo" not in c] \
        == fix["connections"]
    assert {k: v for k, v in var["ports"].items() if k not in ("X1", "X2")} == fix["ports"]
    assert list(var["components"])[0] == list(fix["components"])[0] == "pistons"


def test_default_netlist_is_the_motor_rig():
    assert (NETLISTS / "default.yaml").read_text() == RIG.read_text()


# ----------------------------------------------------------------------------- periodic state
def test_periodic_state_after_one_revolution(main):
    """Mean torque, port flows (exact, from the meters' mass integrals) and bearing loads
    change by < 1e-5 from the 2nd to the 3rd revolution: the rig's time constants are below
    0.1 ms, so a few revolutions are plenty."""
    model, res = main
    w1, w2 = Window(res, 1), Window(res, 2)
    for name in ("unit.shaft.M_torque", "unit.shaft.P_1", "unit.shaft.P_2",
                 "unit.pistons.k_dyn[0]"):
        a, b = w1.mean(w1(name)), w2.mean(w2(name))
        assert abs(a - b) < 1e-5 * abs(b), name
    for q in ("unit.meter_B.mass", "unit.meter_A.mass", "unit.meter_case.mass"):
        d1, d2 = (w(q)[-1] - w(q)[0] for w in (w1, w2))
        assert abs(d1 - d2) < 1e-5 * abs(d2), q
    # the Fig. 13 point: a motor at ~145 N m (V_g dp / 2 pi = 145.5 N m), B in, A out
    M = -w2.mean(w2("unit.shaft.M_torque"))
    assert 135 < M < 150
    assert w2("unit.meter_B.mass")[-1] > w2("unit.meter_B.mass")[0]
    assert w2("unit.meter_A.mass")[-1] < w2("unit.meter_A.mass")[0]


# ----------------------------------------------------------------------------- power
def _g(p, rho0, B):
    """Flow exergy of fluid.ConstantOil (p_ref = 0): g(p) = int_0^p dp / rho(p)."""
    return B / rho0 * (1 - np.exp(-p / B))


def power_terms(model, res, k=2):
    """Mean powers (W) over revolution k: the fluid part, the shaft side and the pieces of
    the mechanical model (see test_power_balance_hydraulic_to_shaft)."""
    w = Window(res, k)
    rho0, B = pval(model, "fluid.rho0"), pval(model, "fluid.B")
    g = lambda p: _g(p, rho0, B)                       # noqa: E731
    rho = lambda p: rho0 * np.exp(p / B)               # noqa: E731
    f = lambda p: g(p) - p / rho(p)                    # free energy per unit mass
    n = len(w(U + "chambers.p"))
    pA, pB, pc = w(U + "meter_A.a.p"), w(U + "meter_B.a.p"), w(U + "meter_case.a.p")
    pch = w(U + "chambers.p")
    P = {}
    # ---- fluid part (exact for a barotropic fluid: power in = throttling + p dV + dE/dt)
    P["hyd"] = w.mean(w(U + "meter_B.m") * g(pB) + w(U + "meter_A.m") * g(pA)
                      - w(U + "meter_case.m") * g(pc))
    mA, mB = w(U + "timing.mA"), w(U + "timing.mB")
    P["L_valveplate"] = w.mean((mB * (g(pB) - g(pch))).sum(0) + (mA * (g(pch) - g(pA))).sum(0))
    leak = (w(U + "pgap.m") + w(U + "bjgap.m")) * (g(pch) - g(pc))
    P["L_leak"] = w.mean(leak.sum(0) + w(U + "gap_A.m") * (g(pA) - g(pc))
                         + w(U + "gap_B.m") * (g(pB) - g(pc)))
    P["fluid"] = w.mean(w(U + "chambers.P_fluid"))
    # stored energy (chambers, port volumes, servo chambers) over the window
    E = (rho(pch) * w(U + "chambers.V") * f(pch)).sum(0)
    for vol in ("vol_A", "vol_B"):
        V = pval(model, f"{U}{vol}.V")
        E = E + rho(w(f"{U}{vol}.p")) * V * f(w(f"{U}{vol}.p"))
    if f"{U}servo.p_1" in res:
        for i in (1, 2):
            p_s = w(f"{U}servo.p_{i}")
            E = E + rho(p_s) * w(f"{U}servo.V_{i}") * f(p_s)
    P["dE"] = float(E[-1] - E[0]) / T
    # ---- shaft (Eq. B7) and pistons
    om = w("dyno.flange.w")
    sh = lambda name: w(U + "shaft." + name)           # noqa: E731
    P["out"] = w.mean(-sh("M_torque") * om)
    P["L_B7"] = w.mean(-(sh("M_ss") + sh("M_rr") + sh("M_sl") + sh("M_drag") + sh("M_J")) * om)
    P["node"] = w.mean(-sh("M_bodies") * om)          # what the bodies take from the node
    # kinematics in numpy: ball centres (Eq. 10), block points, shaft rotation, all in O'
    beta = float(w(U + "plate.beta.u")[0])
    R = R_unit(beta)
    R_A = pval(model, U + "shaft.R_A")
    th = sh("theta")                                   # (n, n_t)
    dA_O = np.stack([-R_A * np.cos(th), -R_A * np.sin(th), 0 * th], -1)
    v_A = np.einsum("ij,ntj->nti", R, dA_O) * om[None, :, None]
    A_r = rows3(w, U + "pistons.A.r", n)
    A_O = np.stack([-R_A * np.sin(th), R_A * np.cos(th), 0 * th], -1)
    assert np.abs(np.einsum("ij,ntj->nti", R, A_O) - A_r).max() < 1e-12      # Eq. 10
    B_r = rows3(w, U + "pistons.B.r", n)
    L_pi = pval(model, U + "pistons.L_pi")
    assert np.abs(np.linalg.norm(B_r - A_r, axis=-1) - L_pi).max() < 1e-12   # rigid piston
    e_z = np.array([0, 0, 1.0])
    v_sl = w(U + "pistons.v_sl")
    v_Bb = np.stack([-B_r[..., 1], B_r[..., 0], 0 * B_r[..., 0]], -1) * om[None, :, None]
    v_B = v_Bb + v_sl[..., None] * e_z                 # the head: block point + sliding
    zP = out3(w, U + "pistons.z_P")
    Om = out3(w, U + "pistons.Omega")
    v_G = v_A + pval(model, U + "pistons.L_AG") * np.cross(Om, zP)
    assert np.abs(v_A + L_pi * np.cross(Om, zP) - v_B).max() < 1e-9 * np.abs(v_B).max()
    w_sh = (R @ e_z)[None, None, :] * om[None, :, None]
    A_f, A_t = rows3(w, U + "pistons.A.f", n), rows3(w, U + "pistons.A.t", n)
    B_f = rows3(w, U + "pistons.B.f", n)
    F_gt = out3(w, U + "pistons.F_g") + out3(w, U + "pistons.F_t")
    F_prB = out3(w, U + "pistons.F_prB")
    dot = lambda a, b: (a * b).sum(-1).sum(0)          # noqa: E731
    dp = pch - pc[None]
    P["prB"] = w.mean(dot(F_prB, v_B))                 # head forces (Eq. 14)
    P["prB_dV"] = w.mean((dp * w(U + "pistons.dV_ax")).sum(0))
    P["pi_sh"] = w.mean(sh("M_pi_sh") * om)            # B7's piston reaction moment
    P["pi_sh_numpy"] = w.mean(-dot(A_f, v_A))          # = -sum F_(sh-pi) . v_A
    P["gt"] = w.mean(dot(F_gt, v_G) + dot(out3(w, U + "pistons.M_inertia"), Om))
    P["Bf"] = w.mean(dot(B_f, v_B))                    # block contact + bore film on pistons
    P["Bf_block"] = w.mean(dot(B_f, v_Bb))             # = -(contact power into the block)
    P["At"] = w.mean(dot(A_t, Om))
    P["joint_sh"] = w.mean(sh("M_pi_sh_fr") * om)      # B7's friction reaction moment
    P["joint_sh_numpy"] = w.mean(-dot(A_t, w_sh))
    P["contact"] = w.mean(w(U + "block.P_contact"))
    # physical loss terms: bodies in the case oil and the plate film (Eq. 20, 32, 33)
    P["L_bodies"] = w.mean(-(w(U + "block.M_cb_visc") + w(U + "block.M_cb_fr")
                             + w(U + "block.M_cb_cl") + w(U + "pistons.M_cl").sum(0)) * om)
    # piston contacts: bore (Eq. 17 shear + Eq. 19), ball joint (Eq. 18 against the socket)
    h, D = pval(model, U + "pistons.h_pi_cb"), pval(model, U + "pistons.D_pi")
    F_ann = -math.pi * ((D + h) ** 2 - D ** 2) / 4 * dp             # Eq. 17 pressure part
    F_shear = w(U + "pistons.F_visc") - F_ann + w(U + "pistons.F_fr")
    P["L_bore"] = w.mean(-(F_shear * v_sl).sum(0))
    P["annulus"] = w.mean((F_ann * v_sl).sum(0))                     # work of Eq. 17's p term
    P["L_joint"] = w.mean(-dot(A_t, Om - w_sh))
    return P


def test_power_balance_fluid_part(main):
    """Hydraulic power in at the unit's ports = valve-plate throttling + leakage throttling
    + the fluid's work on the pistons sum (p_i - p_case) dV_i/dt (Eq. 12) + d(stored)/dt.

    Exact energy accounting of a barotropic fluid: a mass flow m at pressure p carries the
    flow exergy m g(p), g = int dp / rho (for fluid.ConstantOil (B/rho0)(1 - exp(-p/B)); p/rho
    instead would be off by p / 2B = 0.5 % at 150 bar), throttling from p_a to p_b
    dissipates m (g(p_a) - g(p_b)), a volume stores rho V (g - p/rho). Tolerance 1e-5: the
    error of the trapezoidal rule on the 0.5 deg output grid (the valve-plate flows switch
    within their 20 deg ramps): measured 3.8e-6 at 0.5 deg, 0.95e-6 at 0.25 deg (h^2), the
    same at rtol 1e-8 and 1e-10, so the integration error is far below it."""
    model, res = main
    P = power_terms(model, res)
    assert P["hyd"] > 1.4e4
    assert 0 < P["L_valveplate"] < 0.03 * P["hyd"] and 0 < P["L_leak"] < 0.03 * P["hyd"]
    resid = P["hyd"] - P["L_valveplate"] - P["L_leak"] - P["fluid"] - P["dE"]
    assert abs(resid) < 1e-5 * P["hyd"], (resid, P)


def test_power_balance_shaft_side_identity(main):
    """Shaft side, term by term (every term recomputed from the port forces and Eq. 10 in
    numpy): power to the dynamometer = piston reaction power (B7's M_pi_sh w
    = -sum F_(sh-pi).v_A) + joint friction reaction (M_pi_sh_fr w) - seal, bearing and drag
    losses (B7) - what the bodies take from the speed node (their losses minus the contact
    power the block's drive returns); and, by the pistons' virtual power (rigid bodies,
    Table 2 with d'Alembert's forces), the piston reaction power = head forces + weight and
    inertia + block and bore-film forces + joint moments, each with its point's velocity
    (the head B_i: a block point plus the sliding v_sl along z'). Round-off tolerance."""
    model, res = main
    P = power_terms(model, res)
    tol = 1e-9 * P["out"]
    assert abs(P["pi_sh"] - P["pi_sh_numpy"]) < tol
    assert abs(P["joint_sh"] - P["joint_sh_numpy"]) < tol
    assert abs(P["out"] - (P["pi_sh"] + P["joint_sh"] - P["L_B7"] - P["node"])) < tol
    assert abs(P["node"] - (P["L_bodies"] - P["contact"])) < tol
    assert abs(P["contact"] + P["Bf_block"]) < tol
    assert abs(P["pi_sh"] - (P["prB"] + P["gt"] + P["Bf"] + P["At"])) < 1e-8 * P["out"]
    assert abs(P["Bf"] - (P["Bf_block"] + P["annulus"] - P["L_bore"])) < tol
    assert abs(P["At"] - (-P["L_joint"] - P["joint_sh_numpy"])) < tol
    assert 0 < P["L_B7"] < 0.02 * P["out"] and 0 < P["L_bodies"] < 0.02 * P["out"]
    assert abs(P["gt"]) < 1e-6 * P["out"]      # weight and inertia: no work over a revolution


def test_power_balance_hydraulic_to_shaft(main):
    """The physical balance over a revolution at periodic state (issue 5's must-show):

        hydraulic power in (p_B Q_B - p_A Q_A - p_case Q_case, as flow exergy)
          = shaft power out + d(stored)/dt + throttling in the valve plate + leakages
            + seal, bearings, drag (Eq. B7) + churning and block film (Eq. 20, 32, 33)
            + piston/bore friction (Eq. 17 shear, Eq. 19) + ball-joint friction (Eq. 18)

    to 1e-4 of the hydraulic power. The leakages are the exergy drops of the gap flows,
    which include the Couette flow the pistons drag through the bore gaps; its work is that
    of Eq. 17's pressure part on the pistons, which enters with the opposite sign. That it
    closes rests on one kinematics for the chambers and the bodies (PistonSet.stroke), the
    head force along the bore axis, a plate force without a moment about z' and Eq. 18
    against the socket's rotation (see library/bentaxis/pistons.py and block.py); the fluid
    part and the shaft side are each exact (tests above)."""
    model, res = main
    P = power_terms(model, res)
    losses = (P["L_valveplate"] + P["L_leak"] + P["L_B7"] + P["L_bodies"] + P["L_bore"]
              + P["L_joint"] - P["annulus"])
    resid = P["hyd"] - P["dE"] - P["out"] - losses
    assert P["L_joint"] > 0 and P["L_bore"] > 0
    assert abs(P["prB"] - P["fluid"]) < 1e-5 * P["hyd"]      # one kinematics
    assert abs(P["prB_dV"] - P["fluid"]) < 1e-5 * P["hyd"]
    assert abs(resid) < 1e-4 * P["hyd"], (resid / P["hyd"], P)
    # the loss outputs a map reports (losses: auto) are these terms
    w = Window(res, 2)
    out = lambda k: w.mean(w(U + k))                   # noqa: E731
    tol = 1e-9 * P["hyd"]
    assert abs(out("pistons.P_loss_joint") - P["L_joint"]) < tol
    assert abs(out("pistons.P_loss_bore") - P["L_bore"]) < tol
    assert abs(out("pistons.P_annulus") - P["annulus"]) < tol
    assert abs(out("pistons.P_loss_churn") + out("block.P_loss") - P["L_bodies"]) < tol
    B7 = sum(out(f"shaft.P_loss_{k}") for k in ("seal", "rolling", "sliding", "drag"))
    assert abs(B7 - P["L_B7"]) < tol          # M_J: no work over a revolution at constant w


@pytest.mark.parametrize("case,overrides,beta_deg", [
    ("motor, half displacement", {"unit.beta": "12.5 deg", "unit.f_cb_vp": 0.02}, 12.5),
    ("pump, full displacement", {"parameters.p_in": "1 bar", "parameters.p_out": "151 bar"},
     25.0)])
def test_power_balance_in_other_operating_points(case, overrides, beta_deg):
    """The same balance at half displacement (one override; with the sealing face's mixed
    friction f_cb_vp on), where the plate's and the block's moments about z' matter most (a
    plate reaction moment about z' would take ~15 % of the power there), and as a pump (the rig's port pressures swapped: the dynamometer
    drives, A delivers at 150 bar): power flows the other way through every term."""
    model = build(load_rig(overrides))
    res = run_revs(model, 3)
    P = power_terms(model, res)
    losses = (P["L_valveplate"] + P["L_leak"] + P["L_B7"] + P["L_bodies"] + P["L_bore"]
              + P["L_joint"] - P["annulus"])
    resid = P["hyd"] - P["dE"] - P["out"] - losses
    V_g = 7 * math.pi / 4 * pval(model, U + "pistons.D_pi") ** 2 * 2 * \
        pval(model, U + "shaft.R_A") * math.sin(math.radians(beta_deg))
    P_th = V_g * 150e5 * W / (2 * math.pi)
    pump = "pump" in case
    assert (P["hyd"] < 0 and P["out"] < P["hyd"]) if pump else (0 < P["out"] < P["hyd"])
    assert abs(P["hyd"]) == pytest.approx(P_th, rel=0.1)
    assert losses > 0.02 * P_th
    assert abs(resid) < 1e-4 * abs(P["hyd"]), (resid / P["hyd"], P)


# ----------------------------------------------------------------------------- equilibrium
CHECKED: dict = {}          # balance -> relative residual (for a report: pytest -s)


def test_every_body_in_equilibrium_at_every_output_time(main):
    """Pistons (Table 2, Eq. 23-24), block (Table 5, A1-A2), shaft (Table 6, B3-B4),
    variable plate (Table 7) and servo piston, re-summed from the output terms and port
    variables at every output time of the last two revolutions: residual < 1e-9 of the
    largest term of each balance."""
    model, res = main
    w = Window(res, 1)
    w.sl, w.t = slice(1, None), res.t[1:]           # every output after t = 0
    n = len(w(U + "chambers.p"))

    def check(terms, what, axes=slice(None)):
        big = max(np.abs(t[..., axes]).max() for t in terms)
        r = np.abs(sum(terms)[..., axes]).max()
        CHECKED[what] = r / big
        assert r < 1e-9 * big, (what, r, big)
        return big

    # pistons: Eq. 23 (x', y', z') and Eq. 24 about B_i (x', y')
    F_g, F_t, F_prB = (out3(w, U + f"pistons.{k}") for k in ("F_g", "F_t", "F_prB"))
    A_f, A_t = rows3(w, U + "pistons.A.f", n), rows3(w, U + "pistons.A.t", n)
    B_f, A_r, B_r = (rows3(w, U + f"pistons.{k}", n) for k in ("B.f", "A.r", "B.r"))
    G = out3(w, U + "pistons.G")
    assert check([F_g, F_t, F_prB, A_f, B_f], "Eq. 23") > 4e3
    check([np.cross(G - B_r, F_g + F_t), np.cross(A_r - B_r, A_f), A_t,
           out3(w, U + "pistons.M_inertia")], "Eq. 24", slice(0, 2))
    # head force along the bore axis z', magnitude (p_ch - p_ca) A_pi
    dp = w(U + "chambers.p") - w(U + "meter_case.a.p")[None]
    A_pi = math.pi / 4 * pval(model, U + "pistons.D_pi") ** 2
    assert np.allclose(F_prB, -(dp * A_pi)[..., None] * np.array([0, 0, 1.0]), rtol=0,
                       atol=1e-9 * 5e3)
    # block: A1, A2 about O
    z = np.zeros_like(w.t)
    zf = lambda k: np.stack([z, z, w(U + f"block.{k}")], -1)      # noqa: E731
    v3 = lambda k: out3(w, U + k)                                  # noqa: E731
    Bblk_f, Bblk_r = rows3(w, U + "block.B.f", n), rows3(w, U + "block.B.r", n)
    check([v3("block.F_cb_g"), zf("F_cb_push"), zf("F_cb_pull"), v3("block.F_cb_tilt"),
           zf("F_cb_ca"), Bblk_f.sum(0), v3("block.O.f"), v3("block.vp.f")], "A1")
    tz = np.stack([z, z, w(U + "block.M_cb_cl") + w(U + "block.drive.tau")], -1)
    check([v3("block.M_cb_g"), v3("block.M_cb_push"), v3("block.M_cb_pull"),
           v3("block.M_cb_tilt"), np.cross(Bblk_r, Bblk_f).sum(0),
           np.cross(v3("block.O.r"), v3("block.O.f")), np.cross(v3("block.vp.r"),
                                                               v3("block.vp.f")),
           v3("block.vp.t"), tz], "A2")
    # action = reaction between the bodies
    assert np.array_equal(B_f, -Bblk_f) and np.array_equal(A_f, -rows3(w, U + "shaft.A.f", n))
    # shaft: B3 (x, y, z) and B4 (x, y) in O
    beta = float(w(U + "plate.beta.u")[0])
    R = R_unit(beta)
    toO = lambda M: np.einsum("...j,jk->...k", M, R)              # rows: v_O = v_O' R
    F_A, M_A = toO(rows3(w, U + "shaft.A.f", n)), toO(rows3(w, U + "shaft.A.t", n))
    F_O = toO(v3("shaft.O.f"))
    g_O = np.array([pval(model, U + f"shaft.g_{a}") for a in "xyz"])
    Wt = np.broadcast_to(pval(model, U + "shaft.m_sh") * g_O, F_O.shape)
    F_C1 = np.stack([w(U + "shaft.F_C1x"), w(U + "shaft.F_C1y"), z], -1)
    F_C2 = np.stack([w(U + "shaft.F_C2x"), w(U + "shaft.F_C2y"), z], -1)
    F_Cz = np.stack([z, z, w(U + "shaft.F_Cz")], -1)
    check([F_C1, F_C2, F_Cz, F_A.sum(0), F_O, Wt], "B3")
    R_A = pval(model, U + "shaft.R_A")
    th = w(U + "shaft.theta")
    A_O = np.stack([-R_A * np.sin(th), R_A * np.cos(th), 0 * th], -1)
    ax = lambda zz: np.stack([z, z, zz + z], -1)                  # noqa: E731
    check([np.cross(A_O, F_A).sum(0), M_A.sum(0), np.cross(ax(w(U + "shaft.b_1")), F_C1),
           np.cross(ax(w(U + "shaft.b_2")), F_C2), np.cross(ax(pval(model, U + "shaft.z_G")),
                                                             Wt)], "B4", slice(0, 2))
    # variable plate (Table 7): forces, moments y', z' with the cover's transport moments,
    # and x' (steady: the holding force closes it)
    F_cb, t_cb, r_cb = v3("plate.cb.f"), v3("plate.cb.t"), v3("plate.cb.r")
    zp = lambda k: np.stack([z, z, w(U + f"plate.{k}")], -1)       # noqa: E731
    F_terms = [v3("plate.F_vp_g"), zp("F_vp_push"), zp("F_vp_pull"), v3("plate.F_vp_tilt"),
               F_cb, v3("plate.F_act_vp"), v3("plate.F_co_vp")]
    check(F_terms, "Table 7 forces")
    M_terms = [v3("plate.M_vp_g"), v3("plate.M_vp_push"), v3("plate.M_vp_pull"),
               v3("plate.M_vp_tilt"), np.cross(r_cb, F_cb) + t_cb, v3("plate.M_act"),
               np.stack([z, w(U + "plate.M_co_vp_y"), w(U + "plate.M_co_vp_z")], -1)]
    check(M_terms, "Table 7 moments")
    assert np.allclose(v3("block.vp.f"), -F_cb) and np.allclose(v3("block.vp.t"), -t_cb)
    # servo piston at rest (steady plate): pressure force + stop + rod = 0
    check([w(U + "servo.F_p")[..., None], w(U + "servo.F_stop")[..., None],
           w(U + "servo.rod.f")[..., None]], "servo")
    assert np.abs(w(U + "servo.rod.v")).max() < 1e-12


# ----------------------------------------------------------------------------- variants
def _means(overrides=None, unit_file=None, nrev=2, model=None):
    model = model or build(load_rig(overrides, unit_file))
    res = run_revs(model, nrev, first=nrev - 1, rtol=1e-7, atol=1e-7)
    w = Window(res, nrev - 1, first=nrev - 1)
    names = ("unit.shaft.M_torque", "unit.shaft.M_pi_sh", "unit.shaft.M_rr", "unit.shaft.M_sl",
             "unit.shaft.P_1", "unit.shaft.P_2", "unit.shaft.K_a", "unit.pistons.k_stat[0]")
    return model, res, {k: w.mean(w(k)) for k in names}


@pytest.fixture(scope="module")
def base_means(main):
    return _means(model=main[0])          # the default rig's model, built once


def test_fixed_and_variable_plate_give_the_same_torque(base_means):
    """netlist: sh7v55_unit_fixed.yaml (one line of the rig): the plate's reactions change
    (the cover holds it instead of the swivel track and the servo), the bodies that make the
    torque do not."""
    _, res_v, mv = base_means
    model, res_f, mf = _means(unit_file="sh7v55_unit_fixed.yaml")
    assert "unit.servo.p_1" not in res_f and "unit.plate.F_hold" not in res_f
    for k in ("unit.shaft.M_torque", "unit.shaft.P_1", "unit.shaft.P_2"):
        assert mf[k] == pytest.approx(mv[k], rel=1e-6), k
    Fz_v = res_v["unit.plate.F_co_vp.z"][-1]
    Fz_f = res_f["unit.plate.F_co_vp.z"][-1]
    assert abs(Fz_f - Fz_v) > 10.0                  # the plates are held differently
    assert abs(res_v["unit.plate.F_hold"][-1]) > 10.0    # the positioner holds beta


def test_O_and_X_bearings_same_piston_torque_other_bearing_loads(base_means):
    """arrangement X (one override): the pistons' reaction moment is unchanged to the
    solver's accuracy; the flange torque differs only by the bearings' SKF friction (which
    depends on their loads); the bearing loads differ by far more."""
    _, _, mo = base_means
    _, _, mx = _means({"unit.arrangement": "X"})
    assert mx["unit.shaft.M_pi_sh"] == pytest.approx(mo["unit.shaft.M_pi_sh"], rel=1e-7)
    dM = mx["unit.shaft.M_torque"] - mo["unit.shaft.M_torque"]
    d_brg = -((mx["unit.shaft.M_rr"] + mx["unit.shaft.M_sl"])
              - (mo["unit.shaft.M_rr"] + mo["unit.shaft.M_sl"]))
    assert dM == pytest.approx(d_brg, rel=1e-4, abs=1e-6)
    assert abs(dM) < 0.01 * abs(mo["unit.shaft.M_torque"])
    for k in ("unit.shaft.P_1", "unit.shaft.P_2"):
        assert abs(mx[k] - mo[k]) > 0.2 * max(mx[k], mo[k]), k
    assert mx["unit.shaft.K_a"] == pytest.approx(mo["unit.shaft.K_a"], rel=1e-7)


def test_nine_pistons_scale_the_torque_with_the_displacement(base_means):
    """n_p 9 (one override), same pistons and pitch radius: V_g x 9/7; the mean torque
    follows within 1 % (the losses do not scale); the per-piston balance does not change."""
    _, _, m7 = base_means
    model, res, m9 = _means({"unit.n_p": 9})
    assert res["unit.chambers.p"].shape[0] == 9
    assert m9["unit.shaft.M_torque"] / m7["unit.shaft.M_torque"] == pytest.approx(9 / 7,
                                                                                 rel=0.01)
    assert m9["unit.pistons.k_stat[0]"] == pytest.approx(m7["unit.pistons.k_stat[0]"],
                                                         rel=0.05)


def test_sh11c_on_the_same_rig(base_means):
    """netlist: sh11c_unit.yaml (one line): the scaled 11.6 cm^3 unit, torque ~ V_g."""
    _, _, m55 = base_means
    _, _, m11 = _means(unit_file="sh11c_unit.yaml")
    ratio = m11["unit.shaft.M_torque"] / m55["unit.shaft.M_torque"]
    assert ratio == pytest.approx(11.615 / 60.968, rel=0.02)


def test_dynamic_plate_is_held_by_the_cover_friction():
    """plate_mode: dynamic (one override): beta becomes a state of the swivel (I beta'' + b
    beta' = Q_beta, Eq. 35 friction). With the servo unpressurised the moment about the
    swivel axis is 5-30 N m, below the cover friction f_a |F_co| |OK'| (~150 N m), so
    the smooth friction law lets beta creep only at ~w_s |M_x| / M_fr: < 1e-4 rad in a
    revolution, and the torque is that of the steady plate."""
    model = build(load_rig({"unit.plate_mode": "dynamic"}))
    assert any(model.flat.table.vars[v].name == "unit.plate.beta_v" for v in model.x)
    res = simulate(model, grid=np.linspace(0, T, 181), rtol=1e-7, atol=1e-7)
    beta = res["unit.plate.beta.u"]
    assert np.abs(beta - math.radians(25)).max() < 1e-4
    M_fr = 0.1 * np.abs(res["unit.plate.F_co_vp.z"]) * 0.115
    assert np.all(np.abs(res["unit.plate.M_x_sum"][1:]) < 0.5 * M_fr[1:])
    assert np.abs(res["unit.servo.F_stop"]).max() == 0.0


def test_table5_without_the_plane_assumption_is_under_determined_by_two():
    """h2_assumption: none (one override): the structural analysis reports the block's
    Table 5 as it is, 6 equations in 8 unknowns, in block (and pivot) unknowns."""
    with pytest.raises(StructureError) as err:
        build(load_rig({"unit.h2_assumption": "none"}))
    msg = str(err.value)
    assert "under-determined by 2" in msg
    # the two unknowns the matching leaves free are any two of the under-determined part
    # (here e.g. dyno.flange.tau and unit.shaft.O.f.x: the torque path runs through the
    # block's z' balance); that part holds the block's H_2 coordinates, its plate reaction
    # and the pivot reactions, and the message names them
    under = set(err.value.under_vars)
    assert len(err.value.free) == 2 and set(err.value.free) <= under
    assert {"unit.block.x_H2", "unit.block.y_H2"} <= under
    assert under & {"unit.block.O.f.x", "unit.shaft.O.f.x"}
    assert under & {"unit.block.O.f.y", "unit.shaft.O.f.y"}
    assert "unit.block.x_H2" in msg and "unit.block" in msg
    for name in err.value.free:
        assert name in msg


@pytest.mark.parametrize("fluid", ["ConstantOil", "MineralOil"])
def test_mass_states_start_at_p0_and_agree_with_pressure_states(fluid):
    """state: mass (one override; the masses integrated, for cavitating pumps) with the
    pistons' kinematics: the initial masses are solved at t0 (initial equations) so that
    every chamber starts at p0 whatever its volume at the start angle, and the revolution
    is the one of the pressure states (mean torque and port flow to 1e-5). Also with the
    cavitating mineral oil and the dynamic plate."""
    text = RIG.read_text()
    if fluid == "MineralOil":
        old = "fluid: {type: fluid.ConstantOil, rho0: 850 kg/m^3, B: 1.5e9 Pa, mu0: 0.03 Pa*s, p_ref: 0 Pa}"
        assert text.count(old) == 1
        text = text.replace(old, "fluid: {type: fluid.MineralOil}")
    runs = {}
    for state, extra in (("pressure", {}), ("mass", {"unit.plate_mode": "dynamic"})):
        model = build(load_netlist_text(text, file=str(RIG),
                                        overrides={"unit.state": state, **extra}))
        res = run_revs(model, 2, rtol=1e-8, atol=1e-8)
        assert np.allclose(res["unit.chambers.p"][:, 0], 151e5, rtol=1e-9)   # p_in = p0
        w = Window(res, 1)
        runs[state] = (w.mean(w("unit.shaft.M_torque")),
                       w("unit.meter_B.mass")[-1] - w("unit.meter_B.mass")[0])
    for a, b in zip(runs["pressure"], runs["mass"]):
        assert a == pytest.approx(b, rel=1e-5)


def test_component_order_does_not_matter(tmp_path):
    """The unit with its components listed in reverse order builds to the same system (the
    alias elimination substitutes every derivative order, so which member of the beta alias
    class is its representative does not matter), also with the dynamic plate."""
    unit = yaml.safe_load((NETLISTS / "sh7v55_unit.yaml").read_text())
    unit["components"] = dict(reversed(list(unit["components"].items())))
    (tmp_path / "reversed_unit.yaml").write_text(yaml.safe_dump(unit, sort_keys=False))
    for overrides in (None, {"unit.plate_mode": "dynamic"}):
        ref = build(load_rig(overrides))
        text = RIG.read_text().replace(UNIT_LINE, f"netlist: {tmp_path / 'reversed_unit.yaml'}")
        model = build(load_netlist_text(text, file=str(RIG), overrides=overrides))
        names = lambda m, idx: sorted(m.flat.table.vars[v].name for v in idx)  # noqa: E731
        assert len(model.x) == len(ref.x) and len(model.z) == len(ref.z)
        assert names(model, model.x) == names(ref, ref.x)


def test_cli_default_run_is_the_motor_rig(tmp_path):
    """`hydrospice run` without a netlist (the README's main command) runs default.yaml, the
    motor rig, through the CLI's segmented run; shortened here to 2 ms."""
    import json

    from hydrospice.cli.main import default_netlist, main as cli
    assert default_netlist().resolve() == (NETLISTS / "default.yaml").resolve()
    out = tmp_path / "run"
    rc = cli(["run", "--quiet", "--out", str(out), "--set", "simulation.t_end=2 ms",
              "--set", "simulation.n_out=21"])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["states"] >= 10 and summary["algebraic"] > 0        # IDAS: friction loops
    assert (out / "plots.png").stat().st_size > 10_000
