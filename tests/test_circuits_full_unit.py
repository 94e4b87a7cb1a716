"""The FULL hydro-mechanical bent-axis units inside external circuits (issue #9), run from
the netlists of netlists/fullunit_*.yaml (shortened by overrides), checked against hand
results and independent recomputation:

* open circuit (induction motor -> SH7V55-like pump -> line -> dynamic relief + throttle):
  the steady pressure is on the relief valve's force-balance characteristic, the flows add
  up to the pump's delivery = theoretical flow - its computed leakage, and the energy
  balance over the run (start-up, load step, relief opening) closes;
* the one-line swap of a standard circuit's ideal pump for the full unit;
* hydrostatic transmission: both units through the four quadrants; motor speed = pump flow
  x volumetric efficiencies / motor displacement within the computed leakages; energy
  balance over the run (accelerations, braking, reversal);
* variable motor with its servo and pressure (HA-type) control: the displacement step and
  the pressure-controlled response;
* cylinder drive: rod speed = delivered flow / cap area, the stop, the relief flow.

Energy balances are circuit-level bookkeeping: every component's net port power from the
port variables (a hydraulic port carries the flow exergy m g(p), g = int dp / rho, as in
tests/test_full_unit.py power_terms; a rotary port tau w), the stored energies from the
states, the prime mover's converted energy from its quadrature. Each bent-axis unit's loss
is taken from ITS OWN PORTS (hydraulic port powers plus shaft power), so the checks do not
depend on the unit's internal power balance (a known defect, netlists/sh7v55_unit.yaml).

Numbers are SI. Cost: ~80 s CPU, 100-160 s wall on the shared 2-core machine at load 2-4 (five builds of 2-5 s;
the runs: transmission ~35 s, open circuit ~25 s, motor control ~15 s, cylinder ~15 s,
swap ~5 s).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import hydrospice.library  # noqa: F401
from hydrospice.library.laws import geometric_displacement
from hydrospice.solver import build, simulate
from hydrospice.solver.netlist import load_netlist, load_netlist_text

NETLISTS = Path(__file__).resolve().parent.parent / "netlists"
RPM = math.pi / 30
V_G = geometric_displacement(7, 0.020, 0.0328, math.radians(25))   # SH7V55-like, 61 cm^3
V_DEAD, N_P, B_OIL = 5e-6, 7, 1.5e9


# The kidneys of the units' timing tables (sh7v55_unit.yaml, sh11c_unit.yaml: phi_A, phi_B,
# checked by tests/test_full_unit.py) are open from 10 to 170 deg and from 190 to 350 deg:
# a chamber is closed for +-10 deg around each dead centre, and what its piston sweeps
# there is compressed and re-expanded, not passed. The flow a unit passes per revolution is
# therefore n_p A_pi R_A sin(beta) (cos 10 - cos 170) = V_g (cos 10 deg - cos 170 deg) / 2:
TIMING = (math.cos(math.radians(10)) - math.cos(math.radians(170))) / 2      # 0.98481


def compression_loss(dp, V_g=V_G, V_dead=V_DEAD):
    """A unit's compression flow loss as a fraction of its swept flow: each chamber's dead
    volume (at the dead centre) changes pressure by dp once per revolution at each
    kidney change, taking or giving the mass (rho_HP - rho_LP) V_dead = rho V_dead dp / B:
    n_p V_dead dp / (B V_g)."""
    return N_P * V_dead * abs(dp) / (B_OIL * V_g)


def throttling_bound(res, i, chambers, p_hp, p_lp, V_g=V_G, V_dead=V_DEAD):
    """Upper bound of the further flow loss from the valve plate's throttling, as a fraction
    of the swept flow: a kidney closes over a 20 deg ramp, so a chamber leaves the
    delivery kidney above p_hp and the suction kidney below p_lp, and carries the
    difference in its dead volume's mass back. Bounded by the chamber pressure extremes:
    n_p V_dead ((p_max - p_hp) + (p_lp - p_min)) / (B V_g)."""
    pc = res[chambers][:, i]
    return N_P * V_dead * (max(pc.max() - p_hp, 0) + max(p_lp - pc.min(), 0)) / (B_OIL * V_g)


# ----------------------------------------------------------------------------- helpers
def pval(model, name):
    return float(model.param_values[model.param_index(name)])


class Oil:
    """fluid.ConstantOil of the model (p_ref = 0): rho, flow exergy g = int_0^p dp / rho, the
    free energy per unit mass f = g - p / rho (a volume V stores rho V f)."""

    def __init__(self, model):
        self.rho0, self.B = pval(model, "fluid.rho0"), pval(model, "fluid.B")
        assert pval(model, "fluid.p_ref") == 0.0

    def rho(self, p):
        return self.rho0 * np.exp(p / self.B)

    def g(self, p):
        return self.B / self.rho0 * (1 - np.exp(-p / self.B))

    def stored(self, p, V):
        return self.rho(p) * V * (self.g(p) - p / self.rho(p))


def integral(res, y):
    """Trapezoidal time integral of y on the output grid (dense grids: see the callers)."""
    return float(np.sum((y[1:] + y[:-1]) / 2 * np.diff(res.t)))


def hyd_power(res, oil, port):
    """Flow exergy INTO a component through a hydraulic port (``comp.port``), W."""
    return res[f"{port}.m"] * oil.g(res[f"{port}.p"])


def rot_power(res, port):
    """Mechanical power INTO a component through a rotary port, W."""
    return res[f"{port}.tau"] * res[f"{port}.w"]


UNIT_PORTS = {"A": "meter_A.a", "B": "meter_B.a", "case": "meter_case.b"}


def unit_port_power(res, oil, unit, ports=("A", "B", "case"), inner=""):
    """Net power into a bent-axis unit instance at its exposed ports: hydraulic flow exergy at
    A, B, case (+ X1, X2 when connected) plus the shaft power. Its time integral is the
    unit's loss plus its internal storage change, whatever happens inside."""
    u = f"{unit}.{inner}"
    P = sum(hyd_power(res, oil, f"{u}{UNIT_PORTS.get(k, k)}") for k in ports)
    return P + rot_power(res, f"{u}shaft.flange")


