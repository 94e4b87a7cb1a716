"""The components added for the full-unit circuits (issue #9), against hand results:
mechanical.InductionMotor (prime mover), hydraulic.PressureSensor, VariableOrifice,
ControlValve3Way and EfficiencyMeter."""
import math

import numpy as np
import pytest

import hydrospice.library  # noqa: F401
from hydrospice.ports.errors import NetlistError
from hydrospice.solver import Circuit, build, simulate

TOL = dict(rtol=1e-9, atol=1e-9)
W_SYNC, T_B, S_B, J = 1500 * math.pi / 30, 563.0, 0.094, 0.32
DW_B = S_B * W_SYNC                              # breakdown slip speed


def kloss(w, w_s=W_SYNC):
    x = (w_s - w) / DW_B
    return 2 * T_B * x / (1 + x * x)


def motor_circuit(load=None, f_rel=None, t_ramp=0.0, J_load=None):
    c = Circuit("im")
    c.add("m", "mechanical.InductionMotor", w_sync="1500 rpm", T_b=f"{T_B} N*m", s_b=S_B,
          J=f"{J} kg*m^2", t_ramp=f"{t_ramp} s")
    if f_rel is not None:
        c.add("f", "signal.Constant", k=f_rel)
        c.connect("f.y", "m.f_rel")
    if J_load is not None:
        c.add("w", "mechanical.Inertia", J=f"{J_load} kg*m^2")
        c.connect("m.flange", "w.a")
    if load is not None:
        c.add("L", "mechanical.TorqueSource", tau0=f"{-load} N*m")    # resists with `load`
        c.connect("m.flange" if J_load is None else "w.b", "L.flange")
    return c


def test_direct_on_line_run_up_follows_the_kloss_integral():
    """No load, J dw/dt = T(w) with T = 2 T_b x/(1 + x^2), x = (w_s - w)/dw_b. Separating
    variables, dw = -dw_b dx:  t(x) = J dw_b / (2 T_b) [ln(x0/x) + (x0^2 - x^2)/2], x0 =
    w_s / dw_b (start from rest). The simulated speeds are checked against this time."""
    c = motor_circuit(load=0.0)
    res = simulate(build(c), t_end=1.0, n_out=201, **TOL)
    w = res["m.w"]
    x0 = W_SYNC / DW_B
    x = (W_SYNC - w) / DW_B
    run_up = (res.t > 0) & (x > 0.05)                   # t(x) diverges at x -> 0
    assert run_up.sum() > 40
    t_hand = J * DW_B / (2 * T_B) * (np.log(x0 / x[run_up]) + (x0 ** 2 - x[run_up] ** 2) / 2)
    assert np.max(np.abs(t_hand - res.t[run_up])) < 1e-6
    assert w[-1] == pytest.approx(W_SYNC, rel=1e-6)           # no load: synchronous speed
    # energy: converted = delivered (0, no load) + kinetic energy of the rotor
    assert res["m.E_em"][-1] == pytest.approx(0.5 * J * w[-1] ** 2, rel=1e-6)
    assert np.allclose(res["m.T_em"], kloss(w), atol=1e-9)


@pytest.mark.parametrize("T_L, f_rel", [(194.0, 1.0), (194.0, 0.5), (-194.0, -0.5),
                                        (-150.0, 1.0)])
