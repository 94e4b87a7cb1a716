"""Solver: cross-check with scipy's BDF, convergence order, linear analysis, failures."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import hydrospice.library  # noqa: F401
from hydrospice.ports.errors import HydrospiceError
from hydrospice.solver import Circuit, build, simulate
from hydrospice.solver.linear import frequency_response, linearise


def laminar_charge(A="0.05 mm^2"):
    """Volume charged through a small orifice; oil with huge B so density is ~constant."""
    c = Circuit("laminar")
    c.add("fluid", "fluid.ConstantOil", B="1.5e9 Pa", mu0="0.5 Pa*s", rho0="850 kg/m^3")
    c.add("src", "hydraulic.PressureSource", p="10 bar")
    c.add("orf", "hydraulic.Orifice", A=A)
    c.add("vol", "hydraulic.Volume", V="0.1 L")
    c.connect("src.a", "orf.a")
    c.connect("orf.b", "vol.a")
    return c


def rhs_numpy(t, y, A=0.05e-6, V=1e-4, rho0=850.0, B=1.5e9, mu=0.5, ps=1e6, Cq=0.7, lc=1000.0):
    """The same equations written by hand in numpy (Eq. 1-3), for scipy's BDF."""
    p = y[0]
    dp = ps - p
    rho_u = rho0 * np.exp((ps if dp >= 0 else p) / B)
    nu = mu / rho_u
    dh = np.sqrt(4 * A / np.pi)
    s = np.sqrt(2 * abs(dp) / rho_u)
    m = rho_u * Cq * np.tanh(2 * dh * s / (nu * lc)) * A * s * np.sign(dp)
    rho = rho0 * np.exp(p / B)
    return [m * B / (rho * V)]


def test_against_scipy_bdf():
    res = simulate(laminar_charge(), t_end=3.0, n_out=31, rtol=1e-9, atol=1e-9)
    ref = solve_ivp(rhs_numpy, (0, 3.0), [1e5], method="BDF", rtol=1e-10, atol=1e-6,
                    t_eval=res.t)
    assert np.allclose(res["vol.p"], ref.y[0], rtol=1e-6, atol=1.0)


def test_bdf_error_against_exact_solution_falls_with_tolerance():
    """Linear oscillator with known solution x = cos(w t), v = -w sin(w t): the global error of
    the variable-order BDF falls in proportion to the tolerance (slope ~1 in log-log), and is
    within a small factor of the tolerance."""
    from hydrospice.components import Component, Param, Var

    class Osc(Component, type_name="test.Oscillator"):
        """x'' = -w^2 x."""
        w = Param("1/s", 2 * np.pi, "")
        x = Var("1", 1.0)
        v = Var("1", 0.0)

        def equations(self, m):
            m.eq(m.der(self.x), self.v)
            m.eq(m.der(self.v), -self.w ** 2 * self.x)

    c = Circuit("osc")
    c.add("o", "test.Oscillator")
    m = build(c)
    errs, tols = [], [1e-4, 1e-6, 1e-8, 1e-10]
    for tol in tols:
        r = simulate(m, t_end=2.0, n_out=201, rtol=tol, atol=tol)
        exact = np.cos(2 * np.pi * r.t)
        errs.append(np.max(np.abs(r["o.x"] - exact)))
    slope = np.polyfit(np.log10(tols), np.log10(errs), 1)[0]
    assert all(a > b for a, b in zip(errs, errs[1:]))
    assert 0.7 < slope < 1.3, (errs, slope)
    assert errs[-1] < 1e-7