def window(res, t0, t1):
    i = (res.t >= t0 - 1e-12) & (res.t <= t1 + 1e-12)
    return i


def mean(res, y, i):
    t = res.t[i]
    return float(np.trapezoid(y[i], t) / (t[-1] - t[0]))


def dense_grid(t_end, w_max, deg=0.5):
    """Output grid of ``deg`` degrees of shaft angle at the highest speed w_max (rad/s): the
    trapezoidal rule then integrates the piston-frequency ripple to ~1e-5 (test_full_unit)."""
    n = int(math.ceil(t_end / (math.radians(deg) / w_max))) + 1
    return np.linspace(0.0, t_end, n)


# ----------------------------------------------------------------------------- open circuit
OPEN = NETLISTS / "fullunit_pump_relief_load.yaml"
OPEN_SHORT = {"parameters.t_ramp": "0.1 s", "parameters.t_step": "0.2 s"}
T_OPEN = 0.4          # s: start-up 0.1 s, load step at 0.2 s, 0.2 s on the relief valve


@pytest.fixture(scope="module")
def open_run():
    model = build(load_netlist(OPEN, overrides=OPEN_SHORT))
    res = simulate(model, grid=dense_grid(T_OPEN, 1500 * RPM), rtol=1e-7, atol=1e-7)
    return model, res


