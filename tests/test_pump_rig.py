"""The full hydro-mechanical SH7V55-like unit as a PUMP on its rig
(netlists/sh7v55_pump_rig.yaml with the map spec sh7v55_pump_rig_map.yaml): the dynamometer
turns the shaft in +phi, the unit sucks from the tank at B (1 bar) and delivers into the load
at A (151 bar), 1000 rpm, full displacement.

* the rig builds and its map spec checks against the model;
* one map point runs to periodic convergence from a cold start; the pump's signs (torque
  taken from the drive > 0, delivered flow > 0), efficiencies in (0, 1), the mass balance
  Q_low = Q_high + Q_drain at periodic state, the delivered flow below V_g n by the drain
  and more (filling / compression), the drain = the gaps' leakages the map reports, the
  drive's power = hydraulic power + P_loss (the map's columns);
* the power balance of the unit over a revolution at periodic state, term by term: drive
  power = flow exergy delivered at the unit's ports + valve-plate throttling + leakages +
  the mechanical loss outputs the map reports (P_loss_*, minus the work of Eq. 17's
  pressure part) + d(stored)/dt, to 1e-3 of the drive's power (tests/test_full_unit.py
  closes the same balance for the motor to 1e-4).

Numbers are SI. ~10-20 s (one build, the periodic point, three revolutions), no JIT.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import hydrospice.library  # noqa: F401
from hydrospice.analysis.maps import Point, Rig, load_map_spec
from hydrospice.solver import simulate

NETLISTS = Path(__file__).resolve().parent.parent / "netlists"
MAP = NETLISTS / "sh7v55_pump_rig_map.yaml"
N_RPM, DP_BAR = 1000.0, 150.0
W = N_RPM * math.pi / 30
T = 2 * math.pi / W                     # one revolution
PER_REV = 720                           # outputs per revolution of the balance run (0.5 deg)
U = "unit."


@pytest.fixture(scope="module")
def rig():
    spec = load_map_spec(MAP)
    # the C compilation costs more than it saves on one point (as tests/test_periodic.py)
    spec.map["periodic"] = dict(spec.map["periodic"], jit=False)
    return Rig(spec)


@pytest.fixture(scope="module")
def point(rig):
    rec = rig.solve(Point(N_RPM, DP_BAR, 1.0))
    assert rec["error"] is None, rec["error"]
    return rec


def test_pump_rig_builds_and_spec_checks(rig):
    m = rig.model
    assert rig.mode == "pump"
    assert len(m.x) == 12                         # as the motor rig: the same unit
    for n in ("dyno.w0", "load.p", "tank.p", "unit.plate.beta0", "hose_A.p0", "hose_B.p0"):
        assert n in m.param_names, n
    # the netlist's operating point is the map's (1000 rpm, 151 / 1 bar absolute)
    pv = lambda n: float(m.param_values[m.param_index(n)])     # noqa: E731
    assert pv("dyno.w0") == pytest.approx(W)
    assert pv("load.p") == pytest.approx(151e5) and pv("tank.p") == pytest.approx(1e5)
    assert rig.V_g(rig.params(Point(N_RPM, DP_BAR, 1.0)), Point(N_RPM, DP_BAR, 1.0)) == \
        pytest.approx(60.97e-6, rel=1e-3)


def test_map_point_pump_signs_efficiencies_and_balances(point):
    assert point["converged"] and point["periods"] <= 6, point["periods"]
    v = point["values"]                            # display units: L/min, N m, kW
    # signs: the drive supplies the torque, the unit delivers flow at A
    assert v["torque"] > v["M_th"] > 0
    assert v["Q_high"] > 0 and v["Q_low"] > 0 and v["Q_drain"] > 0
    for k in ("eta_v", "eta_hm", "eta_t"):
        assert 0.9 < v[k] < 1.0, (k, v[k])
    assert v["eta_t"] == pytest.approx(v["eta_v"] * v["eta_hm"], rel=1e-12)
    # mass balance at periodic state: in at B = out at A + out of the case (mass / rho0)
    assert abs(v["Q_low"] - v["Q_high"] - v["Q_drain"]) < 1e-6 * v["Q_low"]
    # Q_th - Q_high = drain (leakages) + Q_th - Q_low (filling and compression: the chambers
    # close at 170 / 350 deg, 10 deg before the dead centres, and the dead volume re-expands)
    assert v["Q_th"] - v["Q_high"] >= v["Q_drain"]
    assert 0 < v["Q_th"] - v["Q_low"] < 0.03 * v["Q_th"]
    # the drain is the gaps' leakages the map reports (the servo bleeds carry no mean flow)
    leaks = sum(x for k, x in v.items() if k.startswith("Q_loss_"))
    assert leaks == pytest.approx(v["Q_drain"], rel=1e-4)
    # drive power = hydraulic power + the losses (P_loss); the mechanical ones the map
    # reports one by one are a part of them, the rest is hydraulic (leakage, throttling)
    assert v["P_mech"] == pytest.approx(W * v["torque"] * 1e-3, rel=1e-12)
    # dp at the unit's ports: A above the load, B below the tank by the hoses' drops
    assert DP_BAR < v["dp_eff"] < DP_BAR + 0.5
    assert v["P_hyd"] == pytest.approx(v["dp_eff"] * 1e5 * v["Q_high"] / 6e4 * 1e-3,
                                       rel=1e-12)
    assert v["P_mech"] > v["P_hyd"]
    assert abs(v["P_mech"] - v["P_hyd"] - v["P_loss"]) < 1e-3 * v["P_mech"]
    mech = sum(x for k, x in v.items() if k.startswith("P_loss_"))
    assert 0 < mech < v["P_loss"]
    assert v["P_loss"] - mech > 0.5 * v["dp_eff"] * 1e5 * v["Q_drain"] / 6e4 * 1e-3


def _g(p, rho0, B):
    """Flow exergy of fluid.ConstantOil (p_ref = 0): g(p) = int_0^p dp / rho(p)."""
    return B / rho0 * (1 - np.exp(-p / B))


def test_power_balance_over_a_revolution(rig, point):
    """Drive power = flow exergy delivered at the unit's ports + valve-plate throttling +
    leakages + the mechanical losses the map reports - the work of Eq. 17's pressure part +
    d(stored)/dt, over the third revolution from the rig's start (periodic by then: its
    drive power equals the map point's to 1e-4)."""
    m = rig.model
    grid = np.concatenate([[0.0], np.linspace(2 * T, 3 * T, PER_REV + 1)])
    res = simulate(m, grid=grid, rtol=1e-8, atol=1e-8)
    t = res.t[1:]

    def w(name):
        return np.asarray(res[name])[..., 1:]

    def mean(y):
        return float(np.trapezoid(y, t) / (t[-1] - t[0]))

    pv = lambda n: float(m.param_values[m.param_index(n)])     # noqa: E731
    rho0, B = pv("fluid.rho0"), pv("fluid.B")
    g = lambda p: _g(p, rho0, B)                       # noqa: E731
    rho = lambda p: rho0 * np.exp(p / B)               # noqa: E731
    f = lambda p: g(p) - p / rho(p)                    # free energy per unit mass
    pA, pB, pc = w(U + "meter_A.a.p"), w(U + "meter_B.a.p"), w(U + "meter_case.a.p")
    pch = w(U + "chambers.p")
    P_mech = mean(w("dyno.P"))
    assert P_mech == pytest.approx(W * mean(w("dyno.tau")), rel=1e-12)
    assert P_mech == pytest.approx(point["values"]["P_mech"] * 1e3, rel=1e-4)
    # flow exergy delivered (meter_A.m, meter_B.m: into the unit; meter_case.m: out of it)
    P_out = -mean(w(U + "meter_A.m") * g(pA) + w(U + "meter_B.m") * g(pB)
                  - w(U + "meter_case.m") * g(pc))
    mA, mB = w(U + "timing.mA"), w(U + "timing.mB")
    L_vp = mean((mB * (g(pB) - g(pch))).sum(0) + (mA * (g(pch) - g(pA))).sum(0))
    L_leak = mean(((w(U + "pgap.m") + w(U + "bjgap.m")) * (g(pch) - g(pc))).sum(0)
                  + w(U + "gap_A.m") * (g(pA) - g(pc)) + w(U + "gap_B.m") * (g(pB) - g(pc)))
    # the mechanical losses: the outputs the map reports one by one (losses: auto), each
    # column the cycle mean of its output
    mech = {"pistons.P_loss_joint": "P_loss_pistons_P_loss_joint",
            "pistons.P_loss_bore": "P_loss_pistons_P_loss_bore",
            "pistons.P_loss_churn": "P_loss_pistons_P_loss_churn",
            "shaft.P_loss_seal": "P_loss_shaft_P_loss_seal",
            "shaft.P_loss_rolling": "P_loss_shaft_P_loss_rolling",
            "shaft.P_loss_sliding": "P_loss_shaft_P_loss_sliding",
            "shaft.P_loss_drag": "P_loss_shaft_P_loss_drag", "block.P_loss": "P_loss_block"}
    v = point["values"]
    assert sorted(k for k in v if k.startswith("P_loss_")) == sorted(mech.values())
    for k, col in mech.items():
        assert abs(mean(w(U + k)) - 1e3 * v[col]) < 1e-5 * P_mech, k
    L_mech = sum(mean(w(U + k)) for k in mech)
    annulus = mean(w(U + "pistons.P_annulus"))
    E = (rho(pch) * w(U + "chambers.V") * f(pch)).sum(0)
    for vol in ("vol_A", "vol_B"):
        p = w(f"{U}{vol}.p")
        E = E + rho(p) * pv(f"{U}{vol}.V") * f(p)
    for i in (1, 2):
        p = w(f"{U}servo.p_{i}")
        E = E + rho(p) * w(f"{U}servo.V_{i}") * f(p)
    dE = float(E[-1] - E[0]) / (t[-1] - t[0])
    assert 0 < L_vp < 0.03 * P_mech and 0 < L_leak < 0.03 * P_mech and 0 < L_mech
    resid = P_mech - (P_out + L_vp + L_leak + L_mech - annulus + dE)
    assert abs(resid) < 1e-3 * P_mech, (resid / P_mech, P_mech, P_out, L_vp, L_leak, L_mech,
                                        annulus, dE)
    # a pump's signs: it takes more from the drive than it delivers, every loss is positive
    assert 0 < P_out < P_mech