def test_steady_speed_under_load_on_the_stable_branch(T_L, f_rel):
    """Load torque T_L on the shaft: at rest T_em = T_L, i.e. 2 T_b x/(1 + x^2) = T_L with
    the stable root x = (T_b - sqrt(T_b^2 - T_L^2)) / T_L (|x| < 1); w = f_rel w_sync - x dw_b
    (on a converter the curve keeps its slip speed). T_L < 0 with f_rel = 1: the load drives
    the machine above synchronous speed, it generates (T_em < 0); f_rel < 0: reversed field.
    The converter ramp (t_ramp) brings it there without pulling out."""
    c = motor_circuit(load=T_L, f_rel=f_rel, t_ramp=0.3)
    res = simulate(build(c), t_end=2.0, n_out=201, **TOL)
    x = (T_B - math.sqrt(T_B ** 2 - T_L ** 2)) / T_L
    w_hand = f_rel * W_SYNC - x * DW_B
    assert res["m.w"][-1] == pytest.approx(w_hand, rel=1e-7)
    assert res["m.tau"][-1] == pytest.approx(T_L, rel=1e-7)
    assert res["m.T_em"][-1] == pytest.approx(T_L, rel=1e-7)
    # the rated point of the defaults: 194 N m at 1475 rpm (s_n = 1.7 %)
    if T_L == 194.0 and f_rel == 1.0:
        assert res["m.w"][-1] * 30 / math.pi == pytest.approx(1475, abs=3)
    # energy: converted = delivered at the flange + kinetic energy of the rotor
    E_kin = 0.5 * J * res["m.w"][-1] ** 2
    assert res["m.E_em"][-1] == pytest.approx(res["m.E_shaft"][-1] + E_kin, rel=1e-6)
    P = res["m.P"]
    E_trap = float(np.sum((P[1:] + P[:-1]) / 2 * np.diff(res.t)))
    assert res["m.E_shaft"][-1] == pytest.approx(E_trap, rel=2e-3)   # grid quadrature


def test_breakdown_torque_at_breakdown_slip():
    w = W_SYNC * (1 - S_B)
    assert kloss(w) == pytest.approx(T_B)                 # the hand formula's own check
    c = motor_circuit()
    c.add("spd", "mechanical.SpeedSource", w0=f"{w} rad/s")
    c.connect("m.flange", "spd.flange")
    res = simulate(build(c), t_end=0.01, n_out=3, **TOL)
    assert res["m.T_em"][-1] == pytest.approx(T_B, rel=1e-9)
    assert res["m.slip"][-1] == pytest.approx(S_B, rel=1e-9)


def test_induction_motor_bad_input():
    with pytest.raises(NetlistError, match="rotor inertia must be positive"):
        Circuit().add("m", "mechanical.InductionMotor", J=0)
    with pytest.raises(NetlistError, match="s_b"):
        Circuit().add("m", "mechanical.InductionMotor", s_b=2)


# ----------------------------------------------------------------------------- hydraulic
def _orifice_Q(A, dp, rho=850.0, Cq=0.7):
    """Eq. 3 in the turbulent regime (lambda >> lambda_crit: tanh = 1)."""
    return Cq * A * math.sqrt(2 * dp / rho)


def _fluid(c):
    c.add("fluid", "fluid.ConstantOil", rho0="850 kg/m^3", B="1e15 Pa", mu0="0.001 Pa*s")


def test_variable_orifice_and_sensor():
    """A throttle between two pressure sources, opened 40 % by a signal: the Eq. 3 flow of
    0.4 A_max (turbulent: large flow number with mu = 1 mPa s). The sensor reads p."""
    c = Circuit("vo")
    _fluid(c)
    c.add("s", "hydraulic.PressureSource", p="101 bar")
    c.add("t", "hydraulic.PressureSource", p="1 bar")
    c.add("o", "hydraulic.VariableOrifice", A_max="10 mm^2")
    c.add("u", "signal.Constant", k=0.4)
    c.add("ps", "hydraulic.PressureSensor")
    c.add("g", "signal.Gain", k=1e-5)
    for a, b in (("o.b", "t.a"), ("u.y", "o.u"), ("ps.y", "g.u")):
        c.connect(a, b)
    c.connect("s.a", "o.a", "ps.a")
    c.close("g.y")
    res = simulate(build(c), t_end=0.01, n_out=3, **TOL)
    rho = 850 * math.exp(101e5 / 1e15)
    assert res["o.A"][-1] == pytest.approx(4e-6 + 1e-12, rel=1e-12)
    assert res["o.a.m"][-1] == pytest.approx(rho * _orifice_Q(4e-6, 100e5, rho), rel=1e-6)
    assert res["g.y.u"][-1] == pytest.approx(101.0)       # bar, through the gain