def test_open_circuit_pressure_on_the_relief_characteristic(open_run):
    """After the load step the relief valve is open. Poppet at (periodic) rest on average:
    mean[(p_a - p_b) A_seat - F0 - k x] = mean[M dv/dt + c v] -> 0 over whole ripple periods,
    F0 = p_crack A_seat: the mean line pressure is the force-balance pressure of the mean
    lift (the relief characteristic p = p_T + p_crack + k x / A_seat). The mean flows add up:
    relief + load = the pump's delivered flow = the flow it passes (TIMING V_g n at suction
    density) less its compression loss and its computed leakage (case drain), to 1e-3; the
    efficiency meter's eta_v is that hand value."""
    model, res = open_run
    assert res["relief.x"][(res.t > 0) & (res.t < 0.19)].max() < 0      # seated before the step
    n_rev = 4
    w = res["emotor.w"][-1]
    i = window(res, T_OPEN - n_rev * 2 * math.pi / w, T_OPEN)
    d = pval(model, "relief.d_seat")
    A_seat = math.pi * d ** 2 / 4
    k = pval(model, "relief.k")
    dp = res["relief.a.p"] - res["relief.b.p"]
    x_m = mean(res, res["relief.x"], i)
    assert x_m > 1e-4                                     # open: ~0.25 mm
    p_char = pval(model, "relief.p_crack") + k * x_m / A_seat
    assert mean(res, dp, i) == pytest.approx(p_char, rel=2e-4)
    assert mean(res, dp, i) > pval(model, "relief.p_crack")
    # flows (volumetric at rho0): relief + load = delivered
    Q_rel, Q_load = mean(res, res["relief.Q"], i), mean(res, res["load.Q"], i)
    Q_del = mean(res, res["eff.Q"], i)
    assert Q_rel > 0.4 * Q_del and Q_load > 0.2 * Q_del
    assert Q_rel + Q_load == pytest.approx(Q_del, rel=3e-3)       # line compression ~0
    # the pump (mass flows / rho0 at its meters): delivered + case drain = the mass it
    # passes at suction density, TIMING V_g n rho_s / rho0, less the compression loss (the
    # dead volumes, at delivery pressure, re-expand into the suction kidney)
    n = mean(res, res["pump.shaft.flange.w"], i) / (2 * math.pi)
    Q_th = V_G * n * Oil(model).rho(1e5) / Oil(model).rho0
    Q_case = mean(res, res["pump.meter_case.Q"], i)
    dp_pump = mean(res, res["line.p_a"], i) - 1e5
    assert 0 < Q_case < 0.02 * Q_th
    assert Q_del + Q_case == pytest.approx(Q_th * (TIMING - compression_loss(dp_pump)),
                                           rel=1e-3)
    # volumetric efficiency: the meter's (means over 30 ms) against the hand value
    eta_v = (TIMING - compression_loss(dp_pump)) - Q_case / Q_th
    assert res["eff.eta_v"][-1] == pytest.approx(eta_v, abs=3e-3)


def energy_open(model, res):
    """Energy terms (J) of the open circuit over the run, each from its own component."""
    oil = Oil(model)
    E = {}
    E["in"] = res["emotor.E_em"][-1]                       # converted by the motor (quadrature)
    J = pval(model, "emotor.J")
    E["rotor"] = 0.5 * J * (res["emotor.w"][-1] ** 2 - res["emotor.w"][0] ** 2)
    E["pump"] = integral(res, unit_port_power(res, oil, "pump"))
    E["meter"] = integral(res, hyd_power(res, oil, "eff.hp_a") + hyd_power(res, oil, "eff.hp_b")
                          + hyd_power(res, oil, "eff.lp") + rot_power(res, "eff.s_a")
                          + rot_power(res, "eff.s_b"))
    # line (Pipe without inertance): two half volumes + a laminar element
    Vh = math.pi * pval(model, "line.d") ** 2 / 4 * pval(model, "line.L") / 2
    Es = oil.stored(res["line.p_a"], Vh) + oil.stored(res["line.p_b"], Vh)
    E["line_stored"] = Es[-1] - Es[0]
    E["line_loss"] = integral(res, res["line.mdot"] * (oil.g(res["line.p_a"])
                                                       - oil.g(res["line.p_b"])))
    E["relief"] = integral(res, res["relief.a.m"] * (oil.g(res["relief.a.p"])
                                                     - oil.g(res["relief.b.p"])))
    E["load"] = integral(res, res["load.a.m"] * (oil.g(res["load.a.p"]) - oil.g(res["load.b.p"])))
    E["tank"] = integral(res, hyd_power(res, oil, "tank.a"))   # exergy left in the tank
    return E


