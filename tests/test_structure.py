"""Structural analysis on small hand-made systems with known answers.

Each system is written directly as SX residuals over a hand-filled ``SymbolTable`` and given
to ``solver.structure.analyse`` (or to its parts), so the answers can be checked by hand:
matching sizes, the Dulmage-Mendelsohn split of a bad system, the differentiations Pantelides
must find for the Cartesian pendulum, the dummy derivatives and states, BLT order and loops,
alias counting. The pendulum is then integrated through the whole pipeline.
"""
import casadi as ca
import numpy as np
import pytest
from scipy.special import ellipk

import hydrospice.library  # noqa: F401
from hydrospice.components import Component, Param, SymbolTable, Var
from hydrospice.ports.errors import StructureError
from hydrospice.solver import Circuit, build, simulate
from hydrospice.solver.matching import max_matching
from hydrospice.solver.structure import analyse, dulmage_mendelsohn, eliminate_aliases


def system(*var_specs):
    """A table with scalar variables given as names or (name, start)."""
    tab = SymbolTable()
    syms = []
    for spec in var_specs:
        name, start = (spec, 0.0) if isinstance(spec, str) else spec
        syms.append(tab.new_var(name, "s", "1", start=start, fixed=True, kind="var"))
    return tab, syms


def run(tab, eqs, kinds=None):
    """analyse() with equations given as {name: residual}."""
    names = [f"s.{k}" for k in eqs]
    exprs = list(eqs.values())
    kinds = kinds or ["component"] * len(exprs)
    return analyse(tab, exprs, names, ["s"] * len(exprs), kinds)


def names_of(st, vs):
    return sorted(st.table.vars[v].name for v in vs)


# ----------------------------------------------------------------------------- matching
def test_maximum_matching_sizes():
    # e0: {a}, e1: {a}, e2: {a, b}, e3: {c, d}: vertex cover {a, e2, e3} -> at most 3
    inc = [{0}, {0}, {0, 1}, {2, 3}]
    assert len(max_matching(4, [0, 1, 2, 3], inc)) == 3
    # greedy would take e0-a and strand e1; an augmenting path gives the perfect matching
    inc = [{0, 1}, {0}]
    m = max_matching(2, [0, 1], inc)
    assert m == {0: 1, 1: 0}
    # a 5x5 "staircase" (lower bidiagonal): perfect matching on the diagonal
    inc = [{0}] + [{k - 1, k} for k in range(1, 5)]
    m = max_matching(5, list(range(5)), inc)
    assert m == {k: k for k in range(5)}


# ----------------------------------------------------------------------------- DM
def test_dm_split_names_the_over_and_under_determined_parts():
    tab, (a, b, c, d) = system("a", "b", "c", "d")
    eqs = {"e1": a - 1, "e2": a + b - 2, "e3": b - 3,     # 3 equations in a, b
           "e4": c + d - 1}                               # 1 equation in c, d
    with pytest.raises(StructureError) as exc:
        run(tab, eqs)
    err = exc.value
    msg = str(err)
    assert "under-determined by 1" in msg and "over-determined by 1" in msg
    # DM: the over-determined part is exactly e1..e3 (any one of them is 'the' surplus one),
    # the under-determined part exactly c, d (either is 'the' free unknown)
    assert err.over_eqs == ["s.e1", "s.e2", "s.e3"]
    assert err.under_vars == ["c", "d"]
    assert len(err.surplus) == 1 and err.surplus[0] in err.over_eqs
    assert len(err.free) == 1 and err.free[0] in err.under_vars
    assert f"surplus equations {err.surplus[0]};" in msg
    assert f"free unknowns {err.free[0]};" in msg
    assert "over-determined part involves s.e1, s.e2, s.e3" in msg
    assert "under-determined part involves c, d" in msg