@pytest.mark.parametrize("u", [0.6, -0.6, 0.0])
def test_control_valve_edges(u):
    """3-way valve P = 201 bar, T = 1 bar, A = 101 bar: u > 0 feeds A through P -> A with
    (u A_max), u < 0 drains it through A -> T; centred, only the leakage areas pass."""
    c = Circuit("cv")
    _fluid(c)
    for n, p in (("P", 201), ("T", 1), ("A", 101)):
        c.add(n, "hydraulic.PressureSource", p=f"{p} bar")
    c.add("v", "hydraulic.ControlValve3Way", A_max="2 mm^2", A_leak="1e-4 mm^2")
    c.add("u", "signal.Constant", k=u)
    for a, b in (("P.a", "v.P"), ("T.a", "v.T"), ("A.a", "v.A"), ("u.y", "v.u")):
        c.connect(a, b)
    res = simulate(build(c), t_end=0.01, n_out=3, **TOL)
    A_PA = 1e-10 + 2e-6 * max(u, 0)
    A_AT = 1e-10 + 2e-6 * max(-u, 0)
    assert res["v.A_PA"][-1] == pytest.approx(A_PA, rel=1e-12)
    assert res["v.A_AT"][-1] == pytest.approx(A_AT, rel=1e-12)
    rhoP, rhoA = (850 * math.exp(p / 1e15) for p in (201e5, 101e5))
    m_PA = rhoP * _orifice_Q(A_PA, 100e5, rhoP)
    m_AT = rhoA * _orifice_Q(A_AT, 100e5, rhoA)
    # the open edge (the leakage edges are laminar, small flow number: not hand-checked)
    if u > 0:
        assert res["v.P.m"][-1] == pytest.approx(m_PA, rel=1e-6)
    if u < 0:
        assert -res["v.T.m"][-1] == pytest.approx(m_AT, rel=1e-6)
    assert res["v.A.m"][-1] + res["v.P.m"][-1] + res["v.T.m"][-1] == pytest.approx(0, abs=1e-12)


def test_efficiency_meter_on_an_ideal_pump_with_a_leak():
    """Ideal pump (D = 10 cm^3/rev at 1500 rpm) into a 100 bar source with a leak orifice
    from its delivery to tank upstream of the meter: the meter sees Q = D n - Q_leak,
    dp = 99 bar, torque D dp / 2 pi: eta_v = 1 - Q_leak / (D n), eta_hm = 1, eta_t = eta_v;
    reversed (the source drives the unit as a motor, speed imposed backwards), the motor
    quadrant's definitions apply."""
    D = 10e-6
    for sign in (1, -1):
        c = Circuit("em")
        _fluid(c)
        c.add("drv", "mechanical.SpeedSource", w0=f"{sign * 1500} rpm")
        c.add("pump", "hydraulic.IdealPumpMotor", D=f"{D} m^3/rev")
        c.add("leak", "hydraulic.Orifice", A="0.2 mm^2")
        c.add("meter", "hydraulic.EfficiencyMeter", V_g=f"{D} m^3/rev", tau_f="1 ms")
        c.add("hp", "hydraulic.PressureSource", p="100 bar")
        c.add("tank", "hydraulic.PressureSource", p="1 bar")
        for a, b in (("drv.flange", "meter.s_a"), ("meter.s_b", "pump.shaft"),
                     ("meter.hp_b", "hp.a")):
            c.connect(a, b)
        c.connect("pump.b", "leak.a", "meter.hp_a")
        c.connect("pump.a", "tank.a", "meter.lp", "leak.b")
        res = simulate(build(c), t_end=0.05, n_out=11, **TOL)
        Q_th = D * 25.0
        Q_leak = res["leak.Q"][-1]
        Q = sign * Q_th - Q_leak
        assert res["meter.Q"][-1] == pytest.approx(Q, rel=1e-6)
        if sign > 0:   # pump: eta_v = Q / Q_th
            assert res["meter.eta_v"][-1] == pytest.approx(Q / Q_th, rel=1e-6)
            assert res["meter.eta_t"][-1] == pytest.approx(Q / Q_th, rel=1e-6)
        else:          # motor (flow from hp into the unit): eta_v = Q_th / |Q|
            assert res["meter.eta_v"][-1] == pytest.approx(Q_th / abs(Q), rel=1e-6)
            assert res["meter.eta_t"][-1] == pytest.approx(Q_th / abs(Q), rel=1e-6)
        assert res["meter.eta_hm"][-1] == pytest.approx(1.0, rel=1e-6)
        assert res["meter.E_mech"][-1] == pytest.approx(
            np.trapezoid(res["meter.P_mech"], res.t), rel=1e-3)