def test_open_circuit_energy_balance(open_run):
    """Shaft energy in (the motor's converted energy T_em w) = useful work (the throttled
    load) + losses (pump from its own ports, line friction, relief valve) + stored energy
    change (rotor, line volume) + the exergy the returning oil brings to the tank, to 1e-3
    over the whole run (start-up, load step, relief opening). Each unit's loss is its net
    port power (with its small internal storage change)."""
    model, res = open_run
    E = energy_open(model, res)
    assert abs(E["meter"]) < 1e-9 * E["in"]                # the ideal meter takes nothing
    out = (E["load"] + E["pump"] + E["line_loss"] + E["relief"] + E["rotor"]
           + E["line_stored"] + E["tank"])
    assert abs(E["in"] - out) < 1e-3 * E["in"], {k: v / E["in"] for k, v in E.items()}
    # plausible split: pump losses 5-20 % of its shaft energy, all losses positive
    E_shaft = integral(res, rot_power(res, "pump.shaft.flange"))
    assert 0.05 < E["pump"] / E_shaft < 0.2
    assert E["relief"] > 0 and E["load"] > 0 and E["line_loss"] > 0


# ----------------------------------------------------------------------------- one-line swap
IDEAL_LINE = '  pump: {type: hydraulic.IdealPumpMotor, D: "20 cm^3/rev"}\n'
FULL_LINE = ('  pump: {type: subcircuit, netlist: "hydrospice:sh7v55_pump.yaml", '
             'parameters: {beta: 7.97 deg}, connect: {case: tank.a}}\n')


def test_one_line_swaps_the_ideal_pump_for_the_full_unit():
    """netlists/pump_relief_load.yaml (standard library, ideal pump, 20 cm^3/rev) with its
    pump line replaced by the full unit (sh7v55_pump.yaml, beta 7.97 deg: 20 cm^3/rev): both
    run; both end on the relief valve's characteristic; the full unit delivers its
    theoretical flow minus its leakage and needs more torque than the ideal D dp / 2 pi."""
    path = NETLISTS / "pump_relief_load.yaml"
    text = path.read_text()
    assert text.count(IDEAL_LINE) == 1
    swapped = text.replace(IDEAL_LINE, FULL_LINE)
    assert len(set(text.splitlines()) ^ set(swapped.splitlines())) == 2     # one line
    out = {}
    for name, t in (("ideal", text), ("full", swapped)):
        model = build(load_netlist_text(t, file=str(path)))
        res = simulate(model, t_end=0.3, grid=dense_grid(0.3, 1500 * RPM, deg=2.0),
                       rtol=1e-7, atol=1e-7)
        out[name] = (model, res)
    V_g = geometric_displacement(7, 0.020, 0.0328, math.radians(7.97))
    assert V_g == pytest.approx(20e-6, rel=2e-3)
    n = 1500 * RPM
    for name, (model, res) in out.items():
        i = window(res, 0.3 - 3 * 2 * math.pi / n, 0.3)
        A_seat = math.pi / 4 * 0.006 ** 2
        x_m = mean(res, res["relief.x"], i)
        dp = mean(res, res["line.p"] - 1e5, i)
        assert x_m > 0
        assert dp * A_seat == pytest.approx(150e5 * A_seat + 5e4 * x_m, rel=1e-3), name
        Q_out = mean(res, res["relief.Q"] + res["load.Q"], i)
        if name == "ideal":
            assert Q_out == pytest.approx(V_g * n / (2 * math.pi), rel=3e-3)
            M_ideal = mean(res, res["motor.tau"], i)
            assert M_ideal == pytest.approx(20e-6 * dp / (2 * math.pi), rel=2e-3)
        else:
            Q_case = mean(res, res["pump.unit.meter_case.Q"], i)
            assert 0 < Q_case < 0.05 * Q_out
            # passed flow between the ideal (timing and compression) and that less the
            # throttling carry-over (large at this small displacement: the dead volume is
            # 1.75 strokes)
            Q_id = V_g * n / (2 * math.pi) * (TIMING - compression_loss(dp, V_g))
            carry = throttling_bound(res, i, "pump.unit.chambers.p", dp + 1e5, 1e5, V_g)
            assert 0.002 < carry < 0.03
            assert Q_id * (1 - carry - 2e-3) < Q_out + Q_case < Q_id * (1 + 2e-3)
            M_full = mean(res, res["motor.tau"], i)
    assert M_full > 1.05 * M_ideal                      # friction, bearings, churning