def test_dm_unique_surplus_and_free_are_named_exactly():
    # e3 has no unknown at all (0 = 1: a contradiction), w and z appear nowhere:
    # the surplus equation and the free unknowns are unique
    tab, (x, y, w, z) = system("x", "y", "w", "z")
    eqs = {"e1": x + y - 1, "e2": x - y, "e3": ca.SX(1.0)}
    with pytest.raises(StructureError) as exc:
        run(tab, eqs)
    err = exc.value
    msg = str(err)
    assert "under-determined by 2: free unknowns w, z;" in msg
    assert "over-determined by 1: surplus equations s.e3;" in msg
    assert err.surplus == ["s.e3"] and err.over_eqs == ["s.e3"]
    assert sorted(err.free) == ["w", "z"]


def test_dm_function_directly():
    # rows e0..e3 over columns 0..3: e0 {0}, e1 {0}, e2 {1, 2}, e3 {1, 2, 3}
    inc = [{0}, {0}, {1, 2}, {1, 2, 3}]
    m = max_matching(4, [0, 1, 2, 3], inc)
    over_e, over_v, under_e, under_v = dulmage_mendelsohn(4, [0, 1, 2, 3], inc, m)
    assert over_e == {0, 1} and over_v == {0}
    assert under_v == {1, 2, 3} and under_e == {2, 3}


# ----------------------------------------------------------------------------- Pantelides
def pendulum_table(first_order=True, theta0=0.3, L=1.0, g=9.81, mass=1.0):
    tab = SymbolTable()
    x0, y0 = L * np.sin(theta0), -L * np.cos(theta0)
    x = tab.new_var("x", "pend", "m", start=x0, fixed=True)
    y = tab.new_var("y", "pend", "m", start=y0, fixed=True)
    lam = tab.new_var("lam", "pend", "N/m", start=mass * g * np.cos(theta0) / L)
    if first_order:
        u = tab.new_var("u", "pend", "m/s", fixed=True)
        v = tab.new_var("v", "pend", "m/s", fixed=True)
        eqs = {"kin_x": tab.der(x) - u, "kin_y": tab.der(y) - v,
               "force_x": mass * tab.der(u) + lam * x,
               "force_y": mass * tab.der(v) + lam * y + mass * g,
               "length": x ** 2 + y ** 2 - L ** 2}
    else:
        eqs = {"force_x": mass * tab.der(tab.der(x)) + lam * x,
               "force_y": mass * tab.der(tab.der(y)) + lam * y + mass * g,
               "length": x ** 2 + y ** 2 - L ** 2}
    return tab, eqs


def differentiations(st):
    """{original equation: how often Pantelides differentiated it}."""
    out = {}
    for nm in st.eq_names:
        k = 0
        while nm.startswith("der("):
            nm, k = nm[4:-1], k + 1
        out[nm] = max(out.get(nm, 0), k)
    return out


def test_pendulum_first_order_pantelides_count():
    """Pantelides (1988), Mattsson-Soederlind (1993): in x' = u, y' = v, m u' = -lam x,
    m v' = -lam y - m g, x^2 + y^2 = L^2 the constraint is differentiated twice and the two
    kinematic equations once; the force (momentum) equations are not differentiated (they
    already contain the highest derivatives u', v' and lam). Structural index 3."""
    tab, eqs = pendulum_table(first_order=True)
    st = run(tab, eqs)
    assert differentiations(st) == {"s.kin_x": 1, "s.kin_y": 1, "s.force_x": 0,
                                    "s.force_y": 0, "s.length": 2}
    assert len(st.eqs) == 5 + 4
    assert max(st.eq_order) + 1 == 3          # differentiation index of the pendulum
    # one dummy derivative per differentiated equation; 6 derivatives - 4 dummies = 2 states
    assert len(st.dummies) == 4
    # near the bottom (x small, y ~ -L) the well-conditioned choice keeps x, u as states
    # and makes y, der(y), v and the second derivatives algebraic
    assert names_of(st, st.states) == ["u", "x"]
    assert names_of(st, st.dummies) == ["der(der(x))", "der(der(y))", "der(v)", "der(y)"]
    assert any("index reduction (Pantelides): 4 equations differentiated" in r
               for r in st.report)