def test_linear_analysis_time_constant():
    """Laminar orifice + volume: one real eigenvalue -1/tau, tau = V/(B G) with G the
    linearised mass-flow conductance d m/d dp divided by rho; and |H| of a first-order lag."""
    c = laminar_charge()
    m = build(c)
    res = simulate(m, t_end=5.0, n_out=11)
    x = np.array([res["vol.p"][-1]])
    lin = linearise(m, 5.0, x)
    # conductance in the laminar limit: m = 2 Cq A a dp with a = 2 d_h/(nu lambda_crit)
    A, rho0, B, mu, V, Cq, lc = 0.05e-6, 850.0, 1.5e9, 0.5, 1e-4, 0.7, 1000.0
    p = x[0]
    rho = rho0 * np.exp(p / B)
    dh = np.sqrt(4 * A / np.pi)
    a = 2 * dh / (mu / rho * lc)
    G = 2 * Cq * A * a / rho                     # volumetric conductance m^3/(s Pa)
    tau = V / (B * G)
    assert lin.eigenvalues.real[0] == pytest.approx(-1 / tau, rel=1e-3)
    H = frequency_response(m, "src.p", "vol.p", [0.0, 1 / (2 * np.pi * tau)], 5.0, x)
    assert abs(H[0]) == pytest.approx(1.0, rel=1e-3)
    assert abs(H[1]) == pytest.approx(1 / np.sqrt(2), rel=1e-3)


def test_negative_volume_is_a_clear_error():
    c = Circuit()
    with pytest.raises(HydrospiceError, match=r"vol\.V.*below the minimum"):
        c.add("vol", "hydraulic.Volume", V="-1 L")


def test_failure_names_time_step_and_variable():
    from hydrospice.components import Component, Var

    class Blow(Component, type_name="test.BlowUp"):
        """x' = x^2: finite escape time at t = 1/x0."""
        x = Var("1", 1.0)

        def equations(self, m):
            m.eq(m.der(self.x), self.x ** 2)

    c = Circuit("blow")
    c.add("b", "test.BlowUp")
    with pytest.raises(HydrospiceError) as e:
        simulate(c, t_end=2.0, n_out=5)
    msg = str(e.value)
    assert "at t = 0.99" in msg and "step size" in msg and "b.x" in msg and "component b" in msg


def test_flow_into_closed_volume_stops_with_clear_message(tmp_path):
    c = Circuit("trapped")
    c.add("q", "hydraulic.FlowSource", Q="10 L/min")
    c.add("vol", "hydraulic.Volume", V="0.1 L")
    c.connect("q.a", "vol.a")
    with pytest.raises(HydrospiceError, match=r"vol\.p = .* outside its plausible range"):
        simulate(c, t_end=60.0, n_out=61)


def test_steady_state_start_reports_what_it_solved():
    """Steady start of the charge circuit: the volume starts at the source pressure."""
    res = simulate(laminar_charge(), t_end=0.1, n_out=3, init="steady")
    assert res["vol.p"][0] == pytest.approx(1e6, rel=1e-9)
    assert "solved 1: vol.p" in res.stats["init"]


def test_event_bouncing_ball_restitution():
    """A ball dropped from h0 bounces with restitution e: the first impact is at
    t1 = sqrt(2 h0 / g), the second at t1 + 2 e v1 / g (analytic)."""
    from hydrospice.components import Component, Param, Var

    class Ball(Component, type_name="test.Ball"):
        """Free fall with an impact event that reverses the velocity (restitution e)."""
        h0 = Param("m", 1.0, "")
        e = Param("1", 0.8, "")
        x = Var("m", "h0")
        v = Var("m/s", 0.0)

        def equations(self, m):
            m.eq(m.der(self.x), self.v)
            m.eq(m.der(self.v), -9.81)
            m.when("impact", self.x, reinit={self.v: -self.e * self.v}, direction=-1)

    c = Circuit("ball")
    c.add("b", "test.Ball")
    res = simulate(c, t_end=1.5, n_out=151, rtol=1e-10, atol=1e-10)
    t_ev = [t for t, n in res.stats["events"]]
    g, h0, e = 9.81, 1.0, 0.8
    t1 = np.sqrt(2 * h0 / g)
    t2 = t1 + 2 * e * g * t1 / g
    assert t_ev[0] == pytest.approx(t1, rel=1e-7)
    assert t_ev[1] == pytest.approx(t2, rel=1e-6)
    assert res["b.x"].min() > -1e-6