# ----------------------------------------------------------------------------- transmission
HST = NETLISTS / "fullunit_hst.yaml"
# a shortened profile of the drive frequency (fraction of 50 Hz): forward acceleration, hold,
# through zero to reverse, hold, back to zero; lower speed, smaller flywheel
HST_SHORT = {"f_cmd.t": "[0, 0.12, 0.3, 0.5, 0.62, 0.74, 0.8]",
             "f_cmd.y_data": "[0, 0.5, 0.5, -0.5, -0.5, 0, 0]",
             "parameters.J_load": "0.3 kg*m^2", "simulation.t_end": "0.8 s"}
T_HST = 0.8


@pytest.fixture(scope="module")
def hst_run():
    model = build(load_netlist(HST, overrides=HST_SHORT))
    res = simulate(model, grid=dense_grid(T_HST, 520 * RPM), rtol=1e-7, atol=1e-7)
    return model, res


def quadrants(w, tau):
    """Set of the quadrants (sign of speed, sign of the torque INTO the unit) visited with
    |P| above 2 % of the run's peak power."""
    P = w * tau
    big = np.abs(P) > 0.02 * np.abs(P).max()
    return {(int(np.sign(a)), int(np.sign(b))) for a, b in zip(w[big], tau[big])}


def test_transmission_both_units_through_four_quadrants(hst_run):
    """Forward drive (pump absorbs shaft power, motor delivers), forward braking (the
    flywheel drives the motor, which pumps; the pump motors the drive: regeneration),
    reverse drive and reverse braking: both units see all four (speed, shaft torque) sign
    combinations, and the high-pressure line switches accordingly."""
    model, res = hst_run
    for u in ("pump", "motor"):
        q = quadrants(res[f"{u}.shaft.flange.w"], res[f"{u}.shaft.flange.tau"])
        assert q == {(1, 1), (1, -1), (-1, -1), (-1, 1)}, (u, q)
    dpAB = res["lineA.p"] - res["lineB.p"]
    assert dpAB.max() > 50e5 and dpAB.min() < -50e5
    # the induction motor regenerates while the transmission brakes
    assert res["emotor.P_em"].min() < -0.1 * res["emotor.P_em"].max()