def test_pendulum_second_order_pantelides_count():
    """With x'' written directly only the constraint is differentiated (twice)."""
    tab, eqs = pendulum_table(first_order=False)
    st = run(tab, eqs)
    assert differentiations(st) == {"s.force_x": 0, "s.force_y": 0, "s.length": 2}
    assert len(st.dummies) == 2
    assert names_of(st, st.states) == ["der(x)", "x"]


def test_pendulum_state_selection_follows_the_geometry():
    """Pendulum nearly horizontal (x ~ L, y small): now y, v are the good states."""
    tab, eqs = pendulum_table(first_order=True, theta0=1.35)
    st = run(tab, eqs)
    assert names_of(st, st.states) == ["v", "y"]


class _Pendulum(Component, type_name="test_structure.Pendulum"):
    """Point mass on a massless rod in Cartesian coordinates (index 3)."""
    m = Param("kg", 1.0)
    L = Param("m", 1.0)
    g = Param("m/s^2", 9.81)
    x = Var("m", 0.0)
    y = Var("m", -1.0, fixed=False)       # guesses: y, v follow from the constraint
    u = Var("m/s", 0.0)
    v = Var("m/s", 0.0, fixed=False)
    lam = Var("N/m", 9.81, fixed=False)

    def equations(self, m):
        m.eq(m.der(self.x), self.u, "kin_x")
        m.eq(m.der(self.y), self.v, "kin_y")
        m.eq(self.m * m.der(self.u), -self.lam * self.x, "force_x")
        m.eq(self.m * m.der(self.v), -self.lam * self.y - self.m * self.g, "force_y")
        m.eq(self.x ** 2 + self.y ** 2, self.L ** 2, "length")
        m.output("E", 0.5 * self.m * (self.u ** 2 + self.v ** 2) + self.m * self.g * self.y, "J")


def test_pendulum_integrated_conserves_length_and_energy():
    th0, L, g = 0.5, 1.0, 9.81
    c = Circuit("pendulum")
    c.add("p", "test_structure.Pendulum", start={"x": L * np.sin(th0), "y": -L * np.cos(th0)})
    model = build(c)
    # the states are declared variables (their start values are the initial conditions)
    assert [model.structure.name(v) for v in model.structure.states] == ["p.x", "p.u"]
    res = simulate(model, t_end=8.0, n_out=1601, rtol=1e-10, atol=1e-10)
    x, y = res["p.x"], res["p.y"]
    assert np.max(np.abs(x ** 2 + y ** 2 - L ** 2)) < 1e-9
    E = res["p.E"]
    assert np.ptp(E) < 1e-6 * abs(E[0])
    # period: exact (elliptic) T = 4 sqrt(L/g) K(k^2), k = sin(th0/2)
    t = res.t
    i = np.where((x[:-1] > 0) & (x[1:] <= 0))[0]
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    T = 4 * np.sqrt(L / g) * ellipk(np.sin(th0 / 2) ** 2)
    assert len(tc) >= 3
    assert np.diff(tc) == pytest.approx(T, rel=1e-5)
    # the multiplier is the rod tension per length: at the turning points lam = m g cos(th0)/L
    assert res["p.lam"][0] == pytest.approx(g * np.cos(th0), rel=1e-6)


def test_pendulum_start_velocity_is_honoured():
    """A start value on the state u is the initial condition; v follows from the
    differentiated constraint x u + y v = 0 (v is a dummy, algebraic)."""
    th0, u0 = 0.4, 0.3
    c = Circuit("pendulum2")
    c.add("p", "test_structure.Pendulum",
          start={"x": np.sin(th0), "y": -np.cos(th0), "u": u0})
    res = simulate(c, t_end=1.0, n_out=11, rtol=1e-10, atol=1e-10)
    assert res["p.u"][0] == pytest.approx(u0)
    assert res["p.v"][0] == pytest.approx(-np.sin(th0) * u0 / -np.cos(th0), rel=1e-6)
    E = res["p.E"]
    assert E[0] == pytest.approx(0.5 * u0 ** 2 / np.cos(th0) ** 2 - 9.81 * np.cos(th0))
    assert np.ptp(E) < 1e-7