def test_event_hysteresis_switch():
    """A thermostat-like hysteresis: a discrete state toggles at two thresholds."""
    from hydrospice.components import Component, Var

    class Relay(Component, type_name="test.Relay"):
        """x' = +1 while on, -1 while off; switches off at x = 1, on at x = 0."""
        x = Var("1", 0.5)

        def equations(self, m):
            on = m.discrete("on", 1.0)
            m.eq(m.der(self.x), 2 * on - 1)
            m.when("off", self.x - 1, updates={on: 0.0}, direction=+1)
            m.when("on", self.x, updates={on: 1.0}, direction=-1)

    res = simulate(_relay_circuit(), t_end=3.5, n_out=351)
    names = [n for _, n in res.stats["events"]]
    times = [t for t, _ in res.stats["events"]]
    assert names[:3] == ["r.off", "r.on", "r.off"]
    assert times[:3] == pytest.approx([0.5, 1.5, 2.5], abs=1e-8)
    assert res["r.x"].max() <= 1 + 1e-6 and res["r.x"].min() >= -1e-6


def _relay_circuit():
    c = Circuit("relay")
    c.add("r", "test.Relay")
    return c


@pytest.mark.parametrize("how", ["start", "parameter"])
def test_conflicting_fixed_starts_are_reported(how):
    """Two volumes on one node with different initial pressures: netlist starts clash when
    the alias elimination merges them (build), component defaults (p0) at initialisation."""
    c = Circuit("j")
    c.add("src", "hydraulic.PressureSource", p="100 bar")
    c.add("orf", "hydraulic.Orifice", A="1 mm^2")
    if how == "start":
        c.add("v1", "hydraulic.Volume", V="0.3 L", start={"p": "1 bar"})
        c.add("v2", "hydraulic.Volume", V="0.7 L", start={"p": "50 bar"})
        pattern = r"conflicting start values .*v.\.p = .* and v.\.p = "
    else:
        c.add("v1", "hydraulic.Volume", V="0.3 L", p0="1 bar")
        c.add("v2", "hydraulic.Volume", V="0.7 L", p0="50 bar")
        pattern = r"inconsistent initial values \(v.\.p is fixed"
    c.connect("src.a", "orf.a")
    c.connect("orf.b", "v1.a", "v2.a")
    with pytest.raises(HydrospiceError, match=pattern):
        simulate(c, t_end=0.01, n_out=3)


def test_model_without_states_is_solved_at_output_times():
    """Source -> orifice -> tank: no state; the flow is the orifice law at each time."""
    c = Circuit("static")
    c.add("fluid", "fluid.ConstantOil", B="1e30 Pa")
    c.add("src", "hydraulic.PressureSource", p="11 bar")
    c.add("orf", "hydraulic.Orifice", A="1 mm^2")
    c.add("tank", "hydraulic.Tank", p="1 bar")
    c.connect("src.a", "orf.a")
    c.connect("orf.b", "tank.a")
    res = simulate(c, t_end=1.0, n_out=3)
    rho, dp, A = 850.0, 10e5, 1e-6
    s = np.sqrt(2 * dp / rho)
    lam = np.sqrt(4 * A / np.pi) * s / (0.03 / rho)      # flow number, Eq. 3
    m_eq3 = rho * 0.7 * np.tanh(2 * lam / 1000) * A * s
    assert np.allclose(res["orf.a.m"], m_eq3, rtol=1e-9)


def test_results_saved_with_units_in_three_formats(tmp_path):
    import pandas as pd
    import xarray as xr
    res = simulate(laminar_charge(), t_end=0.1, n_out=11)
    for ext in ("csv", "parquet", "nc"):
        res.save(tmp_path / f"r.{ext}")
    df = pd.read_csv(tmp_path / "r.csv")
    assert np.allclose(df["vol.p [Pa]"], res["vol.p"])
    assert np.allclose(pd.read_parquet(tmp_path / "r.parquet")["vol.p [Pa]"], res["vol.p"])
    ds = xr.open_dataset(tmp_path / "r.nc", engine="scipy")
    assert ds["vol.p"].attrs["units"] == "Pa" and np.allclose(ds["vol.p"], res["vol.p"])
    assert not list(tmp_path.glob("*.part"))