def test_transmission_motor_speed_from_pump_flow_within_the_leakages(hst_run):
    """Forward hold (drive at 0.5 x 1000 rpm, t = 0.15-0.3 s), mass balance of line A with
    each unit's flow from its kinematics: the pump passes TIMING rho_LP V_p n_p, the motor
    takes TIMING rho_HP V_m n_m (TIMING: the kidneys' dead bands, see above); between the
    two are line A's compression V/B dp/dt (known from its pressure) and the losses the
    units compute - their leakages (case drains, an upper bound: part leaks from the low-
    pressure side), compression losses and the valve-plate throttling carry-over. So

        n_m = (TIMING rho_LP V_p n_p - m_line - m_loss) / (TIMING rho_HP V_m),
        0 <= m_loss <= m_leak + m_comp + m_carry,

    i.e. the motor speed is the pump flow times both volumetric efficiencies over the motor
    displacement, within the computed losses."""
    model, res = hst_run
    oil = Oil(model)
    i = window(res, 0.15, 0.3)
    t = res.t[i]
    V_p = geometric_displacement(7, 0.020, 0.0328, math.radians(20)) / (2 * math.pi)
    V_m = V_G / (2 * math.pi)
    n_p = mean(res, res["pump.shaft.flange.w"], i)
    n_m = mean(res, res["motor.shaft.flange.w"], i)
    p_hp, p_lp = mean(res, res["lineA.p"], i), mean(res, res["lineB.p"], i)
    assert p_hp > p_lp + 20e5 and n_p > 0 and n_m > 0
    m_p = TIMING * oil.rho(p_lp) * V_p * n_p
    k_m = TIMING * oil.rho(p_hp) * V_m                     # kg/s per rad/s of the motor
    rho0 = oil.rho0
    m_leak = rho0 * mean(res, res["pump.meter_case.Q"] + res["motor.meter_case.Q"], i)
    pA = res["lineA.p"][i]
    m_line = oil.rho(p_hp) * pval(model, "lineA.V") / oil.B * (pA[-1] - pA[0]) / (t[-1] - t[0])
    dp = p_hp - p_lp
    m_comp = compression_loss(dp, 2 * math.pi * V_p) * m_p + compression_loss(dp) * k_m * n_m
    m_carry = (throttling_bound(res, i, "pump.chambers.p", p_hp, p_lp, 2 * math.pi * V_p) * m_p
               + throttling_bound(res, i, "motor.chambers.p", p_hp, p_lp) * k_m * n_m)
    n_hi = (m_p - m_line) / k_m
    n_lo = (m_p - m_line - m_leak - m_comp - m_carry) / k_m
    assert m_leak > 0 and n_lo > 0.7 * n_hi
    assert n_lo * (1 - 2e-3) < n_m < n_hi * (1 + 2e-3), (n_lo, n_m, n_hi)


def test_transmission_energy_balance(hst_run):
    """Shaft energy in (the induction motor's T_em w: positive while driving, negative while
    regenerating) + the charge pump's exergy = useful work (the load's friction) + losses
    (each unit from its own port powers, the valves' throttling) + stored energy change
    (rotor, flywheel, line and charge volumes) + the exergy left in the tank, to 1e-3 of
    the energy moved through the drive over the run (four quadrants)."""
    model, res = hst_run
    oil = Oil(model)
    E = {}
    E["drive"] = res["emotor.E_em"][-1]
    E["charge"] = -integral(res, hyd_power(res, oil, "charge.a"))      # into the circuit
    J_r, J_w = pval(model, "emotor.J"), pval(model, "wheel.J")
    dK = lambda J, w: 0.5 * J * (w[-1] ** 2 - w[0] ** 2)              # noqa: E731
    E["kin"] = dK(J_r, res["emotor.w"]) + dK(J_w, res["wheel.w"])
    Es = sum(oil.stored(res[f"{v}.p"], pval(model, f"{v}.V")) for v in
             ("lineA", "lineB", "chargeline"))
    E["volumes"] = Es[-1] - Es[0]
    E["pump"] = integral(res, unit_port_power(res, oil, "pump"))
    E["motor"] = integral(res, unit_port_power(res, oil, "motor"))
    E["valves"] = sum(integral(res, res[f"{v}.a.m"] * (oil.g(res[f"{v}.a.p"])
                                                       - oil.g(res[f"{v}.b.p"])))
                      for v in ("charge_relief", "checkA", "checkB", "reliefAB", "reliefBA"))
    E["load"] = integral(res, res["load.P_loss"])                     # useful work
    E["tank"] = integral(res, hyd_power(res, oil, "tank.a"))
    E["meters"] = sum(
        integral(res, sum(hyd_power(res, oil, f"{m}.{k}") for k in ("hp_a", "hp_b", "lp"))
                 + rot_power(res, f"{m}.s_a") + rot_power(res, f"{m}.s_b"))
        for m in ("eff_p", "eff_m"))
    # the scale: energy through the drive in both directions
    scale = integral(res, np.abs(res["emotor.P_em"]))
    assert abs(E["meters"]) < 1e-9 * scale
    resid = (E["drive"] + E["charge"] - E["load"] - E["pump"] - E["motor"] - E["valves"]
             - E["kin"] - E["volumes"] - E["tank"])
    assert abs(resid) < 1e-3 * scale, {k: v / scale for k, v in E.items()}
    assert E["pump"] > 0 and E["motor"] > 0 and E["load"] > 0