# ----------------------------------------------------------------------------- BLT
def test_blt_order_of_a_lower_triangular_system_and_its_loop():
    tab, (a, b, c, d, e, f, x) = system("a", "b", "c", "d", "e", "f", ("x", 1.0))
    # given in scrambled order; the solution order is e1, e2, e3, {e4, e5}, e6
    eqs = {"e6": f - d * e, "e4": d + e - c, "e2": b - 2 * a, "e5": d - e - b,
           "e1": a - 1, "e3": c - b ** 2, "ode": tab.der(x) + x - a}
    st = run(tab, eqs)
    blocks = [[st.eq_names[k] for k in eb] for eb, _ in st.blocks]
    pos = {tuple(sorted(bk)): k for k, bk in enumerate(blocks)}
    chain = [("s.e1",), ("s.e2",), ("s.e3",), ("s.e4", "s.e5"), ("s.e6",)]
    assert all(c in pos for c in chain)
    assert [pos[c] for c in chain] == sorted(pos[c] for c in chain)
    assert pos[("s.ode",)] > pos[("s.e1",)]
    # the loop is reported by name, with its unknowns
    assert len(st.loops) == 1
    line = [r for r in st.report if r.startswith("algebraic loop")]
    assert len(line) == 1 and line[0].startswith("algebraic loop of 2: equations s.e4, s.e5 in ")
    assert sorted(line[0].rsplit(" in ", 1)[1].split(", ")) == ["d", "e"]
    # each block is solved for its matched variable
    for eb, vb in st.blocks:
        for k, v in zip(eb, vb):
            assert st.match[k] == v
    # only e1 (a) feeds the state derivative; the rest is output-only
    feeds = {tuple(sorted(st.eq_names[k] for k in eb)): fd for (eb, _), fd in
             zip(st.blocks, st.feeds)}
    assert feeds[("s.e1",)] and feeds[("s.ode",)]
    assert not any(feeds[c] for c in chain[1:])
    assert names_of(st, st.states) == ["x"]


def test_algebraic_loop_named_in_report():
    tab, (p, q, x) = system("p", "q", ("x", 0.0))
    eqs = {"valve": p - q ** 3 - x, "pipe": q + p - 1, "tank": tab.der(x) - q}
    st = run(tab, eqs)
    assert len(st.loops) == 1
    eb, vb = st.loops[0]
    assert sorted(st.eq_names[k] for k in eb) == ["s.pipe", "s.valve"]
    assert names_of(st, vb) == ["p", "q"]
    assert any(r.startswith("algebraic loop of 2: equations") and "s.pipe" in r and
               "s.valve" in r for r in st.report)


# ----------------------------------------------------------------------------- aliases
def test_alias_elimination_counting():
    tab = SymbolTable()
    internal = tab.new_var("vol.p", "vol", "Pa", start=1e5, fixed=True, kind="var")
    ports = [tab.new_var(f"c{k}.a.p", f"c{k}", "Pa", kind="port") for k in range(3)]
    m1 = tab.new_var("c0.a.m", "c0", "kg/s", kind="port")
    m2 = tab.new_var("c1.a.m", "c1", "kg/s", kind="port")
    closed = tab.new_var("c2.a.m", "c2", "kg/s", kind="port")
    exprs = [ports[1] - ports[0],          # p1 = p0               (alias)
             ports[2] - ports[1],          # p2 = p1               (alias)
             internal - ports[0],          # vol.p = p0            (alias)
             ports[2] - internal,          # closes a cycle        (kept: redundant)
             m1 + m2,                      # m1 = -m2              (signed alias)
             closed,                       # closed port: m = 0    (constant)
             ports[0] - 2 * m1]            # a 'law' with a factor 2: not an alias
    kinds = ["connection"] * 6 + ["connection"]
    names = [f"n.e{k}" for k in range(len(exprs))]
    alias, kept = eliminate_aliases(tab, exprs, names, kinds)
    assert kept == [3, 6]
    assert len(alias) == 5
    rep = tab.index["vol.p"]
    for k in range(3):
        assert alias[tab.index[f"c{k}.a.p"]] == (1.0, rep, 0.0)   # the component variable
    i1, i2 = tab.index["c0.a.m"], tab.index["c1.a.m"]
    assert (i1 in alias) != (i2 in alias)
    c, r, k0 = alias[i1] if i1 in alias else alias[i2]
    assert c == -1.0 and r in (i1, i2) and k0 == 0.0
    assert alias[tab.index["c2.a.m"]] == (0.0, None, 0.0)


