"""Periodic steady state: converges, is independent of the start, conserves mass."""
from pathlib import Path

import numpy as np
import pytest

import hydrospice.library  # noqa: F401
from hydrospice.analysis.periodic import PeriodicRunner
from hydrospice.solver import build
from hydrospice.solver.netlist import load_netlist

NET = Path(__file__).resolve().parent.parent / "netlists"
OUT = ["unit.meter_A.mass", "unit.meter_B.mass", "unit.meter_case.mass"]


@pytest.fixture(scope="module")
def runner():
    m = build(load_netlist(NET / "b1_bent_axis_fluid.yaml"))
    return PeriodicRunner(m, n_per_period=72)


def test_periodic_state_independent_of_start_and_mass_conserving(runner):
    m = runner.model
    T = 60 / 1000.0
    a = runner.run(T, OUT, tol=1e-6)
    # a different start: every state scaled (pressures start 30 % higher / lower)
    xs0 = np.array(m.x0(m.param_values)).ravel() * 1.3
    b = runner.run(T, OUT, xs0=xs0, tol=1e-6)
    assert a.converged and b.converged
    for o in OUT:
        assert b.averages[o] == pytest.approx(a.averages[o], rel=1e-5)
    inflow = a.averages["unit.meter_B.mass"]
    out = -a.averages["unit.meter_A.mass"] + a.averages["unit.meter_case.mass"]
    assert out == pytest.approx(inflow, rel=1e-5)


def test_unconverged_point_is_marked(runner):
    r = runner.run(60 / 1000.0, OUT, tol=1e-12, max_periods=3)
    assert not r.converged and r.periods == 3


def test_compiled_integrator_cache_compiles_once_and_survives_a_damaged_file(tmp_path,
                                                                          monkeypatch):
    """make_integrator: a miss compiles and stores, a hit loads the same integrator (same
    numbers), a damaged cache file is compiled again, not loaded."""
    import shutil
    import casadi as ca
    from hydrospice.solver import integrate as I
    if not shutil.which("gcc"):
        pytest.skip("no C compiler")
    monkeypatch.setenv("HYDROSPICE_CACHE", str(tmp_path))
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p")
    dae = {"x": x, "p": p, "ode": ca.vertcat(x[1], -p * x[0])}     # harmonic oscillator
    opts = I._opts({"jit": True, "rtol": 1e-10, "atol": 1e-10}, None)
    tout = [np.pi / 2, np.pi]
    I.CACHE_LOG.clear()
    a = I.make_integrator("Fosc", "cvodes", dae, 0.0, tout, opts)
    b = I.make_integrator("Fosc", "cvodes", dae, 0.0, tout, opts)
    assert I.CACHE_LOG == ["compiled", "loaded"]
    ra, rb = a(x0=[1, 0], p=1.0), b(x0=[1, 0], p=1.0)
    assert np.allclose(np.array(ra["xf"]), np.array(rb["xf"]), rtol=0, atol=1e-14)
    assert np.array(ra["xf"])[0, 1] == pytest.approx(-1.0, abs=1e-7)     # cos(pi)
    files = list(tmp_path.glob("Fosc-*.casadi"))
    assert len(files) == 1
    # another model structure is another entry
    dae2 = dict(dae, ode=ca.vertcat(x[1], -p * x[0] - 0.1 * x[1]))
    I.make_integrator("Fosc", "cvodes", dae2, 0.0, tout, opts)
    assert len(list(tmp_path.glob("Fosc-*.casadi"))) == 2
    files[0].write_bytes(b"damaged")
    I.CACHE_LOG.clear()
    c = I.make_integrator("Fosc", "cvodes", dae, 0.0, tout, opts)
    assert I.CACHE_LOG == ["compiled"]
    assert np.allclose(np.array(c(x0=[1, 0], p=1.0)["xf"]), np.array(ra["xf"]), atol=1e-14)


def test_full_unit_part_displacement_high_pressure_restarts_and_mass_balance():
    """The full hydro-mechanical SH7V55-like motor at 25 % displacement and 225 bar: every
    restart of a period used to fail in IDACalcIC's line search. It converges now, from two
    different starts to the same cycle means, and the periodic state closes the unit's mass
    balance (inflow at B = outflow at A + drain)."""
    from hydrospice.analysis.maps import Point, Rig, load_map_spec
    spec = load_map_spec(NET / "sh7v55_motor_rig_map.yaml", overrides={"simulation.jit": "false"})
    spec.map["periodic"] = dict(spec.map["periodic"], jit=False)
    rig = Rig(spec)
    pt = Point(1000, 225, 0.25)
    a, p = rig.run_periodic(pt)
    assert a.converged and a.periods < 10
    m = rig.model
    x0 = np.array(m.x0(p)).ravel()
    # another start: every pressure 20 % low (the shaft angle kept: the same phase)
    names = [m.flat.table.vars[v].name for v in m.x]
    b, _ = rig.run_periodic(pt, xs0=x0 * np.array([1.0 if n.endswith(".phi") else 0.8
                                                   for n in names]))
    assert b.converged
    sc = rig.scales(pt, p)
    for o, v in a.averages.items():
        assert abs(b.averages[o] - v) <= 1e-5 * max(abs(v), sc[o]), o     # the tolerance
    q_in = a.averages["unit.meter_B.mass"]
    q_out = -a.averages["unit.meter_A.mass"] + a.averages["unit.meter_case.mass"]
    assert q_out == pytest.approx(q_in, rel=1e-5)


def test_settle_keeps_means_traces_and_phase(runner):
    """A settle fraction before the counted periods: the same cycle means (to the tolerance)
    and the same traces on the same phase as without it, and the end state at t0 + k T, so a
    warm start from it is on the phase a run without settle would give."""
    m = runner.model
    T = 60 / 1000.0
    out = OUT + ["unit.chambers.M_kin"]
    p1 = m.params({"dyno.w0": 1500 * np.pi / 30})
    warm = runner.run(60 / 1500.0, out, p=p1, tol=1e-6)      # a neighbour's periodic state
    a = runner.run(T, out, xs0=warm.xs_end, tol=1e-6)
    b = runner.run(T, out, xs0=warm.xs_end, tol=1e-6, settle=0.15)
    assert a.converged and b.converged and b.settle == pytest.approx(11 / 72)
    for o in out:
        assert b.averages[o] == pytest.approx(a.averages[o], rel=1e-5)
    ya, yb = a.values["unit.chambers.M_kin"], b.values["unit.chambers.M_kin"]
    assert np.max(np.abs(yb - ya)) < 1e-4 * np.max(np.abs(ya))
    assert b.t_end == pytest.approx(b.periods * T, rel=1e-12)
    assert b.t[0] == pytest.approx(b.t_end - T, rel=1e-12)
    # the end states: the same phase (the shaft angle modulo a revolution; the other
    # states equal to the tolerance of the periodic state)
    ang = np.array([m.flat.table.vars[v].name.endswith(".phi") for v in m.x])
    assert ang.sum() == 1
    da = (b.xs_end[ang] - a.xs_end[ang]) * m.x_nom[ang]
    assert np.allclose(np.remainder(da + np.pi, 2 * np.pi) - np.pi, 0.0, atol=1e-9)
    assert np.allclose(b.xs_end[~ang], a.xs_end[~ang], rtol=1e-4, atol=1e-6)