# ----------------------------------------------------------------------------- motor control
MC = NETLISTS / "fullunit_motor_control.yaml"
MC_SHORT = {}          # the netlist as shipped: 1 s


@pytest.fixture(scope="module")
def mc_run():
    model = build(load_netlist(MC, overrides=MC_SHORT))
    res = simulate(model, t_end=1.0, n_out=2001, rtol=1e-6, atol=1e-6)
    return model, res


def test_motor_displacement_step_and_pressure_control(mc_run):
    """Before t_set the setting (100 bar) is below what the load needs at full displacement:
    the plate sits on its maximum stop (x_servo_max = 50.8 mm: beta = asin(50.8/120)) and the
    pressure is set by the load. After t_set (200 bar): the displacement steps down and the
    pressure settles at the setting, within the controller's proportional band 1/K_p; after
    the load step (+30 N m) the motor swivels out and the pressure returns to the setting.
    At each steady state the drum's torque balance holds (motor torque = Coulomb + viscous
    load + step) and the servo is at rest, its X1 valve flow balancing the internal bleed."""
    model, res = mc_run
    beta = res["motor.plate.beta.u"]
    p = res["line.p"]
    K = pval(model, "gain.k")
    beta_stop = math.asin(0.0508 / 0.120)
    phases = {"stop": (0.2, 0.3), "step": (0.57, 0.65), "load": (0.88, 1.0)}
    m = {k: {n: mean(res, res[n], window(res, *w)) for n in
             ("motor.plate.beta.u", "line.p", "drum.w", "eff.tau", "cvalve.Q_PA",
              "cvalve.Q_AT", "motor.bleed_1.Q")} for k, w in phases.items()}
    assert m["stop"]["motor.plate.beta.u"] == pytest.approx(beta_stop, abs=2e-3)
    assert m["stop"]["line.p"] > 50e5 + 1 / K           # the controller is saturated
    assert m["step"]["motor.plate.beta.u"] < beta_stop - math.radians(3)      # swivelled in
    assert m["load"]["motor.plate.beta.u"] > m["step"]["motor.plate.beta.u"] + math.radians(1)
    for k in ("step", "load"):
        assert abs(m[k]["line.p"] - 200e5) < 1 / K, (k, m[k]["line.p"])
    # the final steady state: plate at rest, drum torque balance, servo chamber 1 balance
    i = window(res, *phases["load"])
    assert np.abs(np.diff(beta[i]) / np.diff(res.t[i])).max() < 0.2          # rad/s
    w = m["load"]["drum.w"]
    T_load = 60.0 * math.tanh(w / 1.0) + 1.0 * w + 30.0      # Coulomb + viscous + step
    assert -m["load"]["eff.tau"] == pytest.approx(T_load, rel=0.01)
    q_in = m["load"]["cvalve.Q_PA"] - m["load"]["cvalve.Q_AT"]          # valve -> X1
    assert q_in == pytest.approx(m["load"]["motor.bleed_1.Q"], rel=0.1)   # X1 -> case
    # the stop phase: the torque balance as well (the pressure set by the load)
    w = m["stop"]["drum.w"]
    assert -m["stop"]["eff.tau"] == pytest.approx(60.0 * math.tanh(w) + w, rel=0.01)
    assert p.max() < 350e5