def test_alias_count_in_report_of_a_square_system():
    tab = SymbolTable()
    x = tab.new_var("vol.p", "vol", "Pa", start=1.0, fixed=True, kind="var")
    pa = tab.new_var("vol.a.p", "vol", "Pa", kind="port")
    pb = tab.new_var("src.a.p", "src", "Pa", kind="port")
    ma = tab.new_var("vol.a.m", "vol", "kg/s", kind="port")
    mb = tab.new_var("src.a.m", "src", "kg/s", kind="port")
    # a flow source (2 kg/s out of its port) filling a volume: 3 of 5 equations are aliases
    exprs = [pa - x, tab.der(x) - ma, mb + 2.0, pb - pa, ma + mb]
    kinds = ["connection", "component", "component", "connection", "connection"]
    st = analyse(tab, exprs, ["vol.port", "vol.mass", "src.flow", "n.p", "n.m"],
                 ["vol", "vol", "src", "n", "n"], kinds)
    assert st.report[0] == "alias elimination removed 3 trivial equations (3 variables)"
    assert len(st.eqs) == 2
    assert names_of(st, st.states) == ["vol.p"]
    assert sorted(st.eq_names) == ["src.flow", "vol.mass"]
    assert not st.dummies and all(k == 0 for k in st.eq_order)


# ----------------------------------------------------------------------------- start values
def _filling(starts):
    """A 1 L volume filled from 100 bar through an orifice; ``starts`` maps component ->
    start values."""
    c = Circuit("filling")
    c.add("src", "hydraulic.PressureSource", p="100 bar")
    c.add("o", "hydraulic.Orifice", A="1 mm^2", start=starts.get("o"))
    c.add("v", "hydraulic.Volume", V="1 L", start=starts.get("v"))
    c.connect("src.a", "o.a")
    c.connect("o.b", "v.a")
    return c


@pytest.mark.parametrize("where", [("v", "a.p"), ("o", "b.p")])
def test_start_on_a_connected_variable_is_kept(where):
    """A netlist start on any member of a connection set sets the state it is the same
    variable as: the volume's pressure starts at 50 bar whether the start is given on its
    port or on the orifice's port (alias elimination moves it to the representative), and
    the filling then follows the orifice law (the pressure rises, never above the source)."""
    comp, key = where
    model = build(_filling({comp: {key: "50 bar"}}))
    res = simulate(model, t_end=5e-3, n_out=6)
    assert res["v.p"][0] == pytest.approx(50e5, rel=1e-12)
    assert np.all(np.diff(res["v.p"]) > 0) and res["v.p"][-1] < 100e5
    assert any("start of" in line for line in model.structure.report)


def test_conflicting_starts_on_one_connected_variable_are_an_error():
    with pytest.raises(StructureError) as err:
        build(_filling({"o": {"b.p": "40 bar"}, "v": {"a.p": "50 bar"}}))
    msg = str(err.value)
    assert "conflicting start values" in msg and "v.a.p" in msg and "o.b.p" in msg
