"""The solver layer's interval integrator (solver/interval.py): consistent initialisation,
restart policy, the ODE-alone reduction, a worker's deserialized DAE, events on a DAE."""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import hydrospice.library  # noqa: F401
from hydrospice.components import Component, Param, Var
from hydrospice.ports.errors import SolverError
from hydrospice.solver import Circuit, build, simulate
from hydrospice.solver.interval import Z_TOL, AlgebraicNewton, Dae, IntervalIntegrator

S = {"rtol": 1e-10, "atol": 1e-10}


class CubicLag(Component, type_name="test.CubicLag"):
    """x' = -k x + c y with y + y^3 = x (nonlinear: kept as an algebraic unknown); the
    event doubles x when y falls through 0.5."""
    k = Param("1/s", 1.0, "")
    c = Param("1/s", 0.1, "")
    x = Var("1", 2.0)
    y = Var("1", 1.0)

    def equations(self, m):
        m.eq(m.der(self.x), -self.k * self.x + self.c * self.y)
        m.eq(self.y + self.y ** 3, self.x)
        m.when("drop", self.y - 0.5, reinit={self.x: 2.0 * self.x}, direction=-1)


class CubicOut(Component, type_name="test.CubicOut"):
    """x' = -k x, y + y^3 = x: the ODE never sees the algebraic unknown y."""
    k = Param("1/s", 1.0, "")
    x = Var("1", 2.0)
    y = Var("1", 1.0)

    def equations(self, m):
        m.eq(m.der(self.x), -self.k * self.x)
        m.eq(self.y + self.y ** 3, self.x)


def _model(kind="test.CubicLag"):
    circ = Circuit("cubic")
    circ.add("u", kind)
    m = build(circ)
    assert len(m.x) == 1 and len(m.z) == 1        # the cubic stays implicit: a DAE
    return circ, m


def _y_of(x):
    r = np.roots([1, 0, 1, -x])
    return float(r[np.argmin(np.abs(r.imag))].real)


def test_events_on_a_dae_restart_from_consistent_algebraic_values():
    """Each restart after an event (x doubled, y from before the event) is made consistent
    by Newton: the event times agree with scipy on the reduced ODE x' = -x + 0.1 y(x)."""
    circ, _ = _model()
    res = simulate(circ, t_end=3.0, n_out=31, **S)
    t_ev = [t for t, n in res.stats["events"]]

    def f(t, s):
        return [-s[0] + 0.1 * _y_of(s[0])]

    def ev(t, s):
        return _y_of(s[0]) - 0.5
    ev.terminal, ev.direction = True, -1
    t, x0, ref = 0.0, 2.0, []
    while True:
        sol = solve_ivp(f, (t, 3.0), [x0], events=ev, rtol=1e-12, atol=1e-12)
        if not sol.t_events[0].size:
            break
        t, x0 = float(sol.t_events[0][0]), 2 * float(sol.y_events[0][0][0])
        ref.append(t)
    assert len(t_ev) == len(ref) == 3
    assert t_ev == pytest.approx(ref, rel=1e-8)
    y, x = res["u.y"], res["u.x"]
    assert np.max(np.abs(y + y ** 3 - x)) < 1e-8


def test_consistent_initialisation_and_restart_without_idacalcic():
    """Newton from a poor guess reaches round-off; an integrator without IDACalcIC starts
    from Newton's values (``z_start``) and agrees with one that starts through it."""
    _, m = _model()
    p = m.param_values
    xs = np.array(m.x0(p)).ravel()
    newton = AlgebraicNewton(m)
    z, r, ok = newton.consistent(0.0, xs, np.array([3.0]), p)
    assert ok and r <= 1e-12
    assert float(z[0] * m.z_nom[0]) == pytest.approx(_y_of(2.0), rel=1e-12)
    z2, r2, _ = newton.consistent(0.0, xs, z, p)          # already consistent: kept
    assert r2 <= r
    tau = np.linspace(0, 1, 11)[1:]
    a = IntervalIntegrator(m, S, tau, calc_ic=False)
    b = IntervalIntegrator(m, S, tau, calc_ic=True)
    Xa, Za, _ = a.run(0.0, 0.5, xs, np.array([3.0]), p)
    Xb, Zb, _ = b.run(0.0, 0.5, xs, np.array([3.0]), p)
    assert newton.residual(a.z_start, np.concatenate([xs, p, [0.0]])) <= Z_TOL
    assert np.allclose(Xa, Xb, rtol=1e-8) and np.allclose(Za, Zb, rtol=1e-8)


def test_ode_alone_reduction_integrates_the_states_alone_and_is_checked():
    """The ODE does not see y: the states go alone (CVODES, no algebraic values) with the
    same x(t) as the whole DAE; where it does, the reduction is refused."""
    _, m = _model("test.CubicOut")
    p = m.param_values
    xs = np.array(m.x0(p)).ravel()
    z0 = np.array(m.z0(p)).ravel()
    tau = np.linspace(0, 1, 5)[1:]
    full = IntervalIntegrator(m, S, tau)
    alone = IntervalIntegrator(m, S, tau, ode_alone=[])
    assert alone.solver == "cvodes" and full.solver == "idas"
    Xf, Zf, _ = full.run(0.0, 1.0, xs, z0, p)
    Xa, Za, _ = alone.run(0.0, 1.0, xs, z0, p)
    assert Za.shape == (0, 4) and Zf.shape == (1, 4)
    assert np.allclose(Xa, Xf, rtol=1e-8)
    assert Xa[0, -1] * m.x_nom[0] == pytest.approx(2.0 * np.exp(-1.0), rel=1e-8)
    _, m1 = _model()
    with pytest.raises(SolverError, match="cannot be integrated alone"):
        IntervalIntegrator(m1, S, tau, ode_alone=[])


def test_a_workers_deserialized_dae_integrates_like_the_model():
    """What a calibration worker receives (the DAE as a serialized function) integrates to
    the same numbers as the assembled model."""
    _, m = _model()
    F = ca.Function("dae", [m.t, m.xs, m.zs, m.p], [m.ode, m.alg, m.quad])
    d = Dae.from_function(ca.Function.deserialize(F.serialize()), len(m.x), len(m.z),
                          m.p.numel(), m.quad_names, "worker")
    p = m.param_values
    xs = np.array(m.x0(p)).ravel()
    z0 = np.array(m.z0(p)).ravel()
    tau = np.linspace(0, 1, 5)[1:]
    Xm, Zm, _ = IntervalIntegrator(m, S, tau).run(0.0, 1.0, xs, z0, p)
    Xd, Zd, _ = IntervalIntegrator(d, S, tau).run(0.0, 1.0, xs, z0, p)
    assert np.allclose(Xd, Xm, rtol=1e-12, atol=0) and np.allclose(Zd, Zm, rtol=1e-12, atol=0)