def test_motor_speed_from_flow_and_displacement_within_the_leakages(mc_run):
    """Pressure-controlled steady state: the motor passes TIMING V_g(beta) n (the kidneys'
    dead bands) at inlet density, so its speed is the inflow times its volumetric efficiency
    over the displacement: n = Q_B eta_v / (TIMING V_g), where 1 - eta_v is bounded by the
    losses the unit computes - the oil's compression at inlet pressure, the compression
    loss of the dead volumes, the valve-plate carry-over (chamber pressure extremes) and
    the leakage (case drain, an upper bound: it also carries the servo bleeds, fed from X1
    and X2)."""
    model, res = mc_run
    i = window(res, 0.88, 1.0)
    beta = mean(res, res["motor.plate.beta.u"], i)
    V = geometric_displacement(7, 0.020, 0.0328, beta) / (2 * math.pi)
    n = mean(res, res["drum.w"], i)
    Q_disp = TIMING * V * n
    Q_B = mean(res, res["motor.meter_B.Q"], i)
    Q_case = mean(res, res["motor.meter_case.Q"], i)
    p = mean(res, res["line.p"], i)
    comp = compression_loss(p - 1e5, 2 * math.pi * V)
    carry = throttling_bound(res, i, "motor.chambers.p", p, 1e5, 2 * math.pi * V)
    # intake (mass / rho0) = the passed volume at inlet density (rho_HP / rho0 - 1 <= p / B
    # with B >= 1.5 GPa for the mineral oil) + compression and carry-over + HP leakage
    assert Q_B > Q_disp * (1 - 2e-3)
    assert Q_B < Q_disp * (1 + p / 1.5e9 + comp + carry + 2e-3) + Q_case
    assert 0.8 < Q_disp / Q_B < 1.0


# ----------------------------------------------------------------------------- cylinder
CYL = NETLISTS / "fullunit_cylinder_drive.yaml"


def test_cylinder_speed_stop_and_relief_with_the_full_pump():
    """SH11C-like pump on an induction motor: during the stroke the rod speed is the
    delivered flow (theoretical flow - the pump's computed case drain) over the cap area;
    at rest on the stop the penetration is the net rod force / contact stiffness, and the
    relief valve takes the whole delivered flow."""
    model = build(load_netlist(CYL, overrides={"parameters.stroke": "0.06 m"}))
    res = simulate(model, t_end=0.6, n_out=1201, rtol=1e-6, atol=1e-6)
    A_A = math.pi / 4 * 0.04 ** 2
    V_g = geometric_displacement(7, 0.0115, 0.0189, math.radians(25))
    assert V_g == pytest.approx(11.62e-6, rel=2e-3)
    x = res["mass.x"]
    w = res["pump.shaft.flange.w"]
    i = window(res, 0.15, 0.15 + 4 * 2 * math.pi / w[window(res, 0.15, 0.2)].mean())
    assert x[i].max() < 0.06                              # still extending
    v = mean(res, res["mass.v"], i)
    n = mean(res, w, i) / (2 * math.pi)
    Q_case = mean(res, res["pump.meter_case.Q"], i)
    p = mean(res, res["cyl.p_A"], i)
    oil = Oil(model)
    Q_th = V_g * n * oil.rho(1e5) / oil.rho0               # swept, at suction density
    assert 0 < Q_case < 0.05 * Q_th
    Q_id = Q_th * (TIMING - compression_loss(p - 1e5, V_g, 1.0e-6))
    carry = throttling_bound(res, i, "pump.chambers.p", p, 1e5, V_g, 1.0e-6)
    # delivered mass / rho0 = the cap chamber's volume flow at rho(p_A) / rho0
    Q_cyl = v * A_A * oil.rho(p) / oil.rho0
    assert (Q_id * (1 - carry) - Q_case) * (1 - 2e-3) < Q_cyl < (Q_id - Q_case) * (1 + 2e-3)
    # on the stop
    j = window(res, 0.5, 0.6)
    A_B = A_A - math.pi / 4 * 0.025 ** 2
    F = mean(res, res["cyl.p_A"] * A_A - res["cyl.p_B"] * A_B - 1e5 * (A_A - A_B) - 2000.0, j)
    assert mean(res, x, j) - 0.06 == pytest.approx(F / 1e8, rel=1e-2)
    assert mean(res, res["relief.Q"], j) == pytest.approx(mean(res, res["eff.Q"], j), rel=5e-3)
    assert mean(res, res["cyl.p_A"], j) > 120e5
